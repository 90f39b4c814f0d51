//! Ground truth: which markers ride on which segment and how the segments connect, as the
//! generator writes it for its rigs and as label maps (`<file>.truth.json`) state it for
//! real recordings.

use crate::error::{Context, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A joint's ground truth.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointTruth {
    /// Parent segment.
    pub parent: String,
    /// Joint centre per frame (mm, in the recording's axes).
    pub trajectory: Vec<[f32; 3]>,
}

/// Ground truth of a recording, the format of `--truth` files.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Truth {
    /// Segment name → marker labels.
    pub segments: BTreeMap<String, Vec<String>>,
    /// Child segment → parent segment.
    pub parents: BTreeMap<String, String>,
    /// Labels not to score (markers at joints, props).
    #[serde(default)]
    pub ignore: Vec<String>,
    /// Child segment → its joint with the parent.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub joints: BTreeMap<String, JointTruth>,
}

/// Recordings under `dir` that have a `<file>.truth.json` label map beside them, sorted.
pub fn labelled_recordings(dir: &Path) -> Vec<(PathBuf, PathBuf)> {
    crate::study::batch::recordings(dir)
        .into_iter()
        .map(|r| {
            let truth = PathBuf::from(format!("{}.truth.json", r.display()));
            (r, truth)
        })
        .filter(|(_, t)| t.exists())
        .collect()
}

/// Label maps kept in the repository (`truths`, e.g. `docs/truth`) for recordings of the
/// shared data folder: `<truths>/<path under data>.truth.json` with its recording under
/// `data`, sorted; a map whose recording is absent is left out.
pub fn kept_label_maps(truths: &Path, data: &Path) -> Vec<(PathBuf, PathBuf)> {
    label_maps_under(truths)
        .into_iter()
        .filter_map(|t| {
            let rel = t.strip_prefix(truths).ok()?.to_string_lossy().into_owned();
            let rec = data.join(rel.strip_suffix(".truth.json")?);
            rec.exists().then_some((rec, t))
        })
        .collect()
}

/// Every `*.truth.json` under `dir` (recursively), sorted.
pub fn label_maps_under(dir: &Path) -> Vec<PathBuf> {
    crate::study::batch::files_under(dir, |p| p.to_string_lossy().ends_with(".truth.json"))
}

/// Recordings of one subject to be pooled, as `<truths>/pooled.json` lists them.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct PooledGroup {
    /// What the group is.
    pub name: String,
    /// Its label map: under the truths folder, else under the data folder.
    pub truth: String,
    /// Its recordings, under the data folder, in pooling order.
    pub files: Vec<String>,
}

/// The pooled groups of `<truths>/pooled.json` (none without the file).
pub fn pooled_groups(truths: &Path) -> Result<Vec<PooledGroup>> {
    let path = truths.join("pooled.json");
    if !path.exists() {
        return Ok(Vec::new());
    }
    read_json(
        &path,
        "the pooled groups",
        "a list of pooled groups (name, truth, files)",
    )
}

/// Reads a truth file.
pub fn read_truth(path: &Path) -> Result<Truth> {
    read_json(
        path,
        "the truth file",
        "a truth JSON (segments, parents, ignore)",
    )
}

/// `path` as JSON of `T`; the errors name the file, what it is and the shape expected.
fn read_json<T: serde::de::DeserializeOwned>(path: &Path, what: &str, shape: &str) -> Result<T> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read {what}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("{}: not {shape}", path.display()))
}
