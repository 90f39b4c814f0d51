//! `fbm fill`: every gap of a recording filled where it can be, present samples kept exactly.

use super::args::ModelInput;
use super::output::{check_recording_outputs, emit_beside, write_recording_and_report};
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use fbm::apply::fill::{self, report::summary, Method};
use std::path::PathBuf;

/// How gaps are filled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum FillMethod {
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

impl FillMethod {
    fn method(self) -> Method {
        match self {
            FillMethod::Auto => Method::Auto,
            FillMethod::Rigid => Method::Rigid,
            FillMethod::R2 => Method::R2,
            FillMethod::Linear => Method::Linear,
        }
    }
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

impl FillArgs {
    /// `fbm fill`.
    pub(crate) fn run(&self, quiet: bool) -> Result<()> {
        check_recording_outputs(&self.output, self.report.as_deref(), &self.input.inputs())?;
        if let Some(s) = self.max_gap.filter(|s| !(s.is_finite() && *s > 0.0)) {
            anyhow::bail!("--max-gap {s}: give a positive number of seconds");
        }
        let (rec, _, model) = self.input.load(quiet)?;
        let name = self.input.file.display().to_string();
        let longest = self
            .max_gap
            .map(|s| (s * f64::from(rec.rate)).floor() as usize);
        let (out, report) =
            fill::fill_recording(&rec, Some(&model), self.method.method(), longest, &name)
                .with_context(|| format!("{name}: cannot fill"))?;
        let report_to = self.report.as_deref().map(|p| (p, &report));
        let piped = write_recording_and_report(
            &out,
            &self.input.file,
            &self.output,
            "filled.trc",
            report_to,
        )?;
        emit_beside(&summary(&report), piped);
        Ok(())
    }
}
