//! Ranks and heights both range estimators use (the live one, `tails`, and the previous one,
//! `p2`, the benchmarks' baseline): the type-7 percentile of held order statistics, P²'s
//! parabolic step, and the 32.32 fixed-point positions of ranks.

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

/// P²'s piecewise-parabolic height at offset `d` from the middle of three knots at ranks
/// `n` and heights `h`; linear where the parabola is not monotone.
pub(super) fn step_height(n: [f32; 3], h: [f32; 3], d: f32) -> f32 {
    let ([np, n, nn], [hp, hi, hn]) = (n, h);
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

/// One in the 32.32 fixed point of knot positions. Positions are integer arithmetic: exact,
/// and free of float-to-integer conversions, which cost more than the rest of a step.
pub(super) const ONE: u64 = 1 << 32;

/// A 32.32 position rounded to the nearest rank.
pub(super) fn nearest(position: u64) -> u32 {
    ((position + ONE / 2) >> 32) as u32
}
