//! Deterministic 1-D Gaussian mixture fitted by EM (paper §3.2, DESIGN §4).
//!
//! EM from two fixed starts, the fit of higher likelihood kept (see [`fit`]): initial means at
//! the (2k+1)/2C quantiles of the sorted values, and equally spaced over their span; equal
//! weights and a common initial variance in both. Variance floor relative to the data;
//! log-sum-exp with the maximum subtracted; an iteration cap with an early stop once the mean
//! log-likelihood per value settles. Fixed summation order, no randomness: the same values give
//! the same bits everywhere.

use crate::error::Error;
use crate::ranges::percentile_type7;

/// Mixture components (the paper's peer, close, independent and opponent classes).
pub const COMPONENTS: usize = 4;

/// A fitted mixture, components sorted by mean.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Gmm {
    /// Mixing weights.
    pub weights: [f32; COMPONENTS],
    /// Means.
    pub means: [f32; COMPONENTS],
    /// Standard deviations.
    pub sds: [f32; COMPONENTS],
    /// EM iterations run.
    pub iterations: u16,
    /// Final mean log-likelihood per value.
    pub log_likelihood: f32,
}

const LN_SQRT_2PI: f32 = 0.918_938_5;
/// Weight below which a component is considered empty.
const MIN_WEIGHT: f32 = 1e-12;

impl Gmm {
    /// log(w_k · N(x; μ_k, σ_k)).
    pub fn log_weighted_density(&self, k: usize, x: f32) -> f32 {
        log_component(self.weights[k], self.means[k], self.sds[k], x)
    }

    /// w_k · N(x; μ_k, σ_k).
    pub fn weighted_density(&self, k: usize, x: f32) -> f32 {
        libm::expf(self.log_weighted_density(k, x))
    }
}

/// log(w) − log(σ) − log √(2π): the part of a component's log density that does not depend on x.
fn log_scale(w: f32, sd: f32) -> f32 {
    libm::logf(w.max(MIN_WEIGHT)) - libm::logf(sd) - LN_SQRT_2PI
}

fn log_component(w: f32, mean: f32, sd: f32, x: f32) -> f32 {
    let z = (x - mean) / sd;
    log_scale(w, sd) - 0.5 * z * z
}

/// One EM iterate with its per-component constants computed once.
struct Iterate {
    mu: [f32; COMPONENTS],
    inv_sd: [f32; COMPONENTS],
    scale: [f32; COMPONENTS],
}

impl Iterate {
    #[allow(clippy::needless_range_loop)]
    fn new(w: &[f32; COMPONENTS], mu: &[f32; COMPONENTS], sd: &[f32; COMPONENTS]) -> Self {
        let mut scale = [0.0f32; COMPONENTS];
        let mut inv_sd = [0.0f32; COMPONENTS];
        for k in 0..COMPONENTS {
            scale[k] = log_scale(w[k], sd[k]);
            inv_sd[k] = 1.0 / sd[k];
        }
        Self {
            mu: *mu,
            inv_sd,
            scale,
        }
    }

    /// Responsibilities of the components for `x`; returns (max log term, Σ exp) so that the
    /// log-likelihood of x is max + ln Σ. (Index loops over parallel arrays.)
    #[allow(clippy::needless_range_loop)]
    fn responsibilities(&self, x: f32, r: &mut [f32; COMPONENTS]) -> (f32, f32) {
        let mut lp = [0.0f32; COMPONENTS];
        let mut max = f32::NEG_INFINITY;
        for k in 0..COMPONENTS {
            let z = (x - self.mu[k]) * self.inv_sd[k];
            lp[k] = self.scale[k] - 0.5 * z * z;
            max = max.max(lp[k]);
        }
        let mut sum = 0.0;
        for k in 0..COMPONENTS {
            // The largest term is exp(0) = 1 exactly, and a term below e^-20 (2e-9) of it
            // changes no sum that matters: no call for either (fewer calls when components
            // are narrow and far apart, as in the log domain).
            let d = lp[k] - max;
            r[k] = if d == 0.0 {
                1.0
            } else if d < -20.0 {
                0.0
            } else {
                libm::expf(d)
            };
            sum += r[k];
        }
        let inv = 1.0 / sum;
        for rk in r.iter_mut() {
            *rk *= inv;
        }
        (max, sum)
    }

