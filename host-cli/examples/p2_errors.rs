//! Relative error of streaming vs exact ranges by pair class (study tool).
//! Usage: cargo run --release -p fbm --example p2_errors -- FRAMES [STRIDE] [baseline] [quadruped] [seed N]
use fbm::infer::pipeline;
use fbm::infer::settings::Settings;
use fbm::study::synth::{generate, RigKind, SynthOptions};

fn main() {
    let frames: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(10_000);
    let args: Vec<String> = std::env::args().collect();
    let has = |w: &str| args.iter().any(|a| a == w);
    let seed = args
        .iter()
        .position(|a| a == "seed")
        .and_then(|i| args.get(i + 1)?.parse().ok())
        .unwrap_or(1);
    let o = SynthOptions {
        rig: if has("quadruped") {
            RigKind::Quadruped
        } else {
            RigKind::Human
        },
        frames,
        noise: 1.0,
        gaps: 0.1,
        seed,
        ..SynthOptions::default()
    };
    let (rec, truth) = generate(&o);
    let stride: u8 = std::env::args()
        .nth(2)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1);
    let p = Settings {
        stride,
        ..Settings::default()
    }
    .params(&rec)
    .unwrap();
    let (_, samples) = pipeline::marker_pass(&rec, &p).unwrap();
    let m = rec.markers();
    let ex = pipeline::exact_ranges(&samples, m, &p);
    let st = if has("baseline") {
        pipeline::baseline_ranges(&samples, m, &p)
    } else {
        pipeline::streaming_ranges(&samples, m, &p)
    };
    let seg = |l: &str| {
        truth
            .segments
            .iter()
            .find(|(_, v)| v.iter().any(|x| x == l))
            .map(|(k, _)| k.clone())
    };
    let mut by: std::collections::BTreeMap<&str, (Vec<f64>, Vec<f64>)> = Default::default();
    for a in 0..m {
        for b in a + 1..m {
            let k = fbm_nostd::pair_index(m, a, b);
            let class =
                if seg(&rec.labels[a]).is_some() && seg(&rec.labels[a]) == seg(&rec.labels[b]) {
                    "same"
                } else {
                    "other"
                };
            let e = by.entry(class).or_default();
            e.0.push(((st[k].e - ex[k].e) / ex[k].e).abs() as f64);
            e.1.push(((st[k].c - ex[k].c) / ex[k].c).abs() as f64);
            if has("verbose") && ((st[k].c - ex[k].c) / ex[k].c).abs() > 0.1 {
                println!(
                    "{} {} exact {} streaming {}",
                    rec.labels[a], rec.labels[b], ex[k].c, st[k].c
                );
            }
        }
    }
    for (c, (mut e, mut cc)) in by {
        e.sort_by(f64::total_cmp);
        cc.sort_by(f64::total_cmp);
        let q = |v: &Vec<f64>, p: f64| v[((v.len() - 1) as f64 * p) as usize] * 100.0;
        println!("{c:>5} n={:4}  E median {:.2}% p95 {:.2}% max {:.2}%   C median {:.2}% p95 {:.2}% max {:.2}%", e.len(), q(&e, 0.5), q(&e, 0.95), q(&e, 1.0), q(&cc, 0.5), q(&cc, 0.95), q(&cc, 1.0));
    }
}
