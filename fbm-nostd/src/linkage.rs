//! Edges by function (issue 21; Kirk, O'Brien & Forsyth 2005, O'Brien et al. 2000): two
//! segments are joined where they share a centre of rotation. After the model, a pass over
//! the frames fits a joint to every candidate pair of segments (each segment's
//! [`NEIGHBOURS`] cheapest by the range cost of [`crate::spanning::cost`], plus the edges of the
//! range tree, so the candidates always span the segments), and the tree becomes the minimum
//! spanning tree over what those fits cost:
//!
//! - both segments carry a rigid frame: SCoRE's RMS gap between the two frames' centres ÷ √3
//!   (a 3-D gap, on the scale of a 1-D sphere residual);
//! - one does: the RMS sphere residual of the other's markers in its frame;
//! - neither does, or the fit found no centre: the standard deviation of the distance of their
//!   closest cross pair in the steady pose (mm, the same scale);
//!
//! each multiplied by `1 + max(0, d − REACH) / REACH`, d the larger of the fitted centre's
//! distances to each segment's nearest marker (a joint lies near both of its segments; a one-
//! or two-marker segment with little, planar motion fits almost any centre, far away, and a
//! limb's centre fitted in its grandparent's frame lies far from the grandparent). The edge
//! weight is the geometric mean of that and the range cost ([`Cost::weight`]): measured on the
//! 22 labelled recordings, the fit alone found 159 of 214 true edges, with the range cost 160,
//! the range cost alone 150. A pair whose residual is doubtful
//! ([`crate::skeleton::DOUBTFUL_RESIDUAL`], [`crate::skeleton::DOUBTFUL_RATIO`] times the
//! segments' soft-tissue level) shares no rotation point: it costs [`IMPLAUSIBLE`] more, so it
//! is an edge only where no plausible one joins its part of the body.
//!
//! Bounded: the caller owns the per-pair storage ([`PairFit`], about 1 KiB each), the frames
//! are fed [`PASSES`] times as for [`crate::skeleton::Skeleton`].

use crate::cluster::{Thresholds, NONE};
use crate::model::Model;
use crate::parents::Clusters;
use crate::ranges::RangeMatrix;
use crate::skeleton::fit::{ScoreSums, SphereSums};
use crate::skeleton::rigid::{centroid, kabsch, vector, Pose};
use crate::skeleton::{mean_gap_sq, DOUBTFUL_RATIO, DOUBTFUL_RESIDUAL, MAX_SET, MIN_FRAMES};
use nalgebra::Vector3;

/// Candidate partners per segment, cheapest by the range cost first.
pub const NEIGHBOURS: usize = 5;

/// Passes over the frames a [`Linkage`] needs: sums, then residuals.
pub const PASSES: u8 = 2;

/// Frames the fits take at most: a longer recording gives every [`step`]-th frame (evenly
/// spaced over the whole recording). At 100 Hz neighbouring frames barely differ; a thousand
/// frames spread over the trial hold its motion, and bound the cost of a long recording.
pub const FIT_FRAMES: u32 = 1000;

/// The spacing of the frames a recording of `frames` frames gives the fits: every frame up
/// to [`FIT_FRAMES`], then the fewest steps that keep to it.
pub fn step(frames: u32) -> usize {
    frames.div_ceil(FIT_FRAMES).max(1) as usize
}

/// Distance (mm) from the nearest marker of either segment within which a centre costs its
/// residual alone; beyond it the cost grows by its residual per `REACH` further. A hip centre
/// lies 70–100 mm from the nearest pelvis marker, a knee's at its marker.
pub const REACH: f64 = 100.0;

/// What a doubtful pair weighs on top of its fit: more than any plausible tree's edges.
pub const IMPLAUSIBLE: f32 = 1.0e6;

/// Markers of a frameless segment fitted on spheres in its partner's frame, at most.
pub const SPHERE_MARKERS: usize = 4;

