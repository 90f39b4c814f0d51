//! Exact ranges (the reference mode): true type-7 percentiles of every pair's samples.
//!
//! Only the tails matter (levels are within 10 % of either end), so each pair's values are
//! never stored: one pass keeps the smallest and the largest few in two bounded heaps, sized
//! from the frame count so that they always hold both order statistics type 7 interpolates.
//! The frames go in blocks; within a block the samples are regrouped marker by marker and
//! the pairs are spread over all cores.

use crate::progress::Progress;
use fbm_nostd::params::{Levels, Params};
use fbm_nostd::ranges::{self, percentile_type7, MarkerSample, PairRanges};
use fbm_nostd::{pair_at, pairs};
use rayon::prelude::*;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// An unsigned key with the order of `f32::total_cmp`, so that the heaps compare integers.
fn order_key(x: f32) -> u32 {
    let bits = x.to_bits();
    if bits & 0x8000_0000 != 0 {
        !bits
    } else {
        bits | 0x8000_0000
    }
}

/// The inverse of [`order_key`].
fn from_key(k: u32) -> f32 {
    f32::from_bits(if k & 0x8000_0000 != 0 {
        k & 0x7fff_ffff
    } else {
        !k
    })
}

/// Index of the lower order statistic type 7 uses for `n` values at level `p`.
fn lower_index(n: usize, p: f32) -> usize {
    ((n.saturating_sub(1)) as f32 * p) as usize
}

/// The smallest and largest values of a stream, enough of each for the percentiles at
/// `levels` of any count up to `most`.
struct Tails {
    levels: Levels,
    low: BinaryHeap<u32>,
    high: BinaryHeap<Reverse<u32>>,
    keep_low: usize,
    keep_high: usize,
    count: usize,
}

impl Tails {
    fn new(levels: Levels, most: usize) -> Self {
        // Ranks 0..=i+1 below, i..n-1 above; both bounds grow with n, so `most` covers every
        // count (one spare each for the float rounding of the rank).
        let keep_low = (lower_index(most, levels.lo) + 3).min(most.max(1));
        let keep_high = (most - lower_index(most, levels.hi) + 2).min(most.max(1));
        Self {
            levels,
            low: BinaryHeap::with_capacity(keep_low + 1),
            high: BinaryHeap::with_capacity(keep_high + 1),
            keep_low,
            keep_high,
            count: 0,
        }
    }

    fn push(&mut self, x: f32) {
        let k = order_key(x);
        self.count += 1;
        if self.low.len() < self.keep_low {
            self.low.push(k);
        } else if let Some(mut top) = self.low.peek_mut() {
            if k < *top {
                *top = k;
            }
        }
        if self.high.len() < self.keep_high {
            self.high.push(Reverse(k));
        } else if let Some(mut top) = self.high.peek_mut() {
            if k > top.0 {
                *top = Reverse(k);
            }
        }
    }

    /// Type-7 percentiles at the lower and upper level, `None` without values.
    fn percentiles(self) -> Option<(f32, f32)> {
        let n = self.count as u32;
        if n == 0 {
            return None;
        }
        let low: Vec<f32> = self
            .low
            .into_sorted_vec()
            .into_iter()
            .map(from_key)
            .collect();
        let mut high: Vec<f32> = self.high.into_iter().map(|r| from_key(r.0)).collect();
        high.sort_unstable_by(f32::total_cmp);
        let skipped = self.count - high.len();
        let lo = percentile_type7(n, self.levels.lo, |r| low[r as usize]);
        let hi = percentile_type7(n, self.levels.hi, |r| high[r as usize - skipped]);
        Some((lo, hi))
    }
}

/// Frames per block: a block's columns (markers × block × 32 bytes) stay in cache while
/// every pair reads its two, instead of each pair streaming two whole columns from memory.
const BLOCK: usize = 1024;

/// Both measures' tails of one pair.
struct PairTails {
    e: Tails,
    c: Tails,
}

impl PairTails {
    /// Adds one block: the two markers' columns over the same frames.
    fn push_block(&mut self, a: &[MarkerSample], b: &[MarkerSample]) {
        for (sa, sb) in a.iter().zip(b) {
            if let Some(v) = ranges::distance(sa, sb) {
                self.e.push(v);
            }
            if let Some(v) = ranges::cosine(sa, sb) {
                self.c.push(v);
            }
        }
    }

    fn ranges(self, p: &Params) -> PairRanges {
        let (ne, nc) = (self.e.count as u32, self.c.count as u32);
        PairRanges {
            e: ranges::range_of(self.e.percentiles(), ne, p.min_common),
            c: ranges::range_of(self.c.percentiles(), nc, p.min_common),
        }
    }
}

/// One block's samples (frame-major, `m` per frame) regrouped marker by marker.
fn columns(block: &[MarkerSample], m: usize, out: &mut Vec<MarkerSample>) {
    out.clear();
    for a in 0..m {
        out.extend(block.chunks_exact(m).map(|fr| fr[a]));
    }
}

/// Exact ranges of every pair from every frame's samples (frame-major, `m` per frame).
pub fn exact_ranges(samples: &[MarkerSample], m: usize, p: &Params) -> Vec<PairRanges> {
    exact_ranges_with(samples, m, p, crate::progress::QUIET)
}

