//! Streaming estimate of a lower and an upper percentile in 56 bytes, cheap per sample.
//!
//! The range stage needs two tail levels of every pair's stream, and a device updates 1 378
//! of them per frame at 53 markers. [`Tails`] is laid out so that the common sample costs a
//! handful of instructions: a sample strictly between two hot `f32` fields only counts.
//! Everything else happens on the few samples outside them and on one sample in [`SPAN`]
//! (a *tick*).
//!
//! Three phases share the same bytes (p is the level, e.g. 0.5 %; a tail's knots sit at
//! p/2, p, 1.5p and 3p from its end):
//!
//! 1. *Held* (while the ranks at 3p are among the seven smallest: 384 samples at 0.5 %,
//!    192 at 1 %): the seven smallest and largest samples are held (min and max as `f32`,
//!    the others as 16-bit fractions of [min, max]); the hot fields are the seventh of each.
//! 2. *Shoulders* (until the held samples stop giving exact percentiles: 1 152 samples at
//!    0.5 %, 576 at 1 %): the held samples go on, and per tail the P² knots (Jain &
//!    Chlamtac 1985) at 1.5p and 3p start at exact heights and count their positions
//!    exactly; the hot fields are the 3p knots. Estimates are still the type-7 percentile of
//!    the host's exact mode, to 16-bit resolution.
//! 3. *Late*: the p/2 and p knots join from the held samples, exactly, and all four knots
//!    of each tail step by P²'s parabolic rule.
//!
//! Positions are counted from each tail's own end (the upper tail mirrored), so a sample
//! between the hot fields changes no position at all. A tail's positions move when a sample
//! lands in it (a sample between the 1.5p and 3p knots only adds one to the 3p knot's rank);
//! the knots are brought to their desired positions on the tail's ticks, every 2·`SPAN`
//! samples, the two tails' ticks `SPAN` apart. The innermost knot of each tail interpolates
//! towards the other tail's.
//!
//! Why this shape, measured on generated rigs (`docs/embedded.md`): P² never corrects a
//! knot's rank once it is wrong, it only dilutes the error as the count grows, so what
//! matters is starting the knots at exact heights and keeping their ranks exact.
//! Motion-capture streams drift (a still rest pose, then motion): knots initialised from a
//! body estimate ticked every 32 samples stayed 10–20 % off after 20 000 samples (the
//! coherence of rigid pairs, whose upper tail the rest pose sets), and a body between the
//! tails, once the tails start exact, changed nothing measurable; knots at 1.5p and 3p
//! rather than 2p and 4p interpolate the old data more closely.
//!
//! Hand-written because no crate offers a fixed-size, allocation-free tail estimator with
//! this layout. The previous estimator ([`super::p2::DualQuantile`], 14 packed P² knots
//! stepped on every sample) is kept as the benchmark baseline.

use super::held::{self, f32_at, set_f32};
use super::rank::{nearest, percentile_type7, step_height, ONE};
use crate::params::Levels;

/// Samples held in each tail during the first two phases.
const T: usize = 7;
/// Knots per tail in the late phase.
const SIDE: usize = 4;
/// One sample in `SPAN` is a tick (a power of two).
pub const SPAN: u32 = 64;
const MASK: u32 = SPAN - 1;
/// Bytes of state besides the count and the hot fields.
const BYTES: usize = 44;
/// Counts stop growing here (2³¹ samples, eight months at 100 Hz): positions are halved.
const MAX_COUNT: u32 = 1 << 31;

/// Held layout (phases 1 and 2): min, max, then low(1..T) and high(1..T) fractions, then
/// the 1.5p knots (f32) and the position offsets of the 1.5p and 3p knots of each tail.
const H_LOW: usize = 8;
const H_HIGH: usize = H_LOW + 2 * (T - 1);
const H_KNOT: usize = H_HIGH + 2 * (T - 1);
const H_OFF: usize = H_KNOT + 8;
const _: () = assert!(H_OFF + 4 <= BYTES);
/// Late layout: min, max, then per tail the p/2, p and 1.5p knots (f32), then the position
/// offsets of the four knots of each tail (the 3p knots are the hot fields).
const L_KNOT: usize = 8;
const L_OFF: usize = L_KNOT + 24;
const _: () = assert!(L_OFF + 2 * SIDE <= BYTES);
/// Knot levels of each tail as multiples of its level p (see the module documentation).
const KNOTS_AT: [f32; SIDE] = [0.5, 1.0, 1.5, 3.0];

