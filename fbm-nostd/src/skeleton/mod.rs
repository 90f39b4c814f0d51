//! Joint centres (paper §5.1, DESIGN §8): a pass over the frames after the model, in bounded
//! memory. Per frame, each segment's rigid frame by Kabsch (its markers and extended set
//! against the steady pose); per parent–child edge, the centre of rotation by a sphere fit
//! (child markers in the parent frame) or by SCoRE (both frames, Ehrig et al. 2006) where both
//! segments have rigid frames.
//!
//! The frames are fed at least [`PASSES`] times, until [`Skeleton::end_pass`] says no more:
//! the first passes accumulate the normal equations, a level of the tree at a time; then one
//! measures the residuals and finds the frame turned furthest from the steady pose, and the
//! last the furthest from that one (the range of motion: exact for motion in one plane, at
//! least half of it always). A segment of two markers (or collinear ones) has no rigid frame
//! of its own: once its joint with its parent is found, the joint centre carried by the
//! parent's pose is a third point of its frame, so its own children's joints can be fitted in
//! the next pass (a thigh of two markers gets a frame from the hip centre, then a knee).
//! Positions are in the recording's units (mm); a joint centre "in the parent frame" is its
//! position when the parent is in its steady-frame pose, i.e. in lab axes at the steady frame.

pub mod fit;
pub mod rigid;

use crate::error::{count, Error};
use crate::model::Model;
use fit::{ScoreSums, SphereSums};
use nalgebra::{Matrix3, Vector3};
use rigid::{centroid, kabsch, vector, Pose};

/// Markers of one segment's rigid set at most (its own first, then its extended set).
pub const MAX_SET: usize = 32;

/// Passes over the frames a [`Skeleton`] needs at least (one more per level of two-marker
/// segments given frames by their joints).
pub const PASSES: u8 = 3;

/// Passes at most: [`Skeleton::end_pass`] stops asking for frames after these.
pub const MAX_PASSES: u8 = 16;

/// What the next pass over the frames does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    /// Accumulate the sums of the edges being fitted.
    Fit,
    /// Residuals and the orientation furthest from the steady pose.
    Residuals,
    /// The angle from that orientation.
    Motion,
    /// Every pass done.
    Done,
}

/// Fewest frames with both sides seen for a joint to be computed.
pub const MIN_FRAMES: u32 = 10;

/// Below this range of motion (degrees) the centre is not determined by the data.
pub const MIN_MOTION: f32 = 5.0;

/// Below this range of motion (degrees) a centre is computed but uncertain (DESIGN §8).
pub const LITTLE_MOTION: f32 = 20.0;

/// A joint's residual above this many times its segments' soft-tissue level
/// ([`Skeleton::rigid_rms`], the larger of the two) is doubtful, when it is also above
/// [`DOUBTFUL_RESIDUAL`]. Measured: on generated humans and quadrupeds (1 and 3 mm noise,
/// 2 mm soft tissue) every joint's residual is at most 2.8 times that level; on the labelled
/// recordings the ratio runs on continuously to 400 (a starting block fitted to a foot, 547 mm).
pub const DOUBTFUL_RATIO: f32 = 10.0;

/// Residuals (mm) at or below this are never doubtful for their size alone: real joints are
/// no ideal spheres, and rigid marker plates (0.2–1.3 mm soft-tissue level on
/// aclouthier-auto-marker-label) put a well-fitted 10–20 mm residual far above their level;
/// twice the largest residual of the generated rigs at 3 mm noise (9.9 mm).
pub const DOUBTFUL_RESIDUAL: f32 = 20.0;

/// How a joint centre is found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Method {
    /// Child markers in the parent frame move on spheres about the centre.
    Sphere,
    /// SCoRE: the centre is fixed in both segments' frames (falls back to the sphere fit where
    /// the child has no rigid frame).
    Score,
}

/// Why a joint has no centre.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Unavailable {
    /// The parent has fewer than 3 non-collinear markers: it has no rigid frame.
    ParentFrame,
    /// Fewer than [`MIN_FRAMES`] frames show both sides of the joint.
    TooFewFrames {
        /// Frames that did.
        frames: u32,
    },
    /// The joint moved less than [`MIN_MOTION`] degrees.
    NoMotion {
        /// Range of motion found (degrees).
        motion: f32,
    },
}

