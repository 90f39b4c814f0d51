//! Labels from scratch on a few well-populated key frames. Each segment's candidate point
//! sets are found by a depth-first search over its pairs' distance ranges (a handed segment's
//! shape must fit turned, not mirrored); then a beam search places the segments one after
//! another, judging each candidate by every pair's range against the markers already placed,
//! so a left thigh's plate is told from the right's by its distances to the pelvis and the
//! trunk. The fragments through the key frames take the labels the frames agree on.

use super::predict::{Prepared, SLACK_MM};
use super::{Scale, Scene};
use crate::prepare::despike::dist;
use fbm_nostd::skeleton::rigid::kabsch;
use std::collections::BTreeMap;

/// Key frames searched: the best-populated frame of each of this many stretches.
pub const KEYS: usize = 5;

/// Partial assignments the beam keeps.
const BEAM: usize = 32;

/// Candidates kept per segment (the cheapest).
const CANDIDATES: usize = 24;

/// Search nodes per segment at most (a bound, so a segment of loose pairs cannot run away).
const NODES: usize = 200_000;

/// The cost of leaving one marker of a segment out of a candidate (not in the frame).
const ABSENT: f32 = 4.0;

/// The cost per marker of placing no candidate of a segment at all.
const NONE: f32 = 9.0;

/// A pair further out of its range than this many slacks rules a candidate out (within a
/// segment, and across segments for a pair as rigid as [`TIGHT_SPREAD_MM`]).
const HARD: f32 = 1.5;

/// A pair across segments is a hard constraint when its normal spread is within this (mm):
/// others only weigh (a posture the learnt trial never took moves them out of range).
const TIGHT_SPREAD_MM: f32 = 3.0;

/// A pair across segments out of its range costs its excess² (in slacks), at most this: one
/// pair a posture never learnt moved cannot rule a candidate out, many pairs do.
const CAP: f32 = 4.0;

/// Weight of a pair's distance from its median (in half its range) across segments.
const MEDIAN: f32 = 0.1;

/// A candidate with a larger share of its pairs out of range than this is ruled out.
const MAX_SHARE: f32 = 0.3;

/// … and this when labels are added to those held ([`search_free`]): a ghost must not pass
/// for a marker that is not there.
const KEEP_SHARE: f32 = 0.1;

/// Weight of a pair's deviation from its median (in spreads), which only orders candidates
/// that every range admits.
const SOFT: f32 = 0.02;

/// A handed segment's candidate is mirrored when its shape fits mirrored better by this (mm).
const MIRRORED_MM: f32 = 2.0;

/// The share of each median added to the slack while the scale of another subject is not
/// yet known ([`Scale::Auto`]).
const UNKNOWN_SCALE: f32 = 0.15;

/// Labels fragments of `scene` from the key frames; returns the scale used and the frames.
pub fn seed(scene: &mut Scene, prep: &Prepared, scale: Scale) -> (f32, Vec<usize>) {
    let keys = key_frames(scene);
    let mut s = 1.0;
    if scale == Scale::Auto {
        if let Some(&f) = keys
            .iter()
            .max_by_key(|&&f| (scene.at[f].len(), std::cmp::Reverse(f)))
        {
            let found = search(scene, prep, f, 1.0, UNKNOWN_SCALE);
            s = estimate_scale(scene, prep, f, &found).unwrap_or(1.0);
        }
    }
    let mut votes: BTreeMap<u32, Vec<usize>> = BTreeMap::new();
    for &f in &keys {
        for (l, k) in search(scene, prep, f, s, 0.0) {
            votes.entry(k).or_default().push(l);
        }
    }
    // A fragment takes a label all its key frames gave it; the longest and most voted first.
    let mut agreed: Vec<(u32, usize, usize)> = votes
        .iter()
        .filter(|(_, v)| v.iter().all(|&l| l == v[0]))
        .map(|(&k, v)| (k, v[0], v.len()))
        .collect();
    agreed.sort_by_key(|&(k, _, n)| {
        (
            std::cmp::Reverse(n),
            std::cmp::Reverse(scene.fragments[k as usize].len()),
            k,
        )
    });
    for (k, l, _) in agreed {
        if scene.free_over(k, l) {
            scene.assign(k, l);
        }
    }
    (s, keys)
}

