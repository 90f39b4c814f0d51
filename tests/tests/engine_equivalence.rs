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

/// The core engine fed frame by frame (a device) and by blocks over the host's threads
/// (`fbm replay`) ends in the same pair states, bit for bit, at every stride, blocks ending
/// mid-way included.
#[test]
fn blocks_over_threads_equal_frame_by_frame() {
    use fbm::infer::pipeline::{Buffers, Threads};
    use fbm_nostd::ranges::MarkerSample;
    let (rec, _) = generate(&SynthOptions {
        rig: RigKind::Quadruped,
        frames: 2500,
        gaps: 0.1,
        seed: 9,
        ..SynthOptions::default()
    });
    let m = rec.markers();
    for stride in [1u8, 3] {
        let p = fbm_nostd::params::Params {
            stride,
            ..Settings::default().params(&rec).unwrap()
        };
        let (mut one, mut blocks) = (Buffers::new(m), Buffers::new(m));
        let mut a = fbm_nostd::Engine::<64>::new(p, m, one.storage()).unwrap();
        let mut b = fbm_nostd::Engine::<64>::new(p, m, blocks.storage()).unwrap();
        let frames: Vec<Vec<Option<[f32; 3]>>> = rec.iter_frames().map(|f| f.to_vec()).collect();
        for f in &frames {
            a.push_frame(f).unwrap();
        }
        let mut samples = vec![MarkerSample::MISSING; 300 * m];
        for block in frames.chunks(300) {
            let flat: Vec<Option<[f32; 3]>> = block.concat();
            b.push_block(&flat, &mut samples, &Threads).unwrap();
        }
        assert_eq!(a.frames(), b.frames());
        assert!(
            one.pairs == blocks.pairs,
            "stride {stride}: pair states differ"
        );
    }
}

/// The budget against figures counted by hand from the core's types: a pair is two
/// `Tails` of a `u32` count, two hot `f32`s and 44 bytes of state (112 bytes, DESIGN's bound); the
/// finish buffer is one `PairRanges` (two `f32`) per pair.
#[test]
fn budget_for_53_markers_is_the_hand_count() {
    let b = budget(53);
    println!("{b:?}");
    let per_pair = 2 * (4 + 8 + 44);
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
