//! Ranges R^E and R^C of every marker pair (paper §3.1, DESIGN §2–§3).
//!
//! Per frame, each marker becomes a [`MarkerSample`] (position, gradient); each pair turns two
//! samples into a distance sample and a weighted-cosine sample ([`distance`], [`cosine`]) and
//! feeds them to its [`PairState`]. [`update_pairs`] works on any contiguous chunk of the pair
//! table, so a host can split the table over threads and get bit-identical results.

mod p2;

pub use p2::{percentile_type7, DualQuantile, QuantileConfig};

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

    /// The sample of a marker at `pos` (or missing), given its previous-frame sample.
    pub fn next(prev: &MarkerSample, pos: Option<[f32; 3]>) -> Self {
        let Some(p) = pos.filter(|p| p.iter().all(|c| c.is_finite())) else {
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
            if len.is_finite() {
                s.grad = g;
                s.len = len;
                s.tracked = true;
                s.moving = len > 0.0;
            }
        }
        s
    }
}

fn norm(v: [f32; 3]) -> f32 {
    libm::sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
}

/// D^E (eq. 1a): distance of two present markers, if finite.
pub fn distance(a: &MarkerSample, b: &MarkerSample) -> Option<f32> {
    if !(a.present && b.present) {
        return None;
    }
    let d = norm([
        a.pos[0] - b.pos[0],
        a.pos[1] - b.pos[1],
        a.pos[2] - b.pos[2],
    ]);
    d.is_finite().then_some(d)
}

/// D^C (eq. 3–5): w·(1 − cos) of two moving markers' gradients, w = mean gradient length.
pub fn cosine(a: &MarkerSample, b: &MarkerSample) -> Option<f32> {
    if !(a.moving && b.moving) {
        return None;
    }
    let dot = a.grad[0] * b.grad[0] + a.grad[1] * b.grad[1] + a.grad[2] * b.grad[2];
    let cos = (dot / (a.len * b.len)).clamp(-1.0, 1.0);
    let d = 0.5 * (a.len + b.len) * (1.0 - cos);
    d.is_finite().then_some(d)
}

/// Streaming state of one pair: both measures, 112 bytes (plain bytes, so that a finished
/// table can serve as the later stages' workspace).
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct PairState {
    /// Percentiles of D^E.
    pub e: DualQuantile,
    /// Percentiles of D^C.
    pub c: DualQuantile,
}

impl PairState {
    /// An empty pair.
    pub const EMPTY: Self = Self {
        e: DualQuantile::new(),
        c: DualQuantile::new(),
    };
}

/// Configuration of the range stage, derived once from [`Params`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RangeConfig {
    /// Estimator constants of R^E.
    pub e: QuantileConfig,
    /// Estimator constants of R^C.
    pub c: QuantileConfig,
    /// Fewest samples for a finite range.
    pub min_common: u32,
    /// Each pair takes every `stride`-th frame ([`Params::stride`]).
    pub stride: u32,
}

impl RangeConfig {
    /// Derives the estimator constants.
    pub fn new(p: &Params) -> Self {
        Self {
            e: QuantileConfig::new(p.levels_e),
            c: QuantileConfig::new(p.levels_c),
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
pub fn update_pairs(
    cfg: &RangeConfig,
    samples: &[MarkerSample],
    pairs: &mut [PairState],
    first: usize,
    frame: u32,
) {
    let m = samples.len();
    if m < 2 || pairs.is_empty() {
        return;
    }
    let (mut a, mut b) = crate::pair_at(m, first);
    // Pair k takes frame f when (k + f) % stride == 0: each frame updates 1/stride of the
    // pairs, the same ones every stride frames.
    let stride = cfg.stride.max(1) as usize;
    let mut phase = (first % stride + frame as usize % stride) % stride;
    for state in pairs.iter_mut() {
        if b >= m {
            break;
        }
        if phase == 0 {
            let (sa, sb) = (&samples[a], &samples[b]);
            if let Some(d) = distance(sa, sb) {
                state.e.push(&cfg.e, d);
            }
            if let Some(d) = cosine(sa, sb) {
                state.c.push(&cfg.c, d);
            }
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
pub fn finish_pair(cfg: &RangeConfig, s: &PairState) -> PairRanges {
    PairRanges {
        e: range_of(s.e.estimate(&cfg.e), s.e.count(), cfg.min_common),
        c: range_of(s.c.estimate(&cfg.c), s.c.count(), cfg.min_common),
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
