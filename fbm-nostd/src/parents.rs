//! Parent of each sibling cluster by bottom-up voting (paper §3.5) and the multi-parent
//! extended sets (paper §5.3, DESIGN §7).
//!
//! Clusters are visited from last to first. Each marker of cluster c proposes its f
//! non-excluded markers (outside c and its current subtree) with the smallest R^E; each
//! proposal is a vote for the proposed marker's cluster. Most votes wins; ties go to the
//! smallest summed R^E of the votes, then to the lower cluster index. Only the last cluster
//! visited (cluster 0) can be left with nothing to propose, and it always is: the result is a
//! tree with exactly one root.

use crate::cluster::{Thresholds, NONE};
use crate::ranges::RangeMatrix;

/// Most markers kept in one cluster's extended set.
pub const MAX_EXTENDED: usize = 8;

/// Largest number of parent candidates per marker.
pub const MAX_CANDIDATES: usize = 8;

/// Whether cluster `k` is `c` or lies in the subtree below `c` (walk bounded by `parent.len()`).
pub fn in_subtree(parent: &[u16], k: usize, c: usize) -> bool {
    let mut x = k;
    for _ in 0..=parent.len() {
        if x == c {
            return true;
        }
        match parent.get(x) {
            Some(&p) if p != NONE => x = p as usize,
            _ => return false,
        }
    }
    false
}

/// Inputs of the parent stage.
#[derive(Clone, Copy, Debug)]
pub struct Clusters<'a> {
    /// Markers in TDCB order.
    pub order: &'a [u16],
    /// Cluster of each marker, [`NONE`] if excluded.
    pub cluster_of: &'a [u16],
    /// Seed of each cluster.
    pub seeds: &'a [u16],
}

/// Result for one cluster.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Link {
    /// Parent cluster, [`NONE`] for the root.
    pub parent: u16,
    /// Markers of the parent cluster in this cluster's extended set.
    pub extended: heapless::Vec<u16, MAX_EXTENDED>,
    /// Extended-set members dropped because the set was full.
    pub dropped: u16,
}

/// The f best candidates of marker `i` for cluster `c`: (marker, R^E), ascending.
fn candidates(
    i: usize,
    c: usize,
    cl: &Clusters,
    parent: &[u16],
    r: &RangeMatrix,
    f: usize,
) -> heapless::Vec<(u16, f32), MAX_CANDIDATES> {
    let mut best: heapless::Vec<(u16, f32), MAX_CANDIDATES> = heapless::Vec::new();
    for &j in cl.order {
        let k = cl.cluster_of.get(j as usize).copied().unwrap_or(NONE);
        if k == NONE || k as usize >= parent.len() || in_subtree(parent, k as usize, c) {
            continue;
        }
        let e = r.get(i, j as usize).e;
        let pos = best.iter().position(|&(_, b)| e < b).unwrap_or(best.len());
        if pos < f {
            if best.len() == f {
                best.pop();
            }
            let _ = best.insert(pos, (j, e));
        }
    }
    best
}

/// The link of cluster `c` to `parent`: its extended set holds the markers of `candidates`
/// that belong to the parent and pass both thresholds with `c`'s seed (in that order).
pub fn link(
    cl: &Clusters,
    r: &RangeMatrix,
    t: &Thresholds,
    c: usize,
    parent: u16,
    candidates: &[u16],
) -> Link {
    let mut link = Link {
        parent,
        ..Link::default()
    };
    if parent == NONE {
        return link;
    }
    let seed = cl.seeds[c] as usize;
    for &x in candidates {
        let in_parent = cl.cluster_of.get(x as usize) == Some(&parent);
        if in_parent && t.related(r, x as usize, seed) && link.extended.push(x).is_err() {
            link.dropped += 1;
        }
    }
    link
}

/// Caller-owned working storage of the vote, each at least one entry per cluster.
#[derive(Debug)]
pub struct Scratch<'a> {
    /// Parent of each cluster as it is decided.
    pub parent: &'a mut [u16],
    /// Votes per cluster.
    pub votes: &'a mut [u16],
    /// Summed R^E of the votes per cluster.
    pub sums: &'a mut [f32],
}

