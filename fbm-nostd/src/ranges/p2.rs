//! Streaming estimate of a lower and an upper percentile in 56 bytes.
//!
//! Two phases share the same bytes. P²'s "markers" (the points whose heights track chosen
//! quantiles) are called *knots* here, so that "marker" always means a motion-capture marker.
//!
//! *Early* (up to 1 200 samples at the 0.5 % level, 600 at 1 %): the seven smallest and seven
//! largest samples are held (min and max as f32, the others as 16-bit fractions of
//! [min, max], re-quantised when the span grows: a few parts in 10⁵ of the span), so the
//! estimate is the type-7 percentile of the host's exact mode to that resolution. Alongside, a P² estimator (Jain & Chlamtac 1985) tracks six body
//! quantiles spread evenly over [4·lo, 1 − 4(1 − hi)] from the 15th sample on.
//!
//! *Late*: an extended P² estimator (Raatikainen 1987) with fourteen knots, at 0, lo/2, lo,
//! 2·lo, the six body quantiles, 1 − 2(1 − hi), hi, (1 + hi)/2 and 1, initialised from the
//! exact tails and the body knots of the early phase.
//!
//! Why this shape: motion-capture distance and coherence streams drift with posture (a still
//! rest pose first, then motion). P² adapts a knot's height only by interpolating between
//! its neighbours, so where the final tail lands inside data seen long ago, the estimate is
//! as good as the estimator's picture of that old data. Measured on synthetic rigs: seven
//! knots interpolating each tail against the median left p95 errors of 4–7 % (20–35 % on
//! same-segment coherence streams); holding exact tails longer but starting P² late with a
//! guessed body made it worse (8–11 %); tracking the body from the start and keeping every
//! interpolation local is what brought them under 3 % (see `docs/streaming.md`).
//!
//! Positions are stored as signed byte offsets from the desired rank 1 + (n−1)·q, which P²
//! keeps within a step or two. A height fraction is re-encoded only when its height or the
//! span changed, so unchanged knots never drift by re-quantisation.
//!
//! Hand-written because no crate offers a fixed-size, allocation-free P² with this layout.

use super::held::{self, f32_at, set_f32, set_frac};
use super::rank::{nearest, percentile_type7, step_height, ONE};
use crate::params::Levels;

/// Samples held in each tail during the early phase.
const TAIL: usize = 7;
/// Body quantiles, evenly spaced over [4·lo, 1 − 4(1 − hi)].
const BODY: usize = 6;
/// Knots of the late phase.
const K: usize = BODY + 8;
/// Knots of the early body estimator (min, body quantiles, max).
const B: usize = BODY + 2;
/// Bytes of state besides the count.
const BYTES: usize = 52;
/// Knot of the late phase holding the lower level.
const LO: usize = 2;
/// Knot of the late phase holding the upper level.
const HI: usize = K - 3;

/// Early layout: min, max, then low-tail and high-tail fractions, then the body estimator.
const LOW_AT: usize = 8;
const HIGH_AT: usize = LOW_AT + 2 * (TAIL - 1);
const BODY_FRAC_AT: usize = HIGH_AT + 2 * (TAIL - 1);
const BODY_OFF_AT: usize = BODY_FRAC_AT + 2 * (B - 2);
const _: () = assert!(BODY_OFF_AT + (B - 2) <= BYTES);
/// Late layout: min, max, then fractions and offsets of knots 1..K-1.
const FRAC_AT: usize = 8;
const OFFSET_AT: usize = FRAC_AT + 2 * (K - 2);
const _: () = assert!(OFFSET_AT + (K - 2) <= BYTES);

/// Per-measure constants derived once from the percentile levels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuantileConfig {
    levels: Levels,
    /// Late-phase knot levels, 0.32 fixed point.
    q: [u64; K],
    /// Early body knot levels, 0.32 fixed point.
    body: [u64; B],
    exact_max: u32,
}

