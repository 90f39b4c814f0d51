//! Structure-controlled smoothing (paper §5.2, DESIGN §8): how rigidly each marker rides its
//! segment (V_i, eq. 14: the mean over its siblings of the variance of their distance), the
//! cut-off that follows (Cf_i, eq. 15: linear from the most rigid marker at `max` to the least
//! rigid at `min`), and 2nd-order Butterworth low-pass filters at those cut-offs.
//!
//! Coefficients come from the `biquad` crate: its low-pass is the bilinear transform of the
//! analog prototype with the cut-off pre-warped (RBJ's design), which with Q = 1/√2 is the
//! Butterworth filter. The causal filter here is what a device runs; the host's zero-phase
//! forward–backward pass uses the same coefficients and [`steady_state`].

use crate::error::{count, Buffer, Error, Invalid};
use crate::model::Model;
use crate::steady::Welford;
use biquad::{Biquad, Coefficients, DirectForm2Transposed, Hertz, Type};

/// A cut-off stays below this share of the frame rate (DESIGN §8).
pub const NYQUIST_SHARE: f32 = 0.45;

/// The cut-off range (Hz): `max` for the most rigid marker, `min` for the least.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cutoffs {
    /// Least rigid marker's cut-off.
    pub min: f32,
    /// Most rigid marker's cut-off.
    pub max: f32,
}

impl Cutoffs {
    /// DESIGN §8's defaults: 4 and 12 Hz.
    pub const DEFAULT: Cutoffs = Cutoffs {
        min: 4.0,
        max: 12.0,
    };
}

/// Streams V_i: the variance of every sibling pair's distance, in caller-owned storage (one
/// [`Welford`] per marker pair, `pairs(m)` entries; only sibling pairs are touched).
#[derive(Debug)]
pub struct Rigidity<'a, const M: usize> {
    markers: usize,
    segment_of: [u16; M],
    sums: &'a mut [Welford],
}

impl<'a, const M: usize> Rigidity<'a, M> {
    /// Rigidity of `model`'s markers; clears `sums`.
    pub fn new(model: &Model<M>, sums: &'a mut [Welford]) -> Result<Self, Error> {
        let need = crate::pairs(model.markers);
        if sums.len() < need {
            return Err(Error::BufferTooSmall {
                what: Buffer::Pairs,
                needed: count(need),
                got: count(sums.len()),
            });
        }
        sums[..need].fill(Welford::default());
        Ok(Rigidity {
            markers: model.markers,
            segment_of: model.segment_of,
            sums,
        })
    }

    /// Adds one frame's sibling distances (`None` or non-finite = missing).
    pub fn push_frame(&mut self, frame: &[Option<[f32; 3]>]) -> Result<(), Error> {
        let m = self.markers;
        if frame.len() != m {
            return Err(Error::FrameWidth {
                expected: count(m),
                got: count(frame.len()),
            });
        }
        let seen = |k: usize| frame[k].filter(|p| p.iter().all(|v| v.is_finite()));
        for a in 0..m {
            let (s, Some(pa)) = (self.segment_of[a], seen(a)) else {
                continue;
            };
            for b in a + 1..m {
                if self.segment_of[b] != s || s == crate::cluster::NONE {
                    continue;
                }
                if let Some(pb) = seen(b) {
                    let d2: f32 = (0..3).map(|i| (pa[i] - pb[i]) * (pa[i] - pb[i])).sum();
                    self.sums[crate::pair_index(m, a, b)].push(libm::sqrtf(d2));
                }
            }
        }
        Ok(())
    }

    /// V_i (mm²): the mean over marker `i`'s siblings of their distance's variance; `None`
    /// for a marker alone on its segment (or never seen with a sibling).
    pub fn variance(&self, i: usize) -> Option<f32> {
        let s = *self.segment_of.get(i).filter(|_| i < self.markers)?;
        let (mut sum, mut n) = (0.0f32, 0u32);
        for j in (0..self.markers).filter(|&j| j != i && self.segment_of[j] == s) {
            let w = &self.sums[crate::pair_of(self.markers, i, j)];
            if w.n >= 2 {
                sum += w.m2 / w.n as f32;
                n += 1;
            }
        }
        (n > 0).then(|| sum / n as f32)
    }
}

