//! `fbm batch`: every recording of a folder, one summary row each.

use super::args::Parameters;
use super::output::{check_output, emit};
use anyhow::{bail, Result};
use clap::Args;
use fbm::formats::write_atomic;
use fbm::study::batch;
use std::path::PathBuf;

/// The arguments of `batch`.
#[derive(Args, Debug)]
pub(crate) struct BatchArgs {
    /// Folder (searched recursively for .c3d, .trc, .csv, .tsv).
    dir: PathBuf,
    /// Summary CSV.
    #[arg(short, long, help_heading = "Output")]
    output: PathBuf,
    #[command(flatten)]
    params: Parameters,
}

impl BatchArgs {
    /// `fbm batch`: the parameters apply to each recording (a root marker by its label there).
    pub(crate) fn run(&self) -> Result<()> {
        if !self.dir.is_dir() {
            bail!(
                "{}: not a folder; give the folder holding the recordings",
                self.dir.display()
            );
        }
        check_output(&self.output)?;
        let rows = batch::batch(&self.dir, &self.params.settings()?);
        write_atomic(&self.output, batch::csv_text(&rows)?.as_bytes())?;
        let failed = rows.iter().filter(|r| !r.error.is_empty()).count();
        emit(&format!(
            "{} recordings, {} failed; summary in {}\n",
            rows.len(),
            failed,
            self.output.display()
        ));
        Ok(())
    }
}