/// A level (below 1) as a 0.32 fixed-point fraction.
fn fixed(q: f32) -> u32 {
    (q.clamp(0.0, 0.5) * 4_294_967_296.0) as u32
}

/// Desired position 1 + (count − 1)·q of a knot at fixed-point level `q`, 32.32 (one
/// 32 × 32 → 64-bit multiply).
fn want(q: u32, count: u32) -> u64 {
    ONE + count.saturating_sub(1) as u64 * q as u64
}

/// The smaller of two heights (a compare: `f32::min` is a library call on the device).
fn lesser(a: f32, b: f32) -> f32 {
    if b < a {
        b
    } else {
        a
    }
}

/// The larger of two heights.
fn greater(a: f32, b: f32) -> f32 {
    if b > a {
        b
    } else {
        a
    }
}

/// Per-measure constants derived once from the percentile levels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuantileConfig {
    levels: Levels,
    /// Tail knots' levels from their own end, 0.32 fixed point.
    lower: [u32; SIDE],
    upper: [u32; SIDE],
    /// The 1.5p and 3p knots start at this count (a tick).
    start: u32,
    /// The late phase starts at this count (a tick): the last the tails serve exactly.
    exact_max: u32,
}

impl QuantileConfig {
    /// Derives the knot levels and the phase boundaries. Levels are clamped to
    /// lo ∈ [0.001, 0.1] and 1 − hi ∈ [0.001, 0.1].
    pub fn new(levels: Levels) -> Self {
        let lo = levels.lo.clamp(0.001, 0.1);
        let t = (1.0 - levels.hi).clamp(0.001, 0.1);
        let levels = Levels { lo, hi: 1.0 - t };
        let mut cfg = Self {
            levels,
            lower: KNOTS_AT.map(|k| fixed(k * lo)),
            upper: KNOTS_AT.map(|k| fixed(k * t)),
            start: 0,
            exact_max: 0,
        };
        cfg.exact_max = cfg.find_exact_max();
        cfg.start = cfg.find_start();
        cfg
    }

    /// Largest tick count for which both levels need only ranks held in the tails.
    fn find_exact_max(&self) -> u32 {
        (held::exact_max::<T>(self.levels.lo, self.levels.hi) & !MASK).max(SPAN)
    }

    /// Last tick (not after `exact_max`) at which both 3p knots' ranks are held.
    fn find_start(&self) -> u32 {
        let held = |c: u32| {
            nearest(want(self.lower[SIDE - 1], c)) <= T as u32
                && nearest(want(self.upper[SIDE - 1], c)) <= T as u32
        };
        let mut c = SPAN;
        while c + SPAN <= self.exact_max && held(c + SPAN) {
            c += SPAN;
        }
        c.min(self.exact_max)
    }

    /// The percentile levels.
    pub fn levels(&self) -> Levels {
        self.levels
    }

    /// Counts below this value give exact percentiles.
    pub fn exact_max(&self) -> u32 {
        self.exact_max
    }
}

/// Lower and upper percentile of one stream of samples (56 bytes, no padding: plain bytes).
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct Tails {
    count: u32,
    /// Samples strictly between `lo` and `hi` change nothing but the count (0 and 0, an
    /// empty interval, until seven samples are held).
    lo: f32,
    hi: f32,
    /// The phase's layout, see the module documentation (little-endian fields).
    b: [u8; BYTES],
}

impl Default for Tails {
    fn default() -> Self {
        Self::new()
    }
}