    /// Responsibilities for `x`, its log-likelihood added to `acc`.
    fn accumulate(&self, x: f32, r: &mut [f32; COMPONENTS], acc: &mut LogSum) {
        let (max, sum) = self.responsibilities(x, r);
        acc.add(max, sum);
    }
}

/// Σ (max_i + ln sum_i) with one logarithm at the end: the sums (each in [1, C]) are
/// multiplied and renormalised by their binary exponent whenever the product grows large.
struct LogSum {
    maxes: f32,
    product: f32,
    exponent: i32,
}

impl LogSum {
    const RENORMALISE: f32 = 1.0e30;

    fn new() -> Self {
        Self {
            maxes: 0.0,
            product: 1.0,
            exponent: 0,
        }
    }

    fn add(&mut self, max: f32, sum: f32) {
        self.maxes += max;
        self.product *= sum;
        if self.product > Self::RENORMALISE {
            let (m, e) = libm::frexpf(self.product);
            self.product = m;
            self.exponent += e;
        }
    }

    fn value(&self) -> f32 {
        self.maxes + libm::logf(self.product) + self.exponent as f32 * core::f32::consts::LN_2
    }
}

/// Runs two independent computations, in turn or at once: the two EM starts of a fit are
/// independent, so a host with threads may run them concurrently (same values, same bits).
pub trait Join {
    /// Runs `a` and `b` and returns both results.
    fn join<A: Send, B: Send>(
        &self,
        a: impl FnOnce() -> A + Send,
        b: impl FnOnce() -> B + Send,
    ) -> (A, B);
}

/// [`Join`] in turn, on the calling thread (the device's choice).
#[derive(Clone, Copy, Debug, Default)]
pub struct Serial;

impl Join for Serial {
    fn join<A: Send, B: Send>(
        &self,
        a: impl FnOnce() -> A + Send,
        b: impl FnOnce() -> B + Send,
    ) -> (A, B) {
        (a(), b())
    }
}

/// When EM stops.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Em {
    /// Iteration cap.
    pub iterations: u16,
    /// Stop once the mean log-likelihood per value changes by less than this (scikit-learn's
    /// `tol`, whose default is 1e-3).
    pub tolerance: f32,
}

/// Fits the mixture to `values` (finite; sorted in place) with the EM stopping rule `em`.
///
/// EM runs from two fixed starts and the fit with the higher likelihood wins (the first on a
/// tie): means at the (2k+1)/2C quantiles of the values (DESIGN §4), and means equally spaced
/// over the span of the values. The quantile start puts every mean among the many
/// different-segment pairs when same-segment pairs are only a few per cent of all pairs, and
/// EM then stays in that local optimum; the span start sees the small tight class.
pub fn fit(values: &mut [f32], em: Em, join: &impl Join) -> Result<Gmm, Error> {
    if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
        return Err(Error::NoCommonSamples);
    }
    values.sort_unstable_by(f32::total_cmp);
    let values = &*values;
    let [quantile_means, span_means] = starts(values);
    let (a, b) = join.join(
        || fit_from(values, quantile_means, em, &mut |_| {}),
        || fit_from(values, span_means, em, &mut |_| {}),
    );
    Ok(if b.log_likelihood > a.log_likelihood {
        b
    } else {
        a
    })
}

/// The two starts' initial means of sorted, non-empty `values`: at the (2k+1)/2C quantiles,
/// and at the same fractions of the span.
fn starts(values: &[f32]) -> [[f32; COMPONENTS]; 2] {
    let count = values.len() as u32;
    let mut quantile_means = [0.0f32; COMPONENTS];
    let mut span_means = [0.0f32; COMPONENTS];
    let (lo, hi) = (values[0], values[values.len() - 1]);
    for k in 0..COMPONENTS {
        let q = (2 * k + 1) as f32 / (2 * COMPONENTS) as f32;
        quantile_means[k] = percentile_type7(count, q, |i| values[i as usize]);
        span_means[k] = lo + q * (hi - lo);
    }
    [quantile_means, span_means]
}

