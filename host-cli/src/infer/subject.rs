//! The subject document `fbm-subject/1`: what a labeller needs to know of a subject, learnt
//! from one labelled trial or several pooled (issue 23). Beside the model's segments, tree
//! and joints it keeps the measurements the model document leaves out:
//!
//! - every pair's distance statistics (median, 1st and 99th percentile, normal spread), so a
//!   candidate pair of points can be judged against what the pair did;
//! - each segment's marker geometry in its own frame (principal axes, right-handed), and
//!   whether that geometry is *handed* (not flat: its mirror image cannot be rotated onto it,
//!   so a left-right exchanged assignment fits it worse);
//! - each marker's rigid pattern ([`crate::apply::artefacts::pattern`]): its most rigid
//!   partners with their positions around it in one frame, and the normal residual of the
//!   marker from where they carry it, so a missing label's place can be predicted in any frame
//!   from the partners seen there.

use crate::apply::artefacts::pattern::{self, level, median, quantile};
use crate::apply::joints::JointJson;
use crate::error::{Context, Result};
use crate::infer::document::ModelJson;
use crate::prepare::despike::dist;
use crate::recording::Recording;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use serde::{Deserialize, Serialize};

/// Format string of this version.
pub const FORMAT: &str = "fbm-subject/1";

/// A segment's geometry is handed when its thinnest principal extent (RMS, mm) is at least
/// this: flatter, its mirror image is the same shape turned over.
pub const HANDED_MM: f32 = 4.0;

/// Partners of the pattern of a marker whose segment has fewer than three others: the
/// first three carry it, the rest stand in for those missing.
pub const PARTNERS: usize = 4;

/// Everything a labeller needs of one subject.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Subject {
    /// `fbm-subject/1`.
    pub format: String,
    /// The labelled trials it was learnt from.
    pub files: Vec<String>,
    /// Frame rate of those trials (Hz).
    pub rate: f32,
    /// Marker labels; every index below is into this list.
    pub markers: Vec<String>,
    /// The model's segments, in its order.
    pub segments: Vec<SubjectSegment>,
    /// Each marker's segment (index into `segments`), `None` for a marker the model left out.
    pub segment_of: Vec<Option<usize>>,
    /// Each marker's rigid pattern, `None` where fewer than three partners were seen with it.
    pub patterns: Vec<Option<MarkerPattern>>,
    /// Distance statistics of every pair seen together often enough (`a < b`).
    pub pairs: Vec<PairStats>,
}

/// One segment of the subject.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SubjectSegment {
    /// Its markers (indices into `Subject::markers`).
    pub markers: Vec<usize>,
    /// Parent segment (index), `None` for the root.
    pub parent: Option<usize>,
    /// Each marker's position (mm) in the segment's own frame: origin at their centroid,
    /// axes its principal axes (longest first), right-handed; empty when the segment was
    /// never seen whole.
    pub shape: Vec<[f32; 3]>,
    /// Whether the shape is handed ([`HANDED_MM`]).
    pub handed: bool,
    /// The joint with its parent, as the model has it.
    pub joint: Option<JointJson>,
}

/// A marker's rigid pattern.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MarkerPattern {
    /// Its partners, most rigid first (indices).
    pub partners: Vec<usize>,
    /// The marker's position and then each partner's (mm) in one frame where they stood as
    /// they normally do.
    pub shape: Vec<[f32; 3]>,
    /// The normal distance (mm) of the marker from where its partners carry it.
    pub level: f32,
    /// The first this many partners carry the marker (its segment's, or its three most rigid);
    /// the others only stand in for those missing.
    #[serde(default = "three")]
    pub carriers: usize,
}

impl MarkerPattern {
    /// Where its partners at `point_of(partner)` carry the marker (its shape sized by `s`):
    /// Kabsch on at least three of them, not in a line, the carriers first and the others
    /// only for those missing; `None` with fewer.
    pub fn carry(&self, s: f32, point_of: impl Fn(usize) -> Option<[f32; 3]>) -> Option<[f32; 3]> {
        // Slot 0 is the marker itself; slots 1.. its partners (at most seven).
        let mut reference = [None; 8];
        let mut frame = [None; 8];
        let mut set: heapless::Vec<u16, 8> = heapless::Vec::new();
        for (k, (&j, q)) in self
            .partners
            .iter()
            .zip(&self.shape[1..])
            .enumerate()
            .take(7)
        {
            if k >= self.carriers && set.len() >= 3 {
                break;
            }
            let Some(x) = point_of(j) else {
                continue;
            };
            reference[k + 1] = Some(q.map(|v| v * s));
            frame[k + 1] = Some(x);
            let _ = set.push((k + 1) as u16);
        }
        if set.len() < 3 {
            return None;
        }
        let pose = fbm_nostd::skeleton::rigid::kabsch(&set, &reference, &frame)?;
        let y = pose.apply(&fbm_nostd::skeleton::rigid::vector(
            self.shape[0].map(|v| v * s),
        ));
        Some([y.x as f32, y.y as f32, y.z as f32])
    }
}

