//! What `fbm skeleton` writes from a fitted [`HostSkeleton`]: the joint list with segment
//! lengths (JSON), the joint trajectories (one virtual marker per joint, for a TRC) and a BVH
//! whose hierarchy is the inferred tree.

use crate::apply::joints::{self, pose_at, HostSkeleton, JointJson};
use crate::formats::bvh::{self, Bvh};
use crate::infer::pipeline::HostModel;
use crate::recording::Recording;
use fbm_nostd::params::SignedAxis;
use fbm_nostd::skeleton::rigid::{best_rotation, vector, Pose};
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use serde::{Deserialize, Serialize};

/// `format` of the skeleton document.
pub const FORMAT: &str = "fbm-skeleton/1";

/// One joint of the skeleton document.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointEntry {
    /// Child segment id (the joint's TRC marker is `J<child>`).
    pub child: u16,
    /// Parent segment id.
    pub parent: u16,
    /// The child's markers.
    pub markers: Vec<String>,
    /// The joint, or `null` with the reason in `unavailable`.
    pub joint: Option<JointJson>,
    /// Why there is no centre.
    pub unavailable: Option<String>,
    /// Why the centre is doubtful, when it is ([`joints::doubt`]): no result, left out of the
    /// joint TRC, the BVH and the lengths. Absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub doubtful: Option<String>,
}

/// A segment's length from its joint to a child's joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Length {
    /// Segment id.
    pub segment: u16,
    /// The child segment whose joint ends it.
    pub to: u16,
    /// Joint to joint (mm): the median over the frames with both joints.
    pub length: f32,
}

/// The skeleton document.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SkeletonJson {
    /// Always [`FORMAT`].
    pub format: String,
    /// The recording.
    pub source: String,
    /// `sphere` or `score` (SCoRE falls back to the sphere fit where a child has no frame).
    pub method: String,
    /// Steady frame (0-based): the pose in which "parent frame" coordinates are lab axes.
    pub steady_frame: u32,
    /// One entry per segment with a parent.
    pub joints: Vec<JointEntry>,
    /// Joint-to-joint lengths of segments with a joint to their parent and to a child.
    pub lengths: Vec<Length>,
    /// Warnings, as sentences.
    pub warnings: Vec<String>,
}

/// The document of `s` fitted to `model` on `rec` (labels from `rec`), its lengths from the
/// joints' trajectories played (`motion`).
pub fn document(
    model: &HostModel,
    rec: &Recording,
    s: &HostSkeleton,
    motion: &Motion,
    source: &str,
) -> SkeletonJson {
    let names = |g: u16| -> Vec<String> {
        model
            .members(g)
            .map(|i| rec.labels[i as usize].clone())
            .collect()
    };
    let (found, doubts, warnings) = joints::joints_and_warnings(model, s, |g| names(g).join(" "));
    let mut entries = Vec::new();
    for (id, seg) in model.segments.iter().enumerate() {
        let Some(parent) = seg.parent else { continue };
        let unavailable = s
            .joint(id as u16)
            .and_then(|j| j.err())
            .map(|u| joints::reason_text(&u));
        entries.push(JointEntry {
            child: id as u16,
            parent,
            markers: names(id as u16),
            joint: found[id],
            unavailable,
            doubtful: doubts[id].clone(),
        });
    }
    let mut lengths = Vec::new();
    for (id, seg) in model.segments.iter().enumerate() {
        let Some(p) = seg
            .parent
            .filter(|&p| model.segments[p as usize].parent.is_some())
        else {
            continue;
        };
        let mut d: Vec<f64> = motion
            .joints
            .iter()
            .filter_map(|row| Some((vector(row[id]?) - vector(row[p as usize]?)).norm()))
            .collect();
        if let Some(length) = median_of(&mut d) {
            lengths.push(Length {
                segment: p,
                to: id as u16,
                length: length as f32,
            });
        }
    }
    lengths.sort_by_key(|l| (l.segment, l.to));
    SkeletonJson {
        format: FORMAT.into(),
        source: source.into(),
        method: String::new(),
        steady_frame: model.steady_frame,
        joints: entries,
        lengths,
        warnings,
    }
}

