//! `fbm view`: a recording and its model in a self-contained 3-D page (report/view.rs).

use super::args::ModelInput;
use super::output::{check_output, emit_beside, is_stdout, progress, write_output};
use anyhow::{Context, Result};
use clap::Args;
use fbm::apply::export::SkeletonJson;
use fbm::apply::joints::MODEL_METHOD;
use fbm::report::view;
use fbm_nostd::skeleton::Method;
use std::path::{Path, PathBuf};

/// The arguments of `view`.
#[derive(Args, Debug)]
pub(crate) struct ViewArgs {
    #[command(flatten)]
    pub(crate) input: ModelInput,
    /// A skeleton written earlier by fbm skeleton -o: its joint method (sphere or score) fits
    /// the joint centres the tree is drawn through, on this recording; without it, SCoRE, as
    /// the model's own.
    #[arg(long, help_heading = "Input selection")]
    pub(crate) skeleton: Option<PathBuf>,
    /// The HTML page to write (one file: scripts and data inline, no network access).
    #[arg(short, long, help_heading = "Output")]
    pub(crate) output: PathBuf,
    /// The recording before `fbm fill` (the same markers and frames): the samples it lacks
    /// are drawn hollow, as filled.
    #[arg(long, value_name = "RECORDING", help_heading = "Input selection")]
    pub(crate) filled_from: Option<PathBuf>,
    /// Keep every N-th frame only, for a smaller page (1: every frame).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..), help_heading = "Output")]
    pub(crate) every: u32,
}

impl ViewArgs {
    /// `fbm view`.
    pub(crate) fn run(&self, quiet: bool) -> Result<()> {
        let mut inputs = self.input.inputs();
        inputs.extend(self.filled_from.as_deref());
        check_output(&self.output, &inputs)?;
        let method = match &self.skeleton {
            Some(p) => skeleton_method(p)?,
            None => MODEL_METHOD,
        };
        let (rec, doc, model) = self.input.load(quiet)?;
        let filled = match &self.filled_from {
            Some(p) => Some(self.filled(&rec, p, quiet)?),
            None => None,
        };
        let bar = progress(quiet, "joint centres");
        let every = self.every as usize;
        let page = view::page(&rec, &doc, &model, method, every, filled.as_deref());
        bar.finish_and_clear();
        write_output(&self.output, page.html.as_bytes())?;
        if let Some(why) = &page.no_joints {
            eprintln!("note: the tree is drawn between segment centres: no joint centres ({why})");
        }
        if page.outside > 0 {
            eprintln!(
                "note: {} samples lie far beyond the rest of the recording (a ghost or a swap?) and are not drawn",
                page.outside
            );
        }
        let shown = rec.frames().div_ceil(self.every as usize);
        emit_beside(
            &format!(
                "{}: {} frames × {} markers, {} segments ({:.1} MB); open it in a browser\n",
                self.output.display(),
                shown,
                rec.markers(),
                doc.segments.len(),
                page.html.len() as f64 / 1e6
            ),
            is_stdout(&self.output),
        );
        Ok(())
    }
}

impl ViewArgs {
    /// Per sample of `rec`, whether it is present there and missing in the recording at
    /// `before` (read with the same selection).
    fn filled(
        &self,
        rec: &fbm::recording::Recording,
        before: &Path,
        quiet: bool,
    ) -> Result<Vec<bool>> {
        let old = self.input.select.load(before, quiet)?;
        if old.labels != rec.labels || old.frames() != rec.frames() {
            anyhow::bail!(
                "{}: not the recording {} was filled from ({} markers × {} frames against {} × {}); give the file fbm fill read",
                before.display(),
                self.input.file.display(),
                old.markers(),
                old.frames(),
                rec.markers(),
                rec.frames()
            );
        }
        let made = |(a, b): (&Option<[f32; 3]>, &Option<[f32; 3]>)| a.is_some() && b.is_none();
        Ok(rec.samples.iter().zip(&old.samples).map(made).collect())
    }
}

/// The joint method a skeleton file was fitted by.
fn skeleton_method(path: &Path) -> Result<Method> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the skeleton", path.display()))?;
    let s: SkeletonJson = serde_json::from_str(&text).with_context(|| {
        format!(
            "{}: not an fbm-skeleton/1 JSON (write one with fbm skeleton -o)",
            path.display()
        )
    })?;
    fbm::apply::joints::method_by_name(&s.method).with_context(|| {
        format!(
            "{}: unknown joint method `{}` (fbm skeleton writes sphere or score)",
            path.display(),
            s.method
        )
    })
}
