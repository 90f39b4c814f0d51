//! Streaming estimate of a lower and an upper percentile in 56 bytes.
//!
//! While few samples have been seen, the state holds the eleven smallest and eleven largest
//! samples (min and max as f32, the others as 16-bit fractions of [min, max], i.e. to within
//! span/131 070) and the running mean, so the estimate is the type-7 percentile of the host's
//! exact mode for as long as the tails fit: up to 2 000 samples at the 0.5 % level, 1 000 at 1 %. Short trials,
//! where P² is weakest, are therefore exact. After that the same bytes become an
//! extended P² estimator (Jain & Chlamtac 1985, Raatikainen 1987) initialised from the exact
//! tails, with fifteen markers: 0, lo/2, lo, 2·lo, 4·lo, five spread evenly up to
//! 1 − 4(1 − hi), then 1 − 2(1 − hi), hi, (1 + hi)/2, 1.
//!
//! Why fifteen: motion-capture distance and coherence streams drift with posture (a still
//! rest pose first, then motion), and P² adapts a marker's height only by interpolating
//! between its neighbours. The classic seven-marker layout interpolates each tail level
//! against the median and stayed 20–35 % off on such streams; nine markers halved the error;
//! fifteen keep every interpolation local.
//!
//! Fifteen fit in 52 bytes because the heights between the extremes are stored as 16-bit
//! fractions of [min, max] (resolution span/65 535), and a marker's position, which P² keeps
//! within a step or two of its desired rank 1 + (n−1)·q, as a signed byte offset from it.
//! A fraction is re-encoded only when its height or the span changed, so unchanged markers
//! never drift by re-quantisation.
//!
//! Hand-written because no crate offers a fixed-size, allocation-free P² with this switch.

use crate::params::Levels;

/// Samples kept in each tail while counting is small.
const TAIL: usize = 11;
/// Byte offset of the low tail's fractions (ranks 2..=TAIL) in exact mode.
const LOW_AT: usize = 8;
/// Byte offset of the high tail's fractions in exact mode.
const HIGH_AT: usize = LOW_AT + 2 * (TAIL - 1);
/// Byte offset of the running mean (exact mode).
const MEAN_AT: usize = HIGH_AT + 2 * (TAIL - 1);
const _: () = assert!(MEAN_AT + 4 <= BYTES);
/// P² markers.
const K: usize = 15;
/// Bytes of state besides the count.
const BYTES: usize = 52;
/// Marker holding the lower level.
const LO: usize = 2;
/// Marker holding the upper level.
const HI: usize = K - 3;
/// Byte offset of the 16-bit height fractions of markers 1..K-1.
const FRAC_AT: usize = 8;
/// Byte offset of the position offsets of markers 1..K-1.
const OFFSET_AT: usize = FRAC_AT + 2 * (K - 2);
const _: () = assert!(OFFSET_AT + (K - 2) <= BYTES);

/// Per-measure constants derived once from the percentile levels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuantileConfig {
    levels: Levels,
    q: [f32; K],
    exact_max: u32,
}

impl QuantileConfig {
    /// Derives the marker quantiles and the last count served exactly by the tail buffers.
    /// Levels are clamped to lo ∈ [0.001, 0.1] and 1 − hi ∈ [0.001, 0.1].
    pub fn new(levels: Levels) -> Self {
        let lo = levels.lo.clamp(0.001, 0.1);
        let t = (1.0 - levels.hi).clamp(0.001, 0.1);
        let (a, b) = (4.0 * lo, 1.0 - 4.0 * t);
        let mut q = [0.0f32; K];
        q[1] = 0.5 * lo;
        q[2] = lo;
        q[3] = 2.0 * lo;
        q[4] = a;
        for j in 1..=5 {
            q[4 + j] = a + (b - a) * j as f32 / 6.0;
        }
        q[10] = b;
        q[11] = 1.0 - 2.0 * t;
        q[12] = 1.0 - t;
        q[13] = 1.0 - 0.5 * t;
        q[14] = 1.0;
        let mut cfg = Self {
            levels: Levels { lo, hi: 1.0 - t },
            q,
            exact_max: 0,
        };
        cfg.exact_max = cfg.find_exact_max();
        cfg
    }

    /// Largest n for which both levels need only ranks held in the tail buffers.
    fn find_exact_max(&self) -> u32 {
        let p = self.levels.lo.min(1.0 - self.levels.hi);
        let mut n = (((TAIL - 1) as f32 / p) as u32 + 2).min(1 << 24);
        while n > 2 * TAIL as u32 + 1 && !self.tails_suffice(n) {
            n -= 1;
        }
        n
    }