/// Joint centres of `model` on `rec` by `method`: the document `fbm skeleton -o` writes
/// (named by `source`) and the recording played through the fitted skeleton.
pub fn skeleton(
    model: &HostModel,
    rec: &Recording,
    method: fbm_nostd::skeleton::Method,
    source: &str,
) -> crate::error::Result<(SkeletonJson, Motion)> {
    let mut sk = joints::fit(model, rec, method)?;
    let motion = play(model, rec, &mut sk)?;
    let mut out = document(model, rec, &sk, &motion, source);
    out.method = joints::method_name(method).into();
    Ok((out, motion))
}

/// Per frame, every segment's joint position (`None` for the root, where the parent has no
/// frame, or for a joint without a centre) and its rotation from the steady pose.
pub struct Motion {
    /// `[frame][segment]` joint positions.
    pub joints: Vec<Vec<Option<[f32; 3]>>>,
    /// `[frame][segment]` rigid motions from the steady pose (`None` without a rigid frame).
    pub poses: Vec<Vec<Option<Pose>>>,
    /// `[frame][segment]` centroid of the segment's present markers.
    pub centroids: Vec<Vec<Option<Vector3<f64>>>>,
    /// `[segment]` the joint's centre in its parent's frame: where the steady reference pose
    /// ([`pose_at`]) puts it (`None` as in [`Motion::joints`]).
    pub rest: Vec<Option<Vector3<f64>>>,
}

/// Plays the recording through the fitted skeleton once more.
pub fn play(
    model: &HostModel,
    rec: &Recording,
    s: &mut HostSkeleton,
) -> crate::error::Result<Motion> {
    let g = model.segments.len();
    // A doubtful joint is no result: it has no trajectory (the TRC and the BVH leave it out).
    let sure: Vec<bool> = (0..g as u16)
        .map(|c| joints::doubt(model, s, c).is_none())
        .collect();
    let mut m = Motion {
        joints: Vec::with_capacity(rec.frames()),
        poses: Vec::with_capacity(rec.frames()),
        centroids: Vec::with_capacity(rec.frames()),
        rest: Vec::new(),
    };
    for frame in rec.iter_frames() {
        s.push_frame(frame)?;
        m.joints.push(
            (0..g as u16)
                .map(|c| s.position(c).filter(|_| sure[c as usize]))
                .collect(),
        );
        m.poses
            .push((0..g as u16).map(|c| s.pose(c).copied()).collect());
        m.centroids
            .push((0..g as u16).map(|c| centroid(model, frame, c)).collect());
    }
    m.rest = (0..g as u16)
        .map(|c| rest_position(s, c).filter(|_| sure[c as usize]))
        .collect();
    Ok(m)
}

/// Joint `c`'s centre in its parent's frame: its position in the steady reference pose
/// ([`pose_at`]) that the skeleton's frames are fitted against.
fn rest_position(s: &HostSkeleton, c: u16) -> Option<Vector3<f64>> {
    Some(vector(s.joint(c)?.ok()?.centre))
}

/// Mean of segment `g`'s present markers in `frame`.
fn centroid(model: &HostModel, frame: &[Option<[f32; 3]>], g: u16) -> Option<Vector3<f64>> {
    let (mut c, mut n) = (Vector3::zeros(), 0.0);
    for i in model.members(g) {
        if let Some(p) = frame[i as usize] {
            c += vector(p);
            n += 1.0;
        }
    }
    (n > 0.0).then(|| c / n)
}

/// The joint trajectories as a recording: `J<child id>` per joint, then (with `markers`) the
/// original markers; rate and units of `rec`.
pub fn joint_recording(
    model: &HostModel,
    rec: &Recording,
    motion: &Motion,
    markers: bool,
) -> Recording {
    let with_joint: Vec<usize> = (0..model.segments.len())
        .filter(|&c| model.segments[c].parent.is_some())
        .collect();
    let mut labels: Vec<String> = with_joint.iter().map(|c| format!("J{c}")).collect();
    if markers {
        labels.extend(rec.labels.iter().cloned());
    }
    let mut samples = Vec::with_capacity(rec.frames() * labels.len());
    for (f, row) in motion.joints.iter().enumerate() {
        samples.extend(with_joint.iter().map(|&c| row[c]));
        if markers {
            samples.extend_from_slice(rec.frame(f));
        }
    }
    Recording {
        labels,
        rate: rec.rate,
        samples,
        convention_up: rec.convention_up,
        dropped: Vec::new(),
        renamed: Vec::new(),
        units: rec.units.clone(),
        first_frame: rec.first_frame,
        warnings: Vec::new(),
        declared_up: rec.declared_up,
        declared_up_set_aside: rec.declared_up_set_aside,
        pooled: rec.pooled,
    }
}

