//! Top-down / centre-boundary processing order (paper §3.3, DESIGN §5).
//!
//! PC1 of the steady pose is the main body axis; its sign points up. `Up::Auto` takes the
//! file's convention (C3D +Z, TRC +Y) unless the data clearly say otherwise. The evidence is
//! the floor: subjects stand on it, so along the true up direction the lowest marker of each
//! frame stays at nearly the same height, while along a horizontal direction the most extreme
//! marker follows every turn, step and reach. For each of the six signed axes the core keeps
//! the standard deviation of the per-frame lowest marker; another axis replaces the
//! convention only when its deviation is less than half the convention's, and only if its
//! lowest marker changed at least once: a motionless object holding an extreme frame after
//! frame (starting blocks behind a sprinter, a wheelchair's fixed marker, a mounted base) is
//! steady there without being a floor. The host gives a file's own statement of up (C3D
//! `POINT:Y_SCREEN`) as a fixed axis, ahead of both.
//! The floor replaces the convention (or a file's declaration, which stands in for it) only
//! where the body, over the whole recording, does not stand along the convention. A body that is then horizontal (|PC1·up| < 0.3 in the steady pose and over
//! the whole recording: a quadruped, a prone subject) is oriented by `root_marker`
//! if given, else towards the end whose extreme markers are higher (heads are carried above
//! tails), with a warning.

use crate::error::Error;
use crate::params::{Params, SignedAxis, Up};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// |PC1·up| below which the body counts as horizontal (PC1 within 17.5° of the floor).
/// Measured on every recording of the shared data: upright subjects reach down to 0.32 (a
/// golf swing, C3D.ORG sample 13) and 0.47 (markers_analogs); lying or crawling subjects and
/// props reach 0.19 at most (MotionMonitor's sample 24; the prone trials of
/// aclouthier-auto-marker-label 0.004 and 0.008).
pub const HORIZONTAL: f32 = 0.3;

/// The main axis and how its direction was chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Axis {
    /// Unit PC1, pointing to the top of the body.
    pub pc1: [f32; 3],
    /// Up direction used.
    pub up: SignedAxis,
    /// The up direction came from the data, not the file's convention.
    pub up_from_data: bool,
    /// The body lies horizontally.
    pub horizontal: bool,
    /// The top marker P0.
    pub top: u16,
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross_norm(a: [f32; 3], b: [f32; 3]) -> f32 {
    let c = [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ];
    libm::sqrtf(dot(c, c))
}

/// First principal component of the points `pose[i]` for `i` in `used`.
pub fn pc1(pose: &[[f32; 3]], used: &[u16]) -> Result<[f32; 3], Error> {
    if used.is_empty() {
        return Err(Error::NoSteadyFrame);
    }
    let cov = scatter(used.iter().map(|&i| pose[i as usize]));
    if cov.iter().any(|x| !x.is_finite()) {
        return Err(Error::NoSteadyFrame);
    }
    Ok(principal(cov).unwrap_or([0.0, 0.0, 1.0]))
}

/// The scatter of `points` about their centroid, per point: Σ (x − c)(x − c)ᵀ / n (zero
/// without points). [`pc1`] of a pose and the tracker's body axis over the whole recording
/// ([`crate::steady::MarkerSummary::whole_axis`]) are both its main axis.
pub fn scatter(points: impl Iterator<Item = [f32; 3]> + Clone) -> Matrix3<f32> {
    let n = points.clone().count() as f32;
    let mut cov = Matrix3::<f32>::zeros();
    if n == 0.0 {
        return cov;
    }
    let mut c = [0.0f32; 3];
    for p in points.clone() {
        for (cd, pd) in c.iter_mut().zip(p) {
            *cd += pd;
        }
    }
    let c = [c[0] / n, c[1] / n, c[2] / n];
    for p in points {
        let v = sub(p, c);
        for r in 0..3 {
            for k in 0..3 {
                cov[(r, k)] += v[r] * v[k] / n;
            }
        }
    }
    cov
}