/// A joint centre between a segment and its parent.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Joint {
    /// The method that found it ([`Method::Sphere`] where SCoRE did not apply).
    pub method: Method,
    /// Centre in the parent frame (mm; lab axes at the steady frame).
    pub centre: [f32; 3],
    /// Centre in the child frame (SCoRE only).
    pub centre_child: Option<[f32; 3]>,
    /// The joint turned about one axis only: the centre is the point of that axis nearest the
    /// middle of the two segments.
    pub hinge: bool,
    /// RMS residual (mm): sphere distance error, or SCoRE's gap between the two frames' centres.
    pub residual: f32,
    /// Range of motion of the child relative to the parent (degrees).
    pub motion: f32,
    /// Frames used.
    pub frames: u32,
}

/// A segment's rigid set (its markers, with its extended set only if they are too few) and
/// whether its steady pose can carry a frame.
#[derive(Clone, Debug, Default)]
struct Side {
    set: heapless::Vec<u16, MAX_SET>,
    rigid: bool,
    /// Its joint centre with its parent completes its frame (two or collinear markers).
    by_joint: bool,
}

/// Per-edge state (indexed by the child segment).
#[derive(Clone, Copy, Debug)]
struct Edge {
    parent: u16,
    score: bool,
    by_rotation: bool,
    origin: Vector3<f64>,
    sums: ScoreSums,
    centre: Vector3<f64>,
    centre_child: Vector3<f64>,
    free: u8,
    solved: bool,
    residual2: f64,
    residuals: u64,
    extreme: Matrix3<f64>,
    far: f64,
    motion: f64,
    frames: u32,
    rom_marker: u16,
    /// Accumulating in the current fitting pass.
    fitting: bool,
    /// Fitted in a pass already (solved or not).
    tried: bool,
}

/// Joint centres of a model for up to `M` markers: feed the frames [`PASSES`] times.
#[derive(Debug)]
pub struct Skeleton<const M: usize> {
    markers: usize,
    reference: [Option<[f32; 3]>; M],
    segment_of: [u16; M],
    sides: heapless::Vec<Side, M>,
    edges: heapless::Vec<Option<Edge>, M>,
    spheres: [SphereSums; M],
    poses: [Option<Pose>; M],
    /// Per segment, over the first pass: the sum of each frame's mean squared gap between its
    /// markers and their steady positions carried by its rigid frame, and the frames summed.
    fit: [(f32, u32); M],
    /// Segments parents first (the order poses are found in).
    order: [u16; M],
    pass: u8,
    phase: Phase,
}

impl<const M: usize> Skeleton<M> {
    /// A skeleton of `model`'s tree; `reference` holds each marker's steady-frame position.
    pub fn new(
        model: &Model<M>,
        reference: &[Option<[f32; 3]>],
        method: Method,
    ) -> Result<Self, Error> {
        let m = model.markers;
        if m > M || !model.indices_valid() {
            return Err(Error::TooManyMarkers {
                markers: count(m),
                capacity: count(M),
            });
        }
        if reference.len() != m {
            return Err(Error::FrameWidth {
                expected: count(m),
                got: count(reference.len()),
            });
        }
        let mut s = Skeleton {
            markers: m,
            reference: [None; M],
            segment_of: model.segment_of,
            sides: heapless::Vec::new(),
            edges: heapless::Vec::new(),
            spheres: [SphereSums::default(); M],
            poses: [None; M],
            fit: [(0.0, 0); M],
            order: [0; M],
            pass: 0,
            phase: Phase::Fit,
        };
        s.reference[..m].copy_from_slice(reference);
        for (id, seg) in model.segments.iter().enumerate() {
            let mut side = Side::default();
            // Its own markers carry the frame; the extended set (the parent's markers near the
            // joint, which only nearly follow this segment) only where they are too few. A full
            // set keeps its first MAX_SET markers: plenty for a rigid fit.
            for i in model.members(id as u16) {
                let _ = side.set.push(i);
            }
            side.rigid = kabsch(&side.set, &s.reference[..m], &s.reference[..m]).is_some();
            if !side.rigid {
                for &i in &seg.extended {
                    let _ = side.set.push(i);
                }
                side.rigid = kabsch(&side.set, &s.reference[..m], &s.reference[..m]).is_some();
            }
            // Capacity M ≥ segments: pushes cannot fail.
            let _ = s.sides.push(side);
        }
        for (id, seg) in model.segments.iter().enumerate() {
            let edge = seg.parent.map(|p| s.edge(model, id as u16, p, method));
            let _ = s.edges.push(edge);
        }
        s.parents_first(model);
        s.start_fitting();
        Ok(s)
    }