/// The rotation taking lab axes to BVH axes (up = +Y, right-handed; the identity for +Y).
///
/// The identity for +Y up.
pub fn to_bvh_axes(up: SignedAxis) -> Matrix3<f64> {
    let u = vector(up.vector());
    // Lab x stays BVH x (y when x is up): Y-up data keeps its axes, Z-up becomes (x, z, −y).
    let side = vector(
        SignedAxis {
            axis: u8::from(up.axis == 0),
            negative: false,
        }
        .vector(),
    );
    let third = side.cross(&u);
    Matrix3::from_rows(&[side.transpose(), u.transpose(), third.transpose()])
}

/// The BVH of the tree: segments `S<id>` rooted at the model's root, the rest pose the steady
/// frame; each bone the mean direction of its joint seen from its parent's joint in the
/// parent's frame, at the median joint-to-joint length (a joint without a centre follows its
/// child's marker nearest the parent); rotations from the segments' rigid frames (a segment
/// without one swings with the line from its joint to its markers' centroid), each turned
/// the least that points its bones at its children's joints; axes turned so `up`
/// is +Y.
pub fn bvh(
    model: &HostModel,
    rec: &Recording,
    motion: &Motion,
    up: SignedAxis,
) -> crate::error::Result<Bvh> {
    let g = model.segments.len();
    let root = (0..g)
        .find(|&s| model.segments[s].parent.is_none())
        .ok_or_else(|| crate::err!("the model has no root segment"))?;
    let order = depth_first(model, root)?;
    let reference = pose_at(rec, model.steady_frame as usize);
    let rest_centroid = |s: usize| centroid(model, &reference, s as u16);
    // A joint with no centre (none fitted, or doubtful) follows its child's nearest marker.
    let proxy: Vec<Option<u16>> = (0..g)
        .map(|s| {
            let free = s != root && motion.rest[s].is_none();
            free.then(|| nearest_marker(model, &reference, s)).flatten()
        })
        .collect();
    let track = tracks(motion, rec, &proxy);
    let anchor: Vec<Vector3<f64>> = (0..g)
        .map(|s| {
            if s == root {
                return rest_centroid(s).unwrap_or_else(Vector3::zeros);
            }
            motion.rest[s]
                .or_else(|| reference[proxy[s]? as usize].map(vector))
                .unwrap_or_else(Vector3::zeros)
        })
        .collect();
    let c = to_bvh_axes(up);
    let a = |v: Vector3<f64>| {
        let w = c * v;
        [w.x, w.y, w.z]
    };
    let mut b = Bvh {
        names: order.iter().map(|s| format!("S{s}")).collect(),
        parents: Vec::new(),
        offsets: Vec::new(),
        ends: Vec::new(),
        frame_time: 1.0 / rec.rate.max(f32::MIN_POSITIVE) as f64,
        frames: Vec::with_capacity(rec.frames()),
    };
    // Each segment's line from its joint to its markers' centroid in the steady pose.
    let bones: Vec<Option<Vector3<f64>>> = (0..g)
        .map(|s| rest_centroid(s).map(|c| c - anchor[s]))
        .collect();
    let played = rotations(model, motion, &track, &order, &bones, &anchor);
    let offsets = fitted_offsets(model, &track, &order, &played, &anchor);
    for &s in &order {
        let parent = model.segments[s].parent.map(|p| p as usize);
        b.parents
            .push(parent.and_then(|p| order.iter().position(|&o| o == p)));
        b.offsets.push(a(offsets[s]));
        let leaf = !order
            .iter()
            .any(|&o| model.segments[o].parent == Some(s as u16));
        b.ends
            .push(leaf.then(|| a(rest_centroid(s).unwrap_or(anchor[s]) - anchor[s])));
    }
    for (root_at, global) in &played {
        let global = aimed(
            model,
            &order,
            &offsets,
            *root_at,
            global,
            &track[b.frames.len()],
        );
        let mut row = a(*root_at).to_vec();
        for &s in &order {
            let local = match model.segments[s].parent {
                None => global[s],
                Some(p) => global[p as usize].transpose() * global[s],
            };
            row.extend(bvh::to_zxy(&(c * local * c.transpose())));
        }
        b.frames.push(row);
    }
    Ok(b)
}

