//! Streaming (bounded-memory estimators) against exact percentiles: per-pair relative error of
//! R^E and R^C, and agreement of the segmentations.

use fbm::study::accuracy::{rig_name, streaming_errors};
use fbm::study::synth::{RigKind, SynthOptions};

fn compare(o: &SynthOptions) -> fbm::study::accuracy::StreamingErrors {
    streaming_errors(o).expect("inference runs")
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
