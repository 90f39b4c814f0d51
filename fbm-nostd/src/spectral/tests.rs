use super::*;
use crate::ranges::PairRanges;
extern crate std;
use std::vec::Vec;

/// Ranges of markers in `groups` (group of each marker): a few mm within a group (varied,
/// as soft tissue makes them), `far` mm across.
fn table(groups: &[u16], far: f32) -> Vec<PairRanges> {
    let m = groups.len();
    let mut t = std::vec![PairRanges { e: far, c: far }; crate::pairs(m)];
    for a in 0..m {
        for b in a + 1..m {
            if groups[a] == groups[b] {
                let e = 2.0 + ((a * 7 + b * 3) % 5) as f32 * 0.5;
                t[crate::pair_index(m, a, b)] = PairRanges { e, c: e };
            }
        }
    }
    t
}

#[test]
fn three_rigid_groups_are_three_segments_numbered_from_the_top() {
    let groups = [2u16, 0, 1, 0, 2, 1, 0, 1, 2, 2];
    let t = table(&groups, 60.0);
    let r = RangeMatrix::new(groups.len(), &t).unwrap();
    // TDCB order: marker 1 first, so its group is segment 0.
    let order: Vec<u16> = [1u16, 0, 2, 3, 4, 5, 6, 7, 8, 9].to_vec();
    let mut work = std::vec![0.0f32; workspace_len(10)];
    let (mut of, mut seeds) = ([0u16; 10], [0u16; 10]);
    let s = Spectral {
        scale_neighbour: 2,
        split_ratio: 4.0,
        split_floor: 1.0,
    };
    let k = segments::<16>(&order, &r, &s, &mut work, &mut of, &mut seeds);
    assert_eq!(k, 3);
    assert_eq!(&seeds[..3], &[1, 0, 2]);
    for (x, &g) in groups.iter().enumerate() {
        let want = [0u16, 2, 1][g as usize];
        assert_eq!(of[x], want, "marker {x}");
    }
    // Too short storage: nothing.
    assert_eq!(
        segments::<16>(&order, &r, &s, &mut work[..10], &mut of, &mut seeds),
        0
    );
}

#[test]
fn a_cluster_of_two_groups_has_a_high_merge_ratio() {
    let groups = [0u16, 0, 0, 1, 1, 1];
    let t = table(&groups, 20.0);
    let r = RangeMatrix::new(6, &t).unwrap();
    let mut work = std::vec![0.0f32; workspace_len(6)];
    let two = merge_ratio::<8>(&r, &[0, 1, 2, 3, 4, 5], &mut work);
    let one = merge_ratio::<8>(&r, &[0, 1, 2], &mut work);
    assert!(two > MAY_HOLD_TWO && one < MAY_HOLD_TWO, "{two} {one}");
    assert!(merge_ratio::<8>(&r, &[0, 1], &mut work).is_nan());
    // More than 64 markers (a host's capacity): the same.
    let groups: Vec<u16> = (0..70).map(|i| (i / 35) as u16).collect();
    let t = table(&groups, 20.0);
    let r = RangeMatrix::new(70, &t).unwrap();
    let mut work = std::vec![0.0f32; workspace_len(70)];
    let all: Vec<u16> = (0..70).collect();
    assert!(merge_ratio::<128>(&r, &all, &mut work) > MAY_HOLD_TWO);
    assert!(merge_ratio::<128>(&r, &all[..35], &mut work) < MAY_HOLD_TWO);
}