/// Runs the vote for every cluster and hands each cluster's [`Link`] to `on_link`.
pub fn parents(
    cl: &Clusters,
    r: &RangeMatrix,
    t: &Thresholds,
    f: usize,
    scratch: Scratch,
    mut on_link: impl FnMut(usize, Link),
) {
    let Scratch {
        parent,
        votes,
        sums,
    } = scratch;
    let n = cl
        .seeds
        .len()
        .min(parent.len())
        .min(votes.len())
        .min(sums.len());
    let f = f.clamp(1, MAX_CANDIDATES);
    for p in parent[..n].iter_mut() {
        *p = NONE;
    }
    for c in (0..n).rev() {
        votes[..n].fill(0);
        sums[..n].fill(0.0);
        let mut proposed: heapless::Vec<u16, 128> = heapless::Vec::new();
        for &i in cl.order {
            if cl.cluster_of.get(i as usize) != Some(&(c as u16)) {
                continue;
            }
            for (j, e) in candidates(i as usize, c, cl, &parent[..n], r, f) {
                let k = cl.cluster_of[j as usize] as usize;
                votes[k] += 1;
                sums[k] += e;
                if !proposed.contains(&j) {
                    let _ = proposed.push(j);
                }
            }
        }
        let mut winner = NONE;
        for k in 0..n {
            if votes[k] == 0 {
                continue;
            }
            let better = winner == NONE || {
                let w = winner as usize;
                votes[k] > votes[w] || (votes[k] == votes[w] && sums[k] < sums[w])
            };
            if better {
                winner = k as u16;
            }
        }
        parent[c] = winner;
        on_link(c, link(cl, r, t, c, winner, &proposed));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ranges::PairRanges;
    extern crate std;

    fn matrix(m: usize, close: &[(usize, usize, f32)]) -> std::vec::Vec<PairRanges> {
        let mut t = std::vec![PairRanges { e: 500.0, c: 500.0 }; crate::pairs(m)];
        for &(a, b, e) in close {
            t[crate::pair_of(m, a, b)] = PairRanges { e, c: e };
        }
        t
    }

    fn run(m: usize, t: &[PairRanges], of: &[u16], seeds: &[u16], f: usize) -> std::vec::Vec<Link> {
        let order: std::vec::Vec<u16> = (0..m as u16).collect();
        let r = RangeMatrix::new(m, t).unwrap();
        let cl = Clusters {
            order: &order,
            cluster_of: of,
            seeds,
        };
        let th = Thresholds { e: 5.0, c: 5.0 };
        let n = seeds.len();
        let (mut parent, mut votes, mut sums) =
            (std::vec![0; n], std::vec![0; n], std::vec![0.0; n]);
        let mut links = std::vec![Link::default(); n];
        let scratch = Scratch {
            parent: &mut parent,
            votes: &mut votes,
            sums: &mut sums,
        };
        parents(&cl, &r, &th, f, scratch, |c, l| links[c] = l);
        links
    }

    #[test]
    fn chain_builds_upwards_with_one_root() {
        // Clusters {0,1}, {2,3}, {4,5}: 3 is near 1 (joint), 4 is near 2.
        let t = matrix(
            6,
            &[
                (0, 1, 1.0),
                (2, 3, 1.0),
                (4, 5, 1.0),
                (1, 3, 20.0),
                (2, 4, 20.0),
            ],
        );
        let links = run(6, &t, &[0, 0, 1, 1, 2, 2], &[0, 2, 4], 1);
        assert_eq!(links[2].parent, 1);
        assert_eq!(links[1].parent, 0);
        assert_eq!(links[0].parent, NONE);
    }

    #[test]
    fn vote_ties_go_to_smaller_sum_then_lower_index() {
        // Cluster 2 = {4}: with f = 2, one vote for cluster 0 (marker 0, R 30) and one for
        // cluster 1 (marker 2, R 20): tie on votes, cluster 1 has the smaller sum.
        let t = matrix(
            5,
            &[
                (0, 1, 1.0),
                (2, 3, 1.0),
                (4, 0, 30.0),
                (4, 2, 20.0),
                (2, 0, 10.0),
            ],
        );
        let links = run(5, &t, &[0, 0, 1, 1, 2], &[0, 2, 4], 2);
        assert_eq!(links[2].parent, 1);
        // Equal sums: lower index wins.
        let t = matrix(
            5,
            &[
                (0, 1, 1.0),
                (2, 3, 1.0),
                (4, 0, 20.0),
                (4, 2, 20.0),
                (2, 0, 10.0),
            ],
        );
        let links = run(5, &t, &[0, 0, 1, 1, 2], &[0, 2, 4], 2);
        assert_eq!(links[2].parent, 0);
    }

    #[test]
    fn extended_set_takes_parent_markers_related_to_the_seed() {
        // Marker 1 (cluster 0) is a joint marker related to seed 2 of cluster 1.
        let t = matrix(4, &[(0, 1, 1.0), (2, 3, 1.0), (1, 2, 3.0), (1, 3, 9.0)]);
        let links = run(4, &t, &[0, 0, 1, 1], &[0, 2], 1);
        assert_eq!(links[1].parent, 0);
        assert_eq!(links[1].extended.as_slice(), &[1]);
    }

    #[test]
    fn any_ranges_give_a_tree() {
        // Pseudo-random ranges over many cluster layouts: always exactly one root, no cycles.
        for seed in 0..200u32 {
            let m = 3 + (seed % 9) as usize;
            let mut t = std::vec![PairRanges::UNKNOWN; crate::pairs(m)];
            for (p, x) in t.iter_mut().enumerate() {
                let h = ((p as u32).wrapping_mul(2_654_435_761) ^ seed.wrapping_mul(40503)) % 1000;
                if !h.is_multiple_of(7) {
                    *x = PairRanges {
                        e: h as f32,
                        c: h as f32,
                    };
                }
            }
            let k = 1 + (seed as usize % m);
            let of: std::vec::Vec<u16> = (0..m).map(|i| (i % k) as u16).collect();
            let seeds: std::vec::Vec<u16> = (0..k as u16).collect();
            let links = run(m, &t, &of, &seeds, 1 + seed as usize % 3);
            let roots = links.iter().filter(|l| l.parent == NONE).count();
            assert_eq!(roots, 1, "seed {seed}");
            assert_eq!(links[0].parent, NONE);
            let parent: std::vec::Vec<u16> = links.iter().map(|l| l.parent).collect();
            for c in 0..k {
                assert!(in_subtree(&parent, c, 0), "cluster {c} reaches the root");
            }
        }
    }
}
