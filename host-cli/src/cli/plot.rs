//! `fbm plot`: the paper's figures of a recording's model (report/plot.rs).

use super::args::{Parameters, SelectArgs};
use super::infer::infer;
use super::output::{check_output, emit};
use anyhow::{Context, Result};
use clap::Args;
use fbm::formats::write_atomic;
use fbm::report::plot;
use std::path::PathBuf;

/// The arguments of `plot`.
#[derive(Args, Debug)]
pub(crate) struct PlotArgs {
    /// Recording (.c3d, .trc, .csv/.tsv); several of one subject are pooled.
    #[arg(required = true, num_args = 1..)]
    pub(crate) files: Vec<PathBuf>,
    #[command(flatten)]
    pub(crate) select: SelectArgs,
    /// Folder for the figures: NAME.matrices.svg (R^E and R^C heat maps, paper Fig. 3) and
    /// NAME.classes.svg (histograms with the fitted mixture and thresholds, Fig. 4).
    #[arg(short, long, default_value = ".", help_heading = "Output")]
    pub(crate) output: PathBuf,
    #[command(flatten)]
    pub(crate) params: Parameters,
}

impl PlotArgs {
    /// `fbm plot`.
    pub(crate) fn run(&self, quiet: bool) -> Result<()> {
        std::fs::create_dir_all(&self.output)
            .with_context(|| format!("{}: cannot create the folder", self.output.display()))?;
        let name = self.files[0]
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("recording");
        let matrices = self.output.join(format!("{name}.matrices.svg"));
        let classes = self.output.join(format!("{name}.classes.svg"));
        for p in [&matrices, &classes] {
            check_output(p, &self.files)?;
        }
        let settings = self.params.settings()?;
        let rec = self.select.load_all(&self.files, &settings, quiet)?;
        let got = infer(&self.files, &rec, &settings, quiet)?;
        write_atomic(
            &matrices,
            plot::matrices_svg(&got.model, &got.ranges).as_bytes(),
        )?;
        write_atomic(
            &classes,
            plot::classes_svg(&got.model, &got.ranges).as_bytes(),
        )?;
        emit(&format!(
            "{}: R^E and R^C matrices (paper Fig. 3)\n{}: histograms, mixture, thresholds (Fig. 4)\n",
            matrices.display(),
            classes.display()
        ));
        Ok(())
    }
}
