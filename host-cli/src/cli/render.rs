//! `fbm render`: the skeleton picture of a model (report/render.rs).

use super::args::ModelInput;
use super::output::{check_output, emit};
use anyhow::Result;
use clap::Args;
use fbm::formats::write_atomic;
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
        check_output(&self.output)?;
        let (rec, doc, _) = self.input.load(quiet)?;
        write_atomic(&self.output, skeleton_svg(&doc, &rec).as_bytes())?;
        emit(&format!(
            "{}: {} segments over the steady pose (frame {}), frontal and sagittal views\n",
            self.output.display(),
            doc.segments.len(),
            doc.steady_frame + 1
        ));
        Ok(())
    }
}
