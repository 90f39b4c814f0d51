//! `fbm sweep`: regenerates the measured tables in `docs/`.

use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// The arguments of `sweep`.
#[derive(Args, Debug)]
pub(crate) struct SweepArgs {
    /// Folder of the documents.
    #[arg(long, default_value = "docs")]
    docs: PathBuf,
    /// Folder of real recordings with `<file>.truth.json` label maps.
    #[arg(long, default_value = "../shared/data")]
    data: PathBuf,
    /// Frames per generated case.
    #[arg(long, default_value_t = 5000)]
    frames: usize,
    /// Seeds per noise × gap cell.
    #[arg(long, default_value_t = 3)]
    seeds: u64,
}

/// The arguments of `eval-suite`.
#[derive(Args, Debug)]
pub(crate) struct SuiteArgs {
    /// Folder of the documents; its `truth/` holds label maps for further recordings of the
    /// data folder (`<path under data>.truth.json`) and `truth/pooled.json` the groups of one
    /// subject's recordings to pool.
    #[arg(long, default_value = "docs")]
    docs: PathBuf,
    /// Folder of real recordings with `<file>.truth.json` label maps.
    #[arg(long, default_value = "../shared/data")]
    data: PathBuf,
}

/// The arguments of `applications`.
#[derive(Args, Debug)]
pub(crate) struct ApplicationsArgs {
    /// Folder of the documents.
    #[arg(long, default_value = "docs")]
    docs: PathBuf,
    /// Folder of real recordings with `<file>.truth.json` label maps.
    #[arg(long, default_value = "../shared/data")]
    data: PathBuf,
}

/// The arguments of `fill-bench`.
#[derive(Args, Debug)]
pub(crate) struct FillBenchArgs {
    /// Folder of the documents.
    #[arg(long, default_value = "docs")]
    docs: PathBuf,
    /// Folder of real recordings with `<file>.truth.json` label maps.
    #[arg(long, default_value = "../shared/data")]
    data: PathBuf,
}

impl FillBenchArgs {
    /// `fbm fill-bench`.
    pub(crate) fn run(&self) -> Result<()> {
        fbm::study::fill::fill_bench(&self.docs, &self.data)?;
        eprintln!("wrote {}", self.docs.join("fill.md").display());
        Ok(())
    }
}

/// The arguments of `artefact-bench`.
#[derive(Args, Debug)]
pub(crate) struct ArtefactBenchArgs {
    /// Folder of the documents.
    #[arg(long, default_value = "docs")]
    docs: PathBuf,
    /// Folder of real recordings with `<file>.truth.json` label maps.
    #[arg(long, default_value = "../shared/data")]
    data: PathBuf,
    /// The artefact threshold (fbm fill --artefact-k).
    #[arg(long, default_value_t = fbm::apply::artefacts::K)]
    k: f32,
}

impl ArtefactBenchArgs {
    /// `fbm artefact-bench`.
    pub(crate) fn run(&self) -> Result<()> {
        fbm::study::artefacts::artefact_bench(&self.docs, &self.data, self.k)?;
        eprintln!("wrote {}", self.docs.join("artefacts.md").display());
        Ok(())
    }
}

/// The arguments of `label-bench`.
#[derive(Args, Debug)]
pub(crate) struct LabelBenchArgs {
    /// Folder of the documents.
    #[arg(long, default_value = "docs")]
    docs: PathBuf,
    /// Folder of the shared recordings.
    #[arg(long, default_value = "../shared/data")]
    data: PathBuf,
}

impl LabelBenchArgs {
    /// `fbm label-bench`.
    pub(crate) fn run(&self) -> Result<()> {
        fbm::study::label::label_bench(&self.docs, &self.data)?;
        eprintln!("wrote {}", self.docs.join("label.md").display());
        Ok(())
    }
}

/// The arguments of `robustness`.
#[derive(Args, Debug)]
pub(crate) struct RobustnessArgs {
    /// Folder of the documents.
    #[arg(long, default_value = "docs")]
    docs: PathBuf,
    /// Generated subjects per case.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..=20))]
    seeds: u64,
}

impl RobustnessArgs {
    /// `fbm robustness`.
    pub(crate) fn run(&self) -> Result<()> {
        fbm::study::robustness::robustness(&self.docs, self.seeds)?;
        eprintln!("wrote {}", self.docs.join("robustness.md").display());
        Ok(())
    }
}

impl ApplicationsArgs {
    /// `fbm applications`.
    pub(crate) fn run(&self) -> Result<()> {
        fbm::study::applications::applications(&self.docs, &self.data)?;
        eprintln!("wrote {}", self.docs.join("applications.md").display());
        Ok(())
    }
}

impl SuiteArgs {
    /// `fbm eval-suite`.
    pub(crate) fn run(&self) -> Result<()> {
        fbm::study::suite::eval_suite(&self.docs, &self.data)?;
        eprintln!(
            "wrote {} and {}",
            self.docs.join("EVALUATION.md").display(),
            self.docs.join("evaluation.svg").display()
        );
        Ok(())
    }
}

impl SweepArgs {
    /// `fbm sweep`.
    pub(crate) fn run(&self) -> Result<()> {
        fbm::study::sweep::sweep(&self.docs, &self.data, self.frames, self.seeds)?;
        eprintln!(
            "wrote {} and {}",
            self.docs.join("accuracy.md").display(),
            self.docs.join("streaming.md").display()
        );
        Ok(())
    }
}
