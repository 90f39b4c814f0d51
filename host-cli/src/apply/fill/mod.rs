//! Gap filling (issue 22, first part): where a marker is missing, a prediction from the rest of
//! the recording. Three methods, each a module, each filling a copy of the recording and
//! leaving every present sample as it was:
//!
//! - [`rigid`], FBM's: the marker carried by its most rigid partners (the pair ranges),
//!   fitted on the frames on both sides of the gap and blended across it;
//! - [`r2`], the published baseline: Gløersen & Federolf 2016's PCA of marker
//!   intercorrelations, strategy R2, written here from their description and code;
//! - [`interp`]: linear interpolation across the gap (not at the recording's ends);
//!
//! and [`Method::Auto`], FBM's default: the rigid prediction where the marker rode its
//! partners rigidly next to the gap, R2 elsewhere.
//!
//! `fbm fill-bench` (`crate::study::fill`) measures them side by side on gaps cut out of the
//! shared recordings.

pub mod interp;
pub mod r2;
pub mod report;
pub mod rigid;
pub mod subject;

pub use report::{fill_recording, FillReport};

use crate::recording::Recording;

/// One gap: marker `marker` missing in frames `start..end` (at least one frame).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Gap {
    /// Marker column.
    pub marker: usize,
    /// First missing frame.
    pub start: usize,
    /// One past the last missing frame.
    pub end: usize,
}

/// Every gap of `rec`, marker by marker, in frame order (a marker never present has one gap
/// over the whole recording).
pub fn gaps(rec: &Recording) -> Vec<Gap> {
    (0..rec.markers())
        .flat_map(|marker| {
            rec.runs(marker, false).into_iter().map(move |r| Gap {
                marker,
                start: r.start,
                end: r.end,
            })
        })
        .collect()
}

/// How a gap is filled (the help texts of `fbm fill --method`; the modules: [`auto`],
/// [`rigid`], [`r2`], [`interp`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// FBM's: the rigid fill where the marker rode its partners rigidly next to the gap
    /// (within 3 mm RMS or half its own soft-tissue level), else Gløersen & Federolf's R2
    /// inside the recording, else linear for gaps up to 0.1 s.
    Auto,
    /// Each marker carried by its most rigid partners and the model's joint centres.
    Rigid,
    /// Gløersen & Federolf 2016's PCA of marker intercorrelations (strategy R2).
    R2,
    /// Linear interpolation across each inner gap.
    Linear,
}

impl Method {
    /// Every method, FBM's first.
    pub const ALL: [Method; 4] = [Method::Auto, Method::Rigid, Method::R2, Method::Linear];

    /// Whether the method takes a model's joint centres as partners.
    pub fn uses_joints(self) -> bool {
        matches!(self, Method::Auto | Method::Rigid)
    }

    /// The method's name in tables.
    pub fn name(self) -> &'static str {
        match self {
            Method::Auto => "fbm auto (rigid, else R2)",
            Method::Rigid => "fbm rigid",
            Method::R2 => "R2 (Gløersen & Federolf 2016)",
            Method::Linear => "linear",
        }
    }
}

/// `rec` with its gaps filled by `method`, where it can (a sample it cannot predict stays
/// missing); present samples are copied unchanged. The methods that use joint centres take
/// those of `rec`'s default model.
pub fn fill(rec: &Recording, method: Method) -> crate::error::Result<Recording> {
    let model = method.uses_joints().then(|| default_model(rec)).flatten();
    fill_with(rec, model.as_deref(), method)
}

/// [`fill`] with the joint centres of `model` (inferred from `rec`; none: the markers alone).
pub fn fill_with(
    rec: &Recording,
    model: Option<&crate::infer::pipeline::HostModel>,
    method: Method,
) -> crate::error::Result<Recording> {
    match method {
        Method::Auto => auto(rec, model),
        Method::Rigid => rigid::fill_with(rec, model),
        Method::R2 => Ok(r2::fill(rec)),
        Method::Linear => Ok(interp::fill(rec)),
    }
}

/// A rigid prediction is kept where the marker rode its partners within this RMS (mm) over
/// the frames next to the gap, or within [`AUTO_OF_RANGE`] of the R^E of its most rigid
/// partner over the recording (its own soft-tissue level), whichever is larger; elsewhere
/// [`r2`] fills.
pub const AUTO_SPREAD: f64 = 3.0;

/// See [`AUTO_SPREAD`].
pub const AUTO_OF_RANGE: f64 = 0.5;

/// [`Method::Auto`] with the joint centres of `model`: each missing sample from the rigid
/// fill where the marker rode its partners within [`AUTO_SPREAD`], else, inside the
/// recording, from R2, else, in a gap of at most [`SHORT_GAP`] seconds, by linear
/// interpolation. A gap that reaches an end of the recording is left to the rigid fill alone
/// (R2 would extrapolate from the markers seen there, and a subject walking into view leaves
/// few).
pub fn auto(
    rec: &Recording,
    model: Option<&crate::infer::pipeline::HostModel>,
) -> crate::error::Result<Recording> {
    let mut out = rigid::fill_within(rec, model, AUTO_SPREAD, AUTO_OF_RANGE)?;
    let (pca, line) = (r2::fill(rec), interp::fill(rec));
    let (n, m) = (rec.frames(), rec.markers());
    let short = (SHORT_GAP * f64::from(rec.rate)).floor() as usize;
    for g in gaps(rec).iter().filter(|g| g.start > 0 && g.end < n) {
        for f in g.start..g.end {
            let k = f * m + g.marker;
            let linear = (g.end - g.start <= short)
                .then_some(line.samples[k])
                .flatten();
            out.samples[k] = out.samples[k].or(pca.samples[k]).or(linear);
        }
    }
    Ok(out)
}

/// The longest gap (s) [`Method::Auto`] interpolates linearly when nothing else predicts it.
pub const SHORT_GAP: f64 = 0.1;

/// `rec`'s default model, if one can be inferred.
pub fn default_model(rec: &Recording) -> Option<Box<crate::infer::pipeline::HostModel>> {
    let p = crate::infer::settings::Settings::default()
        .params(rec)
        .ok()?;
    let got = crate::infer::pipeline::infer(rec, &p, crate::infer::pipeline::Mode::Exact);
    got.ok().map(|o| o.model)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A recording of `m` markers from `at(frame, marker)` (`None` = missing).
    pub(crate) fn recording(
        frames: usize,
        m: usize,
        at: impl Fn(usize, usize) -> Option<[f32; 3]>,
    ) -> Recording {
        Recording::new(
            (0..m).map(|i| format!("M{i}")).collect(),
            100.0,
            (0..frames)
                .flat_map(|f| (0..m).map(move |i| (f, i)))
                .map(|(f, i)| at(f, i))
                .collect(),
            fbm_nostd::params::SignedAxis::Z,
        )
    }

    #[test]
    fn gaps_are_found_inside_and_at_the_ends() {
        let rec = recording(10, 2, |f, i| {
            let gone = (i == 0 && (2..5).contains(&f)) || (i == 1 && !(2..8).contains(&f));
            (!gone).then_some([f as f32, 0.0, 0.0])
        });
        assert_eq!(
            gaps(&rec),
            vec![
                Gap {
                    marker: 0,
                    start: 2,
                    end: 5
                },
                Gap {
                    marker: 1,
                    start: 0,
                    end: 2
                },
                Gap {
                    marker: 1,
                    start: 8,
                    end: 10
                },
            ]
        );
    }
}
