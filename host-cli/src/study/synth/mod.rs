//! Deterministic synthetic recordings of articulated rigs with known structure.
//!
//! A rest period (still pose, noise only), then every joint moves with two incommensurate
//! sines per axis within its range of motion, the root sways and turns; Gaussian noise on
//! every coordinate, soft-tissue wobble of each marker in its segment frame, and gaps of
//! random length. The truth lists segments, parents, joint markers (`ignore`) and each
//! joint centre's trajectory.

pub mod rigs;

use crate::recording::Recording;
use fbm_nostd::params::SignedAxis;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rigs::Rig;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Which rig to generate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize, Deserialize)]
pub enum RigKind {
    /// 15 segments, 54 markers.
    Human,
    /// 16 segments, 51 markers.
    Quadruped,
    /// 4 segments, 13 markers.
    Arm,
}

/// How much the joints move.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, Serialize, Deserialize)]
pub enum Motion {
    /// Every joint through its range of motion (a range-of-motion trial).
    #[default]
    Full,
    /// As in a walk: elbows and wrists (forearms and hands) hardly move, the rest does.
    Walk,
}

/// How soft tissue moves a marker on its segment.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, Serialize, Deserialize)]
pub enum Skin {
    /// Each marker wobbles on its own (two sines of 0.8–2 Hz per axis): the original model.
    #[default]
    Independent,
    /// Skin follows the joints, as real soft-tissue artefact does: a segment's markers move
    /// together along shared directions, in proportion to the angles of the segment's own
    /// joint and of its children's (a thigh's skin slides with the knee), each marker adding
    /// a third of its own. Its displacements have the independent wobble's mean size, but
    /// the shared part moves markers together, so distances within a segment change about a
    /// quarter as much (median within-segment R^E 14 mm against 53 mm at `soft` 15 mm).
    Locked,
}

/// Share of its range of motion a still joint moves through in a [`Motion::Walk`].
const STILL: f64 = 0.03;

impl Motion {
    /// The factor of segment `name`'s range of motion.
    fn factor(self, name: &str) -> f64 {
        let still = name.ends_with("_forearm") || name.ends_with("_hand");
        match self {
            Motion::Walk if still => STILL,
            _ => 1.0,
        }
    }
}

impl RigKind {
    /// The rig definition.
    pub fn rig(self) -> Rig {
        match self {
            RigKind::Human => rigs::human(),
            RigKind::Quadruped => rigs::quadruped(),
            RigKind::Arm => rigs::arm(),
        }
    }
}

/// Generator settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SynthOptions {
    /// Rig.
    pub rig: RigKind,
    /// Frames.
    pub frames: usize,
    /// Frame rate (Hz).
    pub rate: f64,
    /// Gaussian noise per coordinate (mm, standard deviation).
    pub noise: f64,
    /// Share of samples missing per marker.
    pub gaps: f64,
    /// Soft-tissue wobble amplitude (mm).
    pub soft: f64,
    /// Random seed.
    pub seed: u64,
    /// Up axis of the written coordinates (+Z or +Y).
    pub up: SignedAxis,
    /// How much the joints move.
    pub motion: Motion,
    /// Every joint turns ±this many degrees about each of its axes instead of its own range
    /// (`None`: the rig's ranges).
    pub amplitude: Option<f64>,
    /// How soft tissue moves (its size is `soft`).
    pub skin: Skin,
}

impl Default for SynthOptions {
    fn default() -> Self {
        Self {
            rig: RigKind::Human,
            frames: 5000,
            rate: 100.0,
            noise: 1.0,
            gaps: 0.0,
            soft: 2.0,
            seed: 1,
            up: SignedAxis::Z,
            motion: Motion::Full,
            amplitude: None,
            skin: Skin::Independent,
        }
    }
}