/// EM from the given initial means (equal weights, common variance var/C); `trace` sees the
/// mean log-likelihood per value of each iteration's starting parameters.
fn fit_from(values: &[f32], init: [f32; COMPONENTS], em: Em, trace: &mut impl FnMut(f32)) -> Gmm {
    let n = values.len() as f32;
    let mean = values.iter().sum::<f32>() / n;
    let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f32>() / n;
    let floor = 1e-6 * var + 1e-20;
    let mut w = [1.0 / COMPONENTS as f32; COMPONENTS];
    let mut mu = init;
    let mut sd = [libm::sqrtf((var / COMPONENTS as f32).max(floor)); COMPONENTS];
    let mut last_ll = f32::NEG_INFINITY;
    let mut iterations = 0;
    let mut r = [0.0f32; COMPONENTS];
    for _ in 0..em.iterations {
        iterations += 1;
        // One pass: responsibilities, their sums, and first and second moments about the
        // current means (shifted sums: no cancellation, since the new mean is near the old).
        let mut rs = [0.0f32; COMPONENTS];
        let mut sd1 = [0.0f32; COMPONENTS];
        let mut sd2 = [0.0f32; COMPONENTS];
        let mut acc = LogSum::new();
        let it = Iterate::new(&w, &mu, &sd);
        for &x in values.iter() {
            it.accumulate(x, &mut r, &mut acc);
            for k in 0..COMPONENTS {
                let d = x - mu[k];
                let rd = r[k] * d;
                rs[k] += r[k];
                sd1[k] += rd;
                sd2[k] += rd * d;
            }
        }
        for k in 0..COMPONENTS {
            if rs[k] > MIN_WEIGHT * n {
                let shift = sd1[k] / rs[k];
                mu[k] += shift;
                w[k] = rs[k] / n;
                sd[k] = libm::sqrtf((sd2[k] / rs[k] - shift * shift).max(floor));
            } else {
                w[k] = MIN_WEIGHT;
            }
        }
        let ll = acc.value() / n;
        trace(ll);
        let gain = ll - last_ll;
        last_ll = ll;
        if gain.is_finite() && gain.abs() < em.tolerance {
            break;
        }
    }
    // The likelihood of the final parameters, so both starts are compared on equal terms.
    let it = Iterate::new(&w, &mu, &sd);
    let mut acc = LogSum::new();
    for &x in values.iter() {
        it.accumulate(x, &mut r, &mut acc);
    }
    let final_ll = acc.value() / n;
    sorted(Gmm {
        weights: w,
        means: mu,
        sds: sd,
        iterations,
        log_likelihood: final_ll,
    })
}

