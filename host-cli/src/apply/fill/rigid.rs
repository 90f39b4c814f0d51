//! FBM's fill: a missing marker carried by its most rigid partners. The partners are ranked
//! by the pair ranges (R^E: how little their distance to the marker changes over the whole
//! recording), not by a label or a hand-picked donor. On each side of a gap the marker's
//! position is found in the partners' frame over the frames next to the gap (Kabsch), then
//! carried through the gap by the partners' motion; the two sides are blended linearly
//! across it, and a gap at an end of the recording takes its one side. The joint centres of
//! the recording's model count as partners too.

use super::{gaps, Gap};
use crate::apply::{export, joints};
use crate::error::Result;
use crate::infer::pipeline::{self, HostModel};
use crate::infer::settings::Settings;
use crate::recording::Recording;
use fbm_nostd::ranges::RangeMatrix;
use fbm_nostd::skeleton::rigid::{kabsch, vector};
use nalgebra::Vector3;

/// Partners that carry a marker through a gap: its most rigid ones present there, at most.
pub const DONORS: usize = 6;

/// A partner is rigid enough to carry a marker while its R^E is within this factor of the
/// marker's most rigid partner's (the three most rigid always count).
pub const RIGID_FACTOR: f32 = 2.0;

/// Frames on each side of a gap over which the marker is seen riding its partners: how
/// rigidly it does (the side's spread) is measured over them.
pub const WINDOW: usize = 10;

/// Of those, the frames nearest the gap that place it in its partners' frame (soft tissue
/// shifts a marker on its partners over a window's length: on the labelled recordings the
/// mean error of 0.1 s gaps fell from 3.0 to 2.7 mm with 3 against 10, and no protocol's
/// by more than 0.1 mm).
pub const NEAR: usize = 3;

/// `rec` with its gaps filled from each marker's most rigid partners, where at least three
/// of them are present on a side of the gap and through it. The partners include the joint
/// centres of `model` (inferred from `rec`; none: the markers alone), as points that ride
/// their segments: a segment of three markers, one of them missing, is carried by the other
/// two and its joint.
pub fn fill_with(rec: &Recording, model: Option<&HostModel>) -> Result<Recording> {
    fill_within(rec, model, f64::INFINITY, 0.0)
}

/// [`fill_with`], keeping only the predictions of sides whose partners carried the marker
/// next to the gap within `spread` mm (RMS), or within the share `of_range` of the R^E of
/// its most rigid partner, whichever is larger (a marker on soft tissue moves that much
/// against its partners wherever it is seen).
pub fn fill_within(
    rec: &Recording,
    model: Option<&HostModel>,
    spread: f64,
    of_range: f64,
) -> Result<Recording> {
    let with_joints = model.and_then(|m| with_joint_centres(rec, m));
    let all = with_joints.as_ref().unwrap_or(rec);
    let partners = partners(all)?;
    let mut out = rec.clone();
    let m = rec.markers();
    for g in gaps(rec) {
        let own = partners[g.marker].first().map_or(0.0, |p| f64::from(p.0));
        let limit = spread.max(of_range * own);
        for (f, p, s) in fill_gap(all, &partners[g.marker], g) {
            if s <= limit {
                out.samples[f * m + g.marker] = Some([p.x as f32, p.y as f32, p.z as f32]);
            }
        }
    }
    Ok(out)
}

/// `rec` followed by one column per joint centre of `model` that has a trajectory (`None`
/// when the joints cannot be fitted: the markers alone then).
fn with_joint_centres(rec: &Recording, model: &HostModel) -> Option<Recording> {
    let mut sk = joints::fit(model, rec, joints::MODEL_METHOD).ok()?;
    let motion = export::play(model, rec, &mut sk).ok()?;
    let centres: Vec<usize> = (0..model.segments.len())
        .filter(|&c| motion.joints.iter().any(|row| row[c].is_some()))
        .collect();
    let mut out = rec.clone();
    out.labels.extend(centres.iter().map(|c| format!("J{c}")));
    out.samples = rec
        .iter_frames()
        .zip(&motion.joints)
        .flat_map(|(frame, row)| {
            frame
                .iter()
                .copied()
                .chain(centres.iter().map(|&c| row[c]))
                .collect::<Vec<_>>()
        })
        .collect();
    Some(out)
}

/// Every marker's partners, most rigid first (smallest R^E of the recording; ties by column),
/// with their R^E.
fn partners(rec: &Recording) -> Result<Vec<Vec<(f32, u16)>>> {
    let m = rec.markers();
    let p = Settings::default().params(rec)?;
    let (_, samples) = pipeline::marker_pass(rec, &p)?;
    let ranges = pipeline::exact_ranges(&samples, m, &p);
    let r = RangeMatrix::new(m, &ranges)
        .ok_or_else(|| crate::err!("the pair ranges do not match the {m} markers"))?;
    Ok((0..m)
        .map(|i| {
            let mut v: Vec<(f32, u16)> = (0..m)
                .filter(|&j| j != i)
                .map(|j| (r.get(i, j).e, j as u16))
                .filter(|(e, _)| e.is_finite())
                .collect();
            v.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            v
        })
        .collect())
}

/// One side of a gap: the anchor frame (next to the gap), its partners, and the marker's
/// position in the anchor's coordinates, as the partners carry it.
struct Side {
    anchor: usize,
    donors: Vec<u16>,
    local: Vector3<f64>,
    /// RMS distance (mm) of the window frames' local positions from their mean: how rigidly
    /// the marker rode these partners next to the gap.
    spread: f64,
}

