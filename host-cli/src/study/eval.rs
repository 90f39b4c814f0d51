//! Scores a model against ground truth: adjusted Rand index of the segments and the share
//! of true tree edges recovered (undirected: FBM roots its tree at the top of the body).

use crate::infer::document::ModelJson;
use crate::study::synth::Truth;
use std::collections::{BTreeMap, BTreeSet};

/// Scores of one model.
#[derive(Clone, Debug, PartialEq)]
pub struct Score {
    /// Adjusted Rand index over the scored labels (excluded markers count as singletons).
    pub ari: f64,
    /// True edges recovered.
    pub edges_found: usize,
    /// True edges.
    pub edges_total: usize,
    /// Labels scored.
    pub scored: usize,
    /// Per true segment: (name, markers, FBM segment holding most of them, share held there).
    pub per_segment: Vec<(String, usize, Option<u16>, f64)>,
    /// Edges no biomechanist accepts: each joins two true segments whose path in the true tree
    /// passes a branching segment (degree 3 or more: a pelvis, a thorax) that is neither end,
    /// as a limb hung from another limb or from the other side's shoulder or hip does (the
    /// true segments' names, child first).
    pub crossings: Vec<(String, String)>,
}

impl Score {
    /// Share of true edges recovered.
    pub fn edge_share(&self) -> f64 {
        if self.edges_total == 0 {
            1.0
        } else {
            self.edges_found as f64 / self.edges_total as f64
        }
    }
}

fn choose2(n: usize) -> f64 {
    (n * n.saturating_sub(1)) as f64 / 2.0
}

/// Adjusted Rand index of two labelings of the same items (Hubert & Arabie 1985).
pub fn adjusted_rand_index(a: &[usize], b: &[usize]) -> f64 {
    let n = a.len();
    let mut table: BTreeMap<(usize, usize), usize> = BTreeMap::new();
    let (mut ra, mut rb) = (BTreeMap::new(), BTreeMap::new());
    for (&x, &y) in a.iter().zip(b) {
        *table.entry((x, y)).or_default() += 1;
        *ra.entry(x).or_insert(0usize) += 1;
        *rb.entry(y).or_insert(0usize) += 1;
    }
    let index: f64 = table.values().map(|&v| choose2(v)).sum();
    let sa: f64 = ra.values().map(|&v| choose2(v)).sum();
    let sb: f64 = rb.values().map(|&v| choose2(v)).sum();
    let expected = sa * sb / choose2(n).max(1.0);
    let max = 0.5 * (sa + sb);
    if (max - expected).abs() < 1e-12 {
        return 1.0;
    }
    (index - expected) / (max - expected)
}

/// Scores `model` against `truth` on the labels the truth lists (minus `ignore`).
pub fn score(model: &ModelJson, truth: &Truth) -> Score {
    let ignore: BTreeSet<&str> = truth.ignore.iter().map(String::as_str).collect();
    let mut fbm_seg: BTreeMap<&str, u16> = BTreeMap::new();
    for s in &model.segments {
        for l in &s.markers {
            fbm_seg.insert(l, s.id);
        }
    }
    let mut a = Vec::new();
    let mut b = Vec::new();
    let mut singleton = 1_000_000;
    let names: Vec<&String> = truth.segments.keys().collect();
    let mut per_segment = Vec::new();
    // Majority FBM segment of each true segment, and true segment of each FBM segment.
    let mut votes: BTreeMap<u16, BTreeMap<usize, usize>> = BTreeMap::new();
    for (ti, name) in names.iter().enumerate() {
        let mut held: BTreeMap<u16, usize> = BTreeMap::new();
        let mut n = 0;
        for l in &truth.segments[*name] {
            if ignore.contains(l.as_str()) || !model.markers.contains(l) {
                continue;
            }
            n += 1;
            a.push(ti);
            match fbm_seg.get(l.as_str()) {
                Some(&s) => {
                    b.push(s as usize);
                    *held.entry(s).or_default() += 1;
                    *votes.entry(s).or_default().entry(ti).or_default() += 1;
                }
                None => {
                    b.push(singleton);
                    singleton += 1;
                }
            }
        }
        let best = held
            .iter()
            .max_by_key(|(s, c)| (**c, std::cmp::Reverse(**s)));
        per_segment.push((
            (*name).clone(),
            n,
            best.map(|(s, _)| *s),
            best.map(|(_, c)| *c as f64 / n.max(1) as f64)
                .unwrap_or(0.0),
        ));
    }
    let to_true: BTreeMap<u16, usize> = votes
        .iter()
        .map(|(s, v)| {
            (
                *s,
                *v.iter()
                    .max_by_key(|(t, c)| (**c, std::cmp::Reverse(**t)))
                    .map(|(t, _)| t)
                    .unwrap_or(&0),
            )
        })
        .collect();
    let mut found_edges: BTreeSet<(usize, usize)> = BTreeSet::new();
    for s in &model.segments {
        if let (Some(p), Some(&tc)) = (s.parent, to_true.get(&s.id)) {
            if let Some(&tp) = to_true.get(&p) {
                if tc != tp {
                    found_edges.insert((tc.min(tp), tc.max(tp)));
                }
            }
        }
    }
    let idx = |n: &str| names.iter().position(|x| x.as_str() == n);
    let mut found = 0;
    let mut total = 0;
    for (c, p) in &truth.parents {
        if let (Some(x), Some(y)) = (idx(c), idx(p)) {
            total += 1;
            if found_edges.contains(&(x.min(y), x.max(y))) {
                found += 1;
            }
        }
    }
    let mut crossings = Vec::new();
    for s in &model.segments {
        if let (Some(p), Some(&tc)) = (s.parent, to_true.get(&s.id)) {
            if let Some(&tp) = to_true.get(&p) {
                if tc != tp && crosses(truth, &names, tc, tp) {
                    crossings.push((names[tc].clone(), names[tp].clone()));
                }
            }
        }
    }
    Score {
        ari: adjusted_rand_index(&a, &b),
        edges_found: found,
        edges_total: total,
        scored: a.len(),
        per_segment,
        crossings,
    }
}

