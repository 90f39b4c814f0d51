//! From the range distribution to one threshold per measure (paper eq. 9, DESIGN §4).
//!
//! The ranges are mapped to the fitting domain, a [`gmm`] is fitted there, the
//! crossing o(g1, g2) of the first two components is found in closed form and eq. 9 places
//! the threshold; the threshold is mapped back to millimetres.

use crate::error::Error;
use crate::gmm::{self, Gmm};
use crate::params::{Crossing, Domain};
use crate::ranges::percentile_type7;

/// The relationship model of one measure.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Relationship {
    /// Mixture in the fitting domain.
    pub gmm: Gmm,
    /// Fitting domain.
    pub domain: Domain,
    /// Crossing of components 1 and 2, in mm.
    pub o12: f32,
    /// Middle of a clear empty gap above the first class, in mm, when one was found.
    pub gap: Option<f32>,
    /// Threshold T, in mm (after any calibration).
    pub threshold: f32,
    /// Threshold of eq. 9 alone, in mm.
    pub eq9: f32,
    /// Values below this were raised to it before taking logs (log domain), in mm.
    pub floor: f32,
    /// Median of the fitted ranges, in mm.
    pub median: f32,
}

/// o(g1, g2) of the chosen kind: [`crossing`] of the weighted components, or of the
/// components with equal weights (the likelihood-ratio boundary).
pub fn o12(g: &Gmm, kind: Crossing) -> f32 {
    match kind {
        Crossing::Weighted => crossing(g),
        Crossing::Balanced => {
            let mut eq = *g;
            eq.weights[0] = 0.5;
            eq.weights[1] = 0.5;
            crossing(&eq)
        }
    }
}

/// Root of w1·N1(x) = w2·N2(x) in [μ1, μ2]: closed form, else a 256-step scan, else μ2.
pub fn crossing(g: &Gmm) -> f32 {
    let (w1, m1, s1) = (g.weights[0], g.means[0], g.sds[0]);
    let (w2, m2, s2) = (g.weights[1], g.means[1], g.sds[1]);
    let diff = |x: f32| g.log_weighted_density(0, x) - g.log_weighted_density(1, x);
    let (v1, v2) = (1.0 / (s1 * s1), 1.0 / (s2 * s2));
    let a = 0.5 * (v2 - v1);
    let b = m1 * v1 - m2 * v2;
    let c = 0.5 * (m2 * m2 * v2 - m1 * m1 * v1) + (libm::logf(w1.max(1e-12)) - libm::logf(s1))
        - (libm::logf(w2.max(1e-12)) - libm::logf(s2));
    let inside = |x: f32| x.is_finite() && x >= m1 && x <= m2;
    let mut best = f32::INFINITY;
    if a.abs() > 1e-12 * (v1 + v2) {
        let disc = b * b - 4.0 * a * c;
        if disc >= 0.0 {
            let sq = libm::sqrtf(disc);
            // Numerically stable pair of roots.
            let q = -0.5 * (b + if b >= 0.0 { sq } else { -sq });
            for x in [q / a, if q != 0.0 { c / q } else { f32::NAN }] {
                if inside(x) && x < best {
                    best = x;
                }
            }
        }
    } else if b != 0.0 {
        let x = -c / b;
        if inside(x) {
            best = x;
        }
    }
    if best.is_finite() {
        return best;
    }
    let steps = 256;
    let mut prev = diff(m1);
    for i in 1..=steps {
        let x = m1 + (m2 - m1) * i as f32 / steps as f32;
        let d = diff(x);
        if (prev > 0.0) != (d > 0.0) {
            return x;
        }
        prev = d;
    }
    m2
}