impl Tails {
    /// An empty estimator.
    pub const fn new() -> Self {
        Self {
            count: 0,
            lo: 0.0,
            hi: 0.0,
            b: [0; BYTES],
        }
    }

    /// Samples seen (halved once at 2³¹).
    pub fn count(&self) -> u32 {
        self.count
    }

    /// Adds one finite sample.
    #[inline(always)]
    pub fn push(&mut self, cfg: &QuantileConfig, x: f32) {
        // Counts stay below 2³¹ (halved at the tick that reaches it): no overflow.
        let c = self.count + 1;
        if x > self.lo && x < self.hi && c & MASK != 0 {
            self.count = c;
        } else {
            self.slow(cfg, x);
        }
    }

    /// A sample outside the hot interval, or a tick.
    #[inline(never)]
    fn slow(&mut self, cfg: &QuantileConfig, x: f32) {
        if self.count < cfg.start {
            self.held_phase(cfg, x);
        } else if self.count < cfg.exact_max {
            self.shoulder_phase(cfg, x);
        } else {
            self.late_phase(cfg, x);
        }
    }

    /// (lower, upper) percentile estimates; `None` before any sample.
    pub fn estimate(&self, cfg: &QuantileConfig) -> Option<(f32, f32)> {
        if self.count == 0 {
            None
        } else if self.count < cfg.exact_max {
            let n = self.count;
            let at = |i: u32| self.exact_rank(i);
            Some((
                percentile_type7(n, cfg.levels.lo, at),
                percentile_type7(n, cfg.levels.hi, at),
            ))
        } else {
            let c = self.count;
            let side = |t: Tail| {
                self.late_side(cfg, t, t.base(c))
                    .at_desired(t.levels(cfg)[1], c)
            };
            Some((side(Tail::Lower), -side(Tail::Upper)))
        }
    }

    fn min_max(&self) -> (f32, f32) {
        (f32_at(&self.b, 0), f32_at(&self.b, 4))
    }

    /// Held samples per tail.
    fn held(&self) -> usize {
        (self.count as usize).min(T)
    }

    /// The j-th smallest held value.
    fn low(&self, j: usize) -> f32 {
        held::low(&self.b, H_LOW, j)
    }

    /// The j-th largest held value.
    fn high(&self, j: usize) -> f32 {
        held::high(&self.b, H_HIGH, j)
    }

    /// The i-th smallest sample (0-based) while held; nearest held value if not held.
    fn exact_rank(&self, i: u32) -> f32 {
        held::rank::<T, BYTES>(&self.b, H_LOW, H_HIGH, self.count, i)
    }

    /// Held value at rank `r` (1-based) from `tail`'s end, mirrored for the upper tail.
    fn held_at(&self, tail: Tail, r: u32) -> f32 {
        let j = (r.max(1) as usize - 1).min(T - 1);
        match tail {
            Tail::Lower => self.low(j),
            Tail::Upper => -self.high(j),
        }
    }

    /// Phase 1: only the held tails change.
    fn held_phase(&mut self, cfg: &QuantileConfig, x: f32) {
        if !(x > self.lo && x < self.hi) {
            self.insert(x);
        }
        self.count += 1;
        (self.lo, self.hi) = if self.held() == T {
            (self.low(T - 1), self.high(T - 1))
        } else {
            (0.0, 0.0)
        };
        if self.count == cfg.start {
            self.start_shoulders(cfg);
        }
    }

    /// Inserts `x` into both held tails.
    fn insert(&mut self, x: f32) {
        let held = self.held();
        held::insert::<T, BYTES>(&mut self.b, held, x, H_LOW, H_HIGH);
    }

    /// Height at rank `r` (1-based, from the bottom) while held: held ranks exactly, others
    /// linearly between the innermost held ones.
    fn held_height(&self, r: u32) -> f32 {
        let n = self.count;
        let t = self.held() as u32;
        if r <= t || r + t > n {
            return self.exact_rank(r.clamp(1, n) - 1);
        }
        let (a, b) = (self.low(t as usize - 1), self.high(t as usize - 1));
        a + (r - t) as f32 / (n + 1 - 2 * t) as f32 * (b - a)
    }

