//! `fbm label`: a trial's trajectories named with a subject's markers (`fbm-subject/1`).

use super::output::{emit_beside, is_stdout, json_bytes, progress, write_output};
use anyhow::{bail, Result};
use clap::Args;
use fbm::apply::label::{self, output, Scale};
use fbm::infer::subject::Subject;
use fbm::progress::Progress as _;
use std::path::PathBuf;

/// How the subject is sized to the trial.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum ScaleArg {
    /// The same subject: distances as learnt.
    Same,
    /// Another subject of the same marker set: one size factor found from the trial.
    Auto,
}

/// The arguments of `label`.
#[derive(Args, Debug)]
pub(crate) struct LabelArgs {
    /// The trial (.c3d, .trc, .csv): unlabelled channels (`*12`, or none) are candidates
    /// as well as labelled ones.
    pub(crate) file: PathBuf,
    /// The subject (fbm-subject/1), written by `fbm infer LABELLED… --subject FILE`.
    #[arg(long, value_name = "SUBJECT.json")]
    pub(crate) model: PathBuf,
    /// The labelled recording (.c3d, .trc or .csv by extension; `-`: TRC on stdout): the
    /// subject's markers in its order, then what was left unlabelled as `*0`, `*1` ….
    #[arg(short, long, help_heading = "Output")]
    pub(crate) output: Option<PathBuf>,
    /// Every trajectory piece with its label, confidence, or why it has none (JSON; `-`:
    /// stdout).
    #[arg(long, help_heading = "Output")]
    pub(crate) report: Option<PathBuf>,
    /// Check a labelled trial instead: list the pieces whose label disagrees with where the
    /// subject's markers ride (swaps, a marker re-stuck elsewhere); nothing is changed.
    #[arg(long)]
    pub(crate) check: bool,
    /// `auto` when the trial is of another subject with the same marker set.
    #[arg(long, value_enum, default_value = "same")]
    pub(crate) scale: ScaleArg,
}

impl LabelArgs {
    /// `fbm label`.
    pub(crate) fn run(&self, quiet: bool) -> Result<()> {
        if self.output.is_none() && !self.check && self.report.is_none() {
            bail!("give -o FILE for the labelled recording (or --report FILE, or --check to only compare the labels the trial has)");
        }
        for p in self.output.iter().chain(self.report.iter()) {
            super::output::check_output(p, &[&self.file, &self.model])?;
        }
        let subject = Subject::read(&self.model)?;
        let bar = progress(quiet, "reading");
        let rec = fbm::formats::read_candidates(&self.file, &bar)?;
        if rec.frames() == 0 || rec.markers() == 0 {
            bail!(
                "{}: no frames or no point channels to label",
                self.file.display()
            );
        }
        bar.finish();
        let name = self.file.display().to_string();
        if (rec.rate - subject.rate).abs() > 0.01 * subject.rate {
            eprintln!(
                "note: {name} is at {} Hz and the subject was learnt at {} Hz; distances do not depend on the rate, so labelling goes on",
                rec.rate, subject.rate
            );
        }
        let bar = progress(quiet, "labelling");
        bar.start(1);
        let scale = match self.scale {
            ScaleArg::Same => Scale::Same,
            ScaleArg::Auto => Scale::Auto,
        };
        let got = label::label(&rec, &subject, scale);
        bar.finish();
        let report = output::report(&rec, &subject, &got, &name, self.check);
        let mut piped = false;
        if let Some(o) = &self.output {
            let (out, sources) = output::labelled_with_sources(&rec, &subject, &got);
            let bytes = if is_stdout(o) {
                piped = true;
                fbm::formats::trc::render(&out, "labelled.trc").into_bytes()
            } else {
                let (bytes, note) =
                    fbm::formats::render_relabelled_over(&out, &sources, o, &self.file)?;
                note.into_iter().for_each(|n| eprintln!("{n}"));
                bytes
            };
            write_output(o, &bytes)?;
        }
        if let Some(r) = &self.report {
            piped |= is_stdout(r);
            write_output(r, &json_bytes(&report)?)?;
        }
        let mut text = output::summary(&report);
        if self.scale == ScaleArg::Same && report.samples_labelled * 2 < report.samples_total {
            text += "  hint: fewer than half the samples were labelled; if the trial is of another subject, give --scale auto\n";
        }
        emit_beside(&text, piped);
        Ok(())
    }
}
