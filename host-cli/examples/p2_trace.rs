//! Traces one pair's streaming vs exact R^C percentiles as frames accumulate (study tool).
use fbm_host::pipeline;
use fbm_host::synth::{generate, RigKind, SynthOptions};
use fbm_nostd::params::Params;
use fbm_nostd::ranges::{cosine, percentile_type7, DualQuantile, QuantileConfig};

fn main() {
    let o = SynthOptions { rig: RigKind::Human, frames: 10_000, noise: 1.0, gaps: 0.1, seed: 1, ..SynthOptions::default() };
    let (rec, _) = generate(&o);
    let p = Params { convention_up: rec.convention_up, ..Params::default() };
    let (_, samples) = pipeline::marker_pass(&rec, &p).unwrap();
    let m = rec.markers();
    let idx = |l: &str| rec.labels.iter().position(|x| x == l).unwrap();
    let (a, b) = (idx(std::env::args().nth(1).as_deref().unwrap_or("LUAA")), idx(std::env::args().nth(2).as_deref().unwrap_or("LUAB")));
    let cfg = QuantileConfig::new(p.levels_c);
    let stream: Vec<String> = samples.chunks_exact(m).filter_map(|fr| cosine(&fr[a], &fr[b])).map(|d| d.to_string()).collect();
    std::fs::write("/tmp/stream.txt", stream.join("\n")).unwrap();
    let mut q = DualQuantile::new();
    let mut all = Vec::new();
    for fr in samples.chunks_exact(m) {
        if let Some(d) = cosine(&fr[a], &fr[b]) {
            q.push(&cfg, d);
            all.push(d);
            if all.len() % 1000 == 0 || all.len() == 501 || all.len() == 600 {
                let mut s = all.clone();
                s.sort_by(f32::total_cmp);
                let ex = |pp: f32| percentile_type7(s.len() as u32, pp, |i| s[i as usize]);
                let (lo, hi) = q.estimate(&cfg).unwrap();
                println!("n={:5} exact lo {:.4} hi {:.4} | p2 lo {:.4} hi {:.4} | max {:.3} p90 {:.3}", all.len(), ex(0.01), ex(0.99), lo, hi, s[s.len()-1], ex(0.9));
            }
        }
    }
}
