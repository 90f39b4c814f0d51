//! The `fbm-model/1` JSON file (DESIGN §9).
//!
//! Field names are a contract: tools read them. They change only with the format string.

use super::settings::{Mode, Settings};
use crate::apply::joints::{self, JointJson};
use crate::infer::pipeline::HostModel;
use crate::recording::{Contradiction, Recording};
use fbm_nostd::model::{MarkerStatus, Measure, Warning};
use fbm_nostd::params::{Domain, Params, Segmentation};
use fbm_nostd::threshold::Relationship;
use serde::{Deserialize, Serialize};

/// Format string of this version.
pub const FORMAT: &str = "fbm-model/1";

/// Where the model came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Source {
    /// File name as given.
    pub file: String,
    /// Frames.
    pub frames: u32,
    /// Frame rate (Hz).
    pub rate: f32,
    /// Markers in the file.
    pub markers: usize,
}

/// One measure's GMM.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GmmJson {
    /// Mixing weights (components by ascending mean).
    pub weights: Vec<f32>,
    /// Means in the fitting domain.
    pub means: Vec<f32>,
    /// Standard deviations in the fitting domain.
    pub sds: Vec<f32>,
    /// Crossing of components 1 and 2, mm.
    pub o12: f32,
    /// Middle of a clear empty gap above the first class (mm), when one moved the boundary.
    pub gap: Option<f32>,
    /// Threshold before calibration (mm).
    pub eq9: f32,
    /// Fitting domain.
    pub domain: Domain,
    /// EM iterations run.
    pub iterations: u16,
}

/// Both GMMs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GmmPair {
    /// R^E.
    pub range_e: GmmJson,
    /// R^C.
    pub range_c: GmmJson,
}

/// Thresholds in mm.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThresholdsJson {
    /// T_R.
    pub range_e: f32,
    /// T_C.
    pub range_c: f32,
}

/// Main axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AxisJson {
    /// PC1, pointing to the top of the body.
    pub pc1: [f32; 3],
    /// Up direction used, e.g. `+z`.
    pub up: String,
    /// Up was taken from the data rather than the file's convention.
    pub up_from_data: bool,
    /// Why this up: `--up`, the file's `POINT:Y_SCREEN`, the floor in the data, or the
    /// format's convention.
    pub up_source: String,
    /// The body lies horizontally.
    pub horizontal: bool,
    /// Top marker P0.
    pub top: String,
}

/// One segment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SegmentJson {
    /// Id (cluster order, 0 = top of the body).
    pub id: u16,
    /// Marker labels in TDCB order.
    pub markers: Vec<String>,
    /// Parent id, `null` for the root.
    pub parent: Option<u16>,
    /// Extended (multi-parent) set: labels of parent markers moving with this segment.
    pub extended: Vec<String>,
    /// Joint with the parent (`null` for the root, or with the reason in `warnings`).
    pub joint: Option<JointJson>,
    /// How clearly the segment stands apart from the closest other, 0–1 (`null` for a single
    /// marker): 1 − its markers' typical nearest range ÷ its joining cost to that segment.
    pub confidence: Option<f32>,
    /// Its markers' top average-linkage merge ÷ their typical nearest range (`null` below 3
    /// markers): a measure, not a verdict (it does not tell a merge from soft tissue).
    pub merge_ratio: Option<f32>,
    /// Why the joint is doubtful, when it is ([`joints::doubt`]): it is then no result, and
    /// the skeleton's TRC and BVH leave it out. Absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_doubt: Option<String>,
}

impl ModelJson {
    /// Reads the model document at `path`: [`ModelJson::parse`] of its text.
    pub fn read(path: &std::path::Path) -> crate::error::Result<ModelJson> {
        use crate::error::Context;
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("{}: cannot read the model file", path.display()))?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parses and checks a model document (`name` names it in messages): the one parser of
    /// model files, for `--model`, `--params-from` and Python's `Model.from_json`. Says
    /// which of these is wrong: not JSON, not an fbm model, another format version,
    /// parameters an older fbm wrote, or a model that is not a tree ([`ModelJson::check`]).
    pub fn parse(text: &str, name: &str) -> crate::error::Result<ModelJson> {
        use crate::{bail, err};
        let how = "write one with fbm infer -o";
        let v: serde_json::Value = serde_json::from_str(text)
            .map_err(|e| err!(Format, "{name}: not an fbm model file ({e}); {how}"))?;
        match v.get("format").and_then(|f| f.as_str()) {
            Some(FORMAT) => {}
            Some(f) => bail!(Format, "{name}: format `{f}`, this fbm reads {FORMAT}"),
            None => bail!(
                Format,
                "{name}: not an fbm model file (fbm-model/1 JSON with `format` and `params`); {how}"
            ),
        }
        let params = v.get("params").cloned().unwrap_or_default();
        if Settings::deserialize(params).is_err() {
            bail!(
                Format,
                "{name}: its `params` do not reproduce a model (written by an older fbm?); give the parameters as flags instead"
            );
        }
        let doc: ModelJson = serde_json::from_value(v)
            .map_err(|e| err!(Format, "{name}: not an fbm-model/1 JSON ({e}); {how}"))?;
        doc.check()
            .map_err(|e| err!(Format, "{name}: not a model fbm can use: {e} ({how})"))?;
        Ok(doc)
    }