    /// `order`: every segment after its parent (depth first over a fixed stack; a segment no
    /// root reaches, which a valid model has not, comes last).
    fn parents_first(&mut self, model: &Model<M>) {
        let g = model.segments.len().min(M);
        let mut placed = [false; M];
        let mut n = 0;
        for _ in 0..g {
            for s in 0..g {
                let ready = match model.segments[s].parent {
                    None => true,
                    Some(p) => placed.get(p as usize).copied().unwrap_or(true),
                };
                if !placed[s] && ready {
                    placed[s] = true;
                    self.order[n] = s as u16;
                    n += 1;
                }
            }
        }
        for s in (0..g).filter(|&s| !placed[s]) {
            self.order[n] = s as u16;
            n += 1;
        }
    }

    /// Marks the edges the next fitting pass accumulates: not tried yet, their parent (and
    /// for SCoRE their child) carrying a frame; returns whether there is any.
    fn start_fitting(&mut self) -> bool {
        let mut any = false;
        for child in 0..self.edges.len() {
            let Some(mut e) = self.edges[child] else {
                continue;
            };
            let parent_rigid = self.sides[e.parent as usize].rigid;
            let child_rigid = self.sides[child].rigid;
            e.fitting = !e.tried && parent_rigid && (!e.score || child_rigid);
            any |= e.fitting;
            self.edges[child] = Some(e);
        }
        any
    }

    fn edge(&self, model: &Model<M>, child: u16, parent: u16, method: Method) -> Edge {
        let a = centroid(
            self.sides[parent as usize].set.iter().copied(),
            &self.reference,
        );
        let b = centroid(model.members(child), &self.reference);
        let rom_marker = model
            .members(child)
            .max_by_key(|&i| (model.present[i as usize], core::cmp::Reverse(i)))
            .unwrap_or(0);
        let rigid_child = self.sides[child as usize].rigid;
        Edge {
            parent,
            score: method == Method::Score && rigid_child,
            by_rotation: rigid_child,
            origin: (a + b) / 2.0,
            sums: ScoreSums::default(),
            centre: Vector3::zeros(),
            centre_child: Vector3::zeros(),
            free: 0,
            solved: false,
            residual2: 0.0,
            residuals: 0,
            extreme: Matrix3::identity(),
            far: -1.0,
            motion: 0.0,
            frames: 0,
            rom_marker,
            fitting: false,
            tried: false,
        }
    }

    /// Feeds one frame of the current pass (one entry per marker, `None` when missing); the
    /// segments' poses in it are then available from [`Skeleton::pose`].
    pub fn push_frame(&mut self, frame: &[Option<[f32; 3]>]) -> Result<(), Error> {
        self.check_width(frame)?;
        self.feed(frame, |s, g| s.own_pose(g, frame))
    }

    /// The poses in `frame` of the segments framed by their own markers (a rigid set of 3 or
    /// more), into `out` (one per segment; `None` for the others): what every pass of
    /// [`Skeleton::push_frame`] computes first. They do not change between passes, so a
    /// caller holding the frames can find them once, on several threads (`&self`), and feed
    /// them to [`Skeleton::push_frame_posed`].
    pub fn own_poses(
        &self,
        frame: &[Option<[f32; 3]>],
        out: &mut [Option<Pose>],
    ) -> Result<(), Error> {
        self.check_width(frame)?;
        for (g, o) in out.iter_mut().enumerate().take(self.sides.len()) {
            *o = self.own_pose(g, frame);
        }
        Ok(())
    }

    /// [`Skeleton::push_frame`] with the poses [`Skeleton::own_poses`] gave for this frame
    /// (`own`, one per segment); the segments framed by their joint are posed here.
    pub fn push_frame_posed(
        &mut self,
        frame: &[Option<[f32; 3]>],
        own: &[Option<Pose>],
    ) -> Result<(), Error> {
        self.check_width(frame)?;
        if own.len() < self.sides.len() {
            return Err(Error::FrameWidth {
                expected: count(self.sides.len()),
                got: count(own.len()),
            });
        }
        self.feed(frame, |_, g| own[g])
    }

