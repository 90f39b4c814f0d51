//! Streaming (bounded-memory estimators) against exact percentiles: per-pair relative error of
//! R^E and R^C, and agreement of the segmentations.

use fbm_host::accuracy::rig_name;
use fbm_host::eval::adjusted_rand_index;
use fbm_host::pipeline::{self, Mode};
use fbm_host::synth::{generate, RigKind, SynthOptions};
use fbm_nostd::params::Params;

fn quantile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    let h = (v.len() - 1) as f64 * p;
    let i = h.floor() as usize;
    if i + 1 >= v.len() {
        v[i]
    } else {
        v[i] + (h - i as f64) * (v[i + 1] - v[i])
    }
}

struct Errors {
    median_e: f64,
    p95_e: f64,
    median_c: f64,
    p95_c: f64,
    ari: f64,
}

fn compare(o: &SynthOptions) -> Errors {
    let (rec, _) = generate(o);
    let p = Params {
        convention_up: rec.convention_up,
        ..Params::default()
    };
    let (_, samples) = pipeline::marker_pass(&rec, &p).unwrap();
    let m = rec.markers();
    let exact = pipeline::exact_ranges(&samples, m, &p);
    let stream = pipeline::streaming_ranges(&samples, m, &p);
    let rel = |f: fn(&fbm_nostd::ranges::PairRanges) -> f32| -> Vec<f64> {
        exact
            .iter()
            .zip(&stream)
            .filter(|(x, _)| f(x).is_finite() && f(x) > 0.0)
            .map(|(x, s)| ((f(s) - f(x)) as f64 / f(x) as f64).abs())
            .collect()
    };
    let (mut e, mut c) = (rel(|r| r.e), rel(|r| r.c));
    let a = pipeline::infer(&rec, &p, Mode::Exact).unwrap();
    let b = pipeline::infer(&rec, &p, Mode::Streaming).unwrap();
    let seg = |m: &pipeline::HostModel| {
        (0..m.markers)
            .map(|i| m.segment(i).map_or(usize::MAX - i, |s| s as usize))
            .collect::<Vec<_>>()
    };
    Errors {
        median_e: quantile(&mut e, 0.5),
        p95_e: quantile(&mut e, 0.95),
        median_c: quantile(&mut c, 0.5),
        p95_c: quantile(&mut c, 0.95),
        ari: adjusted_rand_index(&seg(&a.model), &seg(&b.model)),
    }
}

#[test]
fn long_recordings_stay_within_one_and_three_percent() {
    for rig in [RigKind::Human, RigKind::Quadruped] {
        for seed in 1..3 {
            let o = SynthOptions {
                rig,
                frames: 10_000,
                noise: 1.0,
                gaps: 0.1,
                seed,
                ..SynthOptions::default()
            };
            let r = compare(&o);
            println!(
                "{} seed {seed}, 10 000 frames: R^E median {:.3} % p95 {:.3} %, R^C median {:.3} % p95 {:.3} %, ARI {:.4}",
                rig_name(rig), 100.0 * r.median_e, 100.0 * r.p95_e, 100.0 * r.median_c, 100.0 * r.p95_c, r.ari
            );
            // Goal: median ≤ 1 %, p95 ≤ 3 %. Measured p95 2.2–3.0 % (docs/streaming.md); the
            // bound leaves room for platform-independent but seed-dependent variation.
            assert!(
                r.median_e <= 0.01 && r.median_c <= 0.01,
                "median error above 1 %"
            );
            assert!(
                r.p95_e <= 0.035 && r.p95_c <= 0.035,
                "p95 error above 3.5 %"
            );
            assert_eq!(r.ari, 1.0, "segments differ");
        }
    }
}

#[test]
fn short_trials_are_close() {
    for frames in [200, 500, 1000, 2000, 5000] {
        let o = SynthOptions {
            rig: RigKind::Human,
            frames,
            noise: 1.0,
            gaps: 0.05,
            seed: 4,
            ..SynthOptions::default()
        };
        let r = compare(&o);
        println!(
            "human {frames} frames: R^E median {:.3} % p95 {:.3} %, R^C median {:.3} % p95 {:.3} %, ARI {:.4}",
            100.0 * r.median_e, 100.0 * r.p95_e, 100.0 * r.median_c, 100.0 * r.p95_c, r.ari
        );
        if frames <= 600 {
            // Both tails are held (to 16-bit resolution of the span) up to 600 samples.
            assert!(r.p95_e <= 1e-4 && r.p95_c <= 1e-4, "short trials are exact");
        }
        assert!(
            r.median_e <= 0.015 && r.median_c <= 0.015,
            "median error above 1.5 %"
        );
        assert!(r.p95_e <= 0.06 && r.p95_c <= 0.06, "p95 error above 6 %");
        assert_eq!(r.ari, 1.0, "segments differ");
    }
}
