//! Ranges R^E and R^C of every marker pair (paper §3.1, DESIGN §2–§3).
//!
//! Per frame, each marker becomes a [`MarkerSample`] (position, gradient); each pair turns two
//! samples into a distance sample and a weighted-cosine sample ([`distance`], [`cosine`]) and
//! feeds them to its [`PairState`]. [`update_pairs`] works on any contiguous chunk of the pair
//! table, so a host can split the table over threads and get bit-identical results.

mod held;
pub mod p2;
mod rank;
mod tails;

pub use rank::percentile_type7;
pub use tails::{QuantileConfig, Tails, SPAN};

use crate::params::Params;

/// One marker in one frame, as the range stage sees it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MarkerSample {
    /// Position in mm (meaningful when `present`).
    pub pos: [f32; 3],
    /// Displacement since the previous frame (meaningful when `moving`).
    pub grad: [f32; 3],
    /// Length of `grad`.
    pub len: f32,
    /// The marker is present in this frame.
    pub present: bool,
    /// The marker is present in this and the previous frame: `grad` and `len` exist.
    pub tracked: bool,
    /// Tracked with a non-zero displacement: the gradient has a direction.
    pub moving: bool,
}

impl MarkerSample {
    /// A missing marker.
    pub const MISSING: Self = Self {
        pos: [0.0; 3],
        grad: [0.0; 3],
        len: 0.0,
        present: false,
        tracked: false,
        moving: false,
    };

    /// The sample of a marker at `pos` (or missing), given its previous-frame sample. A
    /// coordinate that is not finite or beyond ±[`MAX_COORD`] makes the marker missing, and
    /// a displacement of at most [`MIN_MOVE`] has no direction: so every distance and
    /// coherence sample of present markers is finite, and the pair loop checks nothing.
    pub fn next(prev: &MarkerSample, pos: Option<[f32; 3]>) -> Self {
        let Some(p) = pos.filter(|p| p.iter().all(|c| c.abs() <= MAX_COORD)) else {
            return Self::MISSING;
        };
        let mut s = Self {
            pos: p,
            present: true,
            ..Self::MISSING
        };
        if prev.present {
            let g = [p[0] - prev.pos[0], p[1] - prev.pos[1], p[2] - prev.pos[2]];
            let len = norm(g);
            s.grad = g;
            s.len = len;
            s.tracked = true;
            s.moving = len > MIN_MOVE;
        }
        s
    }
}

/// Coordinates beyond ±10⁹ mm (a thousand kilometres) are glitches: the marker is missing.
/// Differences of such coordinates square and sum far below `f32::MAX`.
pub const MAX_COORD: f32 = 1.0e9;

/// Displacements of at most 10⁻¹² mm have no direction (the product of two lengths stays a
/// normal float, so the cosine's division is finite).
pub const MIN_MOVE: f32 = 1.0e-12;

fn norm(v: [f32; 3]) -> f32 {
    crate::math::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
}

/// D^E (eq. 1a): distance of two present markers (finite, see [`MarkerSample::next`]).
#[inline(always)]
pub fn distance(a: &MarkerSample, b: &MarkerSample) -> Option<f32> {
    (a.present && b.present).then(|| distance_of(a, b))
}

/// D^E of two markers known to be present.
#[inline(always)]
fn distance_of(a: &MarkerSample, b: &MarkerSample) -> f32 {
    norm([
        a.pos[0] - b.pos[0],
        a.pos[1] - b.pos[1],
        a.pos[2] - b.pos[2],
    ])
}

/// D^C (eq. 3–5): w·(1 − cos) of two moving markers' gradients, w = mean gradient length
/// (finite, see [`MarkerSample::next`]).
#[inline(always)]
pub fn cosine(a: &MarkerSample, b: &MarkerSample) -> Option<f32> {
    (a.moving && b.moving).then(|| cosine_of(a, b))
}

/// D^C of two markers known to be moving.
#[inline(always)]
fn cosine_of(a: &MarkerSample, b: &MarkerSample) -> f32 {
    let dot = a.grad[0] * b.grad[0] + a.grad[1] * b.grad[1] + a.grad[2] * b.grad[2];
    let cos = (dot / (a.len * b.len)).clamp(-1.0, 1.0);
    0.5 * (a.len + b.len) * (1.0 - cos)
}

/// Streaming state of one pair: both measures, 112 bytes (plain bytes, so that a finished
/// table can serve as the later stages' workspace).
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct PairState {
    /// Percentiles of D^E.
    pub e: Tails,
    /// Percentiles of D^C.
    pub c: Tails,
}

impl PairState {
    /// An empty pair.
    pub const EMPTY: Self = Self {
        e: Tails::new(),
        c: Tails::new(),
    };
}