    /// Whether the document describes a model at all: segment ids in order, one root, parents
    /// among the segments and no cycle, each segment's markers among `markers` and in one
    /// segment only. Says what is wrong (a model file edited by hand, or not fbm's).
    pub fn check(&self) -> Result<(), String> {
        if self.format != FORMAT {
            return Err(format!("format is `{}`, not {FORMAT}", self.format));
        }
        let n = self.segments.len();
        let mut owner: std::collections::HashMap<&str, usize> = Default::default();
        for (i, s) in self.segments.iter().enumerate() {
            if s.id as usize != i {
                return Err(format!(
                    "segment {i} has id {}; ids run 0, 1, … in order",
                    s.id
                ));
            }
            if let Some(p) = s.parent.filter(|&p| p as usize >= n || p as usize == i) {
                return Err(format!(
                    "segment {i} has parent {p}, which is not another segment"
                ));
            }
            for m in &s.markers {
                if !self.markers.contains(m) {
                    return Err(format!(
                        "segment {i} holds {m}, which is not among the markers"
                    ));
                }
                if let Some(j) = owner.insert(m, i) {
                    return Err(format!("marker {m} is in segments {j} and {i}"));
                }
            }
        }
        let roots = self.segments.iter().filter(|s| s.parent.is_none()).count();
        if n > 0 && roots != 1 {
            return Err(format!(
                "{roots} segments have no parent; a tree has one root"
            ));
        }
        for start in 0..n {
            // Following parents from any segment reaches the root in fewer than n steps.
            let mut at = start;
            for _ in 0..n {
                match self.segments[at].parent {
                    Some(p) => at = p as usize,
                    None => break,
                }
            }
            if self.segments[at].parent.is_some() {
                return Err(format!("the parents of segment {start} run in a cycle"));
            }
        }
        Ok(())
    }
}

/// An excluded marker.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Excluded {
    /// Label.
    pub marker: String,
    /// Why.
    pub reason: String,
}

/// The whole file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelJson {
    /// Always [`FORMAT`].
    pub format: String,
    /// Input.
    pub source: Source,
    /// Parameters.
    pub params: Settings,
    /// Labels in file order.
    pub markers: Vec<String>,
    /// Used labels in TDCB order.
    pub order: Vec<String>,
    /// Steady frame (0-based).
    pub steady_frame: u32,
    /// Main axis.
    pub axis: AxisJson,
    /// Thresholds.
    pub thresholds: ThresholdsJson,
    /// GMMs.
    pub gmm: GmmPair,
    /// Segments in cluster order.
    pub segments: Vec<SegmentJson>,
    /// Markers not used.
    pub excluded: Vec<Excluded>,
    /// Warnings, as sentences.
    pub warnings: Vec<String>,
}

fn gmm_json(r: &Relationship) -> GmmJson {
    GmmJson {
        weights: r.gmm.weights.to_vec(),
        means: r.gmm.means.to_vec(),
        sds: r.gmm.sds.to_vec(),
        o12: r.o12,
        gap: r.gap,
        eq9: r.eq9,
        domain: r.domain,
        iterations: r.gmm.iterations,
    }
}

/// A warning of `model` (inferred from `rec` with `p`) as a sentence with labels.
fn warning_text(w: &Warning, model: &HostModel, rec: &Recording, p: &Params) -> String {
    let l = |i: u16| {
        rec.labels
            .get(i as usize)
            .map(String::as_str)
            .unwrap_or("?")
    };
    match *w {
        Warning::LowVisibility { marker } => format!("marker {} excluded: present in too few frames", l(marker)),
        Warning::SingleMarkerSegments { segments } => format!("{segments} segments have a single marker"),
        Warning::HorizontalBody => "the body lies horizontally and no --root-marker was given: the top of the body was taken as the higher end".into(),
        // The warning holds only the axis index; the model holds the signed axis used.
        Warning::UpFromData { .. } => format!(
            "up axis taken from the data ({}), not the file's convention ({}): {}",
            model.axis.up,
            rec.convention_up,
            up_source(model, rec, p)
        ),
        Warning::GmmOverlap { measure } => format!(
            "the first two GMM components of {} overlap: the threshold is uncertain",
            if measure == Measure::Distance { "R^E" } else { "R^C" }
        ),
        Warning::SteadyFrameFilled { markers } => format!("{markers} markers missing in the steady frame were filled from their nearest frame"),
        Warning::UnknownPairs { pairs } => format!("{pairs} marker pairs share fewer than {} samples (min_common) and were treated as unrelated", p.min_common),
        Warning::ExtendedTruncated { segment } => format!("extended set of segment {segment} was truncated"),
        Warning::MayHoldTwo { segment } => format!("segment {segment} may hold two segments"),
    }
}

