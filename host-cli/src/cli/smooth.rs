//! `fbm smooth`: every marker low-passed at the cut-off its rigidity on its segment earns.

use super::args::ModelInput;
use super::output::{check_recording_outputs, emit_beside, write_recording_and_report};
use anyhow::{Context, Result};
use clap::Args;
use fbm::apply::smooth::{smooth, SmoothReport, PAD};
use fbm_nostd::filter::Cutoffs;
use std::path::PathBuf;

/// The arguments of `smooth`.
#[derive(Args, Debug)]
pub(crate) struct SmoothArgs {
    #[command(flatten)]
    pub(crate) input: ModelInput,
    /// The smoothed recording (.trc, .c3d or .csv by extension): gaps stay gaps, labels,
    /// rate and frame numbers as read (`-`: to stdout as TRC, the table then goes to stderr).
    #[arg(short, long, help_heading = "Output")]
    pub(crate) output: PathBuf,
    /// Cut-off of the least rigid marker, Hz.
    #[arg(long, default_value_t = Cutoffs::DEFAULT.min, value_name = "HZ")]
    pub(crate) cutoff_min: f32,
    /// Cut-off of the most rigid marker, Hz (both are kept below 0.45 × the frame rate).
    #[arg(long, default_value_t = Cutoffs::DEFAULT.max, value_name = "HZ")]
    pub(crate) cutoff_max: f32,
    /// One causal pass, as a device filters live (default: zero-phase, forward and backward).
    #[arg(long)]
    pub(crate) causal: bool,
    /// Write the per-marker rigidity and cut-off as JSON here (`-`: to stdout).
    #[arg(long, help_heading = "Output")]
    pub(crate) report: Option<PathBuf>,
}

impl SmoothArgs {
    /// `fbm smooth`.
    pub(crate) fn run(&self, quiet: bool) -> Result<()> {
        check_recording_outputs(&self.output, self.report.as_deref(), &self.input.inputs())?;
        let (mut rec, _, model) = self.input.load(quiet)?;
        let c = Cutoffs {
            min: self.cutoff_min,
            max: self.cutoff_max,
        };
        let report = smooth(&model, &mut rec, c, self.causal)
            .with_context(|| format!("{}: cannot smooth", self.input.file.display()))?;
        // No extension to choose by on stdout: the text format every reader takes.
        let name = self
            .input
            .file
            .file_stem()
            .and_then(|n| n.to_str())
            .map_or("smooth.trc".into(), |n| format!("{n}.smooth.trc"));
        let report_to = self.report.as_deref().map(|p| (p, &report));
        let piped =
            write_recording_and_report(&rec, &self.input.file, &self.output, &name, report_to)?;
        emit_beside(&table(&report), piped);
        Ok(())
    }
}

/// The per-marker table.
fn table(r: &SmoothReport) -> String {
    let mut t = format!(
        "{} low-pass, {}–{} Hz by rigidity:\n  marker            segment   V (mm²)   cut-off   runs\n",
        r.mode, r.cutoff_min, r.cutoff_max
    );
    let mut short = 0;
    for m in &r.markers {
        let seg = m.segment.map_or("-".into(), |s| s.to_string());
        let v = m.variance.map_or("alone".into(), |v| format!("{v:.3}"));
        let cf = m
            .cutoff
            .map_or("not filtered".into(), |c| format!("{c:.2} Hz"));
        t += &format!(
            "  {:<16} {:>8}  {:>9}  {:>12}  {:>5}\n",
            m.marker, seg, v, cf, m.runs
        );
        short += m.short_runs;
    }
    if short > 0 {
        t += &format!(
            "  note: {short} runs of {PAD} samples or fewer were left as recorded (too short to filter without a transient)\n"
        );
    }
    t
}