/// A streaming estimate of one measure's two percentile levels: [`Tails`], and the previous
/// estimator [`p2::DualQuantile`] (the benchmarks' baseline).
pub trait Quantiles: Copy + Send {
    /// Its constants for one pair of levels.
    type Config: Copy + Sync;
    /// Adds one finite sample.
    fn push(&mut self, cfg: &Self::Config, x: f32);
    /// (lower, upper) percentile estimates; `None` before any sample.
    fn estimate(&self, cfg: &Self::Config) -> Option<(f32, f32)>;
    /// Samples seen.
    fn count(&self) -> u32;
}

impl Quantiles for Tails {
    type Config = QuantileConfig;
    #[inline(always)]
    fn push(&mut self, cfg: &QuantileConfig, x: f32) {
        Tails::push(self, cfg, x)
    }
    fn estimate(&self, cfg: &QuantileConfig) -> Option<(f32, f32)> {
        Tails::estimate(self, cfg)
    }
    fn count(&self) -> u32 {
        Tails::count(self)
    }
}

/// What the range stage's loops need of a pair's state: [`PairState`], and
/// [`p2::BaselinePair`] (the same loops with the previous estimator).
pub trait Pair: Copy + Send {
    /// The per-measure estimator.
    type Q: Quantiles;
    /// Its distance and coherence estimators.
    fn measures(&mut self) -> (&mut Self::Q, &mut Self::Q);
    /// The same, to read.
    fn read(&self) -> (&Self::Q, &Self::Q);
}

impl Pair for PairState {
    type Q = Tails;
    #[inline(always)]
    fn measures(&mut self) -> (&mut Tails, &mut Tails) {
        (&mut self.e, &mut self.c)
    }
    fn read(&self) -> (&Tails, &Tails) {
        (&self.e, &self.c)
    }
}

/// Configuration of the range stage, derived once from [`Params`], for estimator `Q`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RangeConfig<Q: Quantiles = Tails> {
    /// Estimator constants of R^E.
    pub e: Q::Config,
    /// Estimator constants of R^C.
    pub c: Q::Config,
    /// Fewest samples for a finite range.
    pub min_common: u32,
    /// Each pair takes every `stride`-th frame ([`Params::stride`]).
    pub stride: u32,
}

impl RangeConfig {
    /// Derives the estimator constants.
    pub fn new(p: &Params) -> Self {
        Self::with(p, QuantileConfig::new)
    }
}

impl<Q: Quantiles> RangeConfig<Q> {
    /// Derives the constants of estimator `Q` (`config`: its constants for a pair of levels).
    pub fn with(p: &Params, config: impl Fn(crate::params::Levels) -> Q::Config) -> Self {
        Self {
            e: config(p.levels_e),
            c: config(p.levels_c),
            min_common: p.min_common,
            stride: p.stride.max(1) as u32,
        }
    }
}

/// The two ranges of one pair (mm); `+∞` when the pair has too few common samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairRanges {
    /// R^E.
    pub e: f32,
    /// R^C.
    pub c: f32,
}

impl PairRanges {
    /// A pair without enough samples.
    pub const UNKNOWN: Self = Self {
        e: f32::INFINITY,
        c: f32::INFINITY,
    };
}

/// Feeds frame number `frame` (from 0) to the chunk `pairs` of the pair table, whose first
/// entry is pair number `first` of `samples.len()` markers.
pub fn update_pairs<P: Pair>(
    cfg: &RangeConfig<P::Q>,
    samples: &[MarkerSample],
    pairs: &mut [P],
    first: usize,
    frame: u32,
) {
    if cfg.stride > 1 {
        walk(samples, pairs, first, frame, cfg.stride, |state, sa, sb| {
            pair_step(cfg, state, sa, sb)
        });
        return;
    }
    // Every pair takes every frame: one row of pairs (a, a+1..m) at a time, marker a's
    // sample held in registers, no stride test and no bounds checks in the inner loop.
    let m = samples.len();
    if m < 2 {
        return;
    }
    let (mut a, mut b) = crate::pair_at(m, first);
    let mut rest = pairs;
    while !rest.is_empty() && b < m {
        let sa = samples[a];
        let row = &samples[b..];
        let (chunk, tail) = rest.split_at_mut(row.len().min(rest.len()));
        for (state, sb) in chunk.iter_mut().zip(row) {
            pair_step(cfg, state, &sa, sb);
        }
        rest = tail;
        a += 1;
        b = a + 1;
    }
}

