//! The held extreme samples both range estimators start from (`p2`, `tails`): min and max as
//! `f32` at bytes 0 and 4, the other held samples of each tail as 16-bit fractions of
//! [min, max] (a few parts in 10⁵ of the span, re-quantised when the span grows), and the
//! little-endian byte access of the estimators' plain-bytes state.

/// The `f32` at byte `at`.
pub(super) fn f32_at<const N: usize>(b: &[u8; N], at: usize) -> f32 {
    f32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

/// Writes `x` at byte `at`.
pub(super) fn set_f32<const N: usize>(b: &mut [u8; N], at: usize, x: f32) {
    b[at..at + 4].copy_from_slice(&x.to_le_bytes());
}

/// The 16-bit fraction at byte `at`, in [0, 1].
pub(super) fn frac_at<const N: usize>(b: &[u8; N], at: usize) -> f32 {
    u16::from_le_bytes([b[at], b[at + 1]]) as f32 / 65535.0
}

/// Writes fraction `f` (clamped to [0, 1]) at byte `at`.
pub(super) fn set_frac<const N: usize>(b: &mut [u8; N], at: usize, f: f32) {
    let q = (f * 65535.0 + 0.5).clamp(0.0, 65535.0) as u16;
    b[at..at + 2].copy_from_slice(&q.to_le_bytes());
}

/// The j-th smallest held sample (`low_at`: where the fractions of the 2nd, 3rd, … start).
pub(super) fn low<const N: usize>(b: &[u8; N], low_at: usize, j: usize) -> f32 {
    let (min, max) = (f32_at(b, 0), f32_at(b, 4));
    if j == 0 {
        min
    } else {
        min + (max - min) * frac_at(b, low_at + 2 * (j - 1))
    }
}

/// The j-th largest held sample.
pub(super) fn high<const N: usize>(b: &[u8; N], high_at: usize, j: usize) -> f32 {
    let (min, max) = (f32_at(b, 0), f32_at(b, 4));
    if j == 0 {
        max
    } else {
        max - (max - min) * frac_at(b, high_at + 2 * (j - 1))
    }
}

/// Room for one tail's held samples and the one inserted (`T` < 8 in both estimators).
const SCRATCH: usize = 8;

/// Inserts `x` into both tails of `T` held samples (`held` of them so far) and re-encodes
/// them against the new [min, max].
pub(super) fn insert<const T: usize, const N: usize>(
    b: &mut [u8; N],
    held: usize,
    x: f32,
    low_at: usize,
    high_at: usize,
) {
    const { assert!(T < SCRATCH) };
    let held = held.min(T);
    let mut lo = [0.0f32; SCRATCH];
    let mut hi = [0.0f32; SCRATCH];
    for j in 0..held {
        lo[j] = low(b, low_at, j);
        hi[j] = high(b, high_at, j);
    }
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
    let keep = (held + 1).min(T);
    let (min, max) = (lo[0], hi[0]);
    let span = max - min;
    set_f32(b, 0, min);
    set_f32(b, 4, max);
    for j in 1..keep {
        let (fl, fh) = if span > 0.0 {
            ((lo[j] - min) / span, (max - hi[j]) / span)
        } else {
            (0.0, 0.0)
        };
        set_frac(b, low_at + 2 * (j - 1), fl);
        set_frac(b, high_at + 2 * (j - 1), fh);
    }
}

/// The i-th smallest (0-based) of `n` samples of which the `T` smallest and largest are held;
/// the nearest held one where rank i is not held.
pub(super) fn rank<const T: usize, const N: usize>(
    b: &[u8; N],
    low_at: usize,
    high_at: usize,
    n: u32,
    i: u32,
) -> f32 {
    let held = n.min(T as u32);
    if i < held {
        low(b, low_at, i as usize)
    } else {
        let from_top = (n - 1 - i.min(n - 1)).min(held.max(1) - 1);
        high(b, high_at, from_top as usize)
    }
}

/// The most samples for which `T` held samples of each tail give the type-7 percentiles at
/// levels `lo` and `hi` exactly.
pub(super) fn exact_max<const T: usize>(lo: f32, hi: f32) -> u32 {
    let suffice = |n: u32| {
        let lo_idx = ((n - 1) as f32 * lo) as u32;
        let hi_idx = ((n - 1) as f32 * hi) as u32;
        lo_idx + 1 < T as u32 && n - 1 - hi_idx.min(n - 1) < T as u32
    };
    let p = lo.min(1.0 - hi);
    let mut n = (((T - 1) as f32 / p) as u32 + 2).min(1 << 24);
    while n > 2 * T as u32 + 1 && !suffice(n) {
        n -= 1;
    }
    n
}