/// Widest empty gap between consecutive sorted values that starts in [μ1, (μ1 + μ2)/2),
/// if it is at least 4 σ1 wide: its middle, in the fitting domain.
///
/// Same-segment ranges are not quite Gaussian: a few pairs (more soft tissue, a joint close
/// by) sit 4–5 σ1 above μ1, past any crossing of the fitted components, while the next class
/// starts far above. When the data show such an empty gap, the boundary belongs in it.
pub fn natural_break(sorted: &[f32], g: &Gmm) -> Option<f32> {
    let (m1, s1) = (g.means[0], g.sds[0]);
    let mid = 0.5 * (m1 + g.means[1]);
    let mut best: Option<(f32, f32)> = None;
    for w in sorted.windows(2) {
        let (a, b) = (w[0], w[1]);
        if a < m1 || a >= mid {
            continue;
        }
        if best.is_none_or(|(x, y)| b - a > y - x) {
            best = Some((a, b));
        }
    }
    best.filter(|(a, b)| b - a >= 4.0 * s1)
        .map(|(a, b)| 0.5 * (a + b))
}

/// Eq. 9 in the fitting domain for s ≥ 0; for s < 0 a fraction (1 + s) of μ1 (s ≥ −1).
pub fn eq9(mu1: f32, o12: f32, s: f32) -> f32 {
    if s > 0.0 {
        mu1 + s * (o12 - mu1)
    } else if s == 0.0 {
        mu1
    } else {
        mu1 * (1.0 + s.max(-1.0))
    }
}

/// Fits the relationship model to `values` (finite ranges in mm; overwritten) and places the
/// threshold with tuning `s`.
pub fn relationship(
    values: &mut [f32],
    domain: Domain,
    s: f32,
    kind: Crossing,
    use_break: bool,
    em: gmm::Em,
    join: &impl gmm::Join,
) -> Result<Relationship, Error> {
    if values.is_empty() {
        return Err(Error::NoCommonSamples);
    }
    values.sort_unstable_by(f32::total_cmp);
    let median = percentile_type7(values.len() as u32, 0.5, |i| values[i as usize]);
    let floor = (1e-6 * median).max(1e-12);
    if domain == Domain::Log {
        for v in values.iter_mut() {
            *v = libm::logf(v.max(floor));
        }
    }
    let g = gmm::fit(values, em, join)?;
    let o = o12(&g, kind);
    let back = |x: f32| match domain {
        Domain::Linear => x,
        Domain::Log => libm::expf(x),
    };
    let gap = if use_break {
        natural_break(values, &g)
    } else {
        None
    };
    let boundary = gap.map_or(o, |b| b.max(o));
    let threshold = if s < 0.0 {
        // A fraction of [0, μ1] in millimetres, whatever the domain.
        eq9(back(g.means[0]), back(boundary), s)
    } else {
        back(eq9(g.means[0], boundary, s))
    };
    Ok(Relationship {
        gmm: g,
        domain,
        o12: back(o),
        gap: gap.map(back),
        threshold,
        eq9: threshold,
        floor,
        median,
    })
}

/// Tukey's far-out fence of ln(values), exp(Q3 + 3·IQR): an upper bound of one class that a
/// few stray values do not move (None below 4 values). Reorders `values`.
pub fn log_upper_fence(values: &mut [f32]) -> Option<f32> {
    let n = values.len();
    if n < 4 {
        return None;
    }
    for v in values.iter_mut() {
        *v = libm::logf(v.max(1e-12));
    }
    values.sort_unstable_by(f32::total_cmp);
    let q = |p: f32| percentile_type7(n as u32, p, |i| values[i as usize]);
    let (q1, q3) = (q(0.25), q(0.75));
    Some(libm::expf(q3 + 3.0 * (q3 - q1)))
}

#[cfg(test)]
mod tests {
    use super::*;
    extern crate std;

    fn two(w1: f32, m1: f32, s1: f32, w2: f32, m2: f32, s2: f32) -> Gmm {
        Gmm {
            weights: [w1, w2, 0.0, 0.0],
            means: [m1, m2, 100.0, 200.0],
            sds: [s1, s2, 1.0, 1.0],
            iterations: 1,
            log_likelihood: 0.0,
        }
    }

    #[test]
    fn equal_components_cross_midway() {
        let g = two(0.5, 0.0, 1.0, 0.5, 4.0, 1.0);
        assert!((crossing(&g) - 2.0).abs() < 1e-5);
    }

