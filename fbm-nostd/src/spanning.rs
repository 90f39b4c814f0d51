//! Parents of the segments by a minimum spanning tree (Kirk et al. 2005; measured in
//! `../shared/SEGMENTATION.md`: edge recall 0.95 on generated rigs against 0.90 for the
//! paper's voting). The cost of joining two segments is the mean of the three cheapest cross
//! pairs, a pair costing R^E ÷ T_R + R^C ÷ T_C: markers at a joint keep their distance across
//! it and move alike. (R^E alone found 44 of the 84 true edges of the shared trials, both 46;
//! every generated edge either way.) Prim's algorithm grows the tree from the root the caller
//! names (the top of the body, or the next segment down when that is a rigid prop: see
//! `infer::PROP_RATIO`), so each segment's parent is the tree segment it was joined to.

use crate::cluster::{Thresholds, NONE};
use crate::parents::{Clusters, Link};
use crate::ranges::RangeMatrix;

/// Cross pairs whose ranges make a joining cost.
const CLOSEST: usize = 3;

/// What a cross pair costs: R^E ÷ T_R + R^C ÷ T_C, both relations the paper's thresholds
/// test, each in units of its own threshold ([`Weights::DISTANCE`] counts R^E alone, in mm).
#[derive(Clone, Copy, Debug)]
pub struct Weights {
    /// 1 / T_R.
    pub e: f32,
    /// 1 / T_C, or 0 to leave R^C out.
    pub c: f32,
}

impl Weights {
    /// The weights of thresholds `t` (a zero threshold counts as 1 µm).
    pub fn of(t: &Thresholds) -> Self {
        Self {
            e: 1.0 / t.e.max(1e-3),
            c: 1.0 / t.c.max(1e-3),
        }
    }

    /// R^E alone, in mm.
    pub const DISTANCE: Self = Self { e: 1.0, c: 0.0 };

    fn pair(&self, x: crate::ranges::PairRanges) -> f32 {
        if self.c > 0.0 {
            x.e * self.e + x.c * self.c
        } else {
            x.e * self.e
        }
    }
}

/// The joining cost of segments `g` and `h`: mean of the three smallest cross-pair costs.
pub fn cost(cl: &Clusters, r: &RangeMatrix, w: &Weights, g: u16, h: u16) -> f32 {
    let mut best = [f32::INFINITY; CLOSEST];
    let of = |i: u16| cl.cluster_of.get(i as usize).copied().unwrap_or(NONE);
    for &i in cl.order.iter().filter(|&&i| of(i) == g) {
        for &j in cl.order.iter().filter(|&&j| of(j) == h) {
            let e = w.pair(r.get(i as usize, j as usize));
            if let Some(pos) = best.iter().position(|&b| e < b) {
                best[pos..].rotate_right(1);
                best[pos] = e;
            }
        }
    }
    let known: heapless::Vec<f32, CLOSEST> =
        best.iter().copied().filter(|e| e.is_finite()).collect();
    if known.is_empty() {
        f32::INFINITY
    } else {
        known.iter().sum::<f32>() / known.len() as f32
    }
}