impl QuantileConfig {
    /// Derives the knot quantiles and the last count served exactly by the tails.
    /// Levels are clamped to lo ∈ [0.001, 0.1] and 1 − hi ∈ [0.001, 0.1].
    pub fn new(levels: Levels) -> Self {
        let lo = levels.lo.clamp(0.001, 0.1);
        let t = (1.0 - levels.hi).clamp(0.001, 0.1);
        let (a, b) = (4.0 * lo, 1.0 - 4.0 * t);
        let mut q = [0.0f32; K];
        let mut body = [0.0f32; B];
        q[1] = 0.5 * lo;
        q[2] = lo;
        q[3] = 2.0 * lo;
        // Evenly spaced in logit, denser towards the tails where the levels are.
        let (la, lb) = (libm::logf(a / (1.0 - a)), libm::logf(b / (1.0 - b)));
        for j in 0..BODY {
            let l = la + (lb - la) * j as f32 / (BODY - 1) as f32;
            q[4 + j] = 1.0 / (1.0 + libm::expf(-l));
            body[1 + j] = q[4 + j];
        }
        body[B - 1] = 1.0;
        q[K - 4] = 1.0 - 2.0 * t;
        q[K - 3] = 1.0 - t;
        q[K - 2] = 1.0 - 0.5 * t;
        q[K - 1] = 1.0;
        let mut cfg = Self {
            levels: Levels { lo, hi: 1.0 - t },
            q: q.map(fixed),
            body: body.map(fixed),
            exact_max: 0,
        };
        cfg.exact_max = cfg.find_exact_max();
        cfg
    }

    /// Largest n for which both levels need only ranks held in the tails.
    fn find_exact_max(&self) -> u32 {
        held::exact_max::<TAIL>(self.levels.lo, self.levels.hi)
    }

    /// The percentile levels.
    pub fn levels(&self) -> Levels {
        self.levels
    }

    /// Counts up to this value give exact percentiles.
    pub fn exact_max(&self) -> u32 {
        self.exact_max
    }
}

/// A quantile level as a 0.32 fixed-point fraction.
fn fixed(q: f32) -> u64 {
    (q.clamp(0.0, 1.0) * 4_294_967_296.0) as u64
}

/// Desired position 1 + (count − 1)·q of a knot at fixed-point level `q`, 32.32.
fn want(q: u64, count: u32) -> u64 {
    ONE + count.saturating_sub(1) as u64 * q
}

/// Desired position, rounded to the nearest rank.
fn desired(q: u64, count: u32) -> u32 {
    nearest(want(q, count))
}

/// Counts stop here (2³¹ samples, eight months at 100 Hz): positions stay within 32.32.
const MAX_COUNT: u32 = 1 << 31;

/// Lower and upper percentile of one stream of samples (56 bytes, no padding: plain bytes).
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct DualQuantile {
    count: u32,
    /// Early or late layout, see the module documentation (little-endian fields).
    b: [u8; BYTES],
}

impl Default for DualQuantile {
    fn default() -> Self {
        Self::new()
    }
}

/// Knot set in working form: `h[0]` is the minimum and `h[N-1]` the maximum. Interior
/// heights are decoded from their fractions only when a step needs them (most samples move
/// no height), and only changed fractions are written back.
struct Knots<const N: usize> {
    h: [f32; N],
    n: [u32; N],
    /// Stored fractions of the interior knots.
    frac: [u16; N],
    /// Minimum and span the fractions are relative to.
    min0: f32,
    span0: f32,
    /// Bit i: `h[i]` is decoded / was changed.
    have: u32,
    dirty: u32,
    /// The extremes changed (or the set is new): every fraction is rewritten.
    rescale: bool,
    /// Desired positions after the last step, 32.32 fixed point (0 = not computed).
    want: [u64; N],
}

impl DualQuantile {
    /// An empty estimator.
    pub const fn new() -> Self {
        Self {
            count: 0,
            b: [0; BYTES],
        }
    }

    /// Samples seen.
    pub fn count(&self) -> u32 {
        self.count
    }

    /// Adds one finite sample.
    pub fn push(&mut self, cfg: &QuantileConfig, x: f32) {
        if self.count >= MAX_COUNT {
            return;
        }
        if self.count < cfg.exact_max {
            self.push_early(cfg, x);
        } else {
            let mut m = if self.count == cfg.exact_max {
                self.switch_to_late(cfg)
            } else {
                Knots::<K>::decode(&self.b, self.count, &cfg.q, FRAC_AT, OFFSET_AT)
            };
            self.count = self.count.saturating_add(1);
            m.push(&cfg.q, self.count, x);
            m.encode(&mut self.b, FRAC_AT, OFFSET_AT);
        }
    }

