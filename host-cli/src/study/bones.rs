//! Joint centres against the Plug-in Gait model's own bone points, which Plug-in Gait files
//! carry as computed points: the femur's origin is the knee centre, the tibia's the ankle
//! centre, the humerus's the elbow centre, the radius's the wrist centre, and the femur's
//! proximal point the hip centre. Each FBM joint between two segments that hold most of two
//! true segments is compared, frame by frame, with the bone point of that joint.

use crate::apply::joints;
use crate::error::Result;
use crate::formats::read_recording;
use crate::infer::document::segments_json;
use crate::infer::pipeline::{self, Mode};
use crate::infer::settings::Settings;
use crate::study::synth::Truth;
use std::collections::BTreeMap;
use std::path::Path;

/// The joints compared: (proximal true segment, distal, bone point suffix, name).
pub const JOINTS: [(&str, &str, &str, &str); 5] = [
    ("pelvis", "thigh", "FEP", "hip"),
    ("thigh", "shank", "FEO", "knee"),
    ("shank", "foot", "TIO", "ankle"),
    ("upperarm", "forearm", "HUO", "elbow"),
    ("forearm", "hand", "RAO", "wrist"),
];

/// One joint of one recording against its bone point.
#[derive(Clone, Debug, PartialEq)]
pub struct BoneRow {
    /// `left knee`, `right hip`, …
    pub joint: String,
    /// The bone point's label.
    pub point: String,
    /// Median distance (mm) over the frames with both, or why there is none.
    pub median: std::result::Result<f64, String>,
    /// The joint is marked doubtful.
    pub doubtful: bool,
}

/// The true segment holding most of each model segment's markers.
fn majority(doc: &crate::infer::document::ModelJson, truth: &Truth) -> BTreeMap<u16, String> {
    let of: BTreeMap<&str, &str> = truth
        .segments
        .iter()
        .flat_map(|(s, ls)| ls.iter().map(move |l| (l.as_str(), s.as_str())))
        .collect();
    doc.segments
        .iter()
        .filter_map(|s| {
            let mut n: BTreeMap<&str, usize> = BTreeMap::new();
            for l in &s.markers {
                if let Some(t) = of.get(l.as_str()) {
                    *n.entry(t).or_default() += 1;
                }
            }
            let best = n
                .iter()
                .max_by_key(|(t, c)| (**c, std::cmp::Reverse(**t)))?;
            Some((s.id, best.0.to_string()))
        })
        .collect()
}

/// Every joint of [`JOINTS`] on both sides of the recording at `path` (default inference,
/// SCoRE) whose bone point the file carries; empty when it carries none.
pub fn bone_points(path: &Path, truth: &Truth) -> Result<Vec<BoneRow>> {
    let rec = read_recording(path)?;
    let names: Vec<String> = ["L", "R"]
        .iter()
        .flat_map(|s| JOINTS.iter().map(move |j| format!("{s}{}", j.2)))
        .collect();
    let wanted: Vec<&str> = names.iter().map(String::as_str).collect();
    let is_c3d = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("c3d"));
    if !is_c3d {
        return Ok(Vec::new());
    }
    let bones = crate::formats::c3d::read_channels(path, &wanted)?;
    let index = |label: &str| bones.labels.iter().position(|l| l == label);
    let p = Settings::default().params(&rec)?;
    let model = pipeline::infer(&rec, &p, Mode::Exact)?.model;
    let doc = segments_json(&model, &rec, "recording", &p, Mode::Exact);
    let to_true = majority(&doc, truth);
    let mut sk = joints::fit(&model, &rec, joints::MODEL_METHOD)?;
    let mut rows = Vec::new();
    for (side, prefix) in [("left", "l_"), ("right", "r_")] {
        for (a, b, suffix, name) in JOINTS {
            let point = format!("{}{suffix}", &prefix[..1].to_uppercase());
            let Some(k) = index(&point) else { continue };
            let named = |s: &str| {
                if s == "pelvis" {
                    s.to_string()
                } else {
                    format!("{prefix}{s}")
                }
            };
            let (ta, tb) = (named(a), named(b));
            let edge = model.segments.iter().enumerate().find_map(|(c, seg)| {
                let up = seg.parent?;
                let pair = (to_true.get(&(c as u16))?, to_true.get(&up)?);
                (pair == (&tb, &ta) || pair == (&ta, &tb)).then_some(c as u16)
            });
            let median = match edge {
                None => Err(format!("no edge joins the segments of {ta} and {tb}")),
                Some(c) => match sk.joint(c) {
                    Some(Ok(_)) => median_distance(&mut sk, &rec, &bones, c, k),
                    Some(Err(u)) => Err(format!("no centre: {}", joints::reason_text(&u))),
                    None => Err("the root".into()),
                },
            };
            let doubtful = edge.is_some_and(|c| joints::doubt(&model, &sk, c).is_some());
            rows.push(BoneRow {
                joint: format!("{side} {name}"),
                point,
                median,
                doubtful,
            });
        }
    }
    Ok(rows)
}

/// The median over the frames of the distance between joint `child`'s position and marker `k`.
fn median_distance(
    sk: &mut joints::HostSkeleton,
    rec: &crate::recording::Recording,
    bones: &crate::recording::Recording,
    child: u16,
    k: usize,
) -> std::result::Result<f64, String> {
    let mut d = Vec::new();
    for (frame, points) in rec.iter_frames().zip(bones.iter_frames()) {
        sk.push_frame(frame).map_err(|e| e.to_string())?;
        if let (Some(j), Some(b)) = (sk.position(child), points[k]) {
            let sq: f32 = (0..3).map(|i| (j[i] - b[i]) * (j[i] - b[i])).sum();
            d.push(f64::from(sq.sqrt()));
        }
    }
    d.sort_by(f64::total_cmp);
    d.get(d.len() / 2)
        .copied()
        .ok_or_else(|| "no frame shows both".to_string())
}