/// The tree of the `cl.seeds.len()` segments (at most `M`) grown from segment `root`, then
/// hung from the segment `hang` chooses given the tree's parents (`root` to keep it), each
/// segment's [`Link`] handed to `on_link`: its parent and its extended set (parent markers that
/// pass both thresholds with the segment's seed). The edges do not depend on the root: only
/// which end of each is the parent.
pub fn spanning<const M: usize>(
    cl: &Clusters,
    r: &RangeMatrix,
    t: &Thresholds,
    root: usize,
    hang: impl FnOnce(&[u16]) -> usize,
    mut on_link: impl FnMut(usize, Link),
) {
    let g = cl.seeds.len().min(M);
    if g == 0 {
        return;
    }
    let root = if root < g { root } else { 0 };
    let w = Weights::of(t);
    let mut in_tree = [false; M];
    let mut best = [f32::INFINITY; M];
    let mut from = [NONE; M];
    let mut parent = [NONE; M];
    let mut newest = root;
    in_tree[root] = true;
    for _ in 1..g {
        for h in 0..g {
            if !in_tree[h] {
                let c = cost(cl, r, &w, newest as u16, h as u16);
                if c < best[h] {
                    best[h] = c;
                    from[h] = newest as u16;
                }
            }
        }
        let mut next = None;
        for h in 0..g {
            if !in_tree[h] && next.is_none_or(|n: usize| best[h] < best[n]) {
                next = Some(h);
            }
        }
        let Some(h) = next else { break };
        // A segment with no known range to any other still joins the tree, at the root.
        parent[h] = if from[h] == NONE {
            root as u16
        } else {
            from[h]
        };
        in_tree[h] = true;
        newest = h;
    }
    let new_root = hang(&parent[..g]);
    rehang(&mut parent[..g], new_root);
    for (c, &up) in parent.iter().enumerate().take(g) {
        on_link(c, crate::parents::link(cl, r, t, c, up, cl.order));
    }
}

/// Hangs the tree of `parent` (one entry per segment, [`NONE`] for the root) from `root`:
/// the parents along the path from `root` up to the old root are reversed. Any other tree
/// is left as it is (a `root` out of range, or parents that do not reach the old root).
pub fn rehang(parent: &mut [u16], root: usize) {
    let g = parent.len();
    if root >= g {
        return;
    }
    let (mut at, mut below, mut steps) = (root, NONE, 0);
    while steps <= g {
        let up = parent[at];
        parent[at] = below;
        if up == NONE || up as usize >= g {
            return;
        }
        below = at as u16;
        at = up as usize;
        steps += 1;
    }
}

/// The hub of the tree of `parent`: the segment from which the tree is shallowest (least
/// eccentricity, in edges), a segment of fewer than [`FRAMED`] markers counted one edge
/// deeper when any segment has that many; ties to the larger `size`, then the lower id
/// (nearer the top in TDCB order). The root carries its children's joints in its frame, so a
/// one- or two-marker hub (a lone T8 between thorax and pelvis) gives way to a framed
/// neighbour, never to a framed segment further out (a foot). Bounded: `M` segments, no
/// allocation.
pub fn hub<const M: usize>(parent: &[u16], size: impl Fn(usize) -> u16) -> usize {
    let g = parent.len().min(M);
    let any_framed = (0..g).any(|s| size(s) >= FRAMED);
    let mut best = (usize::MAX, 0u16, 0usize);
    for s in 0..g {
        let unframed = any_framed && size(s) < FRAMED;
        let e = eccentricity::<M>(parent, s) + usize::from(unframed);
        let better = e < best.0 || (e == best.0 && size(s) > best.1);
        if better {
            best = (e, size(s), s);
        }
    }
    best.2
}

/// Markers a segment needs to carry a rigid frame, and so to be the hub.
pub const FRAMED: u16 = 3;