/// How a candidate pair is fitted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
enum Kind {
    /// Both have rigid frames: SCoRE.
    Score,
    /// Only `a` has a rigid frame: `b`'s markers on spheres in it.
    SphereInA,
    /// Only `b` has one.
    SphereInB,
    /// Neither: the closest pair's distance spread.
    #[default]
    Spread,
}

/// What a candidate pair's joint fit costs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cost {
    /// The fit's residual (mm) times its reach factor, or the closest pair's spread.
    pub fit: f32,
    /// The residual is doubtful: the pair shares no rotation point.
    pub doubtful: bool,
}

impl Cost {
    /// The edge weight of the tree: the geometric mean of the fit and the range cost
    /// `range` ([`crate::spanning::cost`]: a joint keeps its markers' distances across it as
    /// well as a centre), plus [`IMPLAUSIBLE`] when doubtful.
    pub fn weight(&self, range: f32) -> f32 {
        let w = libm::sqrtf(self.fit.max(MIN_FIT) * range.max(0.0));
        if self.doubtful || !w.is_finite() {
            w.min(IMPLAUSIBLE) + IMPLAUSIBLE
        } else {
            w
        }
    }
}

/// Fits (mm) below this count as this: a perfect fit (generated data) still orders its pairs
/// by their ranges.
const MIN_FIT: f32 = 0.01;

/// One candidate pair's streamed fit (caller-owned storage, [`Default`] to start).
#[derive(Clone, Copy, Debug, Default)]
pub struct PairFit {
    a: u16,
    b: u16,
    kind: Kind,
    origin: Vector3<f64>,
    score: ScoreSums,
    spheres: [SphereSums; SPHERE_MARKERS],
    sphere_markers: [u16; SPHERE_MARKERS],
    sphere_count: u8,
    centre: Vector3<f64>,
    centre_other: Vector3<f64>,
    solved: bool,
    frames: u32,
    residual2: f64,
    residuals: u64,
    close: (u16, u16),
    spread: (f64, f64, u32),
}

/// Every segment's candidate partners: the segments of `edges` (the range tree: child, parent)
/// and each segment's [`NEIGHBOURS`] cheapest by the range cost, each unordered pair once, in
/// ascending order, into `out`; returns how many (at most `out.len()`).
pub fn candidates<const M: usize>(
    cl: &Clusters,
    r: &RangeMatrix,
    t: &Thresholds,
    edges: &[(u16, u16)],
    out: &mut [(u16, u16)],
) -> usize {
    let g = cl.seeds.len().min(M);
    let w = crate::spanning::Weights::of(t);
    let mut n = 0;
    let mut add = |x: u16, y: u16, n: &mut usize| {
        let p = (x.min(y), x.max(y));
        if x != y && *n < out.len() && !out[..*n].contains(&p) {
            out[*n] = p;
            *n += 1;
        }
    };
    for &(c, p) in edges {
        if (c as usize) < g && (p as usize) < g {
            add(c, p, &mut n);
        }
    }
    for s in 0..g {
        let mut best: heapless::Vec<(f32, u16), NEIGHBOURS> = heapless::Vec::new();
        for h in (0..g).filter(|&h| h != s) {
            let c = crate::spanning::cost(cl, r, &w, s as u16, h as u16);
            if !c.is_finite() {
                continue;
            }
            let pos = best.iter().position(|&(b, _)| c < b).unwrap_or(best.len());
            if pos < NEIGHBOURS {
                if best.is_full() {
                    best.pop();
                }
                let _ = best.insert(pos, (c, h as u16));
            }
        }
        for &(_, h) in &best {
            add(s as u16, h, &mut n);
        }
    }
    out[..n].sort_unstable();
    n
}

/// Joint fits of candidate segment pairs for up to `M` markers: feed the frames [`PASSES`]
/// times, then read [`Linkage::cost`] of each pair.
#[derive(Debug)]
pub struct Linkage<'a, const M: usize> {
    markers: usize,
    reference: &'a [Option<[f32; 3]>],
    sets: heapless::Vec<heapless::Vec<u16, MAX_SET>, M>,
    rigid: heapless::Vec<bool, M>,
    soft: [(f32, u32); M],
    fits: &'a mut [PairFit],
    pass: u8,
}