/// Three carriers: what a pattern written without the field had.
fn three() -> usize {
    3
}

/// Distance statistics of one pair (mm).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairStats {
    /// First marker.
    pub a: usize,
    /// Second marker (`a < b`).
    pub b: usize,
    /// Median distance.
    pub median: f32,
    /// 1st percentile.
    pub low: f32,
    /// 99th percentile.
    pub high: f32,
    /// Normal spread within stretches of the recording (robust, as the artefacts' patterns).
    pub spread: f32,
}

impl Subject {
    /// The subject of `rec` (labelled; read from `files`) with the segments of its `model`.
    pub fn learn(rec: &Recording, model: &ModelJson, files: &[String]) -> Result<Subject> {
        let m = rec.markers();
        let index = |l: &str| rec.labels.iter().position(|x| x == l);
        let mut segment_of = vec![None; m];
        let mut segments = Vec::with_capacity(model.segments.len());
        for (s, seg) in model.segments.iter().enumerate() {
            let markers: Vec<usize> = seg.markers.iter().filter_map(|l| index(l)).collect();
            for &i in &markers {
                segment_of[i] = Some(s);
            }
            let (shape, handed) = segment_shape(rec, &markers);
            let parent = seg
                .parent
                .and_then(|p| model.segments.iter().position(|x| x.id == p));
            segments.push(SubjectSegment {
                markers,
                parent,
                shape,
                handed,
                joint: seg.joint,
            });
        }
        let patterns = pattern::patterns_at_least(rec, &segment_of, PARTNERS)
            .into_iter()
            .enumerate()
            .map(|(i, p)| {
                let p = p?;
                let at = rec.frame(p.reference);
                let mut partners = Vec::new();
                let mut shape = vec![at[i]?];
                for &j in &p.partners {
                    if let Some(q) = at[j as usize] {
                        partners.push(j as usize);
                        shape.push(q);
                    }
                }
                let mates = partners
                    .iter()
                    .filter(|&&j| segment_of[j].is_some() && segment_of[j] == segment_of[i])
                    .count();
                (partners.len() >= 3).then_some(MarkerPattern {
                    carriers: if mates >= 3 { mates } else { 3 },
                    partners,
                    shape,
                    level: p.level,
                })
            })
            .collect();
        Ok(Subject {
            format: FORMAT.to_string(),
            files: files.to_vec(),
            rate: rec.rate,
            markers: rec.labels.clone(),
            segments,
            segment_of,
            patterns,
            pairs: pair_stats(rec),
        })
    }

    /// Reads a subject document; a model document or anything else is refused with what to do.
    pub fn read(path: &std::path::Path) -> Result<Subject> {
        let name = path.display();
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("{name}: cannot read the subject file"))?;
        let v: serde_json::Value =
            serde_json::from_str(&text).with_context(|| format!("{name}: not JSON"))?;
        match v.get("format").and_then(|f| f.as_str()) {
            Some(FORMAT) => serde_json::from_value(v)
                .with_context(|| format!("{name}: not a valid {FORMAT} document")),
            Some(crate::infer::document::FORMAT) => Err(crate::err!(
                "{name}: this is a model document ({}); labelling needs the subject: write it with `fbm infer LABELLED.c3d --subject subject.json`",
                crate::infer::document::FORMAT
            )),
            other => Err(crate::err!(
                "{name}: not a subject document (format {other:?}, expected {FORMAT}); write one with `fbm infer LABELLED.c3d --subject subject.json`"
            )),
        }
    }

    /// The statistics of the pair `a`, `b` (either order), if they were seen together.
    pub fn pair(&self, a: usize, b: usize) -> Option<&PairStats> {
        let (a, b) = (a.min(b), a.max(b));
        // Pairs are stored in (a, b) order: a binary search finds one.
        self.pairs
            .binary_search_by(|p| (p.a, p.b).cmp(&(a, b)))
            .ok()
            .map(|k| &self.pairs[k])
    }
}