    #[test]
    fn crossing_solves_the_equation() {
        let g = two(0.7, 1.0, 0.5, 0.3, 5.0, 2.0);
        let x = crossing(&g);
        assert!(x > 1.0 && x < 5.0);
        let (a, b) = (g.weighted_density(0, x), g.weighted_density(1, x));
        assert!((a - b).abs() < 1e-4 * a.max(b), "{a} vs {b} at {x}");
        // Independent check in f64 by bisection.
        let f = |x: f64| {
            let n = |w: f64, m: f64, s: f64| {
                w / (s * (2.0 * std::f64::consts::PI).sqrt())
                    * (-(x - m).powi(2) / (2.0 * s * s)).exp()
            };
            n(0.7, 1.0, 0.5) - n(0.3, 5.0, 2.0)
        };
        let (mut lo, mut hi) = (1.0f64, 5.0f64);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if f(mid) > 0.0 {
                lo = mid
            } else {
                hi = mid
            }
        }
        assert!((x as f64 - lo).abs() < 1e-4);
    }

    #[test]
    fn natural_break_finds_a_clear_gap_only() {
        let g = two(0.1, 2.0, 0.05, 0.9, 4.0, 0.6);
        // A tight class with a tail at 2.2, then nothing until 3.0.
        let v = [1.95, 2.0, 2.0, 2.05, 2.2, 3.0, 3.2, 3.5, 4.0, 4.5];
        assert!((natural_break(&v, &g).unwrap() - 2.6).abs() < 1e-6);
        // Gaps no wider than 4 σ1 are no evidence.
        let dense = [1.95, 2.0, 2.05, 2.2, 2.35, 2.5, 2.65, 2.8, 2.95, 3.1];
        assert_eq!(natural_break(&dense, &g), None);
    }

    #[test]
    fn balanced_crossing_ignores_weights() {
        let light = two(0.05, 0.0, 1.0, 0.95, 10.0, 1.0);
        assert!((o12(&light, Crossing::Balanced) - 5.0).abs() < 1e-4);
        // Weighted: the light first component loses earlier, ln(19)/10 below the midpoint.
        let w = o12(&light, Crossing::Weighted);
        assert!((w - (5.0 - libm::logf(19.0) / 10.0)).abs() < 1e-4, "{w}");
    }

    #[test]
    fn no_crossing_falls_back_to_mu2() {
        // Component 2 dominates everywhere in [μ1, μ2].
        let g = two(0.001, 0.0, 1.0, 0.999, 0.5, 3.0);
        assert_eq!(crossing(&g), 0.5);
    }

    #[test]
    fn log_upper_fence_is_tukeys_far_out_fence() {
        let mut same = [5.0f32; 6];
        assert!((log_upper_fence(&mut same).unwrap() - 5.0).abs() < 1e-4);
        assert_eq!(log_upper_fence(&mut [5.0, 6.0, 7.0]), None);
        // ln values 0..=4 (e^k): Q1 = 1, Q3 = 3, fence e^(3 + 6) = e^9.
        let mut v = [0.0f32, 1.0, 2.0, 3.0, 4.0].map(libm::expf);
        let f = log_upper_fence(&mut v).unwrap();
        assert!((libm::logf(f) - 9.0).abs() < 1e-4, "{f}");
        // The same quartiles with a far outlier (ln 40): the fence stays at e^9.
        let mut v = [0.0f32, 1.0, 1.0, 2.0, 3.0, 3.0, 40.0].map(libm::expf);
        let f = log_upper_fence(&mut v).unwrap();
        assert!((libm::logf(f) - 9.0).abs() < 1e-4, "{f}");
    }

    #[test]
    fn eq9_for_each_sign_of_s() {
        assert_eq!(eq9(2.0, 6.0, 1.0), 6.0);
        assert_eq!(eq9(2.0, 6.0, 0.5), 4.0);
        assert_eq!(eq9(2.0, 6.0, 1.5), 8.0);
        assert_eq!(eq9(2.0, 6.0, 0.0), 2.0);
        assert_eq!(eq9(2.0, 6.0, -0.25), 1.5);
        assert_eq!(eq9(2.0, 6.0, -3.0), 0.0, "s clamped at -1");
    }
}
