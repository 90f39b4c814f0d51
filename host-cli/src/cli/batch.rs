//! `fbm batch`: every recording of a folder, one summary row each.

use super::args::{Parameters, SelectArgs};
use super::output::{check_output, emit, emit_beside, is_stdout, json_bytes, write_output, Format};
use anyhow::{bail, Result};
use clap::Args;
use fbm::study::batch;
use std::path::PathBuf;

/// The arguments of `batch`.
#[derive(Args, Debug)]
pub(crate) struct BatchArgs {
    /// Folder (searched recursively for .c3d, .trc, .csv, .tsv).
    dir: PathBuf,
    /// Summary CSV (`-`: to stdout, the counts then go to stderr).
    #[arg(short, long, help_heading = "Output")]
    output: PathBuf,
    /// Also write each recording's model into this folder.
    #[arg(long, help_heading = "Output")]
    models: Option<PathBuf>,
    /// `json`: the summary rows also as a JSON array on stdout (the counts go to stderr).
    #[arg(long, value_enum, default_value = "text", help_heading = "Output")]
    format: Format,
    #[command(flatten)]
    select: SelectArgs,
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
        check_output(&self.output, &[&self.dir])?;
        let json = self.format == Format::Json;
        let piped = is_stdout(&self.output);
        if piped && json {
            bail!("-o - and --format json would both write to stdout; give the summary CSV a file name");
        }
        let reading = batch::Reading {
            input: self.select.input(),
            models: self.models.clone(),
        };
        let rows = batch::batch(&self.dir, &self.params.settings()?, &reading);
        write_output(&self.output, batch::csv_text(&rows)?.as_bytes())?;
        let failed: Vec<&batch::Row> = rows.iter().filter(|r| !r.error.is_empty()).collect();
        if json {
            emit(&String::from_utf8(json_bytes(&rows)?)?);
        }
        emit_beside(
            &format!(
                "{} recordings, {} failed; summary {}\n",
                rows.len(),
                failed.len(),
                if piped {
                    "on stdout".to_string()
                } else {
                    format!("in {}", self.output.display())
                }
            ),
            json || piped,
        );
        if let Some(first) = failed.first() {
            bail!(
                "{} of {} recordings failed (their rows hold the error); the first: {}",
                failed.len(),
                rows.len(),
                first.error
            );
        }
        Ok(())
    }
}