    /// (lower, upper) percentile estimates; `None` before any sample.
    pub fn estimate(&self, cfg: &QuantileConfig) -> Option<(f32, f32)> {
        if self.count == 0 {
            None
        } else if self.count <= cfg.exact_max {
            let n = self.count;
            let at = |i: u32| self.exact_rank(i);
            Some((
                percentile_type7(n, cfg.levels.lo, at),
                percentile_type7(n, cfg.levels.hi, at),
            ))
        } else {
            let mut m = Knots::<K>::decode(&self.b, self.count, &cfg.q, FRAC_AT, OFFSET_AT);
            Some((
                m.at_desired(&cfg.q, self.count, LO),
                m.at_desired(&cfg.q, self.count, HI),
            ))
        }
    }

    /// The j-th smallest held value (early phase).
    fn low(&self, j: usize) -> f32 {
        held::low(&self.b, LOW_AT, j)
    }

    /// The j-th largest held value (early phase).
    fn high(&self, j: usize) -> f32 {
        held::high(&self.b, HIGH_AT, j)
    }

    /// The i-th smallest sample (0-based) in the early phase; nearest held value if not held.
    fn exact_rank(&self, i: u32) -> f32 {
        held::rank::<TAIL, BYTES>(&self.b, LOW_AT, HIGH_AT, self.count, i)
    }

    /// Early phase: tails change only when the sample falls into one of them; the body
    /// estimator runs once every rank it starts from is held.
    fn push_early(&mut self, cfg: &QuantileConfig, x: f32) {
        let body_on = self.count as usize >= 2 * TAIL;
        let body = body_on
            .then(|| Knots::<B>::decode(&self.b, self.count, &cfg.body, BODY_FRAC_AT, BODY_OFF_AT));
        let held = (self.count as usize).min(TAIL);
        let inside = held == TAIL && x >= self.low(TAIL - 1) && x <= self.high(TAIL - 1);
        if !inside {
            self.insert_tails(x, held);
        }
        self.count += 1;
        let body = match body {
            Some(mut m) => {
                m.push(&cfg.body, self.count, x);
                Some(m)
            }
            // Every rank is held: start the body estimator at exact heights.
            None if self.count as usize == 2 * TAIL => {
                Some(self.knots_from_ranks::<B>(&cfg.body, None))
            }
            None => None,
        };
        if let Some(mut m) = body {
            m.encode(&mut self.b, BODY_FRAC_AT, BODY_OFF_AT);
        }
    }

    /// Inserts `x` into both held tails. The body fractions are re-encoded by the body
    /// estimator right after.
    fn insert_tails(&mut self, x: f32, held: usize) {
        held::insert::<TAIL, BYTES>(&mut self.b, held, x, LOW_AT, HIGH_AT);
    }

    /// Knots at the rounded desired positions of `q` with heights at those ranks: held
    /// ranks exactly, others linearly between the nearest known points (held ranks and, if
    /// given, the early body knots).
    fn knots_from_ranks<const N: usize>(&self, q: &[u64; N], body: Option<&Knots<B>>) -> Knots<N> {
        let count = self.count;
        let mut n = [0u32; N];
        n[0] = 1;
        n[N - 1] = count;
        for (i, &qi) in q.iter().enumerate().take(N - 1).skip(1) {
            let lo = n[i - 1] + 1;
            let hi = count.saturating_sub((N - 1 - i) as u32).max(lo);
            n[i] = desired(qi, count).min(hi).max(lo);
        }
        let mut h = [0.0f32; N];
        for (h, &rank) in h.iter_mut().zip(n.iter()) {
            *h = self.height_at_rank(rank, body);
        }
        for i in 1..N {
            h[i] = h[i].max(h[i - 1]);
        }
        Knots::fresh(h, n, q, count)
    }

