//! Exact ranges (the reference mode): true type-7 percentiles of every pair's samples.
//!
//! Only the tails matter (levels are within 10 % of either end), so each pair's values are
//! never stored: one pass keeps the smallest and the largest few, enough of
//! each for both order statistics type 7 interpolates at any count up to the frame count.
//! The frames go in blocks; within a block the samples are regrouped marker by marker into
//! plain arrays, the pairs are spread over all cores, and each pair's measures are computed
//! for the whole block at once (vectorised) before the few that may enter a tail are kept.

use crate::progress::Progress;
use fbm_nostd::params::{Levels, Params};
use fbm_nostd::ranges::{self, percentile_type7, MarkerSample, PairRanges};
use fbm_nostd::{pair_at, pairs};
use rayon::prelude::*;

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

/// How far a [`Smallest`] buffer grows, in `keep`s, before it is cut back.
const GROWTH: usize = 4;

/// The `keep` smallest keys of a stream: a buffer of candidates at or below the `keep`-th
/// smallest seen so far, cut back to `keep` by a selection whenever it reaches [`GROWTH`]
/// times that. Most keys of a
/// long stream are above that bound and cost one comparison; one that enters costs an append
/// (a heap would sift for each, and the values of a moving pair enter in runs).
struct Smallest {
    keep: usize,
    buf: Vec<u32>,
    bound: u32,
}

impl Smallest {
    fn new(keep: usize) -> Self {
        Self {
            keep,
            buf: Vec::with_capacity(GROWTH * keep.max(1)),
            bound: u32::MAX,
        }
    }

    #[inline(always)]
    fn push(&mut self, k: u32) {
        if k <= self.bound {
            self.buf.push(k);
            if self.buf.len() >= GROWTH * self.keep.max(1) {
                self.cut();
            }
        }
    }

    /// Keeps the `keep` smallest; the bound becomes the largest of them.
    #[inline(never)]
    fn cut(&mut self) {
        if self.buf.len() >= self.keep && self.keep > 0 {
            // The selection leaves the keep-th smallest at keep − 1, the smaller before it.
            let (_, &mut kth, _) = self.buf.select_nth_unstable(self.keep - 1);
            self.buf.truncate(self.keep);
            self.bound = kth;
        }
    }

    /// The bound as a value: a key below it may enter (+inf, or NaN, while the buffer fills,
    /// so that every value is checked one by one: `<=` is then true or the run is taken as
    /// entering by `>=` of the other side).
    fn bound_value(&self) -> f32 {
        if self.bound == u32::MAX {
            f32::INFINITY
        } else {
            from_key(self.bound)
        }
    }

    /// [`Self::bound_value`] of a buffer of complemented keys: the value above which one may
    /// enter.
    fn bound_value_complement(&self) -> f32 {
        if self.bound == u32::MAX {
            f32::NEG_INFINITY
        } else {
            from_key(!self.bound)
        }
    }

    /// The kept keys, ascending.
    fn sorted(mut self) -> Vec<u32> {
        self.cut();
        self.buf.sort_unstable();
        self.buf
    }
}

/// The smallest and largest values of a stream, enough of each for the percentiles at
/// `levels` of any count up to `most`.
struct Tails {
    levels: Levels,
    low: Smallest,
    /// The largest, as the smallest of the keys' complements.
    high: Smallest,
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
            low: Smallest::new(keep_low),
            high: Smallest::new(keep_high),
            count: 0,
        }
    }

    /// Adds one value.
    #[inline(always)]
    fn push(&mut self, x: f32) {
        let k = order_key(x);
        self.count += 1;
        self.low.push(k);
        self.high.push(!k);
    }

    /// Adds `values`, NaN for none. A run of them that lies strictly between the two tails'
    /// bounds only counts (checked branch-free, so that it vectorises); one that may enter a
    /// tail goes value by value.
    fn push_all(&mut self, values: &[f32]) {
        for run in values.chunks(RUN) {
            let (lo, hi) = (self.low.bound_value(), self.high.bound_value_complement());
            // NaN compares false both ways: a missing frame neither enters nor counts.
            let (mut inside, mut enters) = (0u32, 0u32);
            for &v in run {
                inside += u32::from((v > lo) & (v < hi));
                enters |= u32::from((v <= lo) | (v >= hi));
            }
            if enters != 0 {
                for &v in run.iter().filter(|v| !v.is_nan()) {
                    self.push(v);
                }
            } else {
                self.count += inside as usize;
            }
        }
    }

    /// Type-7 percentiles at the lower and upper level, `None` without values.
    fn percentiles(self) -> Option<(f32, f32)> {
        let n = self.count as u32;
        if n == 0 {
            return None;
        }
        let low: Vec<f32> = self.low.sorted().into_iter().map(from_key).collect();
        let high: Vec<f32> = self
            .high
            .sorted()
            .into_iter()
            .rev()
            .map(|k| from_key(!k))
            .collect();
        let skipped = self.count - high.len();
        let lo = percentile_type7(n, self.levels.lo, |r| low[r as usize]);
        let hi = percentile_type7(n, self.levels.hi, |r| high[r as usize - skipped]);
        Some((lo, hi))
    }
}

/// Frames per block: a block's columns (markers × block × 32 bytes) stay in cache while
/// every pair reads its two, instead of each pair streaming two whole columns from memory.
const BLOCK: usize = 1024;

/// Values checked together against a pair's tail bounds before any is pushed one by one.
const RUN: usize = 64;

/// One block's values of one pair, per measure (a thread's scratch).
struct BlockValues {
    e: [f32; BLOCK],
    c: [f32; BLOCK],
}

/// Both measures' tails of one pair.
struct PairTails {
    e: Tails,
    c: Tails,
}

