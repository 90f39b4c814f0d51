//! Incremental clustering of siblings (paper §3.4, DESIGN §6).
//!
//! Markers are scanned in TDCB order; the first free marker seeds a cluster and every later
//! free marker joins it when both its ranges to the seed are within the thresholds (no
//! linkage update). Clusters are numbered in creation order: cluster 0 is the top of the body.

use crate::ranges::RangeMatrix;

/// Marks a marker that belongs to no cluster (excluded from inference).
pub const NONE: u16 = u16::MAX;

/// Thresholds of both measures, in mm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thresholds {
    /// T_R, on R^E.
    pub e: f32,
    /// T_C, on R^C.
    pub c: f32,
}

impl Thresholds {
    /// Whether markers i and j pass both thresholds.
    pub fn related(&self, r: &RangeMatrix, i: usize, j: usize) -> bool {
        let x = r.get(i, j);
        x.e <= self.e && x.c <= self.c
    }
}

/// Clusters the markers of `order`; writes each marker's cluster into `cluster_of` (others
/// keep [`NONE`]) and each cluster's seed into `seeds`. Returns the number of clusters.
pub fn cluster(
    order: &[u16],
    r: &RangeMatrix,
    t: &Thresholds,
    cluster_of: &mut [u16],
    seeds: &mut [u16],
) -> usize {
    for c in cluster_of.iter_mut() {
        *c = NONE;
    }
    let mut count = 0;
    for (pos, &seed) in order.iter().enumerate() {
        let s = seed as usize;
        if s >= cluster_of.len() || cluster_of[s] != NONE || count >= seeds.len() {
            continue;
        }
        cluster_of[s] = count as u16;
        seeds[count] = seed;
        for &j in &order[pos + 1..] {
            let ju = j as usize;
            if ju < cluster_of.len() && cluster_of[ju] == NONE && t.related(r, s, ju) {
                cluster_of[ju] = count as u16;
            }
        }
        count += 1;
    }
    count
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ranges::PairRanges;

    #[test]
    fn seeds_take_later_related_markers_without_linkage() {
        // 4 markers: 0~1, 1~2 (but 0 and 2 unrelated), 3 alone.
        let m = 4;
        let mut t = [PairRanges { e: 100.0, c: 100.0 }; 6];
        t[crate::pair_index(m, 0, 1)] = PairRanges { e: 1.0, c: 1.0 };
        t[crate::pair_index(m, 1, 2)] = PairRanges { e: 1.0, c: 1.0 };
        let r = RangeMatrix::new(m, &t).unwrap();
        let th = Thresholds { e: 5.0, c: 5.0 };
        let mut of = [0u16; 4];
        let mut seeds = [0u16; 4];
        let n = cluster(&[0, 1, 2, 3], &r, &th, &mut of, &mut seeds);
        assert_eq!(n, 3);
        assert_eq!(
            of,
            [0, 0, 1, 2],
            "2 is not related to seed 0: no linkage update"
        );
        assert_eq!(&seeds[..3], &[0, 2, 3]);
        // Both measures must pass.
        let th_c = Thresholds { e: 5.0, c: 0.5 };
        let n = cluster(&[0, 1, 2, 3], &r, &th_c, &mut of, &mut seeds);
        assert_eq!(n, 4);
    }
}
