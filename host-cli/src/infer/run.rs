//! One inference as every front end runs it (the `fbm` command, the Python package): the
//! settings' mode on a recording, the `fbm-model/1` document and the ranges it was built on,
//! and the document's bytes as every model file is written.

use super::document::{document, ModelJson};
use super::pipeline;
use super::settings::Settings;
use crate::error::{Context, Result};
use crate::progress::Progress;
use crate::recording::Recording;
use fbm_nostd::ranges::PairRanges;
use std::path::Path;

/// A model document and the ranges it was built on.
pub struct Inferred {
    /// The `fbm-model/1` document.
    pub model: ModelJson,
    /// Every pair's ranges, in the core's pair order.
    pub ranges: Vec<PairRanges>,
}

/// Runs inference on `rec` (read from `files`, pooled when several) in the settings' mode,
/// progress on `bar`: the document `fbm infer` writes.
pub fn infer<P: AsRef<Path>>(
    files: &[P],
    rec: &Recording,
    settings: &Settings,
    bar: &dyn Progress,
) -> Result<Inferred> {
    let p = settings.params(rec)?;
    let out = pipeline::infer_with(rec, &p, settings.mode, bar)
        .with_context(|| format!("{}: inference failed", shown(files)))?;
    let mut model = document(files, &out.model, rec, &p, settings.mode);
    // Joint centres instead of markers: said first where the model is read (the tree, the
    // file). Not in replay's document, which a device's (without the ranges) must equal.
    super::keypoints::warn(&mut model, &out.model, &out.ranges);
    Ok(Inferred {
        model,
        ranges: out.ranges,
    })
}

/// The files as a message names them.
pub fn shown<P: AsRef<Path>>(files: &[P]) -> String {
    let names: Vec<String> = files
        .iter()
        .map(|f| f.as_ref().display().to_string())
        .collect();
    names.join(" + ")
}

/// Pretty JSON with a final newline, as every model file is written.
pub fn json_bytes<T: serde::Serialize>(v: &T) -> Result<Vec<u8>> {
    let mut b = serde_json::to_vec_pretty(v)?;
    b.push(b'\n');
    Ok(b)
}