/// Whether the path between true segments `x` and `y` (indices into `names`) in the true tree
/// passes a segment of degree 3 or more that is neither end.
fn crosses(truth: &Truth, names: &[&String], x: usize, y: usize) -> bool {
    let idx = |n: &str| names.iter().position(|s| s.as_str() == n);
    let mut adjacent: Vec<Vec<usize>> = vec![Vec::new(); names.len()];
    for (c, p) in &truth.parents {
        if let (Some(c), Some(p)) = (idx(c), idx(p)) {
            adjacent[c].push(p);
            adjacent[p].push(c);
        }
    }
    // Breadth first from x, then back from y along the parents found.
    let mut from = vec![usize::MAX; names.len()];
    from[x] = x;
    let mut queue = std::collections::VecDeque::from([x]);
    while let Some(s) = queue.pop_front() {
        for &n in &adjacent[s] {
            if from[n] == usize::MAX {
                from[n] = s;
                queue.push_back(n);
            }
        }
    }
    if from[y] == usize::MAX {
        return false;
    }
    let mut at = from[y];
    while at != x {
        if adjacent[at].len() >= 3 {
            return true;
        }
        at = from[at];
    }
    false
}

/// How the retired merge warning's rule ("may hold two": a segment's merge ratio at
/// [`fbm_nostd::spectral::MAY_HOLD_TWO`] or more) fares against the truth.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MergeWarnings {
    /// Segments the rule names that do hold two true segments.
    pub right: usize,
    /// Segments the rule names.
    pub flagged: usize,
    /// Segments that hold two true segments (named or not).
    pub merged: usize,
}

/// The merge warning of `model` against `truth`. A segment holds two when at least two true
/// segments are in it, each with two of its scored markers there (or its only one): a
/// joint-axis marker alone on the other side of its convention is no merge.
pub fn merge_warnings(model: &ModelJson, truth: &Truth) -> MergeWarnings {
    let ignore: BTreeSet<&str> = truth.ignore.iter().map(String::as_str).collect();
    let mut out = MergeWarnings::default();
    for s in &model.segments {
        let holds = truth
            .segments
            .values()
            .filter(|labels| {
                let scored: Vec<&String> = labels
                    .iter()
                    .filter(|l| !ignore.contains(l.as_str()) && model.markers.contains(l))
                    .collect();
                let here = scored.iter().filter(|l| s.markers.contains(l)).count();
                here >= 2.min(scored.len()) && here > 0
            })
            .count();
        let two = holds >= 2;
        let flagged = s
            .merge_ratio
            .is_some_and(|r| r >= fbm_nostd::spectral::MAY_HOLD_TWO);
        out.merged += usize::from(two);
        out.flagged += usize::from(flagged);
        out.right += usize::from(two && flagged);
    }
    out
}

/// A marker lies on the axis of a joint when its distance range (R^E) to the markers of the
/// true segment across the joint is, by median, at most this many times its range to the
/// other markers of its own: it keeps its distance to both sides (a knee marker on the
/// flexion axis), where a marker off the axis (mid-thigh) sees the range across the joint
/// grow with the joint's angle.
pub const AXIS_RATIO: f32 = 2.0;