/// The best-populated frame of each of [`KEYS`] stretches (the earliest on a tie).
pub fn key_frames(scene: &Scene) -> Vec<usize> {
    let n = scene.at.len();
    let size = n.div_ceil(KEYS).max(1);
    (0..n)
        .step_by(size)
        .filter_map(|a| {
            (a..(a + size).min(n)).max_by_key(|&f| (scene.at[f].len(), std::cmp::Reverse(f)))
        })
        .filter(|&f| !scene.at[f].is_empty())
        .collect()
}

/// One segment's candidate: a point (index into the frame's points) per marker, or absent.
#[derive(Clone, Debug)]
struct Candidate {
    points: Vec<Option<u16>>,
    cost: f32,
}

/// A partial assignment of the beam.
#[derive(Clone, Debug)]
struct Partial {
    placed: Vec<(usize, u16)>,
    used: Vec<bool>,
    cost: f32,
}

/// The segments searched: the subject's (by size, largest first), then every marker in none.
fn groups(prep: &Prepared) -> Vec<Vec<usize>> {
    let subject = prep.subject;
    let mut g: Vec<Vec<usize>> = subject
        .segments
        .iter()
        .map(|s| order(prep, &s.markers))
        .filter(|v| !v.is_empty())
        .collect();
    g.extend(
        (0..prep.m)
            .filter(|&i| subject.segment_of[i].is_none())
            .map(|i| vec![i]),
    );
    g.sort_by_key(|v| std::cmp::Reverse(v.len()));
    g
}

/// `markers` in search order: the most rigid pair first, then each next the marker most
/// rigidly tied to those before it.
fn order(prep: &Prepared, markers: &[usize]) -> Vec<usize> {
    let spread = |a: usize, b: usize| prep.pair(a, b).map_or(f32::INFINITY, |p| p.spread);
    let mut left: Vec<usize> = markers.to_vec();
    let mut out = Vec::with_capacity(left.len());
    while !left.is_empty() {
        let pick = (0..left.len())
            .min_by(|&x, &y| {
                let tie = |k: usize| {
                    if out.is_empty() {
                        left.iter()
                            .filter(|&&o| o != left[k])
                            .map(|&o| spread(left[k], o))
                            .fold(f32::INFINITY, f32::min)
                    } else {
                        out.iter()
                            .map(|&o| spread(left[k], o))
                            .fold(f32::INFINITY, f32::min)
                    }
                };
                tie(x).total_cmp(&tie(y)).then(left[x].cmp(&left[y]))
            })
            .unwrap_or(0);
        out.push(left.remove(pick));
    }
    out
}

/// The labels of frame `f` found from scratch: (subject marker, fragment).
fn search(scene: &Scene, prep: &Prepared, f: usize, s: f32, widen: f32) -> Vec<(usize, u32)> {
    search_around(scene, prep, f, s, widen, false)
}

/// The labels free in frame `f` found among its unlabelled fragments, the labels held there
/// kept as they are: (subject marker, fragment), only the new ones.
pub fn search_free(scene: &Scene, prep: &Prepared, f: usize, s: f32) -> Vec<(usize, u32)> {
    search_around(scene, prep, f, s, 0.0, true)
}

/// [`search`], or with `keep` [`search_free`].
fn search_around(
    scene: &Scene,
    prep: &Prepared,
    f: usize,
    s: f32,
    widen: f32,
    keep: bool,
) -> Vec<(usize, u32)> {
    let ids = &scene.at[f];
    let pts: Vec<[f32; 3]> = ids.iter().filter_map(|&k| scene.point(k, f)).collect();
    if pts.len() != ids.len() {
        return Vec::new();
    }
    let mut start = Partial {
        placed: Vec::new(),
        used: vec![false; pts.len()],
        cost: 0.0,
    };
    let mut gs = groups(prep);
    if keep {
        for (q, &k) in ids.iter().enumerate() {
            if let Some(l) = scene.label[k as usize] {
                start.placed.push((l, q as u16));
                start.used[q] = true;
            }
        }
        let held: Vec<usize> = start.placed.iter().map(|x| x.0).collect();
        gs.iter_mut().for_each(|g| g.retain(|l| !held.contains(l)));
        gs.retain(|g| !g.is_empty());
    }
    let fixed = start.placed.len();
    let cands: Vec<Vec<Candidate>> = gs
        .iter()
        .map(|g| candidates(prep, g, &pts, &start.used, s, widen, keep))
        .collect();
    let mut beam = vec![start];
    for (g, cs) in gs.iter().zip(&cands) {
        let mut next: Vec<Partial> = Vec::new();
        for p in &beam {
            let mut none = p.clone();
            none.cost += NONE * g.len() as f32;
            next.push(none);
            for c in cs {
                if let Some(x) = extend(keep, prep, p, g, c, &pts, s, widen) {
                    next.push(x);
                }
            }
        }
        next.sort_by(|a, b| a.cost.total_cmp(&b.cost));
        next.truncate(BEAM);
        beam = next;
    }
    beam.first()
        .map(|b| {
            b.placed[fixed..]
                .iter()
                .map(|&(l, p)| (l, ids[p as usize]))
                .collect()
        })
        .unwrap_or_default()
}