    /// Phase 1 to 2: the 1.5p and 3p knots at their desired ranks, at exact heights.
    fn start_shoulders(&mut self, cfg: &QuantileConfig) {
        let c = self.count;
        let side = |tail: Tail| {
            let q = tail.levels(cfg);
            let r3 = nearest(want(q[2], c)).max(2);
            let r4 = nearest(want(q[3], c)).max(r3 + 1);
            let height = |r: u32| match tail {
                Tail::Lower => self.held_height(r),
                Tail::Upper => -self.held_height(c + 1 - r),
            };
            let (h3, h4) = (height(r3), height(r4));
            Side {
                h: [self.held_at(tail, 1), h3, greater(h4, h3)],
                n: [1, r3, r4],
                inner: (0.0, 0.0),
            }
        };
        let (lower, upper) = (side(Tail::Lower), side(Tail::Upper));
        for (tail, s) in [(Tail::Lower, &lower), (Tail::Upper, &upper)] {
            self.set_shoulder(cfg, tail, tail.base(c), s);
        }
    }

    /// Phase 2: the held tails, and the 1.5p and 3p knots of a tail the sample lands in or
    /// whose tick it is.
    fn shoulder_phase(&mut self, cfg: &QuantileConfig, x: f32) {
        let prev = self.count;
        if x <= self.low(T - 1) || x >= self.high(T - 1) {
            self.insert(x);
        }
        let c = prev + 1;
        self.count = c;
        // The lower tail goes first: it sees the upper tail's 3p rank as of `prev`.
        let hits = [x <= self.lo, x >= self.hi];
        for (tail, hit, far) in [(Tail::Lower, hits[0], prev), (Tail::Upper, hits[1], c)] {
            if hit || tail.ticks(c) {
                let mut s = self.shoulder(cfg, tail, tail.base(prev));
                s.inner = self.far(cfg, tail, H_OFF + 2 * tail.other().at() + 1, far);
                s.step(&tail.levels(cfg)[2..], tail, x, hit, c);
                for i in 1..3 {
                    // Ranks still held are known exactly.
                    if s.n[i] <= T as u32 {
                        s.h[i] = self.held_at(tail, s.n[i]);
                    }
                }
                self.set_shoulder(cfg, tail, tail.base(c), &s);
            }
        }
        if c == cfg.exact_max {
            self.switch(cfg);
        }
    }

    /// The 1.5p and 3p knots of `tail` in working form, positions as offsets from the
    /// desired ranks at `base`, anchored on the held rank below them.
    fn shoulder(&self, cfg: &QuantileConfig, tail: Tail, base: u32) -> Side<3> {
        let (q, at) = (tail.levels(cfg), tail.at());
        let mut n = [0u32; 3];
        for i in 0..2 {
            let r = rank(q[2 + i], base, self.b[H_OFF + 2 * at + i]).max(i as i32 + 2);
            n[i + 1] = (r as u32).max(n[i] + 1);
        }
        n[0] = (n[1] - 1).min(T as u32);
        Side {
            h: [
                self.held_at(tail, n[0]),
                tail.sign() * f32_at(&self.b, H_KNOT + 4 * at),
                self.hot(tail),
            ],
            n,
            inner: (0.0, 0.0),
        }
    }

    fn set_shoulder(&mut self, cfg: &QuantileConfig, tail: Tail, base: u32, s: &Side<3>) {
        let (q, at) = (tail.levels(cfg), tail.at());
        set_f32(&mut self.b, H_KNOT + 4 * at, tail.sign() * s.h[1]);
        for i in 0..2 {
            self.b[H_OFF + 2 * at + i] = offset(s.n[i + 1], q[2 + i], base);
        }
        self.set_hot(tail, s.h[2]);
    }