/// The predictions of gap `g`'s frames: (frame, position, the larger spread of its sides).
fn fill_gap(rec: &Recording, partners: &[(f32, u16)], g: Gap) -> Vec<(usize, Vector3<f64>, f64)> {
    let n = rec.frames();
    let before = g
        .start
        .checked_sub(1)
        .and_then(|a| side(rec, partners, g, a, a.saturating_sub(WINDOW - 1)..a + 1));
    let after = (g.end < n)
        .then(|| side(rec, partners, g, g.end, g.end..(g.end + WINDOW).min(n)))
        .flatten();
    (g.start..g.end)
        .filter_map(|f| {
            let carry = |s: &Side| {
                let pose = kabsch(&s.donors, rec.frame(s.anchor), rec.frame(f))?;
                Some((pose.apply(&s.local), s.spread))
            };
            match (
                before.as_ref().and_then(carry),
                after.as_ref().and_then(carry),
            ) {
                (Some((a, sa)), Some((b, sb))) => {
                    let (a0, a1) = (g.start - 1, g.end);
                    let w = (f - a0) as f64 / (a1 - a0) as f64;
                    Some((f, a * (1.0 - w) + b * w, sa.max(sb)))
                }
                (Some((p, s)), None) | (None, Some((p, s))) => Some((f, p, s)),
                (None, None) => None,
            }
        })
        .collect()
}

/// The side of gap `g` anchored at frame `anchor`, fitted over the frames `window` (where
/// the marker and its partners are present): `None` with fewer than three partners present
/// at the anchor and through the whole gap.
fn side(
    rec: &Recording,
    partners: &[(f32, u16)],
    g: Gap,
    anchor: usize,
    window: std::ops::Range<usize>,
) -> Option<Side> {
    let present = |f: usize, j: u16| rec.frame(f)[j as usize].is_some();
    let there: Vec<(f32, u16)> = partners
        .iter()
        .copied()
        .filter(|&(_, j)| present(anchor, j) && (g.start..g.end).all(|f| present(f, j)))
        .collect();
    let best = there.first().map_or(0.0, |p| p.0);
    let donors: Vec<u16> = there
        .iter()
        .enumerate()
        .take_while(|&(k, p)| k < 3 || p.0 <= RIGID_FACTOR * best)
        .take(DONORS)
        .map(|(_, p)| p.1)
        .collect();
    if donors.len() < 3 {
        return None;
    }
    let locals_at: Vec<(usize, Vector3<f64>)> = window
        .filter_map(|w| {
            let x = rec.frame(w)[g.marker]?;
            let pose = kabsch(&donors, rec.frame(anchor), rec.frame(w))?;
            Some((w, pose.invert(&vector(x))))
        })
        .collect();
    let locals: Vec<Vector3<f64>> = locals_at.iter().map(|x| x.1).collect();
    if locals.is_empty() {
        return None;
    }
    let n = locals.len() as f64;
    let mean = locals.iter().sum::<Vector3<f64>>() / n;
    // The place: the frames nearest the anchor (soft tissue shifts the marker over a
    // window's length); the trust: the whole window's spread about its mean.
    let near: Vec<(usize, &Vector3<f64>)> = {
        let mut v: Vec<(usize, &Vector3<f64>)> = locals_at
            .iter()
            .map(|(w, l)| (w.abs_diff(anchor), l))
            .collect();
        v.sort_by_key(|x| x.0);
        v.truncate(NEAR);
        v
    };
    let local = near.iter().map(|x| *x.1).sum::<Vector3<f64>>() / near.len() as f64;
    let spread = (locals
        .iter()
        .map(|l| (l - mean).norm_squared())
        .sum::<f64>()
        / n)
        .sqrt();
    Some(Side {
        anchor,
        donors,
        local,
        spread,
    })
}

#[cfg(test)]
mod tests {
    use super::super::tests::recording;
    use super::*;

    /// Five markers of one rigid body turning and moving; marker 0 missing inside and at the
    /// end: the fill puts it back where the body carries it.
    #[test]
    fn a_rigid_body_carries_its_missing_marker() {
        let body = [
            [0.0, 0.0, 0.0],
            [100.0, 0.0, 0.0],
            [0.0, 80.0, 0.0],
            [0.0, 0.0, 60.0],
            [50.0, 50.0, 20.0],
        ];
        let at = |f: usize, i: usize| {
            let a = f as f64 * 0.02;
            let (c, s) = (a.cos(), a.sin());
            let p = body[i];
            [
                (c * p[0] - s * p[1] + f as f64) as f32,
                (s * p[0] + c * p[1]) as f32,
                (p[2] + 0.5 * f as f64) as f32,
            ]
        };
        let rec = recording(120, 5, |f, i| {
            let gone = i == 0 && ((40..70).contains(&f) || f >= 110);
            (!gone).then(|| at(f, i))
        });
        let out = fill_with(&rec, None).unwrap();
        for f in (40..70).chain(110..120) {
            let (got, want) = (out.frame(f)[0].unwrap(), at(f, 0));
            let d = crate::prepare::despike::dist(got, want);
            assert!(d < 0.01, "frame {f}: {d} mm");
        }
        assert_eq!(out.frame(10), rec.frame(10));
    }
}
