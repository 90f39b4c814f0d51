//! `fbm budget`: the bytes the core needs for a marker count, as JSON.

use anyhow::Result;
use clap::Args;

/// The arguments of `budget`.
#[derive(Args, Debug)]
pub(crate) struct BudgetArgs {
    /// Number of markers (3–1024; `--markers` elsewhere takes label patterns, so here it is
    /// a count).
    #[arg(long, visible_alias = "markers", value_parser = clap::value_parser!(u16).range(3..=1024))]
    count: u16,
}

impl BudgetArgs {
    /// `fbm budget`.
    pub(crate) fn run(&self) -> Result<()> {
        let b = fbm::device::budget::budget(self.count as usize);
        super::output::emit(&format!("{}\n", serde_json::to_string_pretty(&b)?));
        Ok(())
    }
}
