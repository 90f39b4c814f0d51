//! Ground truth: which markers ride on which segment and how the segments connect, as the
//! generator writes it for its rigs and as label maps (`<file>.truth.json`) state it for
//! real recordings.

use anyhow::{Context, Result};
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

/// Reads a truth file.
pub fn read_truth(path: &Path) -> Result<Truth> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the truth file", path.display()))?;
    serde_json::from_str(&text).with_context(|| {
        format!(
            "{}: not a truth JSON (segments, parents, ignore)",
            path.display()
        )
    })
}