/// The scored markers on a joint axis by the truth ([`AXIS_RATIO`], on `ranges`: every pair's,
/// in the core's pair order over `model.markers`): label → the true segment across the joint.
/// A marker alone on its segment has no range to its own and is on no axis.
pub fn axis_markers(
    model: &ModelJson,
    truth: &Truth,
    ranges: &[fbm_nostd::ranges::PairRanges],
) -> BTreeMap<String, String> {
    let m = model.markers.len();
    let index: BTreeMap<&str, usize> = model
        .markers
        .iter()
        .enumerate()
        .map(|(i, l)| (l.as_str(), i))
        .collect();
    let members = |seg: &str| -> Vec<usize> {
        truth.segments[seg]
            .iter()
            .filter(|l| !truth.ignore.contains(l))
            .filter_map(|l| index.get(l.as_str()).copied())
            .collect()
    };
    let range = |a: usize, b: usize| {
        ranges
            .get(fbm_nostd::pair_of(m, a, b))
            .map_or(f32::INFINITY, |r| r.e)
    };
    let median = |i: usize, to: &[usize]| {
        let mut v: Vec<f32> = to
            .iter()
            .filter(|&&j| j != i)
            .map(|&j| range(i, j))
            .collect();
        v.sort_by(f32::total_cmp);
        v.get(v.len() / 2).copied().filter(|x| x.is_finite())
    };
    let mut out = BTreeMap::new();
    for (child, parent) in &truth.parents {
        if !truth.segments.contains_key(child) || !truth.segments.contains_key(parent) {
            continue;
        }
        for (own, other) in [(child, parent), (parent, child)] {
            let (mine, theirs) = (members(own), members(other));
            for &i in &mine {
                let (Some(a), Some(b)) = (median(i, &mine), median(i, &theirs)) else {
                    continue;
                };
                if b <= AXIS_RATIO * a {
                    out.insert(model.markers[i].clone(), other.clone());
                }
            }
        }
    }
    out
}

/// The ARI with each marker of `axis` ([`axis_markers`]) counted right on either side of its
/// joint: where the model puts it in the segment that holds most of the other side, the truth
/// is taken to say so too.
pub fn tolerant_ari(model: &ModelJson, truth: &Truth, axis: &BTreeMap<String, String>) -> f64 {
    let of: BTreeMap<&str, &str> = truth
        .segments
        .iter()
        .flat_map(|(s, ls)| ls.iter().map(move |l| (l.as_str(), s.as_str())))
        .collect();
    let mut held: BTreeMap<u16, BTreeMap<&str, usize>> = BTreeMap::new();
    for s in &model.segments {
        for l in &s.markers {
            if let Some(t) = of.get(l.as_str()) {
                *held.entry(s.id).or_default().entry(t).or_default() += 1;
            }
        }
    }
    let majority = |id: u16| {
        held.get(&id)
            .and_then(|v| v.iter().max_by_key(|(t, c)| (**c, std::cmp::Reverse(**t))))
            .map(|(t, _)| *t)
    };
    let mut moved = truth.clone();
    for s in &model.segments {
        for l in &s.markers {
            let (Some(across), Some(own)) = (axis.get(l), of.get(l.as_str())) else {
                continue;
            };
            if majority(s.id) == Some(across.as_str()) {
                if let Some(v) = moved.segments.get_mut(*own) {
                    v.retain(|x| x != l);
                }
                if let Some(v) = moved.segments.get_mut(across) {
                    v.push(l.clone());
                }
            }
        }
    }
    score(model, &moved).ari
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ari_known_values() {
        assert_eq!(adjusted_rand_index(&[0, 0, 1, 1], &[5, 5, 7, 7]), 1.0);
        // sklearn.metrics.adjusted_rand_score([0,0,1,1],[0,0,1,2]) = 0.5714285714
        let v = adjusted_rand_index(&[0, 0, 1, 1], &[0, 0, 1, 2]);
        assert!((v - 0.571_428_571_4).abs() < 1e-9, "{v}");
        // sklearn: adjusted_rand_score([0,0,0,1,1,1],[0,0,1,1,2,2]) = 0.2424242424
        let v = adjusted_rand_index(&[0, 0, 0, 1, 1, 1], &[0, 0, 1, 1, 2, 2]);
        assert!((v - 0.242_424_242_4).abs() < 1e-9, "{v}");
    }
}