/// Per frame, where the root is (its anchor carried by its pose, else its centroid, else
/// where it was) and every segment's rotation from the steady pose ([`globals`]).
fn rotations(
    model: &HostModel,
    motion: &Motion,
    track: &[Vec<Option<Vector3<f64>>>],
    order: &[usize],
    bones: &[Option<Vector3<f64>>],
    anchor: &[Vector3<f64>],
) -> Vec<(Vector3<f64>, Vec<Matrix3<f64>>)> {
    let root = order[0];
    let mut held = vec![Matrix3::identity(); model.segments.len()];
    let mut root_at = anchor[root];
    let mut played = Vec::with_capacity(track.len());
    for (f, joints) in track.iter().enumerate() {
        let global = globals(model, motion, joints, f, order, bones, &mut held);
        root_at = motion.poses[f][root]
            .map(|p| p.apply(&anchor[root]))
            .or(motion.centroids[f][root])
            .unwrap_or(root_at);
        played.push((root_at, global));
    }
    played
}

/// Lever (mm) of the rigid frame's axes against the bones in [`aimed`]: short beside a bone, so
/// the bones point at their joints and the frame settles only the twist they leave free.
const TWIST_LEVER: f64 = 10.0;

/// Every segment's rotation in one frame, parents first: its `global` rotation (rigid frame,
/// swing or held) turned the least that points its bones (`offsets` of its children) at
/// where their joints are (`track`) from where the skeleton puts the segment's own joint,
/// by a weighted Kabsch fit of the bones and the frame's axes at [`TWIST_LEVER`]. Each joint
/// is then reached from the one above it, whatever the error above: the forward kinematics
/// stray from a joint by its bone's change of length, not by the sum of every bone's above.
fn aimed(
    model: &HostModel,
    order: &[usize],
    offsets: &[Vector3<f64>],
    root_at: Vector3<f64>,
    global: &[Matrix3<f64>],
    track: &[Option<Vector3<f64>>],
) -> Vec<Matrix3<f64>> {
    let g = model.segments.len();
    let mut r = global.to_vec();
    let mut at = vec![root_at; g];
    for &s in order {
        if let Some(p) = model.segments[s].parent.map(|p| p as usize) {
            at[s] = at[p] + r[p] * offsets[s];
        }
        // Σ bone · (where its joint is)ᵀ, and the frame's own axes carried by its rotation.
        let mut h = Matrix3::zeros();
        let mut bones = 0;
        for c in (0..g).filter(|&c| model.segments[c].parent == Some(s as u16)) {
            if let Some(to) = track[c] {
                h += offsets[c] * (to - at[s]).transpose();
                bones += 1;
            }
        }
        if bones == 0 {
            continue;
        }
        h += global[s].transpose() * (TWIST_LEVER * TWIST_LEVER);
        r[s] = best_rotation(&h).unwrap_or(global[s]);
    }
    r
}

/// Every segment's offset from its parent's joint (the root's: its anchor), in the parent's
/// steady-pose axes, parents first (`order`): pointing the mean way from the parent's joint
/// to its own over the frames (each seen in the parent's frame), as long as the median
/// distance between the two. A reference pose pieced from several frames so no longer sets
/// the bones, and a joint below one without a trajectory is measured from where the skeleton
/// puts that one. The difference of the `anchor`s where a joint has no trajectory.
fn fitted_offsets(
    model: &HostModel,
    track: &[Vec<Option<Vector3<f64>>>],
    order: &[usize],
    played: &[(Vector3<f64>, Vec<Matrix3<f64>>)],
    anchor: &[Vector3<f64>],
) -> Vec<Vector3<f64>> {
    let g = model.segments.len();
    let mut offsets = anchor.to_vec();
    // Forward kinematics so far: `[frame][segment]`, filled parents first.
    let mut at: Vec<Vec<Vector3<f64>>> = played
        .iter()
        .map(|(root_at, _)| vec![*root_at; g])
        .collect();
    for &s in order {
        let Some(p) = model.segments[s].parent.map(|p| p as usize) else {
            continue;
        };
        let (mut sum, mut lengths) = (Vector3::zeros(), Vec::new());
        for (f, (_, global)) in played.iter().enumerate() {
            if let Some(to) = track[f][s] {
                let from = track[f][p].unwrap_or(at[f][p]);
                sum += global[p].transpose() * (to - from);
                lengths.push((to - from).norm());
            }
        }
        offsets[s] = match median_of(&mut lengths) {
            Some(l) if sum.norm() > 0.0 => sum.normalize() * l,
            _ => anchor[s] - anchor[p],
        };
        for (f, (_, global)) in played.iter().enumerate() {
            at[f][s] = at[f][p] + global[p] * offsets[s];
        }
    }
    offsets
}

