//! `fbm fill`: every gap of a recording filled where it can be, present samples kept exactly.

use super::args::ModelInput;
use super::output::{check_recording_outputs, emit_beside, write_recording_and_report};
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use fbm::apply::fill::{self, gaps, Gap};
use fbm::recording::Recording;
use serde::Serialize;
use std::path::PathBuf;

/// How gaps are filled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum FillMethod {
    /// FBM's: the rigid fill where the marker rode its partners rigidly next to the gap
    /// (within 3 mm RMS), Gløersen & Federolf's R2 for the rest.
    Auto,
    /// Each marker carried by its most rigid partners and the model's joint centres.
    Rigid,
    /// Gløersen & Federolf 2016's PCA of marker intercorrelations (strategy R2).
    R2,
    /// Linear interpolation across each inner gap.
    Linear,
}

/// The arguments of `fill`.
#[derive(Args, Debug)]
pub(crate) struct FillArgs {
    #[command(flatten)]
    pub(crate) input: ModelInput,
    /// The filled recording (.trc, .c3d or .csv by extension; `-`: to stdout as TRC, the table
    /// then goes to stderr). Present samples are written as read.
    #[arg(short, long, help_heading = "Output")]
    pub(crate) output: PathBuf,
    /// How gaps are filled.
    #[arg(long, value_enum, default_value = "auto")]
    pub(crate) method: FillMethod,
    /// Leave gaps longer than this many seconds missing.
    #[arg(long, value_name = "SECONDS")]
    pub(crate) max_gap: Option<f64>,
    /// Write every gap (marker, frames, how many samples were filled) as JSON here (`-`: to
    /// stdout).
    #[arg(long, help_heading = "Output")]
    pub(crate) report: Option<PathBuf>,
}

/// One gap of the report.
#[derive(Serialize)]
struct GapJson {
    marker: String,
    /// First and last missing frame, in the file's numbering.
    first_frame: u32,
    last_frame: u32,
    frames: usize,
    filled: usize,
    /// Why it was not filled, when it was not (wholly).
    #[serde(skip_serializing_if = "Option::is_none")]
    left: Option<String>,
}

/// The report.
#[derive(Serialize)]
struct FillReport {
    format: &'static str,
    source: String,
    method: &'static str,
    gaps: Vec<GapJson>,
}

impl FillArgs {
    /// `fbm fill`.
    pub(crate) fn run(&self, quiet: bool) -> Result<()> {
        check_recording_outputs(&self.output, self.report.as_deref(), &self.input.inputs())?;
        if let Some(s) = self.max_gap.filter(|s| !(s.is_finite() && *s > 0.0)) {
            anyhow::bail!("--max-gap {s}: give a positive number of seconds");
        }
        let (rec, _, model) = self.input.load(quiet)?;
        let name = self.input.file.display().to_string();
        let mut out = match self.method {
            FillMethod::Auto => fill::auto(&rec, Some(&model)),
            FillMethod::Rigid => fill::rigid::fill_with(&rec, Some(&model)),
            FillMethod::R2 => Ok(fill::r2::fill(&rec)),
            FillMethod::Linear => Ok(fill::interp::fill(&rec)),
        }
        .with_context(|| format!("{name}: cannot fill"))?;
        let found = gaps(&rec);
        let longest = self
            .max_gap
            .map(|s| (s * f64::from(rec.rate)).floor() as usize);
        let m = rec.markers();
        for g in found
            .iter()
            .filter(|g| longest.is_some_and(|l| g.end - g.start > l))
        {
            for f in g.start..g.end {
                out.samples[f * m + g.marker] = None;
            }
        }
        let report = FillReport {
            format: "fbm-fill/1",
            source: name,
            method: self.method_name(),
            gaps: found
                .iter()
                .map(|g| gap_json(&rec, &out, g, longest, self.method))
                .collect(),
        };
        let report_to = self.report.as_deref().map(|p| (p, &report));
        let piped = write_recording_and_report(&out, &self.output, "filled.trc", report_to)?;
        emit_beside(&summary(&report), piped);
        Ok(())
    }

    fn method_name(&self) -> &'static str {
        match self.method {
            FillMethod::Auto => "auto",
            FillMethod::Rigid => "rigid",
            FillMethod::R2 => "r2",
            FillMethod::Linear => "linear",
        }
    }
}

/// Gap `g` of `rec` as filled in `out`.
fn gap_json(
    rec: &Recording,
    out: &Recording,
    g: &Gap,
    longest: Option<usize>,
    method: FillMethod,
) -> GapJson {
    let m = rec.markers();
    let filled = (g.start..g.end)
        .filter(|&f| out.samples[f * m + g.marker].is_some())
        .count();
    let frames = g.end - g.start;
    let left = if longest.is_some_and(|l| frames > l) {
        Some("longer than --max-gap".into())
    } else if filled < frames {
        Some(reason(method, rec, g))
    } else {
        None
    };
    GapJson {
        marker: rec.labels[g.marker].clone(),
        first_frame: rec.first_frame + g.start as u32,
        last_frame: rec.first_frame + g.end as u32 - 1,
        frames,
        filled,
        left,
    }
}

/// Why (some of) gap `g` got no prediction from `method`.
fn reason(method: FillMethod, rec: &Recording, g: &Gap) -> String {
    let at_end = g.start == 0 || g.end >= rec.frames();
    let seen = |f: usize| rec.frame(f).iter().filter(|s| s.is_some()).count();
    if at_end && seen(if g.start == 0 { 0 } else { rec.frames() - 1 }) < 3 {
        return "at an end of the recording where fewer than 3 markers are seen".into();
    }
    match method {
        FillMethod::Linear if at_end => "at an end of the recording: nothing to interpolate to".into(),
        FillMethod::Rigid => "fewer than 3 of its rigid partners are present on a side of the gap and through it".into(),
        FillMethod::Auto | FillMethod::R2 => "fewer than 3 of its rigid partners are present through the gap, and the other markers have too few complete frames to learn from".into(),
        FillMethod::Linear => "no sample on one side".into(),
    }
}

/// One line per gap not wholly filled, after the totals.
fn summary(r: &FillReport) -> String {
    let (all, done): (usize, usize) = r
        .gaps
        .iter()
        .map(|g| (g.frames, g.filled))
        .fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
    let mut t = format!(
        "{} gaps, {all} missing samples, {done} filled ({}):\n",
        r.gaps.len(),
        r.method
    );
    for g in r.gaps.iter().filter(|g| g.filled < g.frames) {
        t += &format!(
            "  {} frames {}–{}: {} of {} filled ({})\n",
            g.marker,
            g.first_frame,
            g.last_frame,
            g.filled,
            g.frames,
            g.left.as_deref().unwrap_or("")
        );
    }
    t
}
