//! `fbm plot`: the paper's figures of a recording's model (report/plot.rs).

use super::args::{Parameters, SelectArgs};
use super::infer::infer;
use super::output::{check_output, emit};
use anyhow::{Context, Result};
use clap::Args;
use fbm::formats::write_atomic;
use fbm::report::plot;
use std::path::{Path, PathBuf};

/// The arguments of `plot`.
#[derive(Args, Debug)]
pub(crate) struct PlotArgs {
    /// Recording (.c3d, .trc, .csv/.tsv); several of one subject are pooled.
    #[arg(required = true, num_args = 1..)]
    pub(crate) files: Vec<PathBuf>,
    #[command(flatten)]
    pub(crate) select: SelectArgs,
    /// Folder for the figures: NAME.matrices.svg (R^E and R^C heat maps, paper Fig. 3) and
    /// NAME.classes.svg (histograms with the fitted mixture and thresholds, Fig. 4). NAME is
    /// the recording's file name; for pooled recordings their names joined by `+`
    /// (`walk.c3d+rom.c3d`), so a pooled model's figures never replace one recording's own.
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
        let name = pooled_name(&self.files);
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

/// Longest name made of the pooled files' names; beyond it, the first and a count.
const LONGEST_NAME: usize = 120;

/// The figures' NAME: the recording's file name, or the pooled recordings' joined by `+`
/// (the first and how many more when that is too long for a file name).
fn pooled_name(files: &[PathBuf]) -> String {
    let name = |f: &Path| {
        f.file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("recording")
            .to_string()
    };
    let names: Vec<String> = files.iter().map(|f| name(f)).collect();
    let joined = names.join("+");
    if joined.len() <= LONGEST_NAME || names.len() < 2 {
        return joined;
    }
    format!("{}+{}-more", names[0], names.len() - 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pooled_figures_are_named_after_every_recording() {
        let p = |v: &[&str]| pooled_name(&v.iter().map(PathBuf::from).collect::<Vec<_>>());
        assert_eq!(p(&["d/walk.c3d"]), "walk.c3d");
        assert_eq!(p(&["d/walk.c3d", "rom.c3d"]), "walk.c3d+rom.c3d");
        let many: Vec<String> = (0..40).map(|i| format!("trial{i:02}.c3d")).collect();
        let many: Vec<&str> = many.iter().map(String::as_str).collect();
        assert_eq!(p(&many), "trial00.c3d+39-more");
    }
}