    fn height_at_rank(&self, rank: u32, body: Option<&Knots<B>>) -> f32 {
        let n = self.count;
        let t = TAIL as u32;
        if rank <= t || rank + t > n {
            return self.exact_rank(rank - 1);
        }
        // Known points: innermost held rank of each tail and the body knots between.
        let mut below = (t, self.low(TAIL - 1));
        let mut above = (n + 1 - t, self.high(TAIL - 1));
        if let Some(b) = body {
            for i in 1..B - 1 {
                let p = (b.n[i], b.h[i]);
                if p.0 <= rank && p.0 > below.0 {
                    below = p;
                }
                if p.0 >= rank && p.0 < above.0 {
                    above = p;
                }
            }
        }
        if above.0 <= below.0 {
            return below.1;
        }
        below.1 + (rank - below.0) as f32 / (above.0 - below.0) as f32 * (above.1 - below.1)
    }

    fn switch_to_late(&self, cfg: &QuantileConfig) -> Knots<K> {
        let mut body =
            Knots::<B>::decode(&self.b, self.count, &cfg.body, BODY_FRAC_AT, BODY_OFF_AT);
        for i in 1..B - 1 {
            body.height(i);
        }
        self.knots_from_ranks::<K>(&cfg.q, Some(&body))
    }
}

impl<const N: usize> Knots<N> {
    /// A set with every height given (a new layout) after `count` samples.
    fn fresh(h: [f32; N], n: [u32; N], q: &[u64; N], count: u32) -> Self {
        Self {
            h,
            n,
            frac: [0; N],
            min0: h[0],
            span0: 0.0,
            have: u32::MAX,
            dirty: 0,
            rescale: true,
            want: q.map(|q| want(q, count)),
        }
    }

    /// Reads a knot set stored as min/max at bytes 0..8, fractions at `frac` and position
    /// offsets at `off`.
    #[inline(always)]
    fn decode(b: &[u8; BYTES], count: u32, q: &[u64; N], frac: usize, off: usize) -> Self {
        let (min, max) = (f32_at(b, 0), f32_at(b, 4));
        let mut m = Knots {
            h: [0.0; N],
            n: [0; N],
            frac: [0; N],
            min0: min,
            span0: max - min,
            have: 1 | (1 << (N - 1)),
            dirty: 0,
            rescale: false,
            want: [0; N],
        };
        m.h[0] = min;
        m.h[N - 1] = max;
        m.n[0] = 1;
        m.n[N - 1] = count;
        for i in 1..N - 1 {
            let at = frac + 2 * (i - 1);
            m.frac[i] = u16::from_le_bytes([b[at], b[at + 1]]);
        }
        let mut prev = 1i32;
        for i in 1..N - 1 {
            // The desired position is kept: a step after this one moves it by exactly q[i].
            m.want[i] = want(q[i], count);
            let mut pos = nearest(m.want[i]) as i32 + b[off + i - 1] as i8 as i32;
            let hi = count as i32 - (N - 1 - i) as i32;
            if pos <= prev || pos > hi {
                // Only after an offset saturated: keep the positions strictly increasing.
                pos = pos.min(hi.max(prev + 1)).max(prev + 1);
            }
            m.n[i] = pos as u32;
            prev = pos;
        }
        m
    }

    /// Height of knot `i`, decoded on first use.
    fn height(&mut self, i: usize) -> f32 {
        if self.have & (1 << i) == 0 {
            self.h[i] = self.min0 + self.span0 * (self.frac[i] as f32 / 65535.0);
            self.have |= 1 << i;
        }
        self.h[i]
    }

    fn set_height(&mut self, i: usize, v: f32) {
        self.h[i] = v;
        self.have |= 1 << i;
        self.dirty |= 1 << i;
    }

    /// Writes the set back (see [`Knots::decode`]).
    fn encode(&mut self, b: &mut [u8; BYTES], frac: usize, off: usize) {
        if self.rescale {
            for i in 1..N - 1 {
                self.height(i);
            }
        }
        let (min, max) = (self.h[0], self.h[N - 1]);
        set_f32(b, 0, min);
        set_f32(b, 4, max);
        let span = max - min;
        let rewrite = if self.rescale { u32::MAX } else { self.dirty };
        if rewrite != 0 {
            for i in 1..N - 1 {
                if rewrite & (1 << i) != 0 {
                    let f = if span > 0.0 {
                        (self.h[i] - min) / span
                    } else {
                        0.0
                    };
                    set_frac(b, frac + 2 * (i - 1), f);
                }
            }
        }
        for i in 1..N - 1 {
            let target = nearest(self.want[i]);
            let d = (self.n[i] as i32 - target as i32).clamp(-128, 127);
            b[off + i - 1] = d as i8 as u8;
        }
    }