/// The greatest number of edges from segment `from` to any other, over the tree of `parent`
/// taken as undirected (a breadth-first walk over a fixed queue).
fn eccentricity<const M: usize>(parent: &[u16], from: usize) -> usize {
    let g = parent.len().min(M);
    let mut depth = [usize::MAX; M];
    let mut queue = [0usize; M];
    let (mut head, mut tail) = (0, 1);
    queue[0] = from;
    depth[from] = 0;
    let mut deepest = 0;
    while head < tail {
        let s = queue[head];
        head += 1;
        deepest = deepest.max(depth[s]);
        let up = parent[s] as usize;
        for n in (0..g).filter(|&n| n == up || parent[n] as usize == s) {
            if depth[n] == usize::MAX && tail < M {
                depth[n] = depth[s] + 1;
                queue[tail] = n;
                tail += 1;
            }
        }
    }
    deepest
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ranges::PairRanges;
    extern crate std;

    /// A chain 0 – 1 – 2 whose middle segment's markers are close to both ends, and a far
    /// segment 3 closest to 2: the tree follows the closest cross pairs, rooted at 0.
    #[test]
    fn the_tree_follows_the_closest_cross_pairs_from_the_top() {
        let m = 8;
        let mut t = std::vec![PairRanges { e: 400.0, c: 400.0 }; crate::pairs(m)];
        let mut set =
            |a: usize, b: usize, e: f32| t[crate::pair_of(m, a, b)] = PairRanges { e, c: e };
        for (a, b) in [(0, 1), (2, 3), (4, 5), (6, 7)] {
            set(a, b, 1.0);
        }
        set(1, 2, 20.0);
        set(3, 4, 25.0);
        set(5, 6, 30.0);
        set(0, 4, 60.0);
        let r = RangeMatrix::new(m, &t).unwrap();
        let order: std::vec::Vec<u16> = (0..m as u16).collect();
        let of = [0u16, 0, 1, 1, 2, 2, 3, 3];
        let cl = Clusters {
            order: &order,
            cluster_of: &of,
            seeds: &[0, 2, 4, 6],
        };
        let th = Thresholds { e: 5.0, c: 5.0 };
        let mut parents = [0u16; 4];
        spanning::<8>(&cl, &r, &th, 0, |_| 0, |c, l| parents[c] = l.parent);
        assert_eq!(parents, [NONE, 0, 1, 2]);
        // The same edges hung from the hub of the chain 0 – 1 – 2 – 3 (1 and 2 tie at two
        // edges; equal sizes, so the lower id) and from the far end.
        spanning::<8>(
            &cl,
            &r,
            &th,
            0,
            |p| hub::<8>(p, |_| 2),
            |c, l| parents[c] = l.parent,
        );
        assert_eq!(parents, [1, NONE, 1, 2]);
        spanning::<8>(&cl, &r, &th, 0, |_| 3, |c, l| parents[c] = l.parent);
        assert_eq!(parents, [1, 2, 3, NONE]);
    }

    #[test]
    fn the_hub_of_a_body_is_its_trunk() {
        // A star of limbs: trunk 0 with head 1, two arms (2 – 3) and two legs (4 – 5, 6 – 7),
        // first hung from the head.
        let mut parent = [1, NONE, 0, 2, 0, 4, 0, 6];
        assert_eq!(hub::<8>(&parent, |_| 1), 0);
        rehang(&mut parent, 0);
        assert_eq!(parent, [NONE, 0, 0, 2, 0, 4, 0, 6]);
        // A tie between two centres goes to the larger segment.
        let chain = [NONE, 0, 1, 2];
        assert_eq!(hub::<8>(&chain, |s| if s == 2 { 5 } else { 1 }), 2);
        // A one-marker centre gives way to a framed neighbour: trunk 1 — T8 0 — pelvis 2,
        // the pelvis with two legs, the trunk with the head; trunk and pelvis tie, the
        // larger wins.
        let star = [NONE, 0, 0, 1, 2, 2];
        assert_eq!(hub::<8>(&star, |s| [1, 6, 4, 3, 3, 3][s]), 1);
        assert_eq!(hub::<8>(&star, |s| [1, 4, 6, 3, 3, 3][s]), 2);
        // With no framed segment at all, the plain hub.
        assert_eq!(hub::<8>(&star, |_| 2), 0);
        // Framed segments only at the ends (feet) of a chain of pairs: the plain hub.
        let chain = [NONE, 0, 1, 2, 3];
        assert_eq!(hub::<8>(&chain, |s| [2, 2, 2, 2, 3][s]), 2);
        // Out of range or a broken tree: left as it is.
        let mut p = [NONE, 0];
        rehang(&mut p, 7);
        assert_eq!(p, [NONE, 0]);
    }
}