    fn check_width(&self, frame: &[Option<[f32; 3]>]) -> Result<(), Error> {
        if frame.len() != self.markers {
            return Err(Error::FrameWidth {
                expected: count(self.markers),
                got: count(frame.len()),
            });
        }
        Ok(())
    }

    /// Segment `g`'s pose from its own markers in `frame` (`None` unless it is framed so).
    fn own_pose(&self, g: usize, frame: &[Option<[f32; 3]>]) -> Option<Pose> {
        let side = self.sides.get(g)?;
        let own = side.rigid && !side.by_joint;
        own.then(|| kabsch(&side.set, &self.reference[..self.markers], frame))
            .flatten()
    }

    /// One frame of the current pass, the segments framed by their own markers posed by
    /// `own_pose`.
    fn feed(
        &mut self,
        frame: &[Option<[f32; 3]>],
        own_pose: impl Fn(&Self, usize) -> Option<Pose>,
    ) -> Result<(), Error> {
        for k in 0..self.sides.len() {
            let g = self.order[k] as usize;
            let side = &self.sides[g];
            let pose = if !side.rigid {
                None
            } else if side.by_joint {
                self.pose_by_joint(g, frame)
            } else {
                own_pose(self, g)
            };
            self.poses[g] = pose;
            if let (0, Some(p)) = (self.pass, pose.as_ref()) {
                let reference = &self.reference[..self.markers];
                if let Some(sq) = mean_gap_sq(p, &self.sides[g].set, reference, frame) {
                    self.fit[g].0 += sq as f32;
                    self.fit[g].1 += 1;
                }
            }
        }
        for child in 0..self.edges.len() {
            self.update(child, frame);
        }
        Ok(())
    }

    fn pose_by_joint(&self, g: usize, frame: &[Option<[f32; 3]>]) -> Option<Pose> {
        let e = self.edges.get(g).copied().flatten()?;
        let parent = self.poses[e.parent as usize]?;
        let set = &self.sides[g].set;
        let refs = with_centre(set, &self.reference, e.centre);
        let now = with_centre(set, frame, parent.apply(&e.centre));
        kabsch(&LOCAL[..=set.len()], &refs, &now)
    }

    fn update(&mut self, child: usize, frame: &[Option<[f32; 3]>]) {
        let Some(mut e) = self.edges[child] else {
            return;
        };
        let Some(p) = self.poses[e.parent as usize] else {
            return;
        };
        let c = self.poses[child];
        match (self.phase, e.score, c) {
            (Phase::Fit, _, _) if !e.fitting => {}
            (Phase::Fit, true, Some(c)) => {
                e.sums.push(&p, &c, &e.origin);
                e.frames += 1;
            }
            (Phase::Fit, false, _) => {
                let mut seen = false;
                let own = self.segment_of.iter().zip(self.spheres.iter_mut());
                for ((&s, sums), x) in own.zip(frame.iter()) {
                    if let (true, Some(x)) = (s == child as u16, x) {
                        sums.push(&(p.invert(&vector(*x)) - e.origin));
                        seen = true;
                    }
                }
                e.frames += u32::from(seen);
            }
            (Phase::Residuals | Phase::Motion, _, _) if e.solved => {
                self.measure(&mut e, &p, c.as_ref(), frame, child)
            }
            _ => {}
        }
        self.edges[child] = Some(e);
    }

