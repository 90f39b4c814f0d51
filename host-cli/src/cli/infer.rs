//! `fbm infer`, `fbm replay` and `fbm check`: a recording's model, exact or streamed, written
//! or compared with an expected one.

use super::args::{Parameters, SelectArgs};
use super::output::{
    check_output, emit, emit_beside, is_stdout, json_bytes, parse_picture, progress, write_output,
    write_picture, Format, Inferred, PicturePath,
};
use anyhow::{bail, Context, Result};
use clap::Args;
use fbm::infer::run;
use fbm::infer::settings::Settings;
use fbm::prepare::stream::Streamed;
use fbm::recording::Recording;
use fbm::report::tree::tree_text;
use std::path::{Path, PathBuf};

/// The arguments of `infer` and `replay`.
#[derive(Args, Debug)]
pub(crate) struct InferArgs {
    /// Recording (.c3d, .trc, .csv/.tsv); several of one subject are pooled (markers matched
    /// by label, frames in order), so a range-of-motion trial separates what a walk merges.
    #[arg(required = true, num_args = 1..)]
    pub(crate) files: Vec<PathBuf>,
    #[command(flatten)]
    pub(crate) select: SelectArgs,
    /// Write the fbm-model/1 JSON here (`-`: to stdout, the tree then goes to stderr).
    #[arg(short, long, help_heading = "Output")]
    pub(crate) output: Option<PathBuf>,
    /// Write a picture: FILE.svg the skeleton over the steady pose, FILE.html a report with
    /// the tree, the skeleton and the relationship classes (histograms, mixture, thresholds).
    #[arg(long, value_parser = parse_picture, help_heading = "Output")]
    pub(crate) picture: Option<PicturePath>,
    /// `json`: the model on stdout (as `-o -`; the tree goes to stderr), besides any `-o` file.
    #[arg(long, value_enum, default_value = "text", help_heading = "Output")]
    pub(crate) format: Format,
    /// Write the fbm-subject/1 document here: what `fbm label` needs to label this subject's
    /// other trials (every pair's distance range, each segment's shape, each marker's rigid
    /// pattern). Give labelled trials; several are pooled.
    #[arg(long, help_heading = "Output")]
    pub(crate) subject: Option<PathBuf>,
    #[command(flatten)]
    pub(crate) params: Parameters,
}

/// The arguments of `check`.
#[derive(Args, Debug)]
pub(crate) struct CheckArgs {
    /// Recording (.c3d, .trc, .csv/.tsv); several are pooled as `fbm infer` pools them, so a
    /// pooled model can be checked.
    #[arg(required = true, num_args = 1..)]
    pub(crate) files: Vec<PathBuf>,
    #[command(flatten)]
    pub(crate) select: SelectArgs,
    #[command(flatten)]
    pub(crate) params: Parameters,
    /// Expected fbm-model/1 JSON.
    #[arg(long)]
    pub(crate) expected: PathBuf,
    /// Compare against the frame-by-frame replay (as `fbm replay`).
    #[arg(long)]
    pub(crate) replay: bool,
    /// Numbers within this relative difference count as equal (0: exact, as golden files).
    #[arg(long, default_value_t = 0.0)]
    pub(crate) tolerance: f64,
    /// `json`: `{file, expected, matches, differences}` on stdout (the exit code as ever).
    #[arg(long, value_enum, default_value = "text", help_heading = "Output")]
    pub(crate) format: Format,
}

/// Differences shown at most.
const SHOWN: usize = 40;

impl InferArgs {
    /// `fbm infer`.
    pub(crate) fn infer(&self, quiet: bool) -> Result<()> {
        self.check_outputs()?;
        let settings = self.params.settings()?;
        let rec = self.select.load_all(&self.files, &settings, quiet)?;
        let got = infer(&self.files, &rec, &settings, quiet)?;
        self.write(&got, &rec)
    }