/// Cf_i for every marker from its V_i (eq. 15) into `out`: linear from `c.max` at the smallest
/// V to `c.min` at the largest, both clamped below [`NYQUIST_SHARE`] × `rate`; markers without
/// a V (alone on their segment) and a set whose V are all equal get the midpoint.
pub fn cutoffs(v: &[Option<f32>], rate: f32, c: Cutoffs, out: &mut [f32]) -> Result<(), Error> {
    let valid = |x: f32| x.is_finite() && x > 0.0;
    if !(valid(c.min) && valid(c.max) && c.min <= c.max && valid(rate)) {
        return Err(Error::InvalidParameter(Invalid::Cutoff));
    }
    if out.len() < v.len() {
        return Err(Error::BufferTooSmall {
            what: Buffer::Scratch,
            needed: count(v.len()),
            got: count(out.len()),
        });
    }
    let ceiling = NYQUIST_SHARE * rate;
    let (lo, hi) = (c.min.min(ceiling), c.max.min(ceiling));
    let known = v.iter().flatten().copied().filter(|x| x.is_finite());
    let (vmin, vmax) = known.fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    for (o, x) in out.iter_mut().zip(v) {
        let t = match x.filter(|x| x.is_finite()) {
            Some(x) if vmax > vmin => (x - vmin) / (vmax - vmin),
            _ => 0.5,
        };
        *o = hi - t * (hi - lo);
    }
    Ok(())
}

/// The 2nd-order Butterworth low-pass at `cutoff` Hz for `rate` Hz, in double precision (the
/// host's zero-phase pass).
pub fn lowpass_f64(rate: f64, cutoff: f64) -> Result<Coefficients<f64>, Error> {
    let bad = Error::InvalidParameter(Invalid::Cutoff);
    let (fs, f0) = (Hertz::from_hz(rate), Hertz::from_hz(cutoff));
    let (Ok(fs), Ok(f0)) = (fs, f0) else {
        return Err(bad);
    };
    Coefficients::from_params(Type::LowPass, fs, f0, biquad::Q_BUTTERWORTH_F64).map_err(|_| bad)
}

/// [`lowpass_f64`] rounded to single precision (the device's causal filter): designed in
/// double precision so that host and device round the same numbers.
pub fn lowpass(rate: f32, cutoff: f32) -> Result<Coefficients<f32>, Error> {
    let c = lowpass_f64(rate as f64, cutoff as f64)?;
    Ok(Coefficients {
        a1: c.a1 as f32,
        a2: c.a2 as f32,
        b0: c.b0 as f32,
        b1: c.b1 as f32,
        b2: c.b2 as f32,
    })
}

/// The direct-form-II-transposed state (s1, s2) of a filter that has seen the value `x` for
/// ever (scipy's `lfilter_zi` × x): starting there, a run begins without a transient.
pub fn steady_state<T>(c: &Coefficients<T>, x: T) -> (T, T)
where
    T: Copy
        + core::ops::Add<Output = T>
        + core::ops::Sub<Output = T>
        + core::ops::Mul<Output = T>
        + core::ops::Div<Output = T>
        + From<f32>,
{
    let one = T::from(1.0);
    let gain = (c.b0 + c.b1 + c.b2) / (one + c.a1 + c.a2);
    ((gain - c.b0) * x, (c.b2 - c.a2 * gain) * x)
}

/// A marker's causal low-pass (the device's filter): three biquads, restarted at steady state
/// after every gap, so a gap stays a gap and the first sample after it passes unchanged.
#[derive(Clone, Copy, Debug)]
pub struct Causal {
    coefficients: Coefficients<f32>,
    axes: [DirectForm2Transposed<f32>; 3],
    running: bool,
}

impl Causal {
    /// A filter with these coefficients, waiting for its first sample.
    pub fn new(coefficients: Coefficients<f32>) -> Self {
        Causal {
            coefficients,
            axes: [DirectForm2Transposed::<f32>::new(coefficients); 3],
            running: false,
        }
    }

    /// Filters one sample (`None` or non-finite: a gap, returned as `None`).
    pub fn run(&mut self, x: Option<[f32; 3]>) -> Option<[f32; 3]> {
        let Some(x) = x.filter(|p| p.iter().all(|v| v.is_finite())) else {
            self.running = false;
            return None;
        };
        if !self.running {
            for (f, &v) in self.axes.iter_mut().zip(x.iter()) {
                (f.s1, f.s2) = steady_state(&self.coefficients, v);
            }
            self.running = true;
        }
        let mut y = [0.0f32; 3];
        for ((f, &v), o) in self.axes.iter_mut().zip(x.iter()).zip(y.iter_mut()) {
            *o = f.run(v);
        }
        Some(y)
    }
}

#[cfg(test)]
mod tests;
