//! Joint centres against ground truth on generated rigs: each joint's median error over the
//! frames, and how far the BVH's forward kinematics stray from the joint trajectories.

use crate::apply::export::{self, to_bvh_axes, Motion};
use crate::apply::joints;
use crate::error::Result;
use crate::infer::pipeline::{self, HostModel, Mode};
use crate::infer::settings::Settings;
use crate::recording::Recording;
use crate::study::synth::{self, SynthOptions};
use crate::study::truth::Truth;
use fbm_nostd::skeleton::rigid::vector;
use fbm_nostd::skeleton::Method;
use std::collections::BTreeMap;

/// How well one method found a rig's joints.
#[derive(Clone, Debug, PartialEq)]
pub struct JointScore {
    /// True joints.
    pub joints: usize,
    /// Joints with a centre on an edge of the true tree.
    pub found: usize,
    /// Mean over those joints of the median error over frames (mm).
    pub error: f64,
    /// The largest of those medians (mm).
    pub worst: f64,
    /// Mean range of motion measured (degrees).
    pub motion: f64,
    /// Median over frames and joints of |BVH forward kinematics − joint trajectory| (mm).
    pub fk: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

/// Generates the rig of `o`, infers it (exact, default parameters) and scores `method`.
pub fn score(o: &SynthOptions, method: Method) -> Result<JointScore> {
    let (rec, truth) = synth::generate(o);
    let p = Settings::default().params(&rec)?;
    let out = pipeline::infer(&rec, &p, Mode::Exact)?;
    score_model(&out.model, &rec, &truth, method, o.up)
}

/// The true segment of every inferred one (majority of its labelled markers).
fn truth_names(model: &HostModel, rec: &Recording, truth: &Truth) -> Vec<Option<String>> {
    let of: BTreeMap<&str, &str> = truth
        .segments
        .iter()
        .flat_map(|(s, ls)| ls.iter().map(move |l| (l.as_str(), s.as_str())))
        .collect();
    (0..model.segments.len() as u16)
        .map(|g| {
            let mut votes: BTreeMap<&str, usize> = BTreeMap::new();
            for i in model.members(g) {
                if let Some(t) = of.get(rec.labels[i as usize].as_str()) {
                    *votes.entry(t).or_default() += 1;
                }
            }
            votes
                .into_iter()
                .max_by_key(|(_, c)| *c)
                .map(|(t, _)| t.to_string())
        })
        .collect()
}

/// Scores the joints of `model` (inferred from `rec`) against `truth`'s joint trajectories.
pub fn score_model(
    model: &HostModel,
    rec: &Recording,
    truth: &Truth,
    method: Method,
    up: fbm_nostd::params::SignedAxis,
) -> Result<JointScore> {
    let mut sk = joints::fit(model, rec, method)?;
    let motion = export::play(model, rec, &mut sk)?;
    let names = truth_names(model, rec, truth);
    let (mut medians, mut motions) = (Vec::new(), Vec::new());
    for (c, seg) in model.segments.iter().enumerate() {
        let Some(p) = seg.parent else { continue };
        let (Some(a), Some(b)) = (&names[c], &names[p as usize]) else {
            continue;
        };
        // Edges compare undirected: the truth files the joint under its anatomical child.
        let key = if truth.parents.get(a) == Some(b) {
            a
        } else if truth.parents.get(b) == Some(a) {
            b
        } else {
            continue;
        };
        let (Some(t), Some(Ok(j))) = (truth.joints.get(key), sk.joint(c as u16)) else {
            continue;
        };
        let errors = (0..rec.frames())
            .filter_map(|f| {
                let got = vector(motion.joints[f][c]?);
                Some((got - vector(*t.trajectory.get(f)?)).norm())
            })
            .collect();
        medians.push(median(errors));
        motions.push(j.motion as f64);
    }
    let n = medians.len().max(1) as f64;
    Ok(JointScore {
        joints: truth.joints.len(),
        found: medians.len(),
        error: medians.iter().sum::<f64>() / n,
        worst: medians.iter().copied().fold(0.0, f64::max),
        motion: motions.iter().sum::<f64>() / n,
        fk: fk_error(model, rec, &motion, up)?,
    })
}

/// Median over frames and joints of the distance between the BVH's forward kinematics
/// (parsed back from its text) and the joint trajectories.
pub fn fk_error(
    model: &HostModel,
    rec: &Recording,
    motion: &Motion,
    up: fbm_nostd::params::SignedAxis,
) -> Result<f64> {
    let b = export::bvh(model, rec, motion, up)?;
    let b = crate::formats::bvh::parse(&b.render(), "skeleton.bvh")?;
    let c = to_bvh_axes(up);
    let mut d = Vec::new();
    for f in 0..rec.frames() {
        let fk = b.positions(f);
        for (k, name) in b.names.iter().enumerate() {
            let s: usize = name.trim_start_matches('S').parse()?;
            if let Some(j) = motion.joints[f][s] {
                let w = c * vector(j);
                d.push((nalgebra::Vector3::from(fk[k]) - w).norm());
            }
        }
    }
    Ok(median(d))
}

/// The BVH of a labelled recording's default model, against its own joint trajectories.
#[derive(Clone, Debug, PartialEq)]
pub struct BvhRow {
    /// Median over frames and joints of |forward kinematics − joint trajectory| (mm).
    pub fk: f64,
    /// The BVH's root is the model's root.
    pub root_kept: bool,
    /// The model's root, named by the true segment holding most of its markers.
    pub root: String,
    /// Left and right lengths (mm) of each true segment both sides of which have one:
    /// (`thigh`, left, right), from the skeleton document's lengths (the BVH's bones).
    pub pairs: Vec<(String, f64, f64)>,
}

/// [`BvhRow`] of the recording at `path` (default inference, the model's up, SCoRE).
pub fn bvh_on(path: &std::path::Path, truth: &Truth) -> Result<BvhRow> {
    let rec = crate::formats::read_recording(path)?;
    let p = Settings::default().params(&rec)?;
    let model = pipeline::infer(&rec, &p, Mode::Exact)?.model;
    let up = model.axis.up;
    let (doc, motion) = export::skeleton(&model, &rec, joints::MODEL_METHOD, "recording")?;
    let b = export::bvh(&model, &rec, &motion, up)?;
    let root = model.segments.iter().position(|s| s.parent.is_none());
    let names = truth_names(&model, &rec, truth);
    let mut length: BTreeMap<String, f64> = BTreeMap::new();
    for l in &doc.lengths {
        if let Some(n) = &names[l.segment as usize] {
            length.entry(n.clone()).or_insert(f64::from(l.length));
        }
    }
    let pairs = length
        .iter()
        .filter_map(|(n, &left)| {
            let side = n.strip_prefix("l_")?;
            Some((side.to_string(), left, *length.get(&format!("r_{side}"))?))
        })
        .collect();
    Ok(BvhRow {
        fk: fk_error(&model, &rec, &motion, up)?,
        root_kept: root.is_some_and(|r| b.names.first() == Some(&format!("S{r}"))),
        root: root
            .and_then(|r| names[r].clone())
            .unwrap_or_else(|| "?".into()),
        pairs,
    })
}