/// The median of `v` (sorted in place); `None` when empty.
fn median_of(v: &mut [f64]) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    (n > 0).then(|| (v[(n - 1) / 2] + v[n / 2]) / 2.0)
}

/// Segments in depth-first order from `root`; an error for a cycle or a segment not reached.
fn depth_first(model: &HostModel, root: usize) -> crate::error::Result<Vec<usize>> {
    let g = model.segments.len();
    let mut order = Vec::with_capacity(g);
    let mut stack = vec![root];
    while let Some(s) = stack.pop() {
        if order.contains(&s) || order.len() > g {
            crate::bail!("the model's parents form a cycle (a damaged model file)");
        }
        order.push(s);
        let children = (0..g)
            .rev()
            .filter(|&c| model.segments[c].parent == Some(s as u16));
        stack.extend(children);
    }
    if order.len() != g {
        crate::bail!("the model's tree does not reach every segment from its root");
    }
    Ok(order)
}

/// The child's marker nearest the parent's centroid at the steady frame.
fn nearest_marker(model: &HostModel, pose: &[Option<[f32; 3]>], s: usize) -> Option<u16> {
    let p = model.segments[s].parent?;
    let target = centroid(model, pose, p)?;
    let d = |i: u16| pose[i as usize].map(|x| (vector(x) - target).norm());
    model
        .members(s as u16)
        .filter(|&i| d(i).is_some())
        .min_by(|&a, &b| d(a).unwrap_or(0.0).total_cmp(&d(b).unwrap_or(0.0)))
}

/// `[frame][segment]` where the BVH puts each joint: its trajectory, or for a joint with no
/// centre its child's marker nearest the parent (`proxy`), which the BVH's rest pose puts
/// there too.
fn tracks(
    motion: &Motion,
    rec: &Recording,
    proxy: &[Option<u16>],
) -> Vec<Vec<Option<Vector3<f64>>>> {
    motion
        .joints
        .iter()
        .enumerate()
        .map(|(f, row)| {
            row.iter()
                .zip(proxy)
                .map(|(j, m)| match (j, m) {
                    (Some(j), _) => Some(vector(*j)),
                    (None, Some(m)) => rec.frame(f)[*m as usize].map(vector),
                    (None, None) => None,
                })
                .collect()
        })
        .collect()
}

/// Every segment's rotation from the steady pose in frame `f` (parents first): its rigid
/// frame, else the swing of its joint-to-centroid line composed with its parent's rotation,
/// else the last one it had relative to its parent.
fn globals(
    model: &HostModel,
    motion: &Motion,
    track: &[Option<Vector3<f64>>],
    f: usize,
    order: &[usize],
    bones: &[Option<Vector3<f64>>],
    held: &mut [Matrix3<f64>],
) -> Vec<Matrix3<f64>> {
    let g = model.segments.len();
    let mut global = vec![Matrix3::identity(); g];
    for &s in order {
        let parent = model.segments[s].parent.map(|p| global[p as usize]);
        let own = motion.poses[f][s].map(|p| p.r).or_else(|| {
            let p = parent?;
            let joint = track[s]?;
            let rest = bones[s]?;
            let now = motion.centroids[f][s]? - joint;
            let from = p * rest;
            let swing = Rotation3::rotation_between(&from, &now).or_else(|| {
                // Opposite lines: half a turn about any perpendicular.
                let axis = Unit::new_normalize(from.cross(&Vector3::x()));
                Some(Rotation3::from_axis_angle(&axis, std::f64::consts::PI))
            })?;
            Some(swing.matrix() * p)
        });
        global[s] = match own {
            Some(r) => {
                held[s] = parent.map_or(r, |p| p.transpose() * r);
                r
            }
            None => parent.map_or(held[s], |p| p * held[s]),
        };
    }
    global
}