    fn tails_suffice(&self, n: u32) -> bool {
        let lo_idx = ((n - 1) as f32 * self.levels.lo) as u32;
        let hi_idx = ((n - 1) as f32 * self.levels.hi) as u32;
        lo_idx + 1 < TAIL as u32 && n - 1 - hi_idx.min(n - 1) < TAIL as u32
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

/// Type-7 percentile (numpy's default): linear interpolation between order statistics.
/// `sorted(i)` returns the i-th smallest of `n` samples.
pub fn percentile_type7(n: u32, p: f32, sorted: impl Fn(u32) -> f32) -> f32 {
    if n == 0 {
        return f32::NAN;
    }
    let h = (n - 1) as f32 * p;
    let i = (h as u32).min(n - 1);
    let frac = h - i as f32;
    let lower = sorted(i);
    if i + 1 >= n || frac <= 0.0 {
        lower
    } else {
        lower + frac * (sorted(i + 1) - lower)
    }
}

/// Lower and upper percentile of one stream of samples (56 bytes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DualQuantile {
    count: u32,
    /// Exact mode: min, max (f32), fractions of the 10 next smallest and 10 next largest, mean.
    /// P² mode: min, max (f32), 13 height fractions (u16), 13 position offsets (i8).
    b: [u8; BYTES],
}

impl Default for DualQuantile {
    fn default() -> Self {
        Self::new()
    }
}

/// Markers in working form.
struct Markers {
    h: [f32; K],
    n: [u32; K],
    /// Heights as decoded, to re-encode only what changed.
    decoded: [f32; K],
}

/// Nearest integer of a non-negative value.
fn round_u32(x: f32) -> u32 {
    (x + 0.5) as u32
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
        if self.count < cfg.exact_max {
            self.push_exact(x);
        } else {
            let mut m = if self.count == cfg.exact_max {
                self.switch_to_p2(cfg)
            } else {
                self.decode(cfg)
            };
            self.count = self.count.saturating_add(1);
            m.push(cfg, self.count, x);
            self.encode(cfg, &m);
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
            let m = self.decode(cfg);
            Some((m.at_desired(cfg, self.count, LO), m.at_desired(cfg, self.count, HI)))
        }
    }

    fn f32_at(&self, at: usize) -> f32 {
        f32::from_le_bytes([self.b[at], self.b[at + 1], self.b[at + 2], self.b[at + 3]])
    }

    fn set_f32(&mut self, at: usize, x: f32) {
        self.b[at..at + 4].copy_from_slice(&x.to_le_bytes());
    }

    fn frac_at(&self, at: usize) -> f32 {
        u16::from_le_bytes([self.b[at], self.b[at + 1]]) as f32 / 65535.0
    }

    fn set_frac(&mut self, at: usize, f: f32) {
        let q = (f * 65535.0 + 0.5).clamp(0.0, 65535.0) as u16;
        self.b[at..at + 2].copy_from_slice(&q.to_le_bytes());
    }

    /// The j-th smallest held value (exact mode).
    fn low(&self, j: usize) -> f32 {
        let (min, max) = (self.f32_at(0), self.f32_at(4));
        if j == 0 {
            min
        } else {
            min + (max - min) * self.frac_at(LOW_AT + 2 * (j - 1))
        }
    }

    /// The j-th largest held value (exact mode).
    fn high(&self, j: usize) -> f32 {
        let (min, max) = (self.f32_at(0), self.f32_at(4));
        if j == 0 {
            max
        } else {
            max - (max - min) * self.frac_at(HIGH_AT + 2 * (j - 1))
        }
    }

    /// The i-th smallest sample (0-based) in exact mode; nearest kept value if not held.
    fn exact_rank(&self, i: u32) -> f32 {
        let n = self.count;
        let held = n.min(TAIL as u32);
        if i < held {
            self.low(i as usize)
        } else {
            let from_top = (n - 1 - i.min(n - 1)).min(held - 1);
            self.high(from_top as usize)
        }
    }

    /// Exact mode: the new sample changes the tails only when it falls into one of them.
    fn push_exact(&mut self, x: f32) {
        let held = (self.count as usize).min(TAIL);
        let inside = held == TAIL && x >= self.low(TAIL - 1) && x <= self.high(TAIL - 1);
        if !inside {
            self.insert_exact(x, held);
        }
        self.count += 1;
        let mean = self.f32_at(MEAN_AT);
        self.set_f32(MEAN_AT, mean + (x - mean) / self.count as f32);
    }