/// Every pair's statistics over the frames sampled as the patterns sample them.
fn pair_stats(rec: &Recording) -> Vec<PairStats> {
    let m = rec.markers();
    let stride = rec.frames().div_ceil(pattern::SAMPLED).max(1);
    let mut out = Vec::new();
    for a in 0..m {
        for b in a + 1..m {
            let Some((_, spread)) = level(rec, a, b, stride) else {
                continue;
            };
            let mut d: Vec<f32> = (0..rec.frames())
                .step_by(stride)
                .filter_map(|f| Some(dist(rec.frame(f)[a]?, rec.frame(f)[b]?)))
                .collect();
            let (Some(low), Some(high), Some(mid)) = (
                quantile(&mut d, 0.01),
                quantile(&mut d, 0.99),
                median(&mut d),
            ) else {
                continue;
            };
            out.push(PairStats {
                a,
                b,
                median: mid,
                low,
                high,
                spread,
            });
        }
    }
    out
}

/// The shape of the segment of `markers` in its own frame, from the frame where all are
/// present with their distances nearest the medians, and whether it is handed.
fn segment_shape(rec: &Recording, markers: &[usize]) -> (Vec<[f32; 3]>, bool) {
    if markers.len() < 3 {
        return (Vec::new(), false);
    }
    let stride = rec.frames().div_ceil(pattern::SAMPLED).max(1);
    let frames: Vec<usize> = (0..rec.frames())
        .step_by(stride)
        .filter(|&f| markers.iter().all(|&i| rec.frame(f)[i].is_some()))
        .collect();
    let pairs: Vec<(usize, usize, f32)> = markers
        .iter()
        .enumerate()
        .flat_map(|(k, &a)| markers[k + 1..].iter().map(move |&b| (a, b)))
        .filter_map(|(a, b)| {
            let mut d: Vec<f32> = frames
                .iter()
                .filter_map(|&f| Some(dist(rec.frame(f)[a]?, rec.frame(f)[b]?)))
                .collect();
            Some((a, b, median(&mut d)?))
        })
        .collect();
    let cost = |f: usize| -> f32 {
        let at = rec.frame(f);
        pairs
            .iter()
            .filter_map(|&(a, b, mid)| Some((dist(at[a]?, at[b]?) - mid).abs()))
            .sum()
    };
    let Some(best) = frames
        .iter()
        .copied()
        .min_by(|&x, &y| cost(x).total_cmp(&cost(y)).then(x.cmp(&y)))
    else {
        return (Vec::new(), false);
    };
    let points: Vec<[f32; 3]> = markers.iter().filter_map(|&i| rec.frame(best)[i]).collect();
    own_frame(&points)
}

/// `points` in their principal frame (centroid origin, longest axis first, right-handed),
/// and whether their thinnest RMS extent reaches [`HANDED_MM`].
pub fn own_frame(points: &[[f32; 3]]) -> (Vec<[f32; 3]>, bool) {
    let v: Vec<Vector3<f64>> = points
        .iter()
        .map(|p| fbm_nostd::skeleton::rigid::vector(*p))
        .collect();
    let n = v.len().max(1) as f64;
    let c = v.iter().sum::<Vector3<f64>>() / n;
    let scatter = v
        .iter()
        .map(|p| (p - c) * (p - c).transpose())
        .sum::<Matrix3<f64>>()
        / n;
    let eig = SymmetricEigen::new(scatter);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let mut axes: Vec<Vector3<f64>> = order
        .iter()
        .map(|&k| eig.eigenvectors.column(k).into())
        .collect();
    if axes[0].cross(&axes[1]).dot(&axes[2]) < 0.0 {
        axes[2] = -axes[2];
    }
    let thinnest = eig.eigenvalues[order[2]].max(0.0).sqrt() as f32;
    let shape = v
        .iter()
        .map(|p| {
            let d = p - c;
            [
                axes[0].dot(&d) as f32,
                axes[1].dot(&d) as f32,
                axes[2].dot(&d) as f32,
            ]
        })
        .collect();
    (shape, thinnest >= HANDED_MM)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flat_shape_is_not_handed_and_a_tetrahedron_is() {
        let flat = [
            [0.0, 0.0, 0.0],
            [100.0, 0.0, 0.0],
            [0.0, 60.0, 0.0],
            [90.0, 70.0, 0.0],
        ];
        assert!(!own_frame(&flat).1);
        let tetra = [
            [0.0, 0.0, 0.0],
            [100.0, 0.0, 0.0],
            [0.0, 60.0, 0.0],
            [30.0, 20.0, 40.0],
        ];
        let (shape, handed) = own_frame(&tetra);
        assert!(handed);
        // Distances are kept.
        let d = |a: [f32; 3], b: [f32; 3]| dist(a, b);
        assert!((d(shape[0], shape[1]) - 100.0).abs() < 1e-3);
        assert!((d(shape[2], shape[3]) - d(tetra[2], tetra[3])).abs() < 1e-3);
    }
}