/// `p` with candidate `c` of segment `g` placed, if no pair rules it out.
#[allow(clippy::too_many_arguments)]
fn extend(
    keep: bool,
    prep: &Prepared,
    p: &Partial,
    g: &[usize],
    c: &Candidate,
    pts: &[[f32; 3]],
    s: f32,
    widen: f32,
) -> Option<Partial> {
    let (mut sum, mut out, mut pairs) = (0.0f32, 0usize, 0usize);
    for (&a, q) in g.iter().zip(&c.points) {
        let Some(q) = *q else { continue };
        if p.used[q as usize] {
            return None;
        }
        for &(b, r) in &p.placed {
            let d = dist(pts[q as usize], pts[r as usize]);
            let (Some(e), Some(stats)) = (prep.excess(a, b, d, s, widen), prep.pair(a, b)) else {
                continue;
            };
            if stats.spread <= TIGHT_SPREAD_MM && e > HARD {
                return None;
            }
            // Within the range, nearer its median is likelier: what tells a flat plate from
            // its copy turned over, whose distances to the other segments differ by less
            // than their ranges.
            let half = s * (stats.high - stats.low) / 2.0 + SLACK_MM * s;
            let z = (d - s * stats.median) / half;
            sum += (e * e).min(CAP) + MEDIAN * (z * z).min(1.0);
            out += usize::from(e > 1.0);
            pairs += 1;
        }
    }
    let share = out as f32 / pairs.max(1) as f32;
    if share > if keep { KEEP_SHARE } else { MAX_SHARE } {
        return None;
    }
    let cost = p.cost + c.cost + sum;
    let mut x = p.clone();
    x.cost = cost;
    for (&a, q) in g.iter().zip(&c.points) {
        if let Some(q) = *q {
            x.used[q as usize] = true;
            x.placed.push((a, q));
        }
    }
    Some(x)
}

/// The cheapest candidates of segment `g` (in search order) among the frame's points.
fn candidates(
    prep: &Prepared,
    g: &[usize],
    pts: &[[f32; 3]],
    used: &[bool],
    s: f32,
    widen: f32,
    partial: bool,
) -> Vec<Candidate> {
    let absent_allowed = if partial {
        g.len() - 1
    } else {
        g.len().saturating_sub(3).min(g.len() / 3)
    };
    let mut search = Dfs {
        prep,
        g,
        pts,
        used,
        s,
        widen,
        absent_allowed,
        nodes: 0,
        chosen: Vec::with_capacity(g.len()),
        out: Vec::new(),
    };
    search.go(0, 0.0, 0);
    let mut out = search.out;
    out.sort_by(|a, b| a.cost.total_cmp(&b.cost));
    out.truncate(CANDIDATES);
    out
}

/// The depth-first search of one segment's candidates.
struct Dfs<'a, 'p> {
    prep: &'a Prepared<'p>,
    g: &'a [usize],
    pts: &'a [[f32; 3]],
    used: &'a [bool],
    s: f32,
    widen: f32,
    absent_allowed: usize,
    nodes: usize,
    chosen: Vec<Option<u16>>,
    out: Vec<Candidate>,
}

impl Dfs<'_, '_> {
    fn go(&mut self, depth: usize, cost: f32, absent: usize) {
        self.nodes += 1;
        if self.nodes > NODES {
            return;
        }
        if depth == self.g.len() {
            if self.chosen.iter().all(Option::is_none) {
                return;
            }
            if let Some(extra) = self.shape_cost() {
                self.out.push(Candidate {
                    points: self.chosen.clone(),
                    cost: cost + extra,
                });
            }
            return;
        }
        let a = self.g[depth];
        for q in 0..self.pts.len() {
            if self.used[q] || self.chosen.contains(&Some(q as u16)) {
                continue;
            }
            if let Some(c) = self.fits(depth, a, q) {
                self.chosen.push(Some(q as u16));
                self.go(depth + 1, cost + c, absent);
                self.chosen.pop();
            }
        }
        if absent < self.absent_allowed {
            self.chosen.push(None);
            self.go(depth + 1, cost + ABSENT, absent + 1);
            self.chosen.pop();
        }
    }

