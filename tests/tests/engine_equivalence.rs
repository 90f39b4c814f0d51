//! The host's multi-threaded streaming ranges equal one core engine fed frame by frame
//! (`pipeline::replay`, what `fbm replay` runs), bit for bit; and the budget the CLI reports is the hand count of the core's types.

use fbm::device::budget::budget;
use fbm::infer::pipeline::{infer, replay, Mode};
use fbm::infer::settings::Settings;
use fbm::study::synth::{generate, RigKind, SynthOptions};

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

/// The budget against figures counted by hand from the core's types: a pair is two
/// `DualQuantile`s of a `u32` count and 52 bytes of state (112 bytes, DESIGN's bound); the
/// finish buffer is one `PairRanges` (two `f32`) per pair.
#[test]
fn budget_for_53_markers_is_the_hand_count() {
    let b = budget(53);
    println!("{b:?}");
    let per_pair = 2 * (4 + 52);
    assert_eq!(b.bytes_per_pair, per_pair);
    assert!(b.bytes_per_pair <= 112, "DESIGN bounds a pair at 112 bytes");
    assert_eq!(b.pairs, 53 * 52 / 2);
    assert_eq!(b.pair_table_bytes, 1378 * 112);
    assert_eq!(b.ranges_bytes, 1378 * 2 * 4);
    // No scratch of its own: the spectral segmentation's two 53 × 53 f32 matrices fit in the
    // spent pair table.
    assert_eq!(b.scratch_bytes, 0);
    assert!(2 * 53 * 53 * 4 <= b.pair_table_bytes);
    assert!(b.total_bytes < 192 * 1024, "{} bytes", b.total_bytes);
}
