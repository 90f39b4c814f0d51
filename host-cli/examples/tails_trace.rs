//! Study aid: one pair's D^C stream through both estimators, against exact percentiles.
//! Usage: cargo run --release -p fbm --example tails_trace -- FRAMES A B [e]
use fbm::infer::pipeline;
use fbm::infer::settings::Settings;
use fbm::study::synth::{generate, RigKind, SynthOptions};
use fbm_nostd::ranges::{self, p2};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let frames: usize = args[1].parse().unwrap();
    let o = SynthOptions {
        rig: RigKind::Human,
        frames,
        noise: 1.0,
        gaps: 0.1,
        seed: 1,
        ..SynthOptions::default()
    };
    let (rec, _) = generate(&o);
    let p = Settings::default().params(&rec).unwrap();
    let (_, samples) = pipeline::marker_pass(&rec, &p).unwrap();
    let m = rec.markers();
    let ia = rec.labels.iter().position(|l| *l == args[2]).unwrap();
    let ib = rec.labels.iter().position(|l| *l == args[3]).unwrap();
    let use_e = args.get(4).map(|s| s == "e").unwrap_or(false);
    let stream: Vec<f32> = samples
        .chunks_exact(m)
        .filter_map(|f| {
            if use_e {
                ranges::distance(&f[ia], &f[ib])
            } else {
                ranges::cosine(&f[ia], &f[ib])
            }
        })
        .collect();
    let levels = if use_e { p.levels_e } else { p.levels_c };
    let cfg = ranges::QuantileConfig::new(levels);
    let bcfg = p2::QuantileConfig::new(levels);
    let mut t = ranges::Tails::new();
    let mut b = p2::DualQuantile::new();
    let pct = |v: &[f32], q: f32| {
        let mut s = v.to_vec();
        s.sort_by(f32::total_cmp);
        ranges::percentile_type7(s.len() as u32, q, |i| s[i as usize])
    };
    for (i, &x) in stream.iter().enumerate() {
        t.push(&cfg, x);
        b.push(&bcfg, x);
        let n = i + 1;
        if n % 1000 == 0 || n == stream.len() {
            let w = &stream[..n];
            let (tl, th) = t.estimate(&cfg).unwrap();
            let (bl, bh) = b.estimate(&bcfg).unwrap();
            println!(
                "n={n:6} exact lo {:.3} hi {:.3} | new {:.3} {:.3} | base {:.3} {:.3}",
                pct(w, levels.lo),
                pct(w, levels.hi),
                tl,
                th,
                bl,
                bh
            );
        }
    }
}
