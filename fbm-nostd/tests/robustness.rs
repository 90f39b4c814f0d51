//! The engine never panics: arbitrary frames (NaN, ±inf, huge, missing, identical) end in a
//! model or a typed error.

use fbm_nostd::engine::{Engine, Storage};
use fbm_nostd::error::Buffer;
use fbm_nostd::ranges::{PairRanges, PairState};
use fbm_nostd::{pairs, Error, Params};
use proptest::prelude::*;

const M: usize = 8;

fn run(frames: &[Vec<Option<[f32; 3]>>], markers: usize) -> Result<usize, Error> {
    let n = pairs(markers);
    let mut table = vec![PairState::EMPTY; n];
    let mut ranges = vec![PairRanges::UNKNOWN; n];
    let storage = Storage {
        pairs: &mut table,
        ranges: &mut ranges,
    };
    let mut e = Engine::<M>::new(Params::default(), markers, storage)?;
    for f in frames {
        e.push_frame(f)?;
    }
    e.finish().map(|m| m.segments.len())
}

fn coord() -> impl Strategy<Value = f32> {
    prop_oneof![
        4 => -2000.0f32..2000.0,
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(f32::NEG_INFINITY),
        1 => Just(f32::MAX),
        1 => Just(0.0f32),
    ]
}

fn sample() -> impl Strategy<Value = Option<[f32; 3]>> {
    prop_oneof![1 => Just(None), 4 => (coord(), coord(), coord()).prop_map(|(x, y, z)| Some([x, y, z]))]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn arbitrary_frames_never_panic(frames in prop::collection::vec(prop::collection::vec(sample(), M), 0..120)) {
        let _ = run(&frames, M);
    }
}

#[test]
fn no_frames_and_one_frame_are_errors() {
    assert_eq!(run(&[], 5), Err(Error::NoFrames));
    let one = vec![vec![Some([1.0, 2.0, 3.0]); 5]];
    assert!(run(&one, 5).is_err());
}

#[test]
fn identical_positions_are_no_motion() {
    let frames: Vec<_> = (0..200)
        .map(|_| {
            (0..6)
                .map(|k| Some([k as f32 * 100.0, 0.0, 1000.0]))
                .collect()
        })
        .collect();
    assert!(matches!(run(&frames, 6), Err(Error::NoMotion { .. })));
}

#[test]
fn all_missing_markers_are_too_few() {
    let frames: Vec<_> = (0..100).map(|_| vec![None; 6]).collect();
    assert_eq!(run(&frames, 6), Err(Error::TooFewMarkers { usable: 0 }));
}

#[test]
fn more_markers_than_capacity_is_an_error() {
    assert_eq!(
        run(&[], M + 1),
        Err(Error::TooManyMarkers {
            markers: M as u32 + 1,
            capacity: M as u32
        })
    );
}

#[test]
fn short_storage_is_an_error() {
    let mut table = vec![PairState::EMPTY; 2];
    let mut ranges = vec![PairRanges::UNKNOWN; 3];
    let storage = Storage {
        pairs: &mut table,
        ranges: &mut ranges,
    };
    assert!(matches!(
        Engine::<M>::new(Params::default(), 3, storage),
        Err(Error::BufferTooSmall {
            what: Buffer::Pairs,
            ..
        })
    ));
}

#[test]
fn wrong_frame_width_is_an_error() {
    let frames = vec![vec![Some([0.0, 0.0, 0.0]); 4]];
    assert_eq!(
        run(&frames, 5),
        Err(Error::FrameWidth {
            expected: 5,
            got: 4
        })
    );
}

/// A moving 8-marker recording (two rigid bars hinged together) with corrupted samples, so
/// inference reaches every stage.
fn corrupted(n: usize, hits: &[(usize, usize, f32)]) -> Vec<Vec<Option<[f32; 3]>>> {
    let mut frames: Vec<Vec<Option<[f32; 3]>>> = (0..n)
        .map(|f| {
            let a = f as f32 * 0.05;
            (0..M)
                .map(|k| {
                    let r = 100.0 + 40.0 * (k % 4) as f32;
                    let ang = if k < 4 {
                        0.3 * libm::sinf(a)
                    } else {
                        1.2 * libm::sinf(a * 1.7)
                    };
                    Some([
                        r * libm::cosf(ang) + k as f32,
                        r * libm::sinf(ang),
                        1000.0 + (k / 4) as f32 * 300.0,
                    ])
                })
                .collect()
        })
        .collect();
    for &(f, k, v) in hits {
        if let Some(s) = frames.get_mut(f % n).and_then(|fr| fr.get_mut(k % M)) {
            *s = if v.is_nan() { None } else { Some([v, v, v]) };
        }
    }
    frames
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn corrupted_motion_never_panics(hits in prop::collection::vec((0usize..400, 0usize..M, coord()), 0..200)) {
        let _ = run(&corrupted(400, &hits), M);
    }
}

#[test]
fn clean_motion_gives_a_model() {
    assert!(run(&corrupted(400, &[]), M).is_ok());
}

fn range() -> impl Strategy<Value = f32> {
    prop_oneof![
        4 => 0.0f32..500.0,
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(0.0f32),
        1 => Just(f32::MAX),
        1 => Just(1e-30f32),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    /// The segmentation and the tree on any pair table (unknown, zero, huge ranges) return
    /// a partition of the markers and a tree with one root, without panicking.
    #[test]
    fn spectral_segments_and_the_tree_take_any_ranges(
        m in 1usize..14,
        values in prop::collection::vec(range(), 91),
        split in prop_oneof![Just(0.0f32), Just(4.0f32)],
    ) {
        use fbm_nostd::cluster::{Thresholds, NONE};
        use fbm_nostd::parents::Clusters;
        use fbm_nostd::ranges::RangeMatrix;
        use fbm_nostd::spectral::{segments, workspace_len, Spectral};
        let table: Vec<PairRanges> = values[..pairs(m)].iter().map(|&e| PairRanges { e, c: e }).collect();
        let r = RangeMatrix::new(m, &table).unwrap();
        let order: Vec<u16> = (0..m as u16).rev().collect();
        let mut work = vec![0.0f32; workspace_len(m)];
        let (mut of, mut seeds) = (vec![NONE; m], vec![0u16; m]);
        let s = Spectral {
            scale_neighbour: 2,
            split_ratio: split,
            split_floor: 1.0,
        };
        let k = segments::<16>(&order, &r, &s, &mut work, &mut of, &mut seeds);
        prop_assert!(k >= 1 && k <= m);
        prop_assert!(of.iter().all(|&g| (g as usize) < k), "{of:?}");
        let cl = Clusters { order: &order, cluster_of: &of, seeds: &seeds[..k] };
        let mut roots = 0;
        let hub = |p: &[u16]| fbm_nostd::spanning::hub::<16>(p, |_| 1);
        fbm_nostd::spanning::spanning::<16>(&cl, &r, &Thresholds { e: 10.0, c: 10.0 }, m % 3, hub, |_, l| {
            roots += usize::from(l.parent == NONE);
        });
        prop_assert_eq!(roots, 1);
        let members: Vec<u16> = (0..m as u16).collect();
        let _ = fbm_nostd::spectral::merge_ratio::<16>(&r, &members, &mut work);
    }
}