impl SynthOptions {
    /// Checks every option, naming the flag of the one that is out of range.
    pub fn validate(&self) -> crate::error::Result<()> {
        let ok = |v: f64, lo: f64, hi: f64| v.is_finite() && (lo..=hi).contains(&v);
        if self.frames == 0 {
            crate::bail!("--frames must be > 0");
        }
        if !(self.rate.is_finite() && self.rate > 0.0) {
            crate::bail!("--rate {}: must be a finite number of Hz > 0", self.rate);
        }
        if !ok(self.noise, 0.0, 1e3) {
            crate::bail!(
                "--noise {}: must be a finite number of mm in [0, 1000]",
                self.noise
            );
        }
        if !ok(self.soft, 0.0, 1e3) {
            crate::bail!(
                "--soft {}: must be a finite number of mm in [0, 1000]",
                self.soft
            );
        }
        if let Some(a) = self.amplitude.filter(|&a| !ok(a, 0.0, 90.0)) {
            crate::bail!("--amplitude {a}: must be a finite number of degrees in [0, 90]");
        }
        if !ok(self.gaps, 0.0, 0.95) {
            crate::bail!("--gaps {}: must be a share in [0, 0.95]", self.gaps);
        }
        Ok(())
    }
}

pub use crate::study::truth::{JointTruth, Truth};

type Mat = [[f64; 3]; 3];

fn mul(a: &Mat, b: &Mat) -> Mat {
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    r
}

fn apply(a: &Mat, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2])
}

