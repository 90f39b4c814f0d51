//! Joint centres of a model on its recording: the core's [`Skeleton`] fed every frame
//! [`fbm_nostd::skeleton::PASSES`] times or more, the steady pose it needs, and the `joint` entries and warnings of the
//! model document.

use crate::error::Result;
use crate::infer::pipeline::{HostModel, HOST_CAPACITY};
use crate::recording::Recording;
use fbm_nostd::skeleton::rigid::Pose;
use fbm_nostd::skeleton::{Joint, Method, Skeleton, Unavailable, LITTLE_MOTION};
pub use fbm_nostd::skeleton::{DOUBTFUL_RATIO, DOUBTFUL_RESIDUAL};
use rayon::prelude::*;

/// The host's skeleton type.
pub type HostSkeleton = Skeleton<HOST_CAPACITY>;

/// The method the model document's joints use: SCoRE where both segments carry a rigid frame,
/// the sphere fit elsewhere (SCoRE is the more accurate where it applies: `docs/applications.md`).
pub const MODEL_METHOD: Method = Method::Score;

/// A joint as the model document writes it: the core's [`Joint`] (method in lower case).
pub type JointJson = Joint;

/// `sphere` or `score`.
pub fn method_name(m: Method) -> &'static str {
    match m {
        Method::Sphere => "sphere",
        Method::Score => "score",
    }
}

/// The method named `name` (`sphere` or `score`, as [`method_name`] writes them).
pub fn method_by_name(name: &str) -> Option<Method> {
    [Method::Sphere, Method::Score]
        .into_iter()
        .find(|&m| method_name(m) == name)
}

/// Every marker's position at `frame`; a marker missing there takes its nearest frame in time
/// (as the core fills the steady pose), `None` if it is never present.
pub fn pose_at(rec: &Recording, frame: usize) -> Vec<Option<[f32; 3]>> {
    let n = rec.frames();
    let at = frame.min(n.saturating_sub(1));
    (0..rec.markers())
        .map(|k| {
            (0..n)
                .flat_map(|d| [at.checked_sub(d), Some(at + d)])
                .flatten()
                .filter(|&f| f < n)
                .find_map(|f| rec.frame(f)[k])
        })
        .collect()
}

/// The skeleton of `model` on `rec` after every pass (`rec` must be the recording the model
/// was inferred from, with the same markers).
///
/// The poses of the segments framed by their own markers are the same in every pass: they are
/// found once, the frames spread over all cores, and each pass takes them from there.
pub fn fit(model: &HostModel, rec: &Recording, method: Method) -> Result<Box<HostSkeleton>> {
    let reference = pose_at(rec, model.steady_frame as usize);
    let mut s = Box::new(Skeleton::new(model, &reference, method)?);
    let segments = model.segments.len();
    let own: Vec<Vec<Option<Pose>>> = (0..rec.frames())
        .into_par_iter()
        .map(|f| {
            let mut out = vec![None; segments];
            s.own_poses(rec.frame(f), &mut out).map(|()| out)
        })
        .collect::<std::result::Result<_, _>>()?;
    loop {
        for (frame, poses) in rec.iter_frames().zip(&own) {
            s.push_frame_posed(frame, poses)?;
        }
        if !s.end_pass() {
            break;
        }
    }
    Ok(s)
}

/// [`fit`] on frames that `walk` hands over once per pass (a file read again each time),
/// with the steady `reference` pose ([`pose_at`]) found beforehand.
pub fn fit_with(
    model: &HostModel,
    reference: &[Option<[f32; 3]>],
    method: Method,
    mut walk: impl FnMut(&mut dyn FnMut(&[Option<[f32; 3]>]) -> Result<()>) -> Result<()>,
) -> Result<Box<HostSkeleton>> {
    let mut s = Box::new(Skeleton::new(model, reference, method)?);
    loop {
        walk(&mut |frame| Ok(s.push_frame(frame)?))?;
        if !s.end_pass() {
            break;
        }
    }
    Ok(s)
}

/// [`pose_at`] built while frames stream past: feed every frame in order, then take
/// [`Nearest::pose`].
#[derive(Clone, Debug)]
pub struct Nearest {
    at: usize,
    seen: usize,
    best: Vec<Option<(usize, [f32; 3])>>,
}

