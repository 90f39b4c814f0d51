//! Where a label should be in a frame: its rigid pattern's partners that are labelled there,
//! fitted to the pattern's shape by Kabsch (a rotation, never a mirror), carry the label's
//! own position in; and the pair distance ranges a candidate point is judged by.

use super::Scene;
use crate::infer::subject::{PairStats, Subject};

/// A point is on its label's place within this many times the label's normal residual.
pub const K: f32 = 3.0;

/// … and never closer than this (mm): camera noise and soft tissue of the best-fixed marker.
pub const FLOOR_MM: f32 = 8.0;

/// … and never further than this (mm): a marker riding its partners loosely (a hand on the
/// forearm) is judged no more leniently, so another marker or a ghost is not taken for it.
pub const CEILING_MM: f32 = 30.0;

/// The threshold is at most this share of the distance to the marker's nearest partner.
pub const NEAREST_SHARE: f32 = 0.4;

/// A pair's distance may leave its learnt range (1st–99th percentile) by this (mm) plus
/// [`SLACK_SPREADS`] of its normal spread before it counts against a candidate.
pub const SLACK_MM: f32 = 4.0;

/// See [`SLACK_MM`].
pub const SLACK_SPREADS: f32 = 2.0;

/// The subject, indexed for the labeller.
pub struct Prepared<'s> {
    /// The subject.
    pub subject: &'s Subject,
    /// Markers.
    pub m: usize,
    /// m × m: index into `subject.pairs` (`u32::MAX`: never seen together).
    pair_index: Vec<u32>,
    /// Per marker, the median distance to its nearest pattern partner (mm).
    nearest: Vec<f32>,
}

impl<'s> Prepared<'s> {
    /// Indexes `subject`.
    pub fn new(subject: &'s Subject) -> Prepared<'s> {
        let m = subject.markers.len();
        let mut pair_index = vec![u32::MAX; m * m];
        for (k, p) in subject.pairs.iter().enumerate() {
            if p.a < m && p.b < m {
                pair_index[p.a * m + p.b] = k as u32;
                pair_index[p.b * m + p.a] = k as u32;
            }
        }
        let mut prep = Prepared {
            subject,
            m,
            pair_index,
            nearest: Vec::new(),
        };
        prep.nearest = (0..m)
            .map(|l| {
                subject.patterns[l].as_ref().map_or(f32::INFINITY, |p| {
                    p.partners
                        .iter()
                        .filter_map(|&j| prep.pair(l, j).map(|x| x.median))
                        .fold(f32::INFINITY, f32::min)
                })
            })
            .collect();
        prep
    }

    /// The statistics of pair `a`, `b`.
    pub fn pair(&self, a: usize, b: usize) -> Option<&PairStats> {
        let k = *self.pair_index.get(a * self.m + b)?;
        self.subject.pairs.get(k as usize)
    }

    /// How far (in slacks, 0 inside) distance `d` of markers `a`, `b` is outside their range
    /// at scale `s`, with `widen` (a share of the median) added to the slack; `None` for a pair
    /// never seen together.
    pub fn excess(&self, a: usize, b: usize, d: f32, s: f32, widen: f32) -> Option<f32> {
        let p = self.pair(a, b)?;
        let slack = s * (SLACK_MM + SLACK_SPREADS * p.spread) + widen * p.median * s;
        let (lo, hi) = (s * p.low - slack, s * p.high + slack);
        Some(if d < lo {
            (lo - d) / slack
        } else if d > hi {
            (d - hi) / slack
        } else {
            0.0
        })
    }

    /// The on-place threshold of label `l` at scale `s` (mm).
    pub fn threshold(&self, l: usize, s: f32) -> f32 {
        let level = self.subject.patterns[l]
            .as_ref()
            .map_or(FLOOR_MM, |p| p.level);
        (K * level * s).clamp(FLOOR_MM, CEILING_MM * s)
    }
}

/// Label `l`'s predicted position in frame `f` of `scene` from its pattern's partners
/// labelled there (at least three, not in a line), the subject sized by `s`, leaving out the
/// fragment `without` (the one being judged).
pub fn predict(
    scene: &Scene,
    prep: &Prepared,
    l: usize,
    f: usize,
    s: f32,
    without: u32,
) -> Option<[f32; 3]> {
    predict_by(scene, prep, l, f, s, |j| {
        scene.held(f, j).filter(|&h| h != without)
    })
}

/// [`predict`] with the labels `a` and `b` exchanged in frame `f` (is their exchange better?).
pub fn predict_exchanged(
    scene: &Scene,
    prep: &Prepared,
    l: usize,
    f: usize,
    s: f32,
    (a, b): (usize, usize),
) -> Option<[f32; 3]> {
    predict_by(scene, prep, l, f, s, |j| {
        let j = if j == a {
            b
        } else if j == b {
            a
        } else {
            j
        };
        scene.held(f, j)
    })
}

/// Label `l`'s predicted position in frame `f`, `holder` giving the fragment that holds each
/// partner there.
fn predict_by(
    scene: &Scene,
    prep: &Prepared,
    l: usize,
    f: usize,
    s: f32,
    holder: impl Fn(usize) -> Option<u32>,
) -> Option<[f32; 3]> {
    let p = prep.subject.patterns[l].as_ref()?;
    p.carry(s, |j| holder(j).and_then(|h| scene.point(h, f)))
}