/// Why the model's up axis is the one it is.
fn up_source(model: &HostModel, rec: &Recording, p: &Params) -> String {
    use fbm_nostd::params::Up;
    let declared = rec
        .declared_up
        .map(|a| format!("; the file's POINT:Y_SCREEN ({a}) was overridden"))
        .unwrap_or_default();
    match p.up {
        Up::Fixed(_) => "given (--up)".into(),
        Up::Auto if model.axis.up_from_data => {
            format!("the floor: the lowest marker is clearly steadiest along it, and changes (feet, not a fixed object){declared}{}", set_aside(rec))
        }
        Up::Auto if rec.declared_up.is_some() => "the file's POINT:Y_SCREEN".into(),
        Up::Auto => format!(
            "the format's convention ({} up){}",
            rec.convention_up,
            set_aside(rec)
        ),
    }
}

/// The note on a file's POINT:Y_SCREEN that its frames contradicted, if it has one.
fn set_aside(rec: &Recording) -> String {
    match rec.declared_up_set_aside {
        Some((a, Contradiction::Flat)) => format!(
            "; the file's POINT:Y_SCREEN ({}) was set aside: it would lay the body flat (the body's extent in each frame is over twice as large along the format's {} as along {}, and its lowest marker is steadier along {})",
            a,
            rec.convention_up,
            a,
            rec.convention_up
        ),
        Some((a, Contradiction::UpsideDown)) => format!(
            "; the file's POINT:Y_SCREEN ({a}) was set aside: it would turn the body upside down (the markers at its top end are steadier than those at its bottom end: the floor is there)"
        ),
        None => String::new(),
    }
}

/// The labels of segment `g`'s markers, space-separated.
fn segment_names(model: &HostModel, labels: &[String], g: u16) -> String {
    let names: Vec<&str> = model
        .members(g)
        .map(|i| labels.get(i as usize).map_or("?", String::as_str))
        .collect();
    names.join(" ")
}

/// One sentence naming all segments of a single marker (one line each would bury the rest), with
/// a hint when they are most of the body: the thresholds are then likely too strict.
fn single_marker_warning(
    model: &HostModel,
    labels: &[String],
    segmentation: Segmentation,
) -> Option<String> {
    let ids: Vec<u16> = (0..model.segments.len() as u16)
        .filter(|&g| model.segments[g as usize].size == 1)
        .collect();
    let named: Vec<String> = ids
        .iter()
        .map(|&g| {
            let l = model.members(g).next().and_then(|i| labels.get(i as usize));
            format!("{g} ({})", l.map_or("?", String::as_str))
        })
        .collect();
    let mut text = match named.len() {
        0 => return None,
        1 => format!("segment {} has a single marker", named[0]),
        n => format!("{n} segments have a single marker: {}", named.join(", ")),
    };
    if 2 * ids.len() > model.segments.len() {
        text += match segmentation {
            Segmentation::Threshold => {
                "; that is most of the body, so the thresholds are probably too strict for this \
                 recording (soft tissue, little motion): try a larger --t-r, or --s-r above 1"
            }
            Segmentation::Spectral => {
                "; that is most of the body, so the segments were split too finely for this \
                 recording: try a larger --split-ratio (0 turns the split off)"
            }
        };
    }
    Some(text)
}

/// The document of `model`, inferred from the recordings at `files` (pooled when several),
/// named by their file names joined with ` + `.
pub fn document<P: AsRef<std::path::Path>>(
    files: &[P],
    model: &HostModel,
    rec: &Recording,
    p: &Params,
    mode: Mode,
) -> ModelJson {
    let names: Vec<&str> = files
        .iter()
        .map(|f| {
            f.as_ref()
                .file_name()
                .and_then(|n| n.to_str())
                .unwrap_or("recording")
        })
        .collect();
    to_json(model, rec, &names.join(" + "), p, mode)
}