impl<'a, const M: usize> Linkage<'a, M> {
    /// Fits of the `pairs` (from [`candidates`]) of `model`'s segments, in `fits` (one per
    /// pair; extra pairs, and pairs that are not two of the model's segments, are left out:
    /// [`Linkage::cost`] `k` is then the `k`-th pair kept); `reference` holds each marker's
    /// steady-frame position.
    pub fn new(
        model: &Model<M>,
        reference: &'a [Option<[f32; 3]>],
        pairs: &[(u16, u16)],
        fits: &'a mut [PairFit],
    ) -> Self {
        let m = model.markers.min(M).min(reference.len());
        let mut sets = heapless::Vec::new();
        let mut rigid = heapless::Vec::new();
        for s in 0..model.segments.len().min(M) {
            let mut set: heapless::Vec<u16, MAX_SET> = heapless::Vec::new();
            for i in model.members(s as u16).filter(|&i| (i as usize) < m) {
                let _ = set.push(i);
            }
            let _ = rigid.push(kabsch(&set, reference, reference).is_some());
            let _ = sets.push(set);
        }
        // Pairs of two distinct segments of the model only: any other is left out.
        let g = sets.len();
        let valid = |&&(a, b): &&(u16, u16)| a != b && (a as usize) < g && (b as usize) < g;
        let n = pairs.iter().filter(valid).count().min(fits.len());
        let l = Linkage {
            markers: m,
            reference: &reference[..m],
            sets,
            rigid,
            soft: [(0.0, 0); M],
            fits: &mut fits[..n],
            pass: 0,
        };
        for (k, &(a, b)) in pairs.iter().filter(valid).take(n).enumerate() {
            l.fits[k] = l.start(a, b);
        }
        l
    }

    fn start(&self, a: u16, b: u16) -> PairFit {
        let is_rigid = |s: u16| self.rigid.get(s as usize).copied().unwrap_or(false);
        let kind = match (is_rigid(a), is_rigid(b)) {
            (true, true) => Kind::Score,
            (true, false) => Kind::SphereInA,
            (false, true) => Kind::SphereInB,
            (false, false) => Kind::Spread,
        };
        let centroid = |s: u16| centroid(self.set(s).iter().copied(), self.reference);
        let (ca, cb) = (centroid(a), centroid(b));
        let mut f = PairFit {
            a,
            b,
            kind,
            origin: (ca + cb) / 2.0,
            close: self.closest(a, b),
            ..PairFit::default()
        };
        let moving = match kind {
            Kind::SphereInA => b,
            Kind::SphereInB => a,
            _ => NONE,
        };
        for &i in self.set(moving).iter().take(SPHERE_MARKERS) {
            f.sphere_markers[f.sphere_count as usize] = i;
            f.sphere_count += 1;
        }
        f
    }

    fn set(&self, s: u16) -> &[u16] {
        self.sets.get(s as usize).map_or(&[], |v| v.as_slice())
    }

    fn at(&self, i: u16) -> Option<Vector3<f64>> {
        self.reference
            .get(i as usize)
            .copied()
            .flatten()
            .map(vector)
    }

    /// The cross pair of `a` and `b` closest in the steady pose.
    fn closest(&self, a: u16, b: u16) -> (u16, u16) {
        let mut best = (f64::INFINITY, (NONE, NONE));
        for &i in self.set(a) {
            for &j in self.set(b) {
                if let (Some(x), Some(y)) = (self.at(i), self.at(j)) {
                    let d = (x - y).norm();
                    if d < best.0 {
                        best = (d, (i, j));
                    }
                }
            }
        }
        best.1
    }

    /// Feeds one frame of the current pass (one entry per marker, `None` when missing; a
    /// frame of another width is skipped).
    pub fn push_frame(&mut self, frame: &[Option<[f32; 3]>]) {
        if frame.len() != self.markers {
            return;
        }
        let mut poses = [None; M];
        let g = self.segments();
        self.poses_into(frame, &mut poses[..g]);
        self.push_block(&[frame], &poses[..g], &crate::gmm::Serial);
    }