    /// Decodes both tails, inserts `x` and re-encodes them against the new [min, max].
    fn insert_exact(&mut self, x: f32, held: usize) {
        let mut lo = [0.0f32; TAIL + 1];
        let mut hi = [0.0f32; TAIL + 1];
        for j in 0..held {
            lo[j] = self.low(j);
            hi[j] = self.high(j);
        }
        // Insertion into the ascending low tail and the descending high tail.
        let mut j = held;
        while j > 0 && lo[j - 1] > x {
            lo[j] = lo[j - 1];
            j -= 1;
        }
        lo[j] = x;
        let mut j = held;
        while j > 0 && hi[j - 1] < x {
            hi[j] = hi[j - 1];
            j -= 1;
        }
        hi[j] = x;
        let keep = (held + 1).min(TAIL);
        let (min, max) = (lo[0], hi[0]);
        let span = max - min;
        self.set_f32(0, min);
        self.set_f32(4, max);
        for j in 1..keep {
            let (fl, fh) = if span > 0.0 {
                ((lo[j] - min) / span, (max - hi[j]) / span)
            } else {
                (0.0, 0.0)
            };
            self.set_frac(LOW_AT + 2 * (j - 1), fl);
            self.set_frac(HIGH_AT + 2 * (j - 1), fh);
        }
    }

    /// The height at 1-based `rank` of the exact state: held ranks exactly, others linearly
    /// between the innermost held rank of each tail and the median rank, taken at the mean.
    fn exact_height(&self, rank: u32) -> f32 {
        let n = self.count;
        let t = TAIL as u32;
        if rank <= t || rank + t > n {
            return self.exact_rank(rank - 1);
        }
        let (lo_r, lo_h) = (t, self.low(TAIL - 1));
        let (hi_r, hi_h) = (n + 1 - t, self.high(TAIL - 1));
        let mid_r = round_u32(1.0 + (n - 1) as f32 * 0.5).max(lo_r + 1).min(hi_r - 1);
        let mid_h = self.f32_at(MEAN_AT).max(lo_h).min(hi_h);
        let lerp = |r0: u32, h0: f32, r1: u32, h1: f32| {
            h0 + (rank - r0) as f32 / (r1 - r0) as f32 * (h1 - h0)
        };
        if rank <= mid_r {
            lerp(lo_r, lo_h, mid_r, mid_h)
        } else {
            lerp(mid_r, mid_h, hi_r, hi_h)
        }
    }

    /// Lays the exact state of `count` (≥ 2·TAIL + 1) samples out as P² markers.
    fn switch_to_p2(&self, cfg: &QuantileConfig) -> Markers {
        let n = self.count;
        let mut m = Markers {
            h: [0.0; K],
            n: [0; K],
            decoded: [f32::NAN; K],
        };
        m.n[0] = 1;
        m.n[K - 1] = n;
        for i in 1..K - 1 {
            let lo = m.n[i - 1] + 1;
            let hi = n.saturating_sub((K - 1 - i) as u32).max(lo);
            m.n[i] = Self::base(cfg, n, i).min(hi).max(lo);
        }
        for i in 0..K {
            m.h[i] = self.exact_height(m.n[i]);
        }
        for i in 1..K {
            m.h[i] = m.h[i].max(m.h[i - 1]);
        }
        m
    }

    /// Desired position of marker `i` after `count` samples, rounded.
    fn base(cfg: &QuantileConfig, count: u32, i: usize) -> u32 {
        round_u32(1.0 + (count - 1) as f32 * cfg.q[i])
    }

    fn height(&self, min: f32, span: f32, i: usize) -> f32 {
        let at = FRAC_AT + 2 * (i - 1);
        let frac = u16::from_le_bytes([self.b[at], self.b[at + 1]]);
        min + span * (frac as f32 / 65535.0)
    }

    fn decode(&self, cfg: &QuantileConfig) -> Markers {
        let c = self.count;
        let (min, max) = (self.f32_at(0), self.f32_at(4));
        let mut m = Markers {
            h: [0.0; K],
            n: [0; K],
            decoded: [0.0; K],
        };
        m.h[0] = min;
        m.h[K - 1] = max;
        for i in 1..K - 1 {
            m.h[i] = self.height(min, max - min, i);
        }
        m.decoded = m.h;
        m.n[0] = 1;
        m.n[K - 1] = c;
        for i in 1..K - 1 {
            let pos = Self::base(cfg, c, i) as i64 + self.b[OFFSET_AT + i - 1] as i8 as i64;
            let lo = m.n[i - 1] as i64 + 1;
            let hi = (c as i64 - (K - 1 - i) as i64).max(lo);
            m.n[i] = pos.min(hi).max(lo) as u32;
        }
        m
    }

