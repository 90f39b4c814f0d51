//! `fbm budget`: the bytes the core needs for a marker count, as JSON.

use anyhow::Result;
use clap::Args;

/// The arguments of `budget`.
#[derive(Args, Debug)]
pub(crate) struct BudgetArgs {
    /// Number of markers.
    #[arg(long)]
    markers: usize,
}

impl BudgetArgs {
    /// `fbm budget`.
    pub(crate) fn run(&self) -> Result<()> {
        let b = fbm::device::budget::budget(self.markers);
        super::output::emit(&format!("{}\n", serde_json::to_string_pretty(&b)?));
        Ok(())
    }
}
