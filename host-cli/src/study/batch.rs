//! `fbm batch`: every recording in a folder, one summary row each, files spread over all cores.

use crate::infer::document::to_json;
use crate::infer::pipeline::infer;
use crate::infer::settings::Settings;
use crate::study::eval::score;
use crate::study::truth::read_truth;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Extensions `fbm` reads.
pub const EXTENSIONS: [&str; 4] = ["c3d", "trc", "csv", "tsv"];

/// Recordings under `dir` (recursively), sorted.
pub fn recordings(dir: &Path) -> Vec<PathBuf> {
    files_under(dir, |p| {
        p.extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
    })
}

/// Files under `dir` (recursively) that `keep` accepts, sorted.
pub fn files_under(dir: &Path, keep: impl Fn(&Path) -> bool) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for p in entries.flatten().map(|e| e.path()) {
            if p.is_dir() {
                stack.push(p);
            } else if keep(&p) {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// One summary row: every measured cell empty where the recording failed.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Row {
    /// File, relative to the folder.
    pub file: String,
    /// Markers in the recording.
    pub markers: Option<usize>,
    /// Frames.
    pub frames: Option<usize>,
    /// Frame rate (Hz).
    pub rate: Option<f32>,
    /// Segments found.
    pub segments: Option<usize>,
    /// Tree edges (segments with a parent).
    pub edges: Option<usize>,
    /// T_R (mm, 4 digits).
    pub t_r: Option<f64>,
    /// T_C (mm, 4 digits).
    pub t_c: Option<f64>,
    /// Warnings.
    pub warnings: Option<usize>,
    /// ARI against `<file>.truth.json`, when present (4 digits).
    pub ari: Option<f64>,
    /// True tree edges found, as `found/total`, when a truth is present.
    pub true_edges: Option<String>,
    /// ARI with markers on a joint axis counted right on either side
    /// ([`crate::study::eval::tolerant_ari`]).
    pub ari_tolerant: Option<f64>,
    /// Markers on a joint axis by the truth ([`crate::study::eval::axis_markers`]).
    pub axis_markers: Option<usize>,
    /// Edges across a branching segment ([`crate::study::eval::Score::crossings`]), `child-parent` joined by spaces.
    pub crossings: Option<String>,
    /// Why inference failed, if it did.
    pub error: String,
}

/// `x` rounded to 4 decimals (what a summary table needs; the model files keep every digit).
fn round4(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}

/// What every recording of a batch is read with: the marker and frame selection, whether a
/// damaged file is refused, and where each model goes (if anywhere).
#[derive(Clone, Debug, Default)]
pub struct Reading {
    /// `--markers`, `--exclude`, `--frames`, `--strict`, `--keep-spikes`.
    pub input: crate::prepare::Input,
    /// `--models DIR`.
    pub models: Option<PathBuf>,
}

fn row(dir: &Path, path: &Path, settings: &Settings, reading: &Reading) -> Row {
    let file = path.strip_prefix(dir).unwrap_or(path).display().to_string();
    let mut r = Row {
        file,
        ..Row::default()
    };
    let result = (|| -> crate::error::Result<()> {
        let fail = |e: crate::error::Error| crate::err!("{}: {e:#}", path.display());
        let rec = reading.input.load_with(path, crate::progress::QUIET)?;
        let p = settings.params(&rec).map_err(fail)?;
        let out = infer(&rec, &p, settings.mode).map_err(fail)?;
        let mut json = to_json(&out.model, &rec, &r.file, &p, settings.mode);
        crate::infer::keypoints::warn(&mut json, &out.model, &out.ranges);
        (r.markers, r.frames, r.rate) = (Some(rec.markers()), Some(rec.frames()), Some(rec.rate));
        r.segments = Some(json.segments.len());
        r.edges = Some(json.segments.iter().filter(|s| s.parent.is_some()).count());
        r.t_r = Some(round4(json.thresholds.range_e as f64));
        r.t_c = Some(round4(json.thresholds.range_c as f64));
        r.warnings = Some(json.warnings.len());
        let truth = PathBuf::from(format!("{}.truth.json", path.display()));
        if truth.exists() {
            let truth = read_truth(&truth)?;
            let s = score(&json, &truth);
            let axis = crate::study::eval::axis_markers(&json, &truth, &out.ranges);
            r.ari_tolerant = Some(round4(crate::study::eval::tolerant_ari(
                &json, &truth, &axis,
            )));
            r.axis_markers = Some(axis.len());
            r.ari = Some(round4(s.ari));
            r.true_edges = Some(format!("{}/{}", s.edges_found, s.edges_total));
            let crossing: Vec<String> = s
                .crossings
                .iter()
                .map(|(c, p)| format!("{c}-{p}"))
                .collect();
            r.crossings = Some(crossing.join(" "));
        }
        if let Some(dir) = &reading.models {
            let name = format!("{}.model.json", r.file.replace(['/', '\\'], "__"));
            let bytes = crate::infer::run::json_bytes(&json)?;
            crate::formats::write_atomic(&dir.join(name), &bytes)?;
        }
        Ok(())
    })();
    if let Err(e) = result {
        r = Row {
            file: r.file,
            error: format!("{e:#}"),
            ..Row::default()
        };
    }
    r
}

/// Runs every recording under `dir`; rows in file order. With `models`, each model is
/// written there too (`<file with / as __>.model.json`).
pub fn batch(dir: &Path, settings: &Settings, reading: &Reading) -> Vec<Row> {
    recordings(dir)
        .par_iter()
        .map(|p| row(dir, p, settings, reading))
        .collect()
}

/// The rows as CSV text.
pub fn csv_text(rows: &[Row]) -> crate::error::Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)?;
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}
