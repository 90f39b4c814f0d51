//! One inference as every front end runs it (the `fbm` command, the Python package): the
//! settings' mode on a recording or the device's frame-by-frame replay of it, the `fbm-model/1` document and the ranges it was built on,
//! and the document's bytes as every model file is written.

use super::document::{document, document_fitted, ModelJson};
use super::pipeline;
use super::settings::{Mode, Settings};
use crate::apply::joints::{self, Nearest};
use crate::error::{Context, Result};
use crate::prepare::stream::Streamed;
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

/// Replays the recording through the engine frame by frame, as a device does: the model a
/// device must equal, byte for byte (what `fbm replay` writes).
pub fn replay<P: AsRef<Path>>(
    files: &[P],
    rec: &Recording,
    settings: &Settings,
) -> Result<Inferred> {
    let p = settings.params(rec)?;
    let mut out =
        pipeline::replay(rec, &p).with_context(|| format!("{}: inference failed", shown(files)))?;
    super::linkage::retree(&mut out.model, &out.ranges, &p, rec)?;
    Ok(Inferred {
        model: document(files, &out.model, rec, &p, Mode::Streaming),
        ranges: out.ranges,
    })
}

/// [`replay`] of a recording streamed from its file: the engine pass, the steady pose, then
/// the joint passes, each reading the file again; the same document, byte for byte.
/// `progress` gives the progress of each of these phases by name.
pub fn replay_streamed<B: Progress>(
    file: &Path,
    s: &mut Streamed,
    settings: &Settings,
    progress: impl Fn(&str) -> B,
) -> Result<Inferred> {
    let p = settings.params(&s.header)?;
    let bar = progress("replaying");
    bar.start(s.frames() as u64);
    let mut out = pipeline::replay_with(s.header.markers(), &p, |f| {
        s.walk(|frame| {
            bar.advance(1);
            f(frame)
        })
    })
    .with_context(|| format!("{}: inference failed", file.display()))?;
    bar.finish();
    // The steady pose and the joint passes: more readings of the file.
    let bar = progress("joint centres");
    let passes = 1 + fbm_nostd::skeleton::PASSES + fbm_nostd::linkage::PASSES;
    bar.start(passes as u64 * s.frames() as u64);
    let mut nearest = Nearest::new(out.model.steady_frame as usize, s.header.markers());
    s.walk(|frame| {
        bar.advance(1);
        nearest.push(frame);
        Ok(())
    })?;
    let reference = nearest.pose();
    super::linkage::retree_with(&mut out.model, &out.ranges, &p, &reference, |f| {
        s.walk(|frame| {
            bar.advance(1);
            f(frame)
        })
    })?;
    let fitted = joints::fit_with(&out.model, &reference, joints::MODEL_METHOD, |f| {
        s.walk(|frame| {
            bar.advance(1);
            f(frame)
        })
    });
    bar.finish();
    let name = file
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("recording");
    Ok(Inferred {
        model: document_fitted(
            &out.model,
            &s.header,
            name,
            &p,
            Mode::Streaming,
            Some(fitted),
        ),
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