/// Feeds consecutive frames of samples (`m` markers each, the first numbered `frame`) to
/// the whole pair table, split in halves through `join` down to parts of a few hundred
/// pairs: each part takes the frames in order, so the result is bit-identical to one
/// [`update_pairs`] per frame on the whole table.
pub fn update_block<P: Pair, J: crate::gmm::Join + Sync>(
    cfg: &RangeConfig<P::Q>,
    samples: &[MarkerSample],
    m: usize,
    pairs: &mut [P],
    frame: u32,
    join: &J,
) {
    if m == 0 {
        return;
    }
    let grain = pairs.len().div_ceil(16).max(64);
    split(cfg, samples, m, pairs, 0, frame, grain, join);
}

/// [`update_block`] on the chunk `pairs` from pair number `first`.
#[allow(clippy::too_many_arguments)]
fn split<P: Pair, J: crate::gmm::Join + Sync>(
    cfg: &RangeConfig<P::Q>,
    samples: &[MarkerSample],
    m: usize,
    pairs: &mut [P],
    first: usize,
    frame: u32,
    grain: usize,
    join: &J,
) {
    if pairs.len() <= grain {
        for (f, samples) in samples.chunks_exact(m).enumerate() {
            update_pairs(cfg, samples, pairs, first, frame.wrapping_add(f as u32));
        }
        return;
    }
    let mid = pairs.len() / 2;
    let (a, b) = pairs.split_at_mut(mid);
    join.join(
        || split(cfg, samples, m, a, first, frame, grain, join),
        || split(cfg, samples, m, b, first + mid, frame, grain, join),
    );
}

/// One pair's update from its two markers' samples.
#[inline(always)]
fn pair_step<P: Pair>(
    cfg: &RangeConfig<P::Q>,
    state: &mut P,
    sa: &MarkerSample,
    sb: &MarkerSample,
) {
    let (e, c) = state.measures();
    if sa.present && sb.present {
        e.push(&cfg.e, distance_of(sa, sb));
    }
    if sa.moving && sb.moving {
        c.push(&cfg.c, cosine_of(sa, sb));
    }
}

/// Calls `step` with every pair state of the chunk `pairs` (from pair number `first`) that
/// takes frame `frame` at `stride`, and the two markers' samples.
#[inline(always)]
pub fn walk<S>(
    samples: &[MarkerSample],
    pairs: &mut [S],
    first: usize,
    frame: u32,
    stride: u32,
    mut step: impl FnMut(&mut S, &MarkerSample, &MarkerSample),
) {
    let m = samples.len();
    if m < 2 || pairs.is_empty() {
        return;
    }
    let (mut a, mut b) = crate::pair_at(m, first);
    // Pair k takes frame f when (k + f) % stride == 0: each frame updates 1/stride of the
    // pairs, the same ones every stride frames.
    let stride = stride.max(1) as usize;
    let mut phase = (first % stride + frame as usize % stride) % stride;
    for state in pairs.iter_mut() {
        if b >= m {
            break;
        }
        if phase == 0 {
            step(state, &samples[a], &samples[b]);
        }
        phase += 1;
        if phase == stride {
            phase = 0;
        }
        b += 1;
        if b == m {
            a += 1;
            b = a + 1;
        }
    }
}

/// The range of a percentile pair, +∞ below `min_common` samples.
pub fn range_of(lo_hi: Option<(f32, f32)>, count: u32, min_common: u32) -> f32 {
    match lo_hi {
        Some((lo, hi)) if count >= min_common => (hi - lo).max(0.0),
        _ => f32::INFINITY,
    }
}

/// Final ranges of one pair's streaming state.
pub fn finish_pair<P: Pair>(cfg: &RangeConfig<P::Q>, s: &P) -> PairRanges {
    let (e, c) = s.read();
    PairRanges {
        e: range_of(e.estimate(&cfg.e), e.count(), cfg.min_common),
        c: range_of(c.estimate(&cfg.c), c.count(), cfg.min_common),
    }
}

#[cfg(test)]
mod tests;

/// Read access to a full table of pair ranges as a symmetric matrix.
#[derive(Clone, Copy, Debug)]
pub struct RangeMatrix<'a> {
    m: usize,
    pairs: &'a [PairRanges],
}

impl<'a> RangeMatrix<'a> {
    /// Wraps the table of `pairs(m)` ranges; `None` if the length does not match.
    pub fn new(m: usize, pairs: &'a [PairRanges]) -> Option<Self> {
        (pairs.len() == crate::pairs(m)).then_some(Self { m, pairs })
    }

    /// Ranges of markers i and j (zero on the diagonal, unknown out of bounds).
    pub fn get(&self, i: usize, j: usize) -> PairRanges {
        if i == j {
            PairRanges { e: 0.0, c: 0.0 }
        } else if i >= self.m || j >= self.m {
            PairRanges::UNKNOWN
        } else {
            self.pairs
                .get(crate::pair_of(self.m, i, j))
                .copied()
                .unwrap_or(PairRanges::UNKNOWN)
        }
    }

    /// Markers.
    pub fn markers(&self) -> usize {
        self.m
    }
}