/// Rotation by XYZ Euler angles in degrees (x first).
fn rot(deg: [f64; 3]) -> Mat {
    let [x, y, z] = deg.map(|d| d * PI / 180.0);
    let rx = [
        [1.0, 0.0, 0.0],
        [0.0, x.cos(), -x.sin()],
        [0.0, x.sin(), x.cos()],
    ];
    let ry = [
        [y.cos(), 0.0, y.sin()],
        [0.0, 1.0, 0.0],
        [-y.sin(), 0.0, y.cos()],
    ];
    let rz = [
        [z.cos(), -z.sin(), 0.0],
        [z.sin(), z.cos(), 0.0],
        [0.0, 0.0, 1.0],
    ];
    mul(&rz, &mul(&ry, &rx))
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// Two sines with random frequencies and phases: a smooth signal in [-1, 1].
#[derive(Clone, Copy)]
struct Wave {
    f: [f64; 2],
    p: [f64; 2],
}

impl Wave {
    fn new(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> Self {
        Self {
            f: [rng.random_range(lo..hi), rng.random_range(hi..2.5 * hi)],
            p: [
                rng.random_range(0.0..2.0 * PI),
                rng.random_range(0.0..2.0 * PI),
            ],
        }
    }
    fn at(&self, t: f64) -> f64 {
        0.65 * (2.0 * PI * self.f[0] * t + self.p[0]).sin()
            + 0.35 * (2.0 * PI * self.f[1] * t + self.p[1]).sin()
    }
}

/// Motion envelope: 0 during the rest period, a smooth ramp to 1 over one second.
fn envelope(t: f64, rest: f64) -> f64 {
    let x = ((t - rest) / 1.0).clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// The directions locked skin moves along: per segment, one shared direction for each angle
/// of each joint that drives it (its own and its children's), and per marker its own.
struct LockedSkin {
    /// `[segment]`: the driving segments (itself first, then its children).
    drivers: Vec<Vec<usize>>,
    /// `[segment][driver][angle]` shared direction.
    shared: Vec<Vec<[[f64; 3]; 3]>>,
    /// `[marker][driver][angle]` the marker's own direction (a third of the shared one's size).
    own: Vec<Vec<[[f64; 3]; 3]>>,
}

impl LockedSkin {
    /// Directions drawn from their own stream (`seed`), so the independent model's recording
    /// is the same with or without them.
    fn new(rig: &Rig, segment_of: impl Iterator<Item = usize>, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed_5c1e);
        let unit = |rng: &mut ChaCha8Rng| {
            let v: [f64; 3] = [0; 3].map(|_| rng.sample::<f64, _>(StandardNormal));
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt().max(1e-9);
            v.map(|c| c / n)
        };
        let drivers: Vec<Vec<usize>> = (0..rig.segments.len())
            .map(|s| {
                let children =
                    (0..rig.segments.len()).filter(|&c| rig.segments[c].parent == Some(s));
                std::iter::once(s).chain(children).collect()
            })
            .collect();
        let shared = drivers
            .iter()
            .map(|d| d.iter().map(|_| [0; 3].map(|_| unit(&mut rng))).collect())
            .collect();
        let own = segment_of
            .map(|s| {
                drivers[s]
                    .iter()
                    .map(|_| [0; 3].map(|_| unit(&mut rng).map(|c| c / 3.0)))
                    .collect()
            })
            .collect();
        LockedSkin {
            drivers,
            shared,
            own,
        }
    }

    /// Marker `k`'s displacement on segment `s` (its frame, mm) at the joints' `shares`.
    fn at(&self, k: usize, s: usize, shares: &[[f64; 3]], soft: f64) -> [f64; 3] {
        let mut v = [0.0; 3];
        for (j, &d) in self.drivers[s].iter().enumerate() {
            let Some(share) = shares.get(d) else { continue };
            for (a, &g) in share.iter().enumerate() {
                for (c, vc) in v.iter_mut().enumerate() {
                    *vc += g * (self.shared[s][j][a][c] + self.own[k][j][a][c]);
                }
            }
        }
        // Each axis sums 3 terms a driver of variance ≈ 0.27 × 0.37 (a share's square times
        // a direction's component), 0.3 a driver: scaled to the independent wobble's 0.27.
        let drivers = self.drivers[s].len().max(1) as f64;
        v.map(|c| soft * c * (0.9 / drivers).sqrt())
    }
}

/// Generates the recording and its truth.
pub fn generate(o: &SynthOptions) -> (Recording, Truth) {
    let rig = o.rig.rig();
    let mut rng = ChaCha8Rng::seed_from_u64(o.seed);
    let joint_waves: Vec<[Wave; 3]> = rig
        .segments
        .iter()
        .map(|_| [0; 3].map(|_| Wave::new(&mut rng, 0.12, 0.45)))
        .collect();
    let root_waves: [Wave; 4] = [0; 4].map(|_| Wave::new(&mut rng, 0.04, 0.15));
    let markers: Vec<(usize, &rigs::MarkerDef)> = rig
        .segments
        .iter()
        .enumerate()
        .flat_map(|(s, seg)| seg.markers.iter().map(move |m| (s, m)))
        .collect();
    let soft_waves: Vec<[Wave; 3]> = markers
        .iter()
        .map(|_| [0; 3].map(|_| Wave::new(&mut rng, 0.8, 2.0)))
        .collect();
    let locked = LockedSkin::new(&rig, markers.iter().map(|&(s, _)| s), o.seed);
    // N(0, noise) as rand_distr's Normal computes it (mean + sd·z), without its constructor's
    // failure: a noise that SynthOptions::validate would refuse counts as none.
    let sd = if o.noise.is_finite() && o.noise > 0.0 {
        o.noise
    } else {
        0.0
    };
    let noise = |rng: &mut ChaCha8Rng| 0.0 + sd * rng.sample::<f64, _>(StandardNormal);
    let rest = (1.0f64).max(0.1 * o.frames as f64 / o.rate);
    let m = markers.len();
    let to_out = |p: [f64; 3]| up_frame(o.up, p).map(|c| c as f32);
    let mut samples = Vec::with_capacity(o.frames * m);
    let mut joints: Vec<Vec<[f32; 3]>> = vec![Vec::with_capacity(o.frames); rig.segments.len()];
    let mut floor_z: Option<f64> = None;
    for f in 0..o.frames {
        let t = f as f64 / o.rate;
        let env = envelope(t, rest);
        let Pose {
            frames_r,
            frames_p,
            shares,
        } = pose(&rig, o, &joint_waves, &root_waves, t, env);
        let clean: Vec<[f64; 3]> = markers
            .iter()
            .enumerate()
            .map(|(k, (s, mk))| {
                let wob = match o.skin {
                    Skin::Independent => [0, 1, 2].map(|d| o.soft * env * soft_waves[k][d].at(t)),
                    Skin::Locked => locked.at(k, *s, &shares, o.soft),
                };
                add(frames_p[*s], apply(&frames_r[*s], add(mk.offset, wob)))
            })
            .collect();
        let lowest = clean.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min);
        let floor = *floor_z.get_or_insert(lowest);
        let lift = if rig.grounded { floor - lowest } else { 0.0 };
        for p in &clean {
            let p = [
                p[0] + noise(&mut rng),
                p[1] + noise(&mut rng),
                p[2] + lift + noise(&mut rng),
            ];
            samples.push(Some(to_out(p)));
        }
        for (s, p) in frames_p.iter().enumerate() {
            joints[s].push(to_out([p[0], p[1], p[2] + lift]));
        }
    }
    punch_gaps(&mut samples, m, o, &mut rng);
    let rec = Recording::new(
        markers.iter().map(|(_, mk)| mk.label.clone()).collect(),
        o.rate as f32,
        samples,
        o.up,
    );
    (rec, truth_of(&rig, joints))
}

/// Every segment's frame at one time.
struct Pose {
    /// Rotation of each segment.
    frames_r: Vec<Mat>,
    /// Position of each segment's joint.
    frames_p: Vec<[f64; 3]>,
    /// Each joint's angles as shares of their ranges (what locked skin follows).
    shares: Vec<[f64; 3]>,
}

/// The segments' frames at time `t` (`env`: the motion's envelope then), by forward
/// kinematics from the root (no random draw: the generator's stream is unchanged).
fn pose(
    rig: &Rig,
    o: &SynthOptions,
    joint_waves: &[[Wave; 3]],
    root_waves: &[Wave; 4],
    t: f64,
    env: f64,
) -> Pose {
    let mut frames_r: Vec<Mat> = Vec::with_capacity(rig.segments.len());
    // Each joint's angles as shares of their ranges (what locked skin follows).
    let mut shares: Vec<[f64; 3]> = Vec::with_capacity(rig.segments.len());
    let mut frames_p: Vec<[f64; 3]> = Vec::with_capacity(rig.segments.len());
    for (s, seg) in rig.segments.iter().enumerate() {
        let w = &joint_waves[s];
        let rom = o.motion.factor(&seg.name);
        let range = |d: usize| {
            o.amplitude
                .map_or(seg.rom[d], |a| a * (seg.rom[d] != 0.0) as u8 as f64)
        };
        let angles = [0, 1, 2].map(|d| seg.rest[d] + rom * range(d) * env * w[d].at(t));
        shares.push([0, 1, 2].map(|d| rom * env * w[d].at(t) * (range(d) != 0.0) as u8 as f64));
        let local = rot(angles);
        let (r, p) = match seg.parent {
            None => {
                let (amp, yaw) = rig.root_motion;
                let shift = [0, 1, 2].map(|d| amp[d] * env * root_waves[d].at(t));
                let yaw_r = rot([0.0, 0.0, yaw * env * root_waves[3].at(t)]);
                (mul(&yaw_r, &local), add(seg.joint, shift))
            }
            Some(pi) => (
                mul(&frames_r[pi], &local),
                add(frames_p[pi], apply(&frames_r[pi], seg.joint)),
            ),
        };
        frames_r.push(r);
        frames_p.push(p);
    }
    Pose {
        frames_r,
        frames_p,
        shares,
    }
}

/// The generator's Z-up point `p` in axes whose `up` is the generator's +Z: a proper
/// rotation (handedness kept), the identity for +Z, (x, z, -y) for +Y (OpenSim's frame).
pub fn up_frame(up: SignedAxis, p: [f64; 3]) -> [f64; 3] {
    let [x, y, z] = p;
    match (up.axis % 3, up.negative) {
        (2, false) => [x, y, z],
        (2, true) => [x, -y, -z],
        (1, false) => [x, z, -y],
        (1, true) => [x, -z, y],
        (_, false) => [z, x, y],
        (_, true) => [-z, x, -y],
    }
}

/// Removes runs of random length until `gaps` of each marker's samples are missing.
fn punch_gaps(samples: &mut [Option<[f32; 3]>], m: usize, o: &SynthOptions, rng: &mut ChaCha8Rng) {
    let n = o.frames;
    if n == 0 || o.gaps <= 0.0 {
        return;
    }
    let target = ((o.gaps.min(0.95)) * n as f64) as usize;
    for k in 0..m {
        let mut missing = 0;
        let mut guard = 0;
        while missing < target && guard < 100_000 {
            guard += 1;
            let len = 1 + (rng.random::<f64>().powi(2) * 60.0) as usize;
            let start = rng.random_range(0..n);
            for f in start..(start + len).min(n) {
                let s = &mut samples[f * m + k];
                if s.is_some() && missing < target {
                    *s = None;
                    missing += 1;
                }
            }
        }
    }
}

fn truth_of(rig: &Rig, joints: Vec<Vec<[f32; 3]>>) -> Truth {
    let mut t = Truth::default();
    for (s, seg) in rig.segments.iter().enumerate() {
        let labels = seg
            .markers
            .iter()
            .filter(|m| !m.at_joint)
            .map(|m| m.label.clone())
            .collect();
        t.segments.insert(seg.name.clone(), labels);
        t.ignore.extend(
            seg.markers
                .iter()
                .filter(|m| m.at_joint)
                .map(|m| m.label.clone()),
        );
        if let Some(p) = seg.parent {
            let parent = rig.segments[p].name.clone();
            t.parents.insert(seg.name.clone(), parent.clone());
            t.joints.insert(
                seg.name.clone(),
                JointTruth {
                    parent,
                    // 0.01 mm is far below any noise level and keeps truth files small.
                    trajectory: joints[s]
                        .iter()
                        .map(|p| p.map(|c| (c * 100.0).round() / 100.0))
                        .collect(),
                },
            );
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deterministic_and_rigid() {
        let o = SynthOptions {
            frames: 300,
            noise: 0.0,
            soft: 0.0,
            ..SynthOptions::default()
        };
        let (a, ta) = generate(&o);
        let (b, _) = generate(&o);
        assert_eq!(a, b);
        assert_eq!(a.markers(), 54);
        assert_eq!(ta.segments.len(), 15);
        assert_eq!(ta.parents.len(), 14);
        // Without noise and soft tissue, markers of one segment keep their distances.
        let idx = |l: &str| a.labels.iter().position(|x| x == l).unwrap();
        let d = |f: usize, i: usize, j: usize| {
            let (p, q) = (a.frame(f)[i].unwrap(), a.frame(f)[j].unwrap());
            ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
        };
        let (i, j) = (idx("LTHA"), idx("LTHC"));
        let d0 = d(0, i, j);
        for f in (0..300).step_by(17) {
            assert!((d(f, i, j) - d0).abs() < 0.01);
        }
    }

    #[test]
    fn gaps_reach_their_share_and_y_up_rotates() {
        let o = SynthOptions {
            frames: 1000,
            gaps: 0.2,
            up: SignedAxis::Y,
            rig: RigKind::Arm,
            ..SynthOptions::default()
        };
        let (r, _) = generate(&o);
        let missing = r.samples.iter().filter(|s| s.is_none()).count();
        let share = missing as f64 / r.samples.len() as f64;
        assert!((share - 0.2).abs() < 0.01, "{share}");
        // The base sits 1.4 m up: along +Y when Y is up.
        let top = r
            .frame(0)
            .iter()
            .flatten()
            .map(|p| p[1])
            .fold(f32::MIN, f32::max);
        assert!(top > 1300.0, "{top}");
        assert!(r.frame(0).iter().flatten().all(|p| p[2].abs() < 500.0));
    }
}