    /// Phase 2 to 3 at `exact_max`: the p/2 and p knots at their desired ranks, at the held
    /// heights; the 1.5p and 3p knots go on.
    fn switch(&mut self, cfg: &QuantileConfig) {
        let c = self.count;
        let (min, max) = self.min_max();
        let side = |tail: Tail, end: f32| {
            let s = self.shoulder(cfg, tail, tail.base(c));
            let mut out = Side {
                h: [end, 0.0, 0.0, s.h[1], s.h[2]],
                n: [1, 0, 0, s.n[1], s.n[2]],
                inner: (0.0, 0.0),
            };
            for i in 1..3 {
                let r = nearest(want(tail.levels(cfg)[i - 1], c))
                    .min(s.n[1] - (3 - i) as u32)
                    .max(out.n[i - 1] + 1);
                out.n[i] = r;
                out.h[i] = greater(self.held_at(tail, r), out.h[i - 1]);
            }
            out
        };
        let (lower, upper) = (side(Tail::Lower, min), side(Tail::Upper, -max));
        for (tail, s) in [(Tail::Lower, &lower), (Tail::Upper, &upper)] {
            self.set_late_side(cfg, tail, tail.base(c), s);
        }
    }

    /// Phase 3: the knots of a tail the sample lands in or whose tick it is.
    fn late_phase(&mut self, cfg: &QuantileConfig, x: f32) {
        let prev = self.count;
        let c = prev + 1;
        self.count = c;
        let hits = [x <= self.lo, x >= self.hi];
        for (tail, hit, far) in [(Tail::Lower, hits[0], prev), (Tail::Upper, hits[1], c)] {
            let at = tail.at();
            let ticks = tail.ticks(c);
            if hit && !ticks && self.beyond_shoulder(tail, x) {
                // Between the 1.5p and the 3p knot: only the 3p knot's rank grows; it steps
                // on the tail's next tick.
                let o = L_OFF + SIDE * at + SIDE - 1;
                self.b[o] = (self.b[o] as i8).saturating_add(1) as u8;
            } else if hit || ticks {
                let mut s = self.late_side(cfg, tail, tail.base(prev));
                s.inner = self.far(cfg, tail, L_OFF + SIDE * tail.other().at() + SIDE - 1, far);
                if hit {
                    s.h[0] = lesser(s.h[0], tail.sign() * x);
                }
                s.step(tail.levels(cfg), tail, x, hit, c);
                self.set_late_side(cfg, tail, tail.base(c), &s);
            }
        }
        if c >= MAX_COUNT {
            self.halve(cfg);
        }
    }

    /// Sample `x` of `tail` lies between its 1.5p and 3p knots (late layout).
    fn beyond_shoulder(&self, tail: Tail, x: f32) -> bool {
        let k3 = f32_at(&self.b, L_KNOT + 12 * tail.at() + 8);
        match tail {
            Tail::Lower => x >= k3,
            Tail::Upper => x < k3,
        }
    }

    /// At 2³¹ samples: every rank and the count halved (later samples weigh twice).
    fn halve(&mut self, cfg: &QuantileConfig) {
        let c = self.count;
        let mut sides = [Tail::Lower, Tail::Upper].map(|t| self.late_side(cfg, t, t.base(c)));
        for s in sides.iter_mut() {
            for i in 1..=SIDE {
                s.n[i] = (s.n[i] / 2).max(s.n[i - 1] + 1);
            }
        }
        self.count = c / 2;
        for (tail, s) in [Tail::Lower, Tail::Upper].into_iter().zip(sides.iter()) {
            self.set_late_side(cfg, tail, tail.base(c / 2), s);
        }
    }

    /// The late phase's knots of `tail` in working form; positions are offsets from the
    /// desired ranks at `base`.
    fn late_side(&self, cfg: &QuantileConfig, tail: Tail, base: u32) -> Side<{ SIDE + 1 }> {
        let (q, at, sign) = (tail.levels(cfg), tail.at(), tail.sign());
        let k = |i: usize| sign * f32_at(&self.b, L_KNOT + 12 * at + 4 * i);
        let mut n = [1u32; SIDE + 1];
        for i in 0..SIDE {
            let r = rank(q[i], base, self.b[L_OFF + SIDE * at + i]).max(n[i] as i32 + 1);
            n[i + 1] = r as u32;
        }
        Side {
            h: [
                sign * f32_at(&self.b, 4 * at),
                k(0),
                k(1),
                k(2),
                self.hot(tail),
            ],
            n,
            inner: (0.0, 0.0),
        }
    }

