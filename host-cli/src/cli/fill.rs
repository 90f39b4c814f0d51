//! `fbm fill`: the artefacts of a recording repaired, then every gap filled where it can be;
//! other present samples kept exactly.

use super::args::ModelInput;
use super::output::{check_recording_outputs, emit_beside, progress, write_recording_and_report};
use anyhow::{Context, Result};
use clap::Args;
use fbm::apply::artefacts;
use fbm::apply::fill::{self, report::summary, Method};
use fbm::progress::Progress as _;
use std::path::PathBuf;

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
    pub(crate) method: Method,
    /// Leave gaps longer than this many seconds missing.
    #[arg(long, value_name = "SECONDS")]
    pub(crate) max_gap: Option<f64>,
    /// Leave the artefacts as recorded (they are still found and reported): by default
    /// samples off their marker's rigid pattern, and markers that moved on their segment,
    /// are removed and filled, and swapped labels exchanged back.
    #[arg(long)]
    pub(crate) no_repair: bool,
    /// A sample is an artefact when it is further from where its rigid partners carry it
    /// than this many times its normal distance from there.
    #[arg(long, default_value_t = artefacts::K, value_name = "K")]
    pub(crate) artefact_k: f32,
    /// A subject learnt from the other trials of a pooled set (`fbm infer OTHERS… --subject
    /// FILE`): a marker this trial lacks, or never sees, is carried in from its partners.
    #[arg(long, value_name = "SUBJECT.json")]
    pub(crate) subject: Option<PathBuf>,
    /// Write every artefact and every gap (marker, frames, how many samples were filled) as
    /// JSON here (`-`: to stdout).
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
        if !(self.artefact_k.is_finite() && self.artefact_k > 0.0) {
            anyhow::bail!("--artefact-k {}: give a positive number", self.artefact_k);
        }
        let subject = self
            .subject
            .as_deref()
            .map(fbm::infer::subject::Subject::read)
            .transpose()?;
        let (mut rec, spikes) = self.input.read_with_spikes(quiet)?;
        let carried = match &subject {
            Some(s) => {
                let (with, carried) = fill::subject::carry_in(&rec, s);
                rec = with;
                carried
            }
            None => Vec::new(),
        };
        let name = self.input.file.display().to_string();
        let model = match self.input.model_for(&rec, quiet) {
            Ok((_, model)) => Some(model),
            // A recording no structure is inferred from (a static trial) is still filled.
            Err(e) if self.input.model.is_none() => {
                eprintln!("note: {e:#}\n  so the recording is filled from the markers alone, without a model: no joint centres, artefacts judged against each marker's most rigid partners");
                None
            }
            Err(e) => return Err(e),
        };
        // Two stages, each about as long: artefacts, then the fill.
        let bar = progress(quiet, "artefacts and fill");
        bar.start(2);
        // The model inferred now judges the recording; one given is kept after a swap is undone.
        let reinfer = self.input.model.is_none();
        let (k, repair) = (self.artefact_k, !self.no_repair);
        let found = artefacts::find(&mut rec, model.as_deref(), reinfer, &spikes, k, repair);
        bar.reach(1);
        let longest = self
            .max_gap
            .map(|s| (s * f64::from(rec.rate)).floor() as usize);
        let (out, mut report) =
            fill::fill_recording(&rec, model.as_deref(), self.method, longest, &name)
                .with_context(|| format!("{name}: cannot fill"))?;
        bar.finish();
        report.artefacts = found;
        report.carried = carried;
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