impl PairTails {
    /// Adds one block: markers `a` and `b` of the block's `cols`. Both measures are first
    /// computed for every frame of the block from plain arrays, branch-free so that they
    /// vectorise (the same operations in the same order as the core's `distance` and
    /// `cosine`, so the same values), a frame without one marked NaN; then the values go to
    /// the tails.
    fn push_block(&mut self, cols: &Columns, a: usize, b: usize, work: &mut BlockValues) {
        let n = cols.len.min(BLOCK);
        let (ca, cb) = (cols.marker(a), cols.marker(b));
        for f in 0..n {
            let (dx, dy, dz) = (ca.x[f] - cb.x[f], ca.y[f] - cb.y[f], ca.z[f] - cb.z[f]);
            let d = (dx * dx + dy * dy + dz * dz).sqrt();
            work.e[f] = if ca.present[f] & cb.present[f] != 0 {
                d
            } else {
                f32::NAN
            };
            let dot = ca.gx[f] * cb.gx[f] + ca.gy[f] * cb.gy[f] + ca.gz[f] * cb.gz[f];
            let cos = (dot / (ca.len[f] * cb.len[f])).clamp(-1.0, 1.0);
            let w = 0.5 * (ca.len[f] + cb.len[f]) * (1.0 - cos);
            work.c[f] = if ca.moving[f] & cb.moving[f] != 0 {
                w
            } else {
                f32::NAN
            };
        }
        self.e.push_all(&work.e[..n]);
        self.c.push_all(&work.c[..n]);
    }

    fn ranges(self, p: &Params) -> PairRanges {
        let (ne, nc) = (self.e.count as u32, self.c.count as u32);
        PairRanges {
            e: ranges::range_of(self.e.percentiles(), ne, p.min_common),
            c: ranges::range_of(self.c.percentiles(), nc, p.min_common),
        }
    }
}

/// One block's samples regrouped marker by marker into plain arrays (structure of arrays),
/// `len` frames per marker.
#[derive(Default)]
struct Columns {
    len: usize,
    x: Vec<f32>,
    y: Vec<f32>,
    z: Vec<f32>,
    gx: Vec<f32>,
    gy: Vec<f32>,
    gz: Vec<f32>,
    glen: Vec<f32>,
    present: Vec<u8>,
    moving: Vec<u8>,
}

/// One marker's arrays of a [`Columns`].
struct Column<'a> {
    x: &'a [f32],
    y: &'a [f32],
    z: &'a [f32],
    gx: &'a [f32],
    gy: &'a [f32],
    gz: &'a [f32],
    len: &'a [f32],
    present: &'a [u8],
    moving: &'a [u8],
}

impl Columns {
    /// Regroups `block` (frame-major, `m` samples a frame).
    fn fill(&mut self, block: &[MarkerSample], m: usize) {
        self.len = block.len() / m.max(1);
        let arrays = [
            &mut self.x,
            &mut self.y,
            &mut self.z,
            &mut self.gx,
            &mut self.gy,
            &mut self.gz,
            &mut self.glen,
        ];
        let field = |s: &MarkerSample, k: usize| match k {
            0..=2 => s.pos[k],
            3..=5 => s.grad[k - 3],
            _ => s.len,
        };
        for (k, v) in arrays.into_iter().enumerate() {
            v.clear();
            for a in 0..m {
                v.extend(block.chunks_exact(m).map(|fr| field(&fr[a], k)));
            }
        }
        for (v, moving) in [(&mut self.present, false), (&mut self.moving, true)] {
            v.clear();
            for a in 0..m {
                v.extend(
                    block
                        .chunks_exact(m)
                        .map(|fr| u8::from(if moving { fr[a].moving } else { fr[a].present })),
                );
            }
        }
    }

    /// Marker `a`'s arrays.
    fn marker(&self, a: usize) -> Column<'_> {
        let r = a * self.len..(a + 1) * self.len;
        Column {
            x: &self.x[r.clone()],
            y: &self.y[r.clone()],
            z: &self.z[r.clone()],
            gx: &self.gx[r.clone()],
            gy: &self.gy[r.clone()],
            gz: &self.gz[r.clone()],
            len: &self.glen[r.clone()],
            present: &self.present[r.clone()],
            moving: &self.moving[r],
        }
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
    cols: Columns,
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
            cols: Columns::default(),
        }
    }

    /// Adds one block of frames (frame-major, `m` samples a frame).
    pub fn push_block(&mut self, block: &[MarkerSample]) {
        let m = self.m;
        self.cols.fill(block, m);
        let (cols, chunk) = (&self.cols, self.chunk);
        self.tails
            .par_chunks_mut(chunk)
            .enumerate()
            .for_each(|(ci, part)| {
                let mut work = Box::new(BlockValues {
                    e: [0.0; BLOCK],
                    c: [0.0; BLOCK],
                });
                for (j, t) in part.iter_mut().enumerate() {
                    let (a, b) = pair_at(m, ci * chunk + j);
                    t.push_block(cols, a, b, &mut work);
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
            // The same values in runs, with missing frames (NaN) among them: the same tails.
            let mut runs = Tails::new(lv, most);
            let gappy: Vec<f32> = data
                .iter()
                .enumerate()
                .flat_map(|(i, &x)| std::iter::once(x).chain((i % 5 == 0).then_some(f32::NAN)))
                .collect();
            runs.push_all(&gappy);
            let (lo, hi) = t.percentiles().unwrap();
            let ran = runs.percentiles().unwrap();
            assert_eq!(
                (lo.to_bits(), hi.to_bits()),
                (ran.0.to_bits(), ran.1.to_bits())
            );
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
