//! `fbm batch`: every recording in a folder, one summary row each, files spread over all cores.

use crate::formats::read_recording;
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
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for p in entries.flatten().map(|e| e.path()) {
            let ext = p
                .extension()
                .and_then(|e| e.to_str())
                .map(str::to_ascii_lowercase);
            if p.is_dir() {
                stack.push(p);
            } else if ext.is_some_and(|e| EXTENSIONS.contains(&e.as_str())) {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// One summary row.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Row {
    /// File, relative to the folder.
    pub file: String,
    /// Markers used by inference.
    pub markers: usize,
    /// Frames.
    pub frames: usize,
    /// Frame rate.
    pub rate: f32,
    /// Segments found.
    pub segments: usize,
    /// T_R (mm).
    pub t_r: f32,
    /// T_C (mm).
    pub t_c: f32,
    /// Warnings.
    pub warnings: usize,
    /// ARI against `<file>.truth.json`, when present.
    pub ari: Option<f64>,
    /// Why inference failed, if it did.
    pub error: String,
}

fn row(dir: &Path, path: &Path, settings: &Settings) -> Row {
    let file = path.strip_prefix(dir).unwrap_or(path).display().to_string();
    let mut r = Row {
        file,
        markers: 0,
        frames: 0,
        rate: 0.0,
        segments: 0,
        t_r: 0.0,
        t_c: 0.0,
        warnings: 0,
        ari: None,
        error: String::new(),
    };
    let result = (|| -> anyhow::Result<()> {
        let rec = read_recording(path)?;
        (r.markers, r.frames, r.rate) = (rec.markers(), rec.frames(), rec.rate);
        let fail = |e: anyhow::Error| anyhow::anyhow!("{}: {e:#}", path.display());
        let p = settings.params(&rec).map_err(fail)?;
        let out = infer(&rec, &p, settings.mode).map_err(fail)?;
        let json = to_json(&out.model, &rec, &r.file, &p, settings.mode);
        (r.segments, r.t_r, r.t_c, r.warnings) = (
            json.segments.len(),
            json.thresholds.range_e,
            json.thresholds.range_c,
            json.warnings.len(),
        );
        let truth = PathBuf::from(format!("{}.truth.json", path.display()));
        if truth.exists() {
            r.ari = Some(score(&json, &read_truth(&truth)?).ari);
        }
        Ok(())
    })();
    if let Err(e) = result {
        r.error = format!("{e:#}");
    }
    r
}

/// Runs every recording under `dir`; rows in file order.
pub fn batch(dir: &Path, settings: &Settings) -> Vec<Row> {
    recordings(dir)
        .par_iter()
        .map(|p| row(dir, p, settings))
        .collect()
}

/// The rows as CSV text.
pub fn csv_text(rows: &[Row]) -> anyhow::Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)?;
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}