impl Nearest {
    /// Looks for the samples nearest frame `at` of `markers` markers.
    pub fn new(at: usize, markers: usize) -> Self {
        Self {
            at,
            seen: 0,
            best: vec![None; markers],
        }
    }

    /// Takes the next frame.
    pub fn push(&mut self, frame: &[Option<[f32; 3]>]) {
        let f = self.seen;
        self.seen += 1;
        let d = f.abs_diff(self.at);
        for (b, s) in self.best.iter_mut().zip(frame) {
            if let Some(s) = s {
                // Nearer wins; at equal distance the earlier frame, as `pose_at` has it.
                if b.is_none_or(|(bd, _)| d < bd) {
                    *b = Some((d, *s));
                }
            }
        }
    }

    /// The pose: each marker's sample nearest the frame (the frame itself clamped to the last
    /// one seen, as `pose_at` does).
    pub fn pose(&self) -> Vec<Option<[f32; 3]>> {
        self.best.iter().map(|b| b.map(|(_, s)| s)).collect()
    }
}

/// Why a joint has no centre, as a sentence ending the warning `segment N (…): no joint centre: `.
pub fn reason_text(u: &Unavailable) -> String {
    match u {
        Unavailable::ParentFrame => {
            "its parent has fewer than 3 non-collinear markers, so it has no rigid frame".into()
        }
        Unavailable::TooFewFrames { frames } => format!(
            "only {frames} frames show both it and its parent (at least {} are needed)",
            fbm_nostd::skeleton::MIN_FRAMES
        ),
        Unavailable::NoMotion { motion } => format!(
            "it moved only {motion:.1}° relative to its parent (at least {}° are needed)",
            fbm_nostd::skeleton::MIN_MOTION
        ),
    }
}

/// Why the joint of segment `child` is doubtful, if it is: a centre that is no result even
/// though a fit found one.
///
/// - A segment of the joint has a single marker, which shows no rotation about itself: the
///   fit places the centre anywhere on a sphere through the marker's path and the angle swept
///   around it means nothing (a centre 16 mm from its one marker reported 106–131°).
/// - Its residual is far above what soft tissue explains ([`DOUBTFUL_RATIO`],
///   [`DOUBTFUL_RESIDUAL`]): the two segments share no centre of rotation.
/// - Its centre lies farther from each segment's nearest marker than twice the segments'
///   centroids are apart in the steady pose: beyond both, where no joint between them can be
///   (a starting block's "joint" 1.7 m from it and from the foot it hung under). Not the
///   segments' own extents: a cluster of four markers on a plate is 80–125 mm across, and a
///   hip lies 170–190 mm from both its pelvis and its thigh clusters.
pub fn doubt(model: &HostModel, s: &HostSkeleton, child: u16) -> Option<String> {
    let j = s.joint(child)?.ok()?;
    let parent = model.segments.get(child as usize)?.parent?;
    let reference = s.reference();
    let at = |g: u16| -> Vec<[f32; 3]> {
        model
            .members(g)
            .filter_map(|i| reference.get(i as usize).copied().flatten())
            .collect()
    };
    let (pm, cm) = (at(parent), at(child));
    for (g, m) in [(child, &cm), (parent, &pm)] {
        if m.len() == 1 {
            return Some(format!(
                "segment {g} has a single marker, which shows no rotation about itself: the \
                 centre and its {:.0}° of motion are not measured",
                j.motion
            ));
        }
    }
    let soft = [parent, child]
        .iter()
        .filter_map(|&g| s.rigid_rms(g))
        .fold(0.0f32, f32::max);
    if j.residual > DOUBTFUL_RESIDUAL && j.residual > DOUBTFUL_RATIO * soft {
        return Some(format!(
            "its residual, {:.0} mm, is over {DOUBTFUL_RATIO:.0} times what the segments' soft \
             tissue moves ({soft:.1} mm): the two segments share no centre of rotation",
            j.residual
        ));
    }
    let dist = crate::prepare::despike::dist;
    let nearest = |m: &[[f32; 3]]| {
        m.iter()
            .map(|&p| dist(p, j.centre))
            .fold(f32::INFINITY, f32::min)
    };
    let centroid = |m: &[[f32; 3]]| {
        let n = m.len().max(1) as f32;
        [0, 1, 2].map(|k| m.iter().map(|p| p[k]).sum::<f32>() / n)
    };
    let (dp, dc) = (nearest(&pm), nearest(&cm));
    let apart = dist(centroid(&pm), centroid(&cm));
    (dp > 2.0 * apart && dc > 2.0 * apart).then(|| {
        format!(
            "its centre lies {dc:.0} mm from segment {child}'s nearest marker and {dp:.0} mm from \
             segment {parent}'s, beyond both (the segments are {apart:.0} mm apart)"
        )
    })
}

