//! How the commands write: progress bars on a terminal, text to stdout, JSON and pictures to
//! files (atomically), each output path checked before any work starts.

use anyhow::{bail, Result};
use fbm::formats::write_atomic;
use fbm::recording::Recording;
use fbm::report::picture;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};

/// `--format` of the commands that print a result: text for a person, JSON for a pipeline
/// (stdout then carries only the JSON document).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Format {
    /// Readable text.
    Text,
    /// JSON.
    Json,
}

/// A terminal progress bar (indicatif) as the library's [`fbm::progress::Progress`].
pub(crate) struct Bar(ProgressBar);

impl std::ops::Deref for Bar {
    type Target = ProgressBar;
    fn deref(&self) -> &ProgressBar {
        &self.0
    }
}

impl fbm::progress::Progress for Bar {
    fn start(&self, total: u64) {
        self.0.set_length(total);
    }
    fn reach(&self, done: u64) {
        self.0.set_position(done);
    }
    fn advance(&self, n: u64) {
        self.0.inc(n);
    }
    fn finish(&self) {
        self.0.finish_and_clear();
    }
}

/// A progress bar on stderr: drawn only on a terminal and without `--quiet`.
pub(crate) fn progress(quiet: bool, what: &str) -> Bar {
    if quiet {
        return Bar(ProgressBar::hidden());
    }
    let bar = ProgressBar::new(0);
    let style = ProgressStyle::with_template("{msg} [{bar:40}] {percent:>3} % ({eta} left)")
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ");
    bar.set_style(style);
    bar.set_message(what.to_string());
    Bar(bar)
}

/// Writes to stdout; a closed pipe (`fbm … | head`) ends the output quietly.
pub(crate) fn emit(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}

pub(crate) use fbm::infer::run::{json_bytes, Inferred};

/// What a picture path asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum PictureKind {
    /// `.svg`: the skeleton over the steady pose.
    Skeleton,
    /// `.html`: the report with every picture.
    Report,
}

/// A `--picture` path, its kind known from the extension while the arguments are parsed.
#[derive(Clone, Debug)]
pub(crate) struct PicturePath {
    pub(crate) path: PathBuf,
    pub(crate) kind: PictureKind,
}

/// Clap's parser of `--picture`: `.svg` or `.html`, refused before any file is read.
pub(crate) fn parse_picture(s: &str) -> Result<PicturePath, String> {
    let path = PathBuf::from(s);
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    let kind = match ext.to_ascii_lowercase().as_str() {
        "svg" => PictureKind::Skeleton,
        "html" | "htm" => PictureKind::Report,
        _ => {
            return Err(format!(
                "unknown picture format `.{ext}`; use .svg (the skeleton) or .html (the report)"
            ))
        }
    };
    Ok(PicturePath { path, kind })
}

/// Writes the picture `p` of a model.
pub(crate) fn write_picture(p: &PicturePath, got: &Inferred, rec: &Recording) -> Result<()> {
    let text = match p.kind {
        PictureKind::Skeleton => fbm::report::render::skeleton_svg(&got.model, rec),
        PictureKind::Report => picture::report_html(&got.model, rec, &got.ranges),
    };
    Ok(write_atomic(&p.path, text.as_bytes())?)
}

/// Whether `path` is `-`: the document goes to stdout (and the readable text to stderr).
pub(crate) fn is_stdout(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// Writes a document to `path` atomically, or to stdout for `-`.
pub(crate) fn write_output(path: &Path, bytes: &[u8]) -> Result<()> {
    if is_stdout(path) {
        use std::io::Write;
        let mut out = std::io::stdout().lock();
        let _ = out.write_all(bytes).and_then(|()| out.flush());
        return Ok(());
    }
    Ok(write_atomic(path, bytes)?)
}

/// Readable text: to stdout, or to stderr when stdout carries the document (`-o -`).
pub(crate) fn emit_beside(text: &str, document_on_stdout: bool) {
    if document_on_stdout {
        eprint!("{text}");
    } else {
        emit(text);
    }
}

/// Refuses an output path that is a folder or lies under a file, before any work.
pub(crate) fn check_output<P: AsRef<Path>>(path: &Path, inputs: &[P]) -> Result<()> {
    if is_stdout(path) {
        return Ok(());
    }
    // Writing over a file this command reads (the recording, a model) would destroy it.
    if let Ok(out) = path.canonicalize() {
        if let Some(i) = inputs
            .iter()
            .find(|i| i.as_ref().canonicalize().is_ok_and(|i| i == out))
        {
            bail!(
                "{}: is the input {}; give another name for the output",
                path.display(),
                i.as_ref().display()
            );
        }
    }
    if path.is_dir() {
        bail!(
            "{}: is a folder; give a file name for the output",
            path.display()
        );
    }
    // The nearest existing ancestor must be a folder (the rest is created when writing).
    if let Some(a) = path.ancestors().skip(1).find(|a| a.exists()) {
        if !a.is_dir() {
            bail!(
                "{}: cannot write there, {} is a file, not a folder",
                path.display(),
                a.display()
            );
        }
    }
    Ok(())
}

/// The checks of a command that writes a recording to `output` and a report to `report`:
/// a known format (or `-`), not both to stdout, neither over an input. Returns whether the
/// recording goes to stdout.
pub(crate) fn check_recording_outputs<P: AsRef<Path>>(
    output: &Path,
    report: Option<&Path>,
    inputs: &[P],
) -> Result<bool> {
    let piped = is_stdout(output);
    if !piped {
        fbm::formats::output_format(output)?;
    }
    if piped && report.is_some_and(is_stdout) {
        anyhow::bail!(
            "-o - and --report - would both write to stdout; give one of them a file name"
        );
    }
    for p in std::iter::once(output).chain(report) {
        check_output(p, inputs)?;
    }
    Ok(piped)
}

/// Writes `rec` (read from `input`) to `output` (by its extension, a C3D over a C3D input:
/// [`fbm::formats::render_recording_over`]; `-`: TRC named `name` on stdout), then `report`
/// as JSON where asked; returns whether anything went to stdout.
pub(crate) fn write_recording_and_report<T: serde::Serialize>(
    rec: &Recording,
    input: &Path,
    output: &Path,
    name: &str,
    report: Option<(&Path, &T)>,
) -> Result<bool> {
    let piped = is_stdout(output);
    let bytes = if piped {
        fbm::formats::trc::render(rec, name).into_bytes()
    } else {
        let (bytes, note) = fbm::formats::render_recording_over(rec, output, input)?;
        note.into_iter().for_each(|n| eprintln!("{n}"));
        bytes
    };
    write_output(output, &bytes)?;
    if let Some((path, r)) = report {
        write_output(path, &json_bytes(r)?)?;
    }
    Ok(piped || report.is_some_and(|(p, _)| is_stdout(p)))
}
