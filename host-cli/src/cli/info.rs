//! `fbm info`: what a recording holds, before any inference.

use super::args::SelectArgs;
use super::output::{emit, Format};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// The arguments of `info`.
#[derive(Args, Debug)]
pub(crate) struct InfoArgs {
    /// Recording.
    file: PathBuf,
    #[command(flatten)]
    select: SelectArgs,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    format: Format,
    /// List every excluded channel (by default they are summarised by reason).
    #[arg(long, short)]
    verbose: bool,
}

impl InfoArgs {
    /// `fbm info`.
    pub(crate) fn run(&self, quiet: bool) -> Result<()> {
        let rec = self.select.load(&self.file, quiet)?;
        let i = fbm::report::info::info(&rec, &self.file.display().to_string());
        emit(&match self.format {
            Format::Text => fbm::report::info::text(&i, self.verbose),
            Format::Json => format!("{}\n", serde_json::to_string_pretty(&i)?),
        });
        Ok(())
    }
}