    /// Segments of the model.
    pub fn segments(&self) -> usize {
        self.sets.len()
    }

    /// Each segment's pose in `frame` into `out` (one per segment; `None` without a rigid
    /// frame): what [`Linkage::push_frame`] finds first, apart so that a host can find the
    /// poses of many frames at once, on all cores, and feed both passes the same ones
    /// ([`Linkage::push_block`]).
    pub fn poses_into(&self, frame: &[Option<[f32; 3]>], out: &mut [Option<Pose>]) {
        for ((pose, set), &rigid) in out.iter_mut().zip(&self.sets).zip(&self.rigid) {
            *pose = if rigid && frame.len() == self.markers {
                kabsch(set, self.reference, frame)
            } else {
                None
            };
        }
    }

    /// Feeds a block of `frames` of the current pass with their segments' `poses`
    /// ([`Linkage::segments`] per frame, in frame order, from [`Linkage::poses_into`]), the
    /// pairs split over `join`: each pair takes the frames in order, so the sums do not depend
    /// on the blocks or the threads ([`Linkage::push_frame`] is a block of one frame).
    pub fn push_block(
        &mut self,
        frames: &[&[Option<[f32; 3]>]],
        poses: &[Option<Pose>],
        join: &(impl crate::gmm::Join + Sync),
    ) {
        let g = self.segments().max(1);
        if frames.iter().any(|f| f.len() != self.markers) || poses.len() < frames.len() * g {
            return;
        }
        if self.pass == 0 {
            for (frame, pose) in frames.iter().zip(poses.chunks(g)) {
                for (s, set) in self.sets.iter().enumerate() {
                    let Some(p) = pose.get(s).copied().flatten() else {
                        continue;
                    };
                    if let Some(sq) = mean_gap_sq(&p, set, self.reference, frame) {
                        self.soft[s].0 += sq as f32;
                        self.soft[s].1 += 1;
                    }
                }
            }
        }
        split(self.fits, frames, poses, g, self.pass, join);
    }

    /// Ends a pass; returns whether another pass over the frames is needed.
    pub fn end_pass(&mut self) -> bool {
        if self.pass == 0 {
            for f in self.fits.iter_mut() {
                solve(f);
            }
        }
        self.pass = self.pass.saturating_add(1).min(PASSES);
        self.pass < PASSES
    }

    /// Segment `s`'s soft-tissue level (mm), as [`crate::skeleton::Skeleton::rigid_rms`].
    fn soft(&self, s: u16) -> Option<f32> {
        let (sum, n) = *self.soft.get(s as usize)?;
        (n > 0).then(|| libm::sqrtf(sum / n as f32))
    }

    /// What the joint fit of the pair of `fits[k]` costs (see the module), after the last
    /// pass; `None` past the pairs.
    pub fn cost(&self, k: usize) -> Option<Cost> {
        let f = self.fits.get(k)?;
        let fitted = (f.solved && f.frames >= MIN_FRAMES && f.residuals > 0).then(|| {
            let rms = libm::sqrt(f.residual2 / f.residuals as f64);
            let residual = if f.kind == Kind::Score {
                rms / libm::sqrt(3.0)
            } else {
                rms
            };
            (residual, self.reach(f))
        });
        let Some((residual, reach)) = fitted.or_else(|| spread_sd(f).map(|sd| (sd, 1.0))) else {
            return Some(Cost {
                fit: IMPLAUSIBLE,
                doubtful: true,
            });
        };
        let residual = residual as f32;
        let soft = [f.a, f.b]
            .iter()
            .filter_map(|&s| self.soft(s))
            .fold(0.0f32, f32::max);
        Some(Cost {
            fit: residual * reach as f32,
            doubtful: residual > DOUBTFUL_RESIDUAL && residual > DOUBTFUL_RATIO * soft,
        })
    }