    fn set_late_side(
        &mut self,
        cfg: &QuantileConfig,
        tail: Tail,
        base: u32,
        s: &Side<{ SIDE + 1 }>,
    ) {
        let (q, at, sign) = (tail.levels(cfg), tail.at(), tail.sign());
        set_f32(&mut self.b, 4 * at, sign * s.h[0]);
        for i in 0..SIDE - 1 {
            set_f32(&mut self.b, L_KNOT + 12 * at + 4 * i, sign * s.h[i + 1]);
        }
        for (i, &q) in q.iter().enumerate() {
            self.b[L_OFF + SIDE * at + i] = offset(s.n[i + 1], q, base);
        }
        self.set_hot(tail, s.h[SIDE]);
    }

    /// The innermost knot of the other tail seen from `tail` (rank from this end, height
    /// mirrored): its rank's offset is at byte `off`, relative to its desired rank at its
    /// own tick of `count`.
    fn far(&self, cfg: &QuantileConfig, tail: Tail, off: usize, count: u32) -> (f32, f32) {
        let o = tail.other();
        let q = o.levels(cfg)[SIDE - 1];
        let r = rank(q, o.base(count), self.b[off]) as u32;
        ((self.count + 1).wrapping_sub(r) as f32, -self.hot(o))
    }

    /// The hot field of `tail`, mirrored.
    fn hot(&self, tail: Tail) -> f32 {
        match tail {
            Tail::Lower => self.lo,
            Tail::Upper => -self.hi,
        }
    }

    fn set_hot(&mut self, tail: Tail, v: f32) {
        match tail {
            Tail::Lower => self.lo = v,
            Tail::Upper => self.hi = -v,
        }
    }
}

/// The rank stored as offset byte `d` from the desired rank of level `q` at `base`.
fn rank(q: u32, base: u32, d: u8) -> i32 {
    nearest(want(q, base)) as i32 + d as i8 as i32
}

/// The byte offset of rank `n` from the desired rank of level `q` at `base`.
fn offset(n: u32, q: u32, base: u32) -> u8 {
    (n.wrapping_sub(nearest(want(q, base))) as i32).clamp(-128, 127) as i8 as u8
}

/// Which tail.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Tail {
    Lower,
    Upper,
}

impl Tail {
    fn other(self) -> Self {
        match self {
            Tail::Lower => Tail::Upper,
            Tail::Upper => Tail::Lower,
        }
    }

    /// 0 for the lower tail, 1 for the upper (its place in the layouts).
    fn at(self) -> usize {
        self as usize
    }

    /// +1 for the lower tail, −1 for the upper (mirrored).
    fn sign(self) -> f32 {
        match self {
            Tail::Lower => 1.0,
            Tail::Upper => -1.0,
        }
    }

    fn levels(self, cfg: &QuantileConfig) -> &[u32; SIDE] {
        match self {
            Tail::Lower => &cfg.lower,
            Tail::Upper => &cfg.upper,
        }
    }

    /// The tail's last tick at or before `count`: each tail ticks every 2·`SPAN` samples,
    /// the lower at multiples of 2·`SPAN`, the upper half-way between.
    fn base(self, count: u32) -> u32 {
        match self {
            Tail::Lower => count & !(2 * SPAN - 1),
            Tail::Upper => ((count + SPAN) & !(2 * SPAN - 1)).saturating_sub(SPAN),
        }
    }

    /// `count` is one of this tail's ticks.
    fn ticks(self, count: u32) -> bool {
        count != 0 && self.base(count) == count
    }
}