/// The unit eigenvector of the largest eigenvalue of the symmetric `cov` (sign arbitrary),
/// `None` when it cannot be found.
pub fn principal(cov: Matrix3<f32>) -> Option<[f32; 3]> {
    let eig = SymmetricEigen::try_new(cov, f32::EPSILON, 256)?;
    let mut best = 0;
    for k in 1..3 {
        if eig.eigenvalues[k] > eig.eigenvalues[best] {
            best = k;
        }
    }
    let v: Vector3<f32> = eig.eigenvectors.column(best).into_owned();
    let len = v.norm();
    if len.is_nan() || len <= 0.0 {
        return None;
    }
    Some([v[0] / len, v[1] / len, v[2] / len])
}

/// Index of a signed axis in the floor statistics (+x, +y, +z, −x, −y, −z).
fn floor_index(a: SignedAxis) -> usize {
    (a.axis % 3) as usize + if a.negative { 3 } else { 0 }
}

/// The up direction by the rule of this module's documentation; `floor_sd[i]` is the standard
/// deviation of the per-frame lowest marker along signed axis `i`, `floor_switches[i]` how
/// often that marker changed. An axis whose lowest marker never changed is held by a
/// motionless object (starting blocks, a prop, a fixed mount), not a floor people stand on, and
/// cannot replace the convention. True when the data overrode the convention.
pub fn choose_up(p: &Params, floor: &Floor, whole: Option<[f32; 3]>) -> (SignedAxis, bool) {
    let (floor_sd, floor_switches) = (floor.sd, floor.switches);
    let conv = match p.up {
        Up::Fixed(a) => return (a, false),
        Up::Auto => p.convention_up,
    };
    let mut best = conv;
    for i in 0..6u8 {
        let a = SignedAxis {
            axis: i % 3,
            negative: i >= 3,
        };
        let floor = floor_switches[i as usize] > 0;
        if floor && floor_sd[i as usize] < floor_sd[floor_index(best)] {
            best = a;
        }
    }
    let clear = floor_sd[floor_index(best)] < 0.5 * floor_sd[floor_index(conv)];
    // Over the whole recording ([`crate::steady::MarkerSummary::whole_axis`]), the floor
    // replaces the convention only where the body does not stand along the convention
    // ([`HORIZONTAL`]): a walker's head can be steadier than the feet (a floor at the top:
    // evart.c3d), and that turns no standing body; a quadruped lies flat along every axis but
    // its floor's. Upside-down declarations are the readers' to judge (`upaxis`), on the
    // extremes of both ends.
    let turns = whole.is_none_or(|w| libm::fabsf(dot(w, conv.vector())) < HORIZONTAL);
    if best != conv && clear && turns {
        (best, true)
    } else {
        (conv, false)
    }
}

/// Mean height of the markers in the top (`top` = true) or bottom fifth along `axis`.
fn end_height(pose: &[[f32; 3]], used: &[u16], axis: [f32; 3], up: [f32; 3], top: bool) -> f32 {
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for &i in used {
        let t = dot(axis, pose[i as usize]);
        lo = lo.min(t);
        hi = hi.max(t);
    }
    let cut = 0.2 * (hi - lo);
    let (mut sum, mut n) = (0.0f32, 0u32);
    for &i in used {
        let t = dot(axis, pose[i as usize]);
        if (top && t >= hi - cut) || (!top && t <= lo + cut) {
            sum += dot(up, pose[i as usize]);
            n += 1;
        }
    }
    sum / n.max(1) as f32
}

/// The floor statistics [`choose_up`] reads: per signed axis, the standard deviation of the
/// per-frame lowest marker and how often that marker changed.
#[derive(Clone, Copy, Debug)]
pub struct Floor<'a> {
    /// Standard deviations (+x, +y, +z, −x, −y, −z).
    pub sd: &'a [f32; 6],
    /// Changes of the lowest marker.
    pub switches: &'a [u32; 6],
}