    /// `1 + max(0, d − REACH) / REACH`, d the centre's distance to the nearest marker of
    /// either segment in the steady pose.
    fn reach(&self, f: &PairFit) -> f64 {
        let c = f.centre;
        let near = |s: u16| {
            self.set(s)
                .iter()
                .filter_map(|&i| self.at(i))
                .map(|x| (x - c).norm())
                .fold(f64::INFINITY, f64::min)
        };
        let d = near(f.a).max(near(f.b));
        if d.is_finite() {
            1.0 + (d - REACH).max(0.0) / REACH
        } else {
            1.0
        }
    }
}

/// Pairs fed a block at a time, fewer than this split no further.
const SPLIT: usize = 8;

/// Feeds `fits` the block, halves of them at once through `join`.
fn split(
    fits: &mut [PairFit],
    frames: &[&[Option<[f32; 3]>]],
    poses: &[Option<Pose>],
    g: usize,
    pass: u8,
    join: &(impl crate::gmm::Join + Sync),
) {
    if fits.len() > SPLIT {
        let (a, b) = fits.split_at_mut(fits.len() / 2);
        join.join(
            || split(a, frames, poses, g, pass, join),
            || split(b, frames, poses, g, pass, join),
        );
        return;
    }
    for f in fits.iter_mut() {
        for (frame, pose) in frames.iter().zip(poses.chunks(g)) {
            let at = |s: u16| pose.get(s as usize).copied().flatten();
            let (pa, pb) = (at(f.a), at(f.b));
            match pass {
                0 => accumulate(f, pa, pb, frame),
                _ => measure(f, pa, pb, frame),
            }
        }
    }
}

/// The frame's position of marker `i`.
fn point(frame: &[Option<[f32; 3]>], i: u16) -> Option<Vector3<f64>> {
    frame.get(i as usize).copied().flatten().map(vector)
}

/// The frame a sphere pair's markers are fitted in: `a`'s pose or `b`'s (`None` for SCoRE and
/// spread pairs).
fn sphere_frame(f: &PairFit, pa: Option<Pose>, pb: Option<Pose>) -> Option<Pose> {
    match f.kind {
        Kind::SphereInA => pa,
        Kind::SphereInB => pb,
        Kind::Score | Kind::Spread => None,
    }
}

/// Pass 1: the fit's sums and the closest pair's distance.
fn accumulate(f: &mut PairFit, pa: Option<Pose>, pb: Option<Pose>, frame: &[Option<[f32; 3]>]) {
    if let (Some(x), Some(y)) = (point(frame, f.close.0), point(frame, f.close.1)) {
        let d = (x - y).norm();
        f.spread.0 += d;
        f.spread.1 += d * d;
        f.spread.2 += 1;
    }
    if f.kind == Kind::Score {
        if let (Some(p), Some(c)) = (pa, pb) {
            f.score.push(&p, &c, &f.origin);
            f.frames += 1;
        }
        return;
    }
    let Some(p) = sphere_frame(f, pa, pb) else {
        return;
    };
    let mut seen = false;
    for k in 0..f.sphere_count as usize {
        if let Some(x) = point(frame, f.sphere_markers[k]) {
            f.spheres[k].push(&(p.invert(&x) - f.origin));
            seen = true;
        }
    }
    f.frames += u32::from(seen);
}

/// Solves the fit after pass 1.
fn solve(f: &mut PairFit) {
    match f.kind {
        Kind::Score => {
            if let Some(s) = f.score.solve() {
                f.centre = Vector3::new(s.x[0], s.x[1], s.x[2]) + f.origin;
                f.centre_other = Vector3::new(s.x[3], s.x[4], s.x[5]) + f.origin;
                f.solved = true;
            }
        }
        Kind::SphereInA | Kind::SphereInB => {
            let sums = &f.spheres[..f.sphere_count as usize];
            if let Some(s) = crate::skeleton::fit::sphere(sums) {
                f.centre = s.x + f.origin;
                f.solved = true;
            }
        }
        Kind::Spread => {}
    }
}

