//! Streaming estimate of a lower and an upper percentile in 56 bytes.
//!
//! While few samples have been seen, the state holds the six smallest and six largest samples
//! exactly, so the estimate *is* the type-7 percentile (the same numbers as the host's exact
//! mode) for as long as the tails fit: up to 1 000 samples at the 0.5 % level, 500 at 1 %.
//! Short trials, where P² is weakest, are therefore exact. After that the same bytes become an
//! extended P² estimator (Jain & Chlamtac 1985, Raatikainen 1987) with seven markers at
//! 0, lo/2, lo, (lo+hi)/2, hi, (1+hi)/2, 1, initialised from the exact tails.
//!
//! Hand-written because no crate offers a fixed-size, allocation-free P² with this switch.

use crate::params::Levels;

/// Samples kept exactly in each tail while counting is small.
const TAIL: usize = 6;

/// Per-measure constants derived once from the percentile levels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuantileConfig {
    levels: Levels,
    q: [f32; 7],
    exact_max: u32,
}

impl QuantileConfig {
    /// Derives the marker quantiles and the last count served exactly by the tail buffers.
    pub fn new(levels: Levels) -> Self {
        let (lo, hi) = (levels.lo, levels.hi);
        let q = [
            0.0,
            lo * 0.5,
            lo,
            (lo + hi) * 0.5,
            hi,
            (1.0 + hi) * 0.5,
            1.0,
        ];
        let mut cfg = Self {
            levels,
            q,
            exact_max: 0,
        };
        cfg.exact_max = cfg.find_exact_max();
        cfg
    }

    /// Largest n for which both levels need only ranks held in the tail buffers.
    fn find_exact_max(&self) -> u32 {
        let bound = |p: f32| {
            if p > 0.0 {
                (5.0 / p) as u32 + 2
            } else {
                u32::MAX - 1
            }
        };
        let mut n = bound(self.levels.lo)
            .min(bound(1.0 - self.levels.hi))
            .min(1 << 24);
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
    /// Exact mode: six smallest ascending, then the running mean. P² mode: marker heights.
    h: [f32; 7],
    /// Exact mode: six largest descending, as `f32` bits. P² mode: positions of markers 1..=5.
    b: [u32; 6],
}

impl Default for DualQuantile {
    fn default() -> Self {
        Self::new()
    }
}

impl DualQuantile {
    /// An empty estimator.
    pub const fn new() -> Self {
        Self {
            count: 0,
            h: [0.0; 7],
            b: [0; 6],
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
            if self.count == cfg.exact_max {
                self.switch_to_p2(cfg);
            }
            self.push_p2(cfg, x);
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
            Some((self.h[2], self.h[4]))
        }
    }

    fn high(&self, j: usize) -> f32 {
        f32::from_bits(self.b[j])
    }

    /// The i-th smallest sample (0-based) in exact mode; nearest kept value if not held.
    fn exact_rank(&self, i: u32) -> f32 {
        let n = self.count;
        let held = n.min(TAIL as u32);
        if i < held {
            self.h[i as usize]
        } else {
            let from_top = (n - 1 - i.min(n - 1)).min(held - 1);
            self.high(from_top as usize)
        }
    }

    fn push_exact(&mut self, x: f32) {
        let held = (self.count as usize).min(TAIL);
        // Six smallest, ascending.
        if held < TAIL || x < self.h[TAIL - 1] {
            let mut j = held.min(TAIL - 1);
            while j > 0 && self.h[j - 1] > x {
                self.h[j] = self.h[j - 1];
                j -= 1;
            }
            self.h[j] = x;
        }
        // Six largest, descending.
        if held < TAIL || x > self.high(TAIL - 1) {
            let mut j = held.min(TAIL - 1);
            while j > 0 && self.high(j - 1) < x {
                self.b[j] = self.b[j - 1];
                j -= 1;
            }
            self.b[j] = x.to_bits();
        }
        self.count += 1;
        let mean = &mut self.h[TAIL];
        *mean += (x - *mean) / self.count as f32;
    }

    /// Re-lays the exact state of `count` samples as seven P² markers at exact ranks.
    fn switch_to_p2(&mut self, cfg: &QuantileConfig) {
        let n = self.count;
        let mean = self.h[TAIL];
        let mut pos = [0u32; 7];
        let mut heights = [0.0f32; 7];
        pos[0] = 1;
        pos[6] = n;
        for i in 1..6 {
            let desired = 1.0 + (n - 1) as f32 * cfg.q[i];
            let lo = pos[i - 1] + 1;
            let hi = n - (6 - i as u32);
            pos[i] = ((desired + 0.5) as u32).min(hi).max(lo);
        }
        for i in 0..7 {
            let rank = pos[i]; // 1-based
            heights[i] = if rank as usize <= TAIL || rank + (TAIL as u32) > n {
                self.exact_rank(rank - 1)
            } else {
                mean
            };
        }
        heights[3] = heights[3].min(heights[4]).max(heights[2]);
        self.h = heights;
        for i in 1..6 {
            self.b[i - 1] = pos[i];
        }
        self.b[5] = 0;
    }

    fn pos(&self, i: usize) -> u32 {
        match i {
            0 => 1,
            6 => self.count,
            _ => self.b[i - 1],
        }
    }

    fn push_p2(&mut self, cfg: &QuantileConfig, x: f32) {
        let h = &mut self.h;
        let k = if x < h[0] {
            h[0] = x;
            0
        } else if x >= h[6] {
            h[6] = x;
            5
        } else {
            let mut k = 0;
            while k < 5 && x >= h[k + 1] {
                k += 1;
            }
            k
        };
        for i in k + 1..6 {
            self.b[i - 1] += 1;
        }
        self.count = self.count.saturating_add(1);
        for i in 1..6 {
            self.adjust(cfg, i);
        }
    }

    /// Moves marker `i` one step towards its desired position when it is off by ≥ 1.
    fn adjust(&mut self, cfg: &QuantileConfig, i: usize) {
        let n = self.pos(i) as f32;
        let (np, nn) = (self.pos(i - 1) as f32, self.pos(i + 1) as f32);
        let desired = 1.0 + (self.count - 1) as f32 * cfg.q[i];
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
            self.b[i - 1] += 1;
        } else {
            self.b[i - 1] -= 1;
        }
    }
}