/// An anchor and `K − 1` knots of one tail in working form, seen from the tail's own end
/// (the upper tail mirrored: heights negated, ranks counted from the top).
#[derive(Clone, Copy, Debug)]
struct Side<const K: usize> {
    /// The anchor (the end, or a held sample) and the knots.
    h: [f32; K],
    /// Their ranks from the end.
    n: [u32; K],
    /// Real rank and height of the inner neighbour of the innermost knot.
    inner: (f32, f32),
}

impl<const K: usize> Side<K> {
    /// Sample `x` (real), `hit` if it lands in this tail, after `count` samples: counts it
    /// and steps knots towards their desired ranks (levels `q`).
    fn step(&mut self, q: &[u32], tail: Tail, x: f32, hit: bool, count: u32) {
        if hit {
            self.sample(tail.sign() * x, tail == Tail::Upper);
            self.settle(q, count, true);
        }
        if tail.ticks(count) {
            self.settle(q, count, false);
        }
    }

    /// Counts sample `x` (mirrored for the upper tail, where a sample equal to a knot is
    /// above it: `ties` true).
    fn sample(&mut self, x: f32, ties: bool) {
        for i in 1..K {
            if self.h[i] > x || (ties && self.h[i] == x) {
                self.n[i] += 1;
            }
        }
    }

    /// Steps knots towards their desired ranks (levels `q`; at most three steps each);
    /// `down_only` after a tail sample, where only ranks that grew can be due.
    fn settle(&mut self, q: &[u32], count: u32, down_only: bool) {
        for i in 1..K {
            let w = want(q[i - 1], count);
            for _ in 0..3 {
                let at = (self.n[i] as u64) << 32;
                let next = if i == K - 1 {
                    self.inner.0
                } else {
                    self.n[i + 1] as f32
                };
                let s = if !down_only && w >= at + ONE && next > (self.n[i] + 1) as f32 {
                    1
                } else if w + ONE <= at && self.n[i - 1] + 1 < self.n[i] {
                    -1
                } else {
                    break;
                };
                self.h[i] = self.interpolate(i, s as f32);
                self.n[i] = (self.n[i] as i32 + s) as u32;
            }
        }
    }

    /// P²'s piecewise-parabolic height at offset `d` from knot `i`; linear where that is not
    /// monotone.
    fn interpolate(&self, i: usize, d: f32) -> f32 {
        let n = self.n[i] as f32;
        let np = self.n[i - 1] as f32;
        let (nn, hn) = if i == K - 1 {
            self.inner
        } else {
            (self.n[i + 1] as f32, self.h[i + 1])
        };
        let (hp, hi) = (self.h[i - 1], self.h[i]);
        if nn <= n || n <= np {
            return hi;
        }
        step_height([np, n, nn], [hp, hi, hn], d)
    }

    /// Height of the level-p knot's (the second's) curve at its exact desired position.
    fn at_desired(&self, q: u32, count: u32) -> f32 {
        let d = (want(q, count) as i64 - ((self.n[2] as i64) << 32)) as f32 / 4_294_967_296.0;
        self.interpolate(2, d.clamp(-1.0, 1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_halve_at_the_cap_and_estimates_hold() {
        let cfg = QuantileConfig::new(Levels { lo: 0.01, hi: 0.99 });
        let mut q = Tails::new();
        let x = |i: u32| (i.wrapping_mul(2_654_435_761) >> 20) as f32;
        for i in 0..4_000 {
            q.push(&cfg, x(i));
        }
        let before = q.estimate(&cfg).unwrap();
        // Positions are offsets from the desired ranks, so the same bytes at a count just
        // below the cap are a valid state with the same percentiles.
        q.count = MAX_COUNT - 3;
        for i in 0..3 {
            q.push(&cfg, x(i));
        }
        assert_eq!(q.count(), MAX_COUNT / 2);
        for i in 0..10_000 {
            q.push(&cfg, x(i));
        }
        let after = q.estimate(&cfg).unwrap();
        assert!((after.0 - before.0).abs() < 40.0 && (after.1 - before.1).abs() < 40.0);
        assert!(after.0 < after.1, "{after:?}");
    }
}
