//! `fbm render`: the skeleton picture of a model (report/render.rs).

use super::args::ModelInput;
use super::output::{check_output, emit_beside, is_stdout, write_output};
use anyhow::Result;
use clap::Args;
use fbm::report::render::skeleton_svg;
use std::path::PathBuf;

/// The arguments of `render`.
#[derive(Args, Debug)]
pub(crate) struct RenderArgs {
    #[command(flatten)]
    pub(crate) input: ModelInput,
    /// The SVG to write.
    #[arg(short, long, help_heading = "Output")]
    pub(crate) output: PathBuf,
}

impl RenderArgs {
    /// `fbm render`.
    pub(crate) fn run(&self, quiet: bool) -> Result<()> {
        check_output(&self.output, &self.input.inputs())?;
        let (rec, doc, _) = self.input.load(quiet)?;
        write_output(&self.output, skeleton_svg(&doc, &rec).as_bytes())?;
        emit_beside(
            &format!(
                "{}: {} segments over the steady pose (frame {}), frontal and sagittal views\n",
                self.output.display(),
                doc.segments.len(),
                fbm::report::render::steady_number(&doc, &rec)
            ),
            is_stdout(&self.output),
        );
        Ok(())
    }
}