/// Orients PC1 and picks P0; `whole` is the body's axis over the whole recording
/// ([`crate::steady::MarkerSummary::whole_axis`]).
pub fn main_axis(
    p: &Params,
    pose: &[[f32; 3]],
    used: &[u16],
    floor: &Floor,
    whole: Option<[f32; 3]>,
) -> Result<Axis, Error> {
    let mut a = pc1(pose, used)?;
    let (up, up_from_data) = choose_up(p, floor, whole);
    let u = up.vector();
    // Horizontal where both the steady pose and the whole recording lie flat: one pose (the
    // steadiest frame with a leg raised, an arabesque) does not lay a standing subject down,
    // and where it lies across the body's axis, the up axis itself orders the markers. (The
    // whole recording's axis alone would lay down a subject whose hands' 40 markers reach
    // out: A.R.T.'s hands sample, 0.17.)
    let across = libm::fabsf(dot(a, u)) < HORIZONTAL;
    let stands = whole.is_some_and(|w| libm::fabsf(dot(w, u)) >= HORIZONTAL);
    let horizontal = across && !stands;
    if across && stands {
        a = u;
    }
    let along = dot(a, u);
    let flip = if !horizontal {
        along < 0.0
    } else if let Some(r) = p.root_marker.filter(|r| used.contains(r)) {
        let c = centroid(pose, used);
        dot(a, sub(pose[r as usize], c)) < 0.0
    } else {
        end_height(pose, used, a, u, false) > end_height(pose, used, a, u, true)
    };
    if flip {
        a = [-a[0], -a[1], -a[2]];
    }
    let top = match p.root_marker.filter(|r| used.contains(r)) {
        Some(r) => r,
        None => {
            let mut best = used[0];
            for &i in used {
                if dot(a, pose[i as usize]) > dot(a, pose[best as usize]) {
                    best = i;
                }
            }
            best
        }
    };
    Ok(Axis {
        pc1: a,
        up,
        up_from_data,
        horizontal,
        top,
    })
}

fn centroid(pose: &[[f32; 3]], used: &[u16]) -> [f32; 3] {
    let mut c = [0.0f32; 3];
    for &i in used {
        for d in 0..3 {
            c[d] += pose[i as usize][d];
        }
    }
    let n = used.len().max(1) as f32;
    [c[0] / n, c[1] / n, c[2] / n]
}