    /// Pass 2: residuals and the orientation furthest from the steady pose; pass 3: the
    /// angle from that orientation.
    fn measure(
        &mut self,
        e: &mut Edge,
        p: &Pose,
        c: Option<&Pose>,
        frame: &[Option<[f32; 3]>],
        child: usize,
    ) {
        let first = self.phase == Phase::Residuals;
        if first {
            if let (true, Some(c)) = (e.score, c) {
                let gap = p.apply(&e.centre) - c.apply(&e.centre_child);
                e.residual2 += gap.norm_squared();
                e.residuals += 1;
            } else if !e.score {
                for k in self.members(child as u16) {
                    if let Some(x) = frame[k] {
                        let s = &self.spheres[k];
                        let local = p.invert(&vector(x)) - e.origin;
                        let r = libm::sqrt(s.radius2(&(e.centre - e.origin)).max(0.0));
                        let d = (local - (e.centre - e.origin)).norm() - r;
                        e.residual2 += d * d;
                        e.residuals += 1;
                    }
                }
            }
        }
        let now = if e.by_rotation {
            let Some(c) = c else { return };
            p.r.transpose() * c.r
        } else {
            let Some(x) = frame[e.rom_marker as usize] else {
                return;
            };
            let u = p.invert(&vector(x)) - e.centre;
            Matrix3::from_columns(&[u, Vector3::zeros(), Vector3::zeros()])
        };
        let from = if first { self.rest(e) } else { e.extreme };
        let angle = if e.by_rotation {
            rigid::rotation_angle(&from, &now)
        } else {
            rigid::direction_angle(&from.column(0).into_owned(), &now.column(0).into_owned())
        };
        if first && angle > e.far {
            e.far = angle;
            e.extreme = now;
        }
        if !first {
            e.motion = e.motion.max(angle);
        }
    }

    /// The steady-pose orientation: no relative rotation, or the ROM marker's direction.
    fn rest(&self, e: &Edge) -> Matrix3<f64> {
        if e.by_rotation {
            return Matrix3::identity();
        }
        let x = self.reference[e.rom_marker as usize].map_or(e.centre, vector);
        Matrix3::from_columns(&[x - e.centre, Vector3::zeros(), Vector3::zeros()])
    }

    fn members(&self, s: u16) -> impl Iterator<Item = usize> + '_ {
        (0..self.markers).filter(move |&k| self.segment_of[k] == s)
    }

    /// Ends a pass; returns whether another pass over the frames is needed (at most
    /// [`MAX_PASSES`] in all).
    pub fn end_pass(&mut self) -> bool {
        self.pass = self.pass.saturating_add(1);
        self.phase = match self.phase {
            Phase::Fit => {
                for child in 0..self.edges.len() {
                    self.solve(child);
                }
                // Leave room for the two measuring passes.
                let room = self.pass.saturating_add(2) < MAX_PASSES;
                if room && self.frame_by_joints() && self.start_fitting() {
                    Phase::Fit
                } else {
                    Phase::Residuals
                }
            }
            Phase::Residuals => Phase::Motion,
            Phase::Motion | Phase::Done => Phase::Done,
        };
        if self.pass >= MAX_PASSES {
            self.phase = Phase::Done;
        }
        self.phase != Phase::Done
    }

    /// Gives a frame to each segment without one whose joint with its parent is now solved
    /// and whose markers with that centre are not collinear; returns whether any got one.
    fn frame_by_joints(&mut self) -> bool {
        let mut any = false;
        for g in 0..self.sides.len() {
            let Some(e) = self.edges[g] else { continue };
            if self.sides[g].rigid || !e.solved || !self.sides[e.parent as usize].rigid {
                continue;
            }
            let set = &self.sides[g].set;
            let refs = with_centre(set, &self.reference, e.centre);
            if kabsch(&LOCAL[..=set.len()], &refs, &refs).is_some() {
                self.sides[g].rigid = true;
                self.sides[g].by_joint = true;
                any = true;
            }
        }
        any
    }

    fn solve(&mut self, child: usize) {
        let Some(mut e) = self.edges[child] else {
            return;
        };
        if !e.fitting {
            return;
        }
        e.fitting = false;
        e.tried = true;
        if e.score {
            if let Some(s) = e.sums.solve() {
                e.centre = Vector3::new(s.x[0], s.x[1], s.x[2]) + e.origin;
                e.centre_child = Vector3::new(s.x[3], s.x[4], s.x[5]) + e.origin;
                e.free = s.free;
                e.solved = true;
            }
        } else {
            // Every child marker's sums, as accumulated (not only a rigid set's first MAX_SET).
            if let Some(s) = fit::sphere(self.members(child as u16).map(|k| &self.spheres[k])) {
                e.centre = s.x + e.origin;
                e.free = s.free;
                e.solved = true;
            }
        }
        self.edges[child] = Some(e);
    }

    /// The joint between segment `child` and its parent, after the last pass (`None` for the
    /// root or a segment id past the model).
    pub fn joint(&self, child: u16) -> Option<Result<Joint, Unavailable>> {
        let e = self.edges.get(child as usize).copied().flatten()?;
        if !self.sides[e.parent as usize].rigid {
            return Some(Err(Unavailable::ParentFrame));
        }
        if e.frames < MIN_FRAMES {
            return Some(Err(Unavailable::TooFewFrames { frames: e.frames }));
        }
        let motion = e.motion as f32;
        if !e.solved || self.phase != Phase::Done || motion < MIN_MOTION {
            return Some(Err(Unavailable::NoMotion { motion }));
        }
        let f = |v: Vector3<f64>| [v.x as f32, v.y as f32, v.z as f32];
        let residual = libm::sqrt(e.residual2 / (e.residuals.max(1) as f64)) as f32;
        Some(Ok(Joint {
            method: if e.score {
                Method::Score
            } else {
                Method::Sphere
            },
            centre: f(e.centre),
            centre_child: e.score.then(|| f(e.centre_child)),
            hinge: e.free > 0,
            residual,
            motion,
            frames: e.frames,
        }))
    }

    /// Segment `s`'s soft-tissue level (mm): the RMS gap between its markers and their steady
    /// positions carried by its rigid frame, over the first pass (`None` without a frame).
    pub fn rigid_rms(&self, s: u16) -> Option<f32> {
        let (sum, n) = *self.fit.get(s as usize)?;
        (n > 0).then(|| libm::sqrtf(sum / n as f32))
    }

    /// Each marker's steady-frame position, as given to [`Skeleton::new`].
    pub fn reference(&self) -> &[Option<[f32; 3]>] {
        &self.reference[..self.markers]
    }

    /// Segment `s`'s pose in the last frame pushed (`None` without a rigid frame there).
    pub fn pose(&self, s: u16) -> Option<&Pose> {
        self.poses.get(s as usize)?.as_ref()
    }

    /// Joint `child`'s position in the last frame pushed: the centre carried by the parent's
    /// pose (SCoRE: the mean of both frames' centres where the child has a pose too).
    pub fn position(&self, child: u16) -> Option<[f32; 3]> {
        let j = self.joint(child)?.ok()?;
        let e = self.edges.get(child as usize).copied().flatten()?;
        let p = self.pose(e.parent)?.apply(&vector(j.centre));
        let x = match (j.centre_child, self.pose(child)) {
            (Some(cc), Some(c)) => (p + c.apply(&vector(cc))) / 2.0,
            _ => p,
        };
        Some([x.x as f32, x.y as f32, x.z as f32])
    }
}