    /// `fbm replay`: always the streaming engine, frame by frame.
    pub(crate) fn replay(&self, quiet: bool) -> Result<()> {
        if self.params.flags.streaming {
            bail!("--streaming is what replay always does; it is a choice of fbm infer");
        }
        self.check_outputs()?;
        let settings = self.params.settings()?;
        // One C3D file without a picture is read frame by frame, never whole.
        if let ([file], None) = (&self.files[..], &self.picture) {
            if let Some(mut s) = Streamed::open(file, &self.select.input())? {
                let got =
                    run::replay_streamed(file, &mut s, &settings, |what| progress(quiet, what))?;
                return self.write(&got, &s.header);
            }
        }
        let rec = self.select.load_all(&self.files, &settings, quiet)?;
        let got = run::replay(&self.files, &rec, &settings)?;
        self.write(&got, &rec)
    }

    fn check_outputs(&self) -> Result<()> {
        for p in self
            .output
            .iter()
            .chain(self.picture.iter().map(|p| &p.path))
            .chain(self.subject.iter())
        {
            check_output(p, &self.files)?;
        }
        Ok(())
    }

    /// Writes the outputs asked for and prints the tree.
    fn write(&self, got: &Inferred, rec: &Recording) -> Result<()> {
        let bytes = json_bytes(&got.model)?;
        if let Some(o) = &self.output {
            write_output(o, &bytes)?;
        }
        if let Some(p) = &self.picture {
            write_picture(p, got, rec)?;
        }
        if let Some(p) = &self.subject {
            let files: Vec<String> = self.files.iter().map(|f| f.display().to_string()).collect();
            let subject = fbm::infer::subject::Subject::learn(rec, &got.model, &files)?;
            write_output(p, &json_bytes(&subject)?)?;
        }
        let json = self.format == Format::Json;
        if json && !self.output.as_deref().is_some_and(is_stdout) {
            write_output(Path::new("-"), &bytes)?;
        }
        let piped = json || self.output.as_deref().is_some_and(is_stdout);
        emit_beside(&tree_text(&got.model), piped);
        Ok(())
    }
}

impl CheckArgs {
    /// `fbm check`: non-zero exit and the differing fields when the model changed.
    pub(crate) fn run(&self, quiet: bool) -> Result<()> {
        let settings = self.params.settings()?;
        let want = read_json(&self.expected)?;
        let rec = self.select.load_all(&self.files, &settings, quiet)?;
        let files = &self.files;
        let model = if self.replay {
            run::replay(files, &rec, &settings)?.model
        } else {
            infer(files, &rec, &settings, quiet)?.model
        };
        let name = run::shown(files);
        // Through text, as the golden file was: f32 values compare by their printed form.
        let got: serde_json::Value = serde_json::from_slice(&json_bytes(&model)?)?;
        let diff = fbm::infer::check::differences(&want, &got, SHOWN, self.tolerance);
        if self.format == Format::Json {
            let v = serde_json::json!({
                "file": name,
                "expected": self.expected.display().to_string(),
                "matches": diff.is_empty(),
                "differences": diff,
            });
            emit(&String::from_utf8(json_bytes(&v)?)?);
            if !diff.is_empty() {
                bail!(
                    "{}: the model differs from {}",
                    name,
                    self.expected.display()
                );
            }
            return Ok(());
        }
        if !diff.is_empty() {
            bail!(
                "{}: the model differs from {} in {}{} places:\n  {}\nIf the change is intended, write the expected model again (fbm infer FILE -o EXPECTED, with the same parameters) and review the difference.",
                name,
                self.expected.display(),
                diff.len(),
                if diff.len() >= SHOWN { "+" } else { "" },
                diff.join("\n  ")
            );
        }
        emit(&format!("{}: matches {}\n", name, self.expected.display()));
        Ok(())
    }
}

fn read_json(path: &Path) -> Result<serde_json::Value> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the expected model", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("{}: not JSON", path.display()))
}

/// Runs inference in the settings' mode and returns the model document.
pub(crate) fn infer<P: AsRef<Path>>(
    files: &[P],
    rec: &Recording,
    settings: &Settings,
    quiet: bool,
) -> Result<Inferred> {
    Ok(fbm::infer::run::infer(
        files,
        rec,
        settings,
        &progress(quiet, "ranges"),
    )?)
}