/// The joints of every segment (`None` for the root), each one's doubt ([`doubt`]), and the
/// warnings they raise, each naming its segment by `name(id)`.
pub fn joints_and_warnings(
    model: &HostModel,
    s: &HostSkeleton,
    name: impl Fn(u16) -> String,
) -> (Vec<Option<JointJson>>, Vec<Option<String>>, Vec<String>) {
    let mut warnings = Vec::new();
    let doubts: Vec<Option<String>> = (0..model.segments.len() as u16)
        .map(|id| doubt(model, s, id))
        .collect();
    let joints = (0..model.segments.len() as u16)
        .map(|id| match s.joint(id)? {
            Ok(j) => {
                if let Some(why) = &doubts[id as usize] {
                    warnings.push(format!(
                        "the joint of segment {id} ({}) is doubtful: {why}; it is left out of \
                         the skeleton's joint TRC and BVH",
                        name(id)
                    ));
                } else if j.motion < LITTLE_MOTION {
                    warnings.push(format!(
                        "the joint of segment {id} ({}) moved only {:.0}° in this recording: its \
                         centre is uncertain (record a trial with more motion at that joint)",
                        name(id),
                        j.motion
                    ));
                }
                Some(j)
            }
            Err(u) => {
                warnings.push(format!(
                    "segment {id} ({}): no joint centre: {}",
                    name(id),
                    reason_text(&u)
                ));
                None
            }
        })
        .collect();
    (joints, doubts, warnings)
}

/// The core model a model document describes, on the recording `rec` (markers matched by
/// label): what [`fit`] needs to compute joints for a model written earlier.
pub fn model_from_json(
    doc: &crate::infer::document::ModelJson,
    rec: &Recording,
    name: &str,
) -> Result<Box<HostModel>> {
    use crate::bail;
    use crate::error::Context;
    let m = rec.markers();
    if m > HOST_CAPACITY {
        bail!("{name}: {m} markers, more than the {HOST_CAPACITY} fbm handles");
    }
    let index = |label: &String| {
        rec.labels.iter().position(|l| l == label).with_context(|| {
            format!(
                "{name}: the model's marker {label} is not in the recording; give the recording \
                 the model was inferred from, with the same --markers/--exclude"
            )
        })
    };
    let mut model = Box::new(HostModel::blank(m, rec.frames() as u32));
    for frame in rec.iter_frames() {
        for (k, s) in frame.iter().enumerate() {
            model.present[k] += u32::from(s.is_some());
        }
    }
    for label in &doc.order {
        let _ = model.order.push(index(label)? as u16);
    }
    for (id, seg) in doc.segments.iter().enumerate() {
        let members = seg.markers.iter().map(index).collect::<Result<Vec<_>>>()?;
        for &k in &members {
            model.segment_of[k] = id as u16;
        }
        let mut extended = heapless::Vec::new();
        for label in &seg.extended {
            let _ = extended.push(index(label)? as u16);
        }
        let segment = fbm_nostd::model::Segment {
            seed: members.first().copied().unwrap_or(0) as u16,
            parent: seg.parent,
            extended,
            size: members.len() as u16,
            confidence: seg.confidence,
            merge_ratio: seg.merge_ratio,
        };
        if model.segments.push(segment).is_err() {
            bail!("{name}: more segments than markers");
        }
    }
    model.steady_frame = doc.steady_frame.min(rec.frames().saturating_sub(1) as u32);
    if !model.indices_valid() || model.members(0).next().is_none() && !doc.segments.is_empty() {
        bail!("{name}: the model's segments or parents point outside it (a damaged model file)");
    }
    Ok(model)
}