/// Indices `0..=MAX_SET`: a frame's points gathered by [`with_centre`], for [`kabsch`].
const LOCAL: [u16; MAX_SET + 1] = {
    let mut a = [0u16; MAX_SET + 1];
    let mut i = 0;
    while i <= MAX_SET {
        a[i] = i as u16;
        i += 1;
    }
    a
};

/// The positions in `points` of a segment's markers `set`, then its joint centre `centre`:
/// the points of a frame completed by its joint ([`Side::by_joint`]), the first
/// `set.len() + 1` of them used.
fn with_centre(
    set: &[u16],
    points: &[Option<[f32; 3]>],
    centre: Vector3<f64>,
) -> [Option<[f32; 3]>; MAX_SET + 1] {
    let mut out = [None; MAX_SET + 1];
    for (o, &i) in out.iter_mut().zip(set) {
        *o = points.get(i as usize).copied().flatten();
    }
    out[set.len().min(MAX_SET)] = Some([centre.x as f32, centre.y as f32, centre.z as f32]);
    out
}

/// The mean squared gap (mm²) between the markers of `set` present in `frame` and their
/// `reference` positions carried by `pose`; `None` when none is present in both.
pub(crate) fn mean_gap_sq(
    pose: &Pose,
    set: &[u16],
    reference: &[Option<[f32; 3]>],
    frame: &[Option<[f32; 3]>],
) -> Option<f64> {
    let (mut sum, mut n) = (0.0, 0u32);
    for &i in set {
        let (Some(Some(a)), Some(Some(b))) = (reference.get(i as usize), frame.get(i as usize))
        else {
            continue;
        };
        sum += (pose.apply(&vector(*a)) - vector(*b)).norm_squared();
        n += 1;
    }
    (n > 0).then(|| sum / f64::from(n))
}

#[cfg(test)]
mod tests;