    /// The cost of point `q` as marker `a` against the points chosen so far (`None`: ruled out).
    fn fits(&self, depth: usize, a: usize, q: usize) -> Option<f32> {
        let mut cost = 0.0;
        for (&b, r) in self.g[..depth].iter().zip(&self.chosen) {
            let Some(r) = *r else { continue };
            let d = dist(self.pts[q], self.pts[r as usize]);
            let e = self.prep.excess(a, b, d, self.s, self.widen)?;
            if e > HARD {
                return None;
            }
            let p = self.prep.pair(a, b)?;
            let soft = (d - self.s * p.median) / (self.s * p.spread + 2.0);
            cost += e * e + SOFT * soft * soft;
        }
        Some(cost)
    }

    /// For a handed segment with four or more points chosen: `None` when its shape fits them
    /// mirrored better than turned, else how badly it fits turned (in its thresholds²).
    fn shape_cost(&self) -> Option<f32> {
        let Some(seg) = self
            .g
            .first()
            .and_then(|&a| self.prep.subject.segment_of[a])
        else {
            return Some(0.0);
        };
        let seg = &self.prep.subject.segments[seg];
        let present = self.chosen.iter().filter(|c| c.is_some()).count();
        if !seg.handed || present < 4 || seg.shape.len() != seg.markers.len() {
            return Some(0.0);
        }
        let mut reference = Vec::with_capacity(self.g.len());
        let mut mirror = Vec::with_capacity(self.g.len());
        let mut frame = Vec::with_capacity(self.g.len());
        for (&a, c) in self.g.iter().zip(&self.chosen) {
            let k = seg.markers.iter().position(|&x| x == a)?;
            let q = seg.shape[k].map(|v| v * self.s);
            reference.push(Some(q));
            mirror.push(Some([q[0], q[1], -q[2]]));
            frame.push(c.map(|c| self.pts[c as usize]));
        }
        let set: Vec<u16> = (0..self.g.len() as u16).collect();
        let turned = rms(&set, &reference, &frame)?;
        let mirrored = rms(&set, &mirror, &frame)?;
        if mirrored + MIRRORED_MM < turned {
            return None;
        }
        let t = super::predict::FLOOR_MM * self.s;
        Some((turned / t) * (turned / t))
    }
}

/// The RMS distance (mm) of `frame` from `reference` fitted onto it by a rotation.
fn rms(set: &[u16], reference: &[Option<[f32; 3]>], frame: &[Option<[f32; 3]>]) -> Option<f32> {
    let pose = kabsch(set, reference, frame)?;
    let (mut sum, mut n) = (0.0, 0);
    for &i in set {
        let (Some(a), Some(b)) = (reference[i as usize], frame[i as usize]) else {
            continue;
        };
        let y = pose.apply(&fbm_nostd::skeleton::rigid::vector(a));
        let b = fbm_nostd::skeleton::rigid::vector(b);
        sum += (y - b).norm_squared();
        n += 1;
    }
    (n > 0).then(|| (sum / n as f64).sqrt() as f32)
}

/// The scale of the trial's subject against the model's: the median ratio of the distances
/// found in frame `f` to the learnt medians, over pairs of one segment.
fn estimate_scale(scene: &Scene, prep: &Prepared, f: usize, found: &[(usize, u32)]) -> Option<f32> {
    let mut ratios = Vec::new();
    for (x, &(a, ka)) in found.iter().enumerate() {
        for &(b, kb) in &found[x + 1..] {
            let same = prep.subject.segment_of[a].is_some()
                && prep.subject.segment_of[a] == prep.subject.segment_of[b];
            let Some(p) = prep.pair(a, b).filter(|p| same && p.median > 20.0) else {
                continue;
            };
            ratios.push(dist(scene.point(ka, f)?, scene.point(kb, f)?) / p.median);
        }
    }
    crate::apply::artefacts::pattern::median(&mut ratios)
}