/// Components in ascending order of mean (ties by weight, then by index: stable).
fn sorted(g: Gmm) -> Gmm {
    let mut idx = [0usize; COMPONENTS];
    for (k, i) in idx.iter_mut().enumerate() {
        *i = k;
    }
    // Insertion sort: four items, stable, no allocation.
    for i in 1..COMPONENTS {
        let mut j = i;
        while j > 0 && g.means[idx[j - 1]] > g.means[idx[j]] {
            idx.swap(j - 1, j);
            j -= 1;
        }
    }
    let mut out = g;
    for (k, &i) in idx.iter().enumerate() {
        out.weights[k] = g.weights[i];
        out.means[k] = g.means[i];
        out.sds[k] = g.sds[i];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    extern crate std;
    use std::vec::Vec;

    fn em(iterations: u16) -> Em {
        Em {
            iterations,
            tolerance: 1e-7,
        }
    }

    /// Deterministic standard normal deviates (Box–Muller on a Weyl sequence).
    fn normals(n: usize) -> Vec<f32> {
        let mut out = Vec::with_capacity(n);
        let mut s = 0.5f64;
        let g = 0.618_033_988_749_894_9f64;
        let mut t = 0.25f64;
        let h = 0.754_877_666_246_692_7f64;
        for _ in 0..n {
            s = (s + g) % 1.0;
            t = (t + h) % 1.0;
            let r = (-2.0 * (s.max(1e-12)).ln()).sqrt();
            out.push((r * (2.0 * std::f64::consts::PI * t).cos()) as f32);
        }
        out
    }

    fn mixture(truth: &[(f32, f32, f32)], n: usize) -> Vec<f32> {
        let z = normals(n);
        let mut v = Vec::new();
        let mut i = 0;
        for &(w, m, s) in truth {
            for _ in 0..(w * n as f32) as usize {
                v.push(m + s * z[i]);
                i += 1;
            }
        }
        v
    }

    fn assert_recovers(truth: &[(f32, f32, f32)], g: &Gmm) {
        for (k, &(w, m, s)) in truth.iter().enumerate() {
            assert!(
                (g.weights[k] - w).abs() < 0.02,
                "w{k} {} vs {w}",
                g.weights[k]
            );
            assert!((g.means[k] - m).abs() < 0.05, "mu{k} {} vs {m}", g.means[k]);
            assert!((g.sds[k] - s).abs() < 0.05, "sd{k} {} vs {s}", g.sds[k]);
        }
    }

    #[test]
    fn em_recovers_a_known_mixture() {
        let truth = [
            (0.25, 1.0, 0.2),
            (0.25, 3.0, 0.3),
            (0.25, 6.0, 0.5),
            (0.25, 10.0, 0.4),
        ];
        let g = fit(&mut mixture(&truth, 4000), em(500), &Serial).unwrap();
        assert_recovers(&truth, &g);
        assert!(g.iterations < 500);
    }

    #[test]
    fn em_finds_a_small_tight_first_class() {
        // Like log-ranges: 5 % same-segment pairs in a tight class below the rest.
        let truth = [
            (0.05, 2.3, 0.04),
            (0.35, 5.0, 0.6),
            (0.4, 6.2, 0.35),
            (0.2, 6.8, 0.2),
        ];
        let g = fit(&mut mixture(&truth, 4000), em(200), &Serial).unwrap();
        assert!((g.weights[0] - 0.05).abs() < 0.005, "{g:?}");
        assert!((g.means[0] - 2.3).abs() < 0.01, "{g:?}");
        assert!((g.sds[0] - 0.04).abs() < 0.01, "{g:?}");
    }

    #[test]
    fn degenerate_inputs_do_not_panic() {
        let mut one = [3.0f32];
        let g = fit(&mut one, em(50), &Serial).unwrap();
        assert!(g.means.iter().all(|m| m.is_finite()));
        let mut same = [2.0f32; 40];
        let g = fit(&mut same, em(50), &Serial).unwrap();
        assert!(g.sds.iter().all(|s| s.is_finite() && *s > 0.0));
        assert!(fit(&mut [], em(10), &Serial).is_err());
        assert!(fit(&mut [1.0, f32::NAN], em(10), &Serial).is_err());
    }

    #[test]
    fn deterministic_bits() {
        let mut a: Vec<f32> = normals(999).iter().map(|x| x * 3.0 + 1.0).collect();
        let mut b = a.clone();
        b.reverse();
        assert_eq!(
            fit(&mut a, em(200), &Serial).unwrap(),
            fit(&mut b, em(200), &Serial).unwrap()
        );
    }

    proptest::proptest! {
        /// EM never lowers the likelihood: each iteration's mean log-likelihood per value is
        /// at least the previous one's (to f32 rounding), from both starts, on mixtures of
        /// one to four clusters of any spread and on skewed log-range-like data.
        #[test]
        fn em_log_likelihood_never_falls(
            clusters in proptest::collection::vec((0.0f32..200.0, 0.05f32..20.0, 3usize..150), 1..5),
            skew in 0.0f32..3.0,
        ) {
            let mut values: Vec<f32> = Vec::new();
            let mut z = normals(clusters.iter().map(|c| c.2).sum()).into_iter();
            for &(mean, sd, n) in &clusters {
                for _ in 0..n {
                    let x = mean + sd * z.next().unwrap_or(0.0);
                    values.push(if skew > 1.5 { libm::logf(1.0 + x.abs()) * skew } else { x });
                }
            }
            values.sort_unstable_by(f32::total_cmp);
            for init in starts(&values) {
                let mut lls = Vec::new();
                fit_from(&values, init, em(200), &mut |ll| lls.push(ll));
                for w in lls.windows(2) {
                    let slack = 1e-5 * (1.0 + w[0].abs());
                    proptest::prop_assert!(w[1] >= w[0] - slack, "{} then {} ({lls:?})", w[0], w[1]);
                }
            }
        }
    }
}
