//! Structure-controlled smoothing of a recording: each marker low-passed at the cut-off its
//! rigidity on its segment earns (core [`fbm_nostd::filter`]), zero-phase (forward and
//! backward, as scipy's `filtfilt` with odd extension) or causal (as a device would).

use crate::error::Result;
use crate::infer::pipeline::HostModel;
use crate::recording::Recording;
use biquad::{Biquad, Coefficients, DirectForm2Transposed};
use fbm_nostd::filter::{cutoffs, lowpass, lowpass_f64, steady_state, Causal, Cutoffs, Rigidity};
use fbm_nostd::steady::Welford;
use serde::{Deserialize, Serialize};

/// Samples of odd extension at each end of a run: 3 × the filter's order + 1, scipy's
/// `filtfilt` default `3 * max(len(a), len(b))`; runs this short or shorter stay unfiltered.
pub const PAD: usize = 9;

/// What smoothing did to one marker.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MarkerReport {
    /// Label.
    pub marker: String,
    /// Segment id (`null` when the marker is not in the model).
    pub segment: Option<u16>,
    /// V_i (mm²), `null` for a marker alone on its segment.
    pub variance: Option<f32>,
    /// Cut-off used (Hz; `null` when not filtered).
    pub cutoff: Option<f32>,
    /// Contiguous present runs filtered.
    pub runs: usize,
    /// Runs left as they were: too short (≤ [`PAD`] samples) to filter without a transient.
    pub short_runs: usize,
}

/// The smoothing report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SmoothReport {
    /// `zero-phase` or `causal`.
    pub mode: String,
    /// Cut-off of the least rigid marker (Hz).
    pub cutoff_min: f32,
    /// Cut-off of the most rigid marker (Hz).
    pub cutoff_max: f32,
    /// One row per marker of the recording.
    pub markers: Vec<MarkerReport>,
}

/// V_i of every marker of `rec` under `model` (markers matched by index).
pub fn variances(model: &HostModel, rec: &Recording) -> Result<Vec<Option<f32>>> {
    let mut sums = vec![Welford::default(); fbm_nostd::pairs(rec.markers())];
    let mut r = Rigidity::new(model, &mut sums)?;
    for frame in rec.iter_frames() {
        r.push_frame(frame)?;
    }
    let used = |k: usize| model.segment(k).is_some();
    Ok((0..rec.markers())
        .map(|k| r.variance(k).filter(|_| used(k)))
        .collect())
}

/// Smooths `rec` in place under `model`; returns what was done per marker.
pub fn smooth(
    model: &HostModel,
    rec: &mut Recording,
    c: Cutoffs,
    causal: bool,
) -> Result<SmoothReport> {
    let v = variances(model, rec)?;
    let mut cf = vec![0.0f32; v.len()];
    cutoffs(&v, rec.rate, c, &mut cf)?;
    let m = rec.markers();
    let mut markers = Vec::with_capacity(m);
    for k in 0..m {
        let segment = model.segment(k);
        let mut row = MarkerReport {
            marker: rec.labels[k].clone(),
            segment,
            variance: v[k],
            cutoff: segment.map(|_| cf[k]),
            runs: 0,
            short_runs: 0,
        };
        if segment.is_some() {
            if causal {
                causal_marker(rec, k, lowpass(rec.rate, cf[k])?);
                row.runs = runs(rec, k).len();
            } else {
                let coefficients = lowpass_f64(rec.rate as f64, cf[k] as f64)?;
                for (start, len) in runs(rec, k) {
                    if len <= PAD {
                        row.short_runs += 1;
                        continue;
                    }
                    zero_phase_run(rec, k, start, len, &coefficients);
                    row.runs += 1;
                }
            }
        }
        markers.push(row);
    }
    Ok(SmoothReport {
        mode: if causal { "causal" } else { "zero-phase" }.into(),
        cutoff_min: c.min,
        cutoff_max: c.max,
        markers,
    })
}

/// Contiguous present runs of marker `k`: (first frame, length).
fn runs(rec: &Recording, k: usize) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    for f in 0..=rec.frames() {
        let present = f < rec.frames() && rec.frame(f)[k].is_some();
        match (present, start) {
            (true, None) => start = Some(f),
            (false, Some(s)) => {
                out.push((s, f - s));
                start = None;
            }
            _ => {}
        }
    }
    out
}

fn causal_marker(rec: &mut Recording, k: usize, c: Coefficients<f32>) {
    let m = rec.markers();
    let mut f = Causal::new(c);
    for t in 0..rec.frames() {
        let s = &mut rec.samples[t * m + k];
        *s = f.run(*s);
    }
}

/// Filters one run of marker `k` forward and backward on each axis.
fn zero_phase_run(rec: &mut Recording, k: usize, start: usize, len: usize, c: &Coefficients<f64>) {
    let m = rec.markers();
    for axis in 0..3 {
        let x: Vec<f64> = (start..start + len)
            .map(|t| rec.samples[t * m + k].map_or(0.0, |p| p[axis] as f64))
            .collect();
        let y = filtfilt(c, &x);
        for (i, t) in (start..start + len).enumerate() {
            if let Some(p) = rec.samples[t * m + k].as_mut() {
                p[axis] = y[i] as f32;
            }
        }
    }
}

/// scipy.signal.filtfilt(b, a, x) with padtype "odd", padlen [`PAD`] (x longer than PAD).
pub fn filtfilt(c: &Coefficients<f64>, x: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut ext = Vec::with_capacity(n + 2 * PAD);
    ext.extend((1..=PAD).rev().map(|i| 2.0 * x[0] - x[i]));
    ext.extend_from_slice(x);
    ext.extend((1..=PAD).map(|i| 2.0 * x[n - 1] - x[n - 1 - i]));
    let pass = |v: &mut Vec<f64>| {
        let mut f = DirectForm2Transposed::<f64>::new(*c);
        (f.s1, f.s2) = steady_state(c, v[0]);
        for s in v.iter_mut() {
            *s = f.run(*s);
        }
    };
    pass(&mut ext);
    ext.reverse();
    pass(&mut ext);
    ext.reverse();
    ext[PAD..PAD + n].to_vec()
}