/// Pass 2: the fit's residuals.
fn measure(f: &mut PairFit, pa: Option<Pose>, pb: Option<Pose>, frame: &[Option<[f32; 3]>]) {
    if !f.solved {
        return;
    }
    if f.kind == Kind::Score {
        if let (Some(p), Some(c)) = (pa, pb) {
            let gap = p.apply(&f.centre) - c.apply(&f.centre_other);
            f.residual2 += gap.norm_squared();
            f.residuals += 1;
        }
        return;
    }
    let Some(p) = sphere_frame(f, pa, pb) else {
        return;
    };
    let c = f.centre - f.origin;
    for k in 0..f.sphere_count as usize {
        if let Some(x) = point(frame, f.sphere_markers[k]) {
            let r = libm::sqrt(f.spheres[k].radius2(&c).max(0.0));
            let d = (p.invert(&x) - f.origin - c).norm() - r;
            f.residual2 += d * d;
            f.residuals += 1;
        }
    }
}

/// The standard deviation (mm) of the closest pair's distance, over at least
/// [`MIN_FRAMES`] frames.
fn spread_sd(f: &PairFit) -> Option<f64> {
    let (s, s2, n) = f.spread;
    (n >= MIN_FRAMES).then(|| {
        let n = n as f64;
        libm::sqrt((s2 / n - (s / n) * (s / n)).max(0.0))
    })
}

/// The minimum spanning tree (Kruskal, ties to the lower pair) over `edges` (pair, weight) of
/// `g` segments, hung from the segment `hang` chooses given its parents: each segment's
/// parent into `parent` ([`NONE`] for the root; a segment no edge reaches hangs from the root).
pub fn tree<const M: usize>(
    g: usize,
    edges: &mut [((u16, u16), f32)],
    parent: &mut [u16],
    hang: impl FnOnce(&[u16]) -> usize,
) {
    let g = g.min(M).min(parent.len());
    edges.sort_unstable_by(|x, y| x.1.total_cmp(&y.1).then(x.0.cmp(&y.0)));
    let mut set = [0u16; M];
    for (s, x) in set.iter_mut().enumerate().take(g) {
        *x = s as u16;
    }
    let find = |set: &[u16; M], mut x: usize| {
        for _ in 0..g {
            if set[x] as usize == x {
                break;
            }
            x = set[x] as usize;
        }
        x
    };
    let mut chosen = [(NONE, NONE); M];
    let mut n = 0;
    for &((a, b), _) in edges.iter() {
        let (a, b) = (a as usize, b as usize);
        if a >= g || b >= g {
            continue;
        }
        let (ra, rb) = (find(&set, a), find(&set, b));
        if ra != rb && n < M {
            set[ra.max(rb)] = ra.min(rb) as u16;
            chosen[n] = (a as u16, b as u16);
            n += 1;
        }
    }
    hang_from::<M>(&chosen[..n], 0, &mut parent[..g]);
    let root = hang(&parent[..g]);
    crate::spanning::rehang(&mut parent[..g], root);
}

/// Parents of the undirected `edges` of the `parent.len()` segments (at most `M`) as a tree
/// hung from `root` (breadth first); a segment they do not reach hangs from `root`.
fn hang_from<const M: usize>(edges: &[(u16, u16)], root: usize, parent: &mut [u16]) {
    parent.fill(NONE);
    let g = parent.len().min(M);
    let mut seen = [false; M];
    let seen = &mut seen[..g];
    if root >= g {
        return;
    }
    seen[root] = true;
    let mut frontier = [NONE; M];
    let (mut head, mut tail) = (0, 1);
    frontier[0] = root as u16;
    while head < tail {
        let s = frontier[head];
        head += 1;
        for &(a, b) in edges {
            let other = if a == s {
                b
            } else if b == s {
                a
            } else {
                continue;
            };
            if let Some(false) = seen.get(other as usize) {
                seen[other as usize] = true;
                parent[other as usize] = s;
                frontier[tail] = other;
                tail += 1;
            }
        }
    }
    for (s, &was) in seen.iter().enumerate() {
        if !was {
            parent[s] = root as u16;
        }
    }
}

#[cfg(test)]
mod tests;