/// Builds the JSON document of a model.
pub fn to_json(
    model: &HostModel,
    rec: &Recording,
    file: &str,
    p: &Params,
    mode: Mode,
) -> ModelJson {
    let fitted = joints::fit(model, rec, joints::MODEL_METHOD);
    document_fitted(model, rec, file, p, mode, Some(fitted))
}

/// [`to_json`] without the joint centres (every `joint` `null`, no joint warnings): what the
/// accuracy studies score, where three more passes over the frames per variant buy nothing.
pub fn segments_json(
    model: &HostModel,
    rec: &Recording,
    file: &str,
    p: &Params,
    mode: Mode,
) -> ModelJson {
    document_fitted(model, rec, file, p, mode, None)
}

/// The document of `model` with the joint centres of `fitted` (`None`: no joints computed):
/// what [`to_json`] writes, where `rec` may hold no samples (a streamed recording, whose
/// skeleton was fitted while its file was read again).
pub fn document_fitted(
    model: &HostModel,
    rec: &Recording,
    file: &str,
    p: &Params,
    mode: Mode,
    fitted: Option<crate::error::Result<Box<joints::HostSkeleton>>>,
) -> ModelJson {
    let labels = &rec.labels;
    let name = |i: u16| labels[i as usize].clone();
    let (mut joints, mut doubts, joint_warnings) = match fitted {
        Some(Ok(sk)) => {
            joints::joints_and_warnings(model, &sk, |g| segment_names(model, labels, g))
        }
        Some(Err(e)) => (
            Vec::new(),
            Vec::new(),
            vec![format!("joint centres not computed: {e}")],
        ),
        None => (Vec::new(), Vec::new(), Vec::new()),
    };
    joints.resize(model.segments.len(), None);
    doubts.resize(model.segments.len(), None);
    let segments = model
        .segments
        .iter()
        .enumerate()
        .map(|(id, s)| SegmentJson {
            id: id as u16,
            markers: model.members(id as u16).map(name).collect(),
            parent: s.parent,
            extended: s.extended.iter().map(|&i| name(i)).collect(),
            joint: joints[id].take(),
            confidence: s.confidence,
            merge_ratio: s.merge_ratio,
            joint_doubt: doubts[id].take(),
        })
        .collect();
    let excluded: Vec<Excluded> = (0..model.markers)
        .filter_map(|k| {
            let reason = match model.status[k] {
                MarkerStatus::Used => return None,
                MarkerStatus::NeverPresent => "never present".to_string(),
                MarkerStatus::LowVisibility { present } => format!(
                    "present in {:.1} % of frames (< {:.0} %)",
                    100.0 * present as f32 / model.frames.max(1) as f32,
                    100.0 * p.min_visibility
                ),
            };
            Some(Excluded {
                marker: labels[k].clone(),
                reason,
            })
        })
        .collect();
    let mut warnings: Vec<String> = model
        .warnings
        .iter()
        .filter(|w| {
            !matches!(
                w,
                Warning::SingleMarkerSegments { .. } | Warning::MayHoldTwo { .. }
            )
        })
        .map(|w| warning_text(w, model, rec, p))
        .collect();
    warnings.extend(single_marker_warning(model, labels, p.segmentation));
    warnings.extend(rec.warnings.iter().cloned());
    warnings.extend(joint_warnings);
    if model.warnings_dropped > 0 {
        warnings.push(format!("{} more warnings not kept", model.warnings_dropped));
    }
    warnings.extend(rec.renamed.iter().map(|(l, u)| match l.is_empty() {
        true => format!("an unlabelled column was named {u}"),
        false => format!("label {l} appears more than once; this column is {u}"),
    }));
    ModelJson {
        format: FORMAT.into(),
        source: Source {
            file: file.into(),
            frames: model.frames,
            rate: rec.rate,
            markers: rec.markers(),
        },
        params: Settings::recorded(p, mode, labels),
        markers: labels.clone(),
        order: model.order.iter().map(|&i| name(i)).collect(),
        steady_frame: model.steady_frame,
        axis: AxisJson {
            pc1: model.axis.pc1,
            up: model.axis.up.to_string(),
            up_from_data: model.axis.up_from_data,
            up_source: up_source(model, rec, p),
            horizontal: model.axis.horizontal,
            top: name(model.axis.top),
        },
        thresholds: ThresholdsJson {
            range_e: model.range_e.threshold,
            range_c: model.range_c.threshold,
        },
        gmm: GmmPair {
            range_e: gmm_json(&model.range_e),
            range_c: gmm_json(&model.range_c),
        },
        segments,
        excluded,
        warnings,
    }
}
