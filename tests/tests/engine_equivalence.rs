//! The host's multi-threaded streaming ranges equal one core engine fed frame by frame
//! (`pipeline::replay`, what `fbm replay` runs), bit for bit; and the budget the CLI reports is what the core's types take.

use fbm::device::budget::budget;
use fbm::infer::pipeline::{infer, replay, Mode};
use fbm::infer::settings::Settings;
use fbm::study::synth::{generate, RigKind, SynthOptions};
use fbm_nostd::ranges::PairState;

#[test]
fn threaded_streaming_equals_the_engine() {
    for rig in [RigKind::Human, RigKind::Quadruped] {
        let (rec, _) = generate(&SynthOptions {
            rig,
            frames: 3000,
            gaps: 0.1,
            seed: 5,
            ..SynthOptions::default()
        });
        let p = Settings::default().params(&rec).unwrap();
        let host = infer(&rec, &p, Mode::Streaming).unwrap();
        let device = replay(&rec, &p).unwrap();
        assert_eq!(host.model, device.model, "models differ");
        let same_bits = host
            .ranges
            .iter()
            .zip(&device.ranges)
            .all(|(a, b)| a.e.to_bits() == b.e.to_bits() && a.c.to_bits() == b.c.to_bits());
        assert!(same_bits, "ranges differ");
    }
}

#[test]
fn budget_for_53_markers_fits_the_design() {
    let b = budget(53);
    println!("{b:?}");
    assert_eq!(b.bytes_per_pair, std::mem::size_of::<PairState>());
    assert!(b.bytes_per_pair <= 112);
    assert_eq!(b.pairs, 1378);
    assert_eq!(b.pair_table_bytes, 1378 * b.bytes_per_pair);
    assert!(b.total_bytes < 192 * 1024, "{} bytes", b.total_bytes);
}