/// Writes the TDCB order of `used` into `order` (same length): bucket by D^TD, then D^CB,
/// then marker index.
pub fn order(pose: &[[f32; 3]], used: &[u16], axis: &Axis, buckets: u8, order: &mut [u16]) {
    let p0 = pose[axis.top as usize];
    let td = |i: u16| -dot(axis.pc1, sub(pose[i as usize], p0));
    let cb = |i: u16| cross_norm(axis.pc1, sub(pose[i as usize], p0));
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for &i in used {
        lo = lo.min(td(i));
        hi = hi.max(td(i));
    }
    let width = (hi - lo) / buckets.max(1) as f32;
    let bucket = |i: u16| -> u32 {
        if width > 0.0 {
            (((td(i) - lo) / width) as u32).min(buckets as u32 - 1)
        } else {
            0
        }
    };
    let n = used.len().min(order.len());
    order[..n].copy_from_slice(&used[..n]);
    // Insertion sort: stable, bounded, no allocation; M is small.
    for i in 1..n {
        let mut j = i;
        while j > 0 {
            let (x, y) = (order[j - 1], order[j]);
            let kx = (bucket(x), cb(x));
            let ky = (bucket(y), cb(y));
            let after = kx.0 > ky.0 || (kx.0 == ky.0 && (kx.1 > ky.1 || (kx.1 == ky.1 && x > y)));
            if !after {
                break;
            }
            order.swap(j - 1, j);
            j -= 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FLAT_FLOOR: Floor = Floor {
        sd: &[1.0; 6],
        switches: &[1; 6],
    };

    /// A symmetric stick figure standing along +Z (so PC1 is exactly Z).
    fn figure() -> [[f32; 3]; 10] {
        [
            [0.0, 0.0, 1700.0],    // 0 head
            [-200.0, 0.0, 1450.0], // 1 left shoulder
            [200.0, 0.0, 1450.0],  // 2 right shoulder
            [-700.0, 0.0, 1400.0], // 3 left hand
            [700.0, 0.0, 1400.0],  // 4 right hand
            [0.0, 0.0, 1000.0],    // 5 pelvis
            [-100.0, 0.0, 500.0],  // 6 left knee
            [100.0, 0.0, 500.0],   // 7 right knee
            [-100.0, 0.0, 50.0],   // 8 left foot
            [100.0, 0.0, 50.0],    // 9 right foot
        ]
    }

    #[test]
    fn known_pose_gives_head_first_feet_last() {
        let pose = figure();
        let used: [u16; 10] = [9, 8, 7, 6, 5, 4, 3, 2, 1, 0];
        let p = Params {
            up: Up::Fixed(SignedAxis::Z),
            ..Params::default()
        };
        let axis = main_axis(&p, &pose, &used, &FLAT_FLOOR, None).unwrap();
        assert!(axis.pc1[2] > 0.999, "{:?}", axis.pc1);
        assert_eq!(axis.top, 0);
        let mut o = [0u16; 10];
        order(&pose, &used, &axis, 10, &mut o);
        // D^TD = 1700 - z, buckets of 165 mm: head 0; shoulders (250) and hands (300) share
        // bucket 1 and sort by D^CB (200 < 700), left before right on ties; pelvis 4;
        // knees 7; feet 9.
        assert_eq!(o, [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]);
    }

    #[test]
    fn auto_up_follows_a_clearly_steadier_floor() {
        let p = Params {
            up: Up::Auto,
            convention_up: SignedAxis::Y,
            ..Params::default()
        };
        // The floor rule on per-axis SDs and lowest-marker changes, with the body's axis over
        // the whole recording (`None`: not known).
        let up = |sd: [f32; 6], switches: [u32; 6], whole: Option<[f32; 3]>| {
            choose_up(
                &p,
                &Floor {
                    sd: &sd,
                    switches: &switches,
                },
                whole,
            )
        };
        // Lowest marker along +z barely moves; along +y (the convention) it moves a lot.
        let sd = [300.0, 200.0, 20.0, 300.0, 250.0, 90.0];
        let moving = [5; 6];
        assert_eq!(up(sd, moving, None), (SignedAxis::Z, true));
        // Not clearly steadier (more than half the convention's deviation): keep +y.
        let close = [300.0, 30.0, 20.0, 300.0, 250.0, 90.0];
        assert_eq!(up(close, moving, None), (SignedAxis::Y, false));
        // Steadiest along −x, but one marker held that extreme in every frame (starting
        // blocks, a fixed prop): no floor; the next steadiest, +z, is a floor and wins.
        let held = [5, 5, 5, 0, 5, 5];
        assert_eq!(
            up([300.0, 200.0, 20.0, 1.0, 250.0, 90.0], held, None),
            (SignedAxis::Z, true)
        );
        // The same with +z not clearly steadier than +y: the convention stays.
        assert_eq!(
            up([300.0, 30.0, 20.0, 1.0, 250.0, 90.0], held, None),
            (SignedAxis::Y, false)
        );
        // Over the whole recording the body stands along the convention (+y): a steadier
        // extreme elsewhere (a walker's head, a floor at the top) does not turn it; a body
        // that stands along +z does turn.
        assert_eq!(
            up(sd, moving, Some([0.1, 0.99, 0.1])),
            (SignedAxis::Y, false)
        );
        assert_eq!(
            up(sd, moving, Some([0.1, 0.1, 0.99])),
            (SignedAxis::Z, true)
        );
        // A quadruped lies flat along both: its floor decides.
        assert_eq!(
            up(sd, moving, Some([0.99, 0.1, 0.1])),
            (SignedAxis::Z, true)
        );
        // A fixed axis is never overridden.
        let fixed = Params {
            up: Up::Fixed(SignedAxis {
                axis: 0,
                negative: true,
            }),
            ..p
        };
        assert!(
            !choose_up(
                &fixed,
                &Floor {
                    sd: &[300.0, 200.0, 20.0, 300.0, 250.0, 90.0],
                    switches: &[5; 6]
                },
                None
            )
            .1
        );
    }

    #[test]
    fn horizontal_body_points_to_the_higher_end() {
        // A dog along X, Z up: head end (x = 1600) higher than the tail end (x = 0).
        let pose = [
            [1600.0, 0.0, 700.0],
            [1400.0, 0.0, 600.0],
            [800.0, 0.0, 550.0],
            [0.0, 0.0, 500.0],
            [1400.0, 0.0, 0.0],
            [200.0, 0.0, 0.0],
        ];
        let used: [u16; 6] = [0, 1, 2, 3, 4, 5];
        let p = Params {
            convention_up: SignedAxis::Z,
            ..Params::default()
        };
        let axis = main_axis(&p, &pose, &used, &FLAT_FLOOR, None).unwrap();
        assert!(axis.horizontal);
        assert!(!axis.up_from_data);
        assert!(axis.pc1[0] > 0.0);
        assert_eq!(axis.top, 0);
    }

    /// A dancer who stands and moves for most of the recording and holds an arabesque (torso
    /// forward, a leg raised behind: the body's axis within 17° of the floor) as the stillest
    /// stretch, so the steady frame is the arabesque: the whole recording stands her up.
    #[test]
    fn a_standing_subject_with_a_leg_raised_in_the_steady_frame_is_not_horizontal() {
        use crate::steady::Tracker;
        let standing: [[f32; 3]; 8] = [
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 450.0],
            [0.0, 0.0, 900.0],
            [0.0, 0.0, 1200.0],
            [0.0, 0.0, 1450.0],
            [0.0, 0.0, 1650.0],
            [150.0, 0.0, 450.0],
            [150.0, 0.0, 50.0],
        ];
        let arabesque: [[f32; 3]; 8] = [
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 450.0],
            [0.0, 0.0, 900.0],
            [350.0, 0.0, 980.0],
            [650.0, 0.0, 1030.0],
            [900.0, 0.0, 1060.0],
            [-500.0, 0.0, 930.0],
            [-1000.0, 0.0, 960.0],
        ];
        let mut t = Tracker::<8>::new(8, 0.5).unwrap();
        let frame = |pose: &[[f32; 3]; 8], sway: f32| {
            pose.map(|p| Some([p[0] + sway * p[2] / 1650.0, p[1] + sway, p[2]]))
        };
        for f in 0..300 {
            t.push(&frame(&standing, 60.0 * libm::sinf(f as f32 * 0.2)))
                .unwrap();
        }
        for _ in 0..40 {
            t.push(&frame(&arabesque, 0.0)).unwrap();
        }
        let s = t.summary();
        assert!(s.steady_frame >= 300, "the arabesque is the steady frame");
        let used: [u16; 8] = [0, 1, 2, 3, 4, 5, 6, 7];
        let p = Params::default();
        let pose = &s.steady_pose[..8];
        let flat = main_axis(&p, pose, &used, &FLAT_FLOOR, None).unwrap();
        assert!(flat.horizontal, "the steady pose alone lies flat");
        let axis = main_axis(&p, pose, &used, &FLAT_FLOOR, s.whole_axis()).unwrap();
        assert!(!axis.horizontal);
        // Ordered along up: the head's marker is the top.
        assert_eq!(axis.pc1, [0.0, 0.0, 1.0]);
        assert_eq!(axis.top, 5);
    }
}