    /// P² step: sample `x` becomes the `count`-th.
    fn push(&mut self, q: &[u64; N], count: u32, x: f32) {
        let k = if x < self.h[0] {
            self.h[0] = x;
            self.rescale = true;
            0
        } else if x >= self.h[N - 1] {
            self.h[N - 1] = x;
            self.rescale = true;
            N - 2
        } else {
            // Largest k with h[k] <= x (heights are non-decreasing).
            let (mut lo, mut hi) = (0, N - 1);
            while hi - lo > 1 {
                let mid = (lo + hi) / 2;
                if self.height(mid) <= x {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            lo
        };
        for i in k + 1..N - 1 {
            self.n[i] += 1;
        }
        self.n[N - 1] = count;
        // An index loop: the iterator-adapter form cost ~10 % of all instructions here.
        #[allow(clippy::needless_range_loop)]
        for i in 1..N - 1 {
            // want(q, count) = want(q, count − 1) + q once the previous count was ≥ 1 (always,
            // past a decode or a fresh set): the same value without a multiplication.
            self.want[i] = if self.want[i] != 0 && count >= 2 {
                self.want[i] + q[i]
            } else {
                want(q[i], count)
            };
            self.adjust(i);
        }
    }

    /// Piecewise-parabolic height through knots i−1, i, i+1 at offset `d` from knot i
    /// (P²'s model); linear where that is not monotone.
    fn interpolate(&mut self, i: usize, d: f32) -> f32 {
        let n = self.n[i] as f32;
        let (np, nn) = (self.n[i - 1] as f32, self.n[i + 1] as f32);
        let (hp, hi, hn) = (self.height(i - 1), self.height(i), self.height(i + 1));
        step_height([np, n, nn], [hp, hi, hn], d)
    }

    /// Moves knot `i` one step towards its desired position when it is off by ≥ 1.
    fn adjust(&mut self, i: usize) {
        let n = self.n[i];
        let (w, at) = (self.want[i], (n as u64) << 32);
        let s = if w >= at + ONE && self.n[i + 1] > n + 1 {
            1
        } else if w + ONE <= at && self.n[i - 1] + 1 < n {
            -1
        } else {
            return;
        };
        let h = self.interpolate(i, s as f32);
        self.set_height(i, h);
        self.n[i] = (n as i32 + s) as u32;
    }

    /// Height of knot `i`'s curve at its exact desired position: the knot sits up to a
    /// rank away from it, and in a tail one rank is a wide step.
    fn at_desired(&mut self, q: &[u64; N], count: u32, i: usize) -> f32 {
        let d = (want(q[i], count) as i64 - ((self.n[i] as i64) << 32)) as f32 / 4_294_967_296.0;
        self.interpolate(i, d.clamp(-1.0, 1.0))
    }
}

/// The previous range estimator's pair state (two [`DualQuantile`]s, 112 bytes): the
/// baseline that `fbm bench` and the accuracy study measure [`super::Tails`] against, through
/// the same loops ([`super::update_pairs`], [`super::finish_pair`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BaselinePair {
    /// Percentiles of D^E.
    pub e: DualQuantile,
    /// Percentiles of D^C.
    pub c: DualQuantile,
}

impl super::Quantiles for DualQuantile {
    type Config = QuantileConfig;
    fn push(&mut self, cfg: &QuantileConfig, x: f32) {
        DualQuantile::push(self, cfg, x)
    }
    fn estimate(&self, cfg: &QuantileConfig) -> Option<(f32, f32)> {
        DualQuantile::estimate(self, cfg)
    }
    fn count(&self) -> u32 {
        DualQuantile::count(self)
    }
}

impl super::Pair for BaselinePair {
    type Q = DualQuantile;
    fn measures(&mut self) -> (&mut DualQuantile, &mut DualQuantile) {
        (&mut self.e, &mut self.c)
    }
    fn read(&self) -> (&DualQuantile, &DualQuantile) {
        (&self.e, &self.c)
    }
}

/// The range stage's constants for the baseline estimator.
pub fn baseline_config(p: &crate::params::Params) -> super::RangeConfig<DualQuantile> {
    super::RangeConfig::with(p, QuantileConfig::new)
}