    fn encode(&mut self, cfg: &QuantileConfig, m: &Markers) {
        let (min, max) = (m.h[0], m.h[K - 1]);
        let same_span = min.to_bits() == m.decoded[0].to_bits()
            && max.to_bits() == m.decoded[K - 1].to_bits();
        self.set_f32(0, min);
        self.set_f32(4, max);
        let span = max - min;
        for i in 1..K - 1 {
            if !(same_span && m.h[i].to_bits() == m.decoded[i].to_bits()) {
                let f = if span > 0.0 {
                    ((m.h[i] - min) / span * 65535.0 + 0.5).clamp(0.0, 65535.0) as u16
                } else {
                    0
                };
                let at = FRAC_AT + 2 * (i - 1);
                self.b[at..at + 2].copy_from_slice(&f.to_le_bytes());
            }
            let d = (m.n[i] as i64 - Self::base(cfg, self.count, i) as i64).clamp(-128, 127);
            self.b[OFFSET_AT + i - 1] = d as i8 as u8;
        }
    }
}

impl Markers {
    /// Height of marker `i`'s curve at its exact desired position: the marker sits up to a
    /// rank away from it, and in a tail one rank is a wide step. Piecewise-parabolic through
    /// the marker and its neighbours (P²'s own model), linear where that is not monotone.
    fn at_desired(&self, cfg: &QuantileConfig, count: u32, i: usize) -> f32 {
        let n = self.n[i] as f32;
        let (np, nn) = (self.n[i - 1] as f32, self.n[i + 1] as f32);
        let d = 1.0 + (count - 1) as f32 * cfg.q[i] - n;
        let (hp, hi, hn) = (self.h[i - 1], self.h[i], self.h[i + 1]);
        let parabolic = hi
            + d / (nn - np)
                * ((n - np + d) * (hn - hi) / (nn - n) + (nn - n - d) * (hi - hp) / (n - np));
        if hp <= parabolic && parabolic <= hn {
            parabolic
        } else if d > 0.0 {
            hi + d * (hn - hi) / (nn - n)
        } else {
            hi + d * (hi - hp) / (n - np)
        }
    }

    /// P² step: sample `x` becomes the `count`-th.
    fn push(&mut self, cfg: &QuantileConfig, count: u32, x: f32) {
        let h = &mut self.h;
        let k = if x < h[0] {
            h[0] = x;
            0
        } else if x >= h[K - 1] {
            h[K - 1] = x;
            K - 2
        } else {
            let mut k = 0;
            while k < K - 2 && x >= h[k + 1] {
                k += 1;
            }
            k
        };
        for i in k + 1..K - 1 {
            self.n[i] += 1;
        }
        self.n[K - 1] = count;
        for i in 1..K - 1 {
            self.adjust(cfg, count, i);
        }
    }

    /// Moves marker `i` one step towards its desired position when it is off by ≥ 1.
    fn adjust(&mut self, cfg: &QuantileConfig, count: u32, i: usize) {
        let n = self.n[i] as f32;
        let (np, nn) = (self.n[i - 1] as f32, self.n[i + 1] as f32);
        let desired = 1.0 + (count - 1) as f32 * cfg.q[i];
        let d = desired - n;
        let s = if d >= 1.0 && nn - n > 1.0 {
            1.0
        } else if d <= -1.0 && np - n < -1.0 {
            -1.0
        } else {
            return;
        };
        let (hp, hi, hn) = (self.h[i - 1], self.h[i], self.h[i + 1]);
        let parabolic = hi
            + s / (nn - np)
                * ((n - np + s) * (hn - hi) / (nn - n) + (nn - n - s) * (hi - hp) / (n - np));
        self.h[i] = if hp < parabolic && parabolic < hn {
            parabolic
        } else if s > 0.0 {
            hi + (hn - hi) / (nn - n)
        } else {
            hi - (hp - hi) / (np - n)
        };
        if s > 0.0 {
            self.n[i] += 1;
        } else {
            self.n[i] -= 1;
        }
    }
}

#[cfg(test)]
mod debug {
    use super::*;
    extern crate std;
    use std::vec::Vec;
    fn sorted_percentile(v: &[f32], p: f32) -> f32 {
        let mut s = v.to_vec();
        s.sort_by(f32::total_cmp);
        percentile_type7(s.len() as u32, p, |i| s[i as usize])
    }
#[test]
#[ignore]
fn debug_shift() {
    let cfg = QuantileConfig::new(Levels { lo: 0.01, hi: 0.99 });
    let mut q = DualQuantile::new();
    let mut all = Vec::new();
    let text = std::fs::read_to_string("/tmp/stream.txt").unwrap_or_default();
    let v: Vec<f32> = text.lines().filter_map(|l| l.parse().ok()).collect();
    for &x in v.iter().take(7000) {
        q.push(&cfg, x);
        all.push(x);
        if [501, 502, 510, 600, 1000, 3000, 7000].contains(&all.len()) {
            let m = q.decode(&cfg);
            std::println!("n={} est {:?} exact hi {}", all.len(), q.estimate(&cfg), sorted_percentile(&all, 0.99));
            std::println!("  n: {:?}", m.n);
            std::println!("  h: {:?}", m.h);
        }
    }
}
}