/// [`exact_ranges`], advancing `bar` in frames.
pub fn exact_ranges_with(
    samples: &[MarkerSample],
    m: usize,
    p: &Params,
    bar: &dyn Progress,
) -> Vec<PairRanges> {
    let frames = samples.len() / m.max(1);
    bar.start(frames as u64);
    let mut pass = ExactPass::new(m, p, frames);
    for block in samples.chunks(BLOCK * m.max(1)) {
        pass.push_block(block);
        bar.advance((block.len() / m.max(1)) as u64);
    }
    pass.finish(p)
}

/// The exact ranges built block by block ([`Self::BLOCK`] frames at a time, in order), so that a
/// caller can make each block's marker samples as it goes instead of holding every frame's.
pub struct ExactPass {
    tails: Vec<PairTails>,
    m: usize,
    chunk: usize,
    cols: Vec<MarkerSample>,
}

impl ExactPass {
    /// Frames per block: push blocks of this many frames (the last may be shorter).
    pub const BLOCK: usize = BLOCK;

    /// A pass over `frames` frames of `m` markers.
    pub fn new(m: usize, p: &Params, frames: usize) -> Self {
        Self {
            tails: (0..pairs(m))
                .map(|_| PairTails {
                    e: Tails::new(p.levels_e, frames),
                    c: Tails::new(p.levels_c, frames),
                })
                .collect(),
            m,
            chunk: pairs(m).div_ceil(rayon::current_num_threads() * 4).max(1),
            cols: Vec::with_capacity(BLOCK * m),
        }
    }

    /// Adds one block of frames (frame-major, `m` samples a frame).
    pub fn push_block(&mut self, block: &[MarkerSample]) {
        let m = self.m;
        columns(block, m, &mut self.cols);
        let len = block.len() / m.max(1);
        let (cols, chunk) = (&self.cols, self.chunk);
        let col = |a: usize| &cols[a * len..(a + 1) * len];
        self.tails
            .par_chunks_mut(chunk)
            .enumerate()
            .for_each(|(ci, part)| {
                for (j, t) in part.iter_mut().enumerate() {
                    let (a, b) = pair_at(m, ci * chunk + j);
                    t.push_block(col(a), col(b));
                }
            });
    }

    /// The ranges of every pair.
    pub fn finish(self, p: &Params) -> Vec<PairRanges> {
        self.tails.into_par_iter().map(|t| t.ranges(p)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_keys_sort_like_total_cmp_and_round_trip() {
        let mut v = [
            3.5f32,
            -0.0,
            0.0,
            -2.0,
            f32::INFINITY,
            1e-30,
            -1e30,
            7.25,
            f32::MIN_POSITIVE,
        ];
        let mut keys: Vec<u32> = v.iter().map(|&x| order_key(x)).collect();
        keys.sort_unstable();
        v.sort_unstable_by(f32::total_cmp);
        let back: Vec<u32> = keys.iter().map(|&k| from_key(k).to_bits()).collect();
        let want: Vec<u32> = v.iter().map(|x| x.to_bits()).collect();
        assert_eq!(back, want);
    }

    /// Type 7 by hand on the fully sorted values: an independent computation.
    fn sorted_percentile(v: &[f32], p: f32) -> f32 {
        let mut s = v.to_vec();
        s.sort_unstable_by(f32::total_cmp);
        let h = (s.len() - 1) as f32 * p;
        let i = h as usize;
        let next = s.get(i + 1).copied().unwrap_or(s[i]);
        s[i] + (h - i as f32) * (next - s[i])
    }

    fn check(data: &[f32], most: usize) {
        for lv in [
            Levels {
                lo: 0.005,
                hi: 0.995,
            },
            Levels { lo: 0.01, hi: 0.99 },
            Levels { lo: 0.1, hi: 0.9 },
            Levels {
                lo: 0.001,
                hi: 0.999,
            },
        ] {
            let mut t = Tails::new(lv, most);
            data.iter().for_each(|&x| t.push(x));
            let (lo, hi) = t.percentiles().unwrap();
            for (got, p) in [(lo, lv.lo), (hi, lv.hi)] {
                let want = sorted_percentile(data, p);
                assert!(
                    (got - want).abs() <= 1e-5 * want.abs().max(1.0),
                    "n {} most {most} p {p}: {got} vs {want}",
                    data.len()
                );
            }
        }
    }

    #[test]
    fn tails_give_the_sorted_percentiles() {
        let scrambled: Vec<f32> = (0..5237u32)
            .map(|i| ((i.wrapping_mul(2_654_435_761) >> 7) % 10_000) as f32 * 0.013)
            .collect();
        for n in [1, 2, 3, 7, 16, 100, 799, 800, 5237] {
            let d = &scrambled[..n];
            check(d, n);
            // Fewer values than frames (gaps): the heaps are sized for the frame count.
            check(d, n + 17);
            check(d, 3 * n);
            // Time-ordered data: rising and falling runs.
            let mut up = d.to_vec();
            up.sort_unstable_by(f32::total_cmp);
            check(&up, n);
            up.reverse();
            check(&up, n);
        }
        assert!(Tails::new(Levels { lo: 0.01, hi: 0.99 }, 0)
            .percentiles()
            .is_none());
    }
}
