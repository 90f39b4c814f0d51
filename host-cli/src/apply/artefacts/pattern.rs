//! Each marker's rigid pattern: its most rigid partners (by the spread of their distance to
//! it, among its segment's markers first), a reference frame where marker and partners stand
//! as they normally do (their distances nearest the medians), and per frame the **residual**:
//! how far the marker is from where its partners, fitted to the reference by Kabsch, carry
//! its reference position. The residual's normal level is the median over stretches of the
//! recording of each stretch's 90th percentile: a posture held in part of every stretch (a
//! gait cycle) is normal, an artefact in a few stretches is not.

use crate::prepare::despike::dist;
use crate::recording::Recording;
use fbm_nostd::skeleton::rigid::{kabsch, vector};

/// Partners a marker's pattern is made of, at most: its most rigid ones.
pub const PARTNERS: usize = 6;

/// Frames sampled (evenly) to learn a pair's normal distance and spread, at most.
pub(crate) const SAMPLED: usize = 2000;

/// The residual's level within a stretch: this quantile of it (a posture held for a tenth
/// of every stretch, as in a gait cycle, is normal).
const WITHIN: f32 = 0.9;

/// Stretches of the recording a pair's spread is measured in.
const BLOCKS: usize = 10;

/// A pair must be seen together in this many sampled frames to be a partner.
const MIN_SEEN: usize = 30;

/// A spread is never taken below this (mm): camera noise.
const MIN_SPREAD_MM: f32 = 0.5;

/// One partner of a marker: its column, their normal distance and spread (mm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Partner {
    /// The partner's marker column.
    pub marker: usize,
    /// Median distance (mm).
    pub distance: f32,
    /// Normal spread of the distance (mm).
    pub spread: f32,
}

/// The median of `v` (reordered); `None` when empty.
pub(crate) fn median(v: &mut [f32]) -> Option<f32> {
    if v.is_empty() {
        return None;
    }
    let k = v.len() / 2;
    Some(*v.select_nth_unstable_by(k, f32::total_cmp).1)
}

/// The median absolute deviation of `d` from `mid`.
fn mad(d: &[f32], mid: f32) -> Option<f32> {
    let mut dev: Vec<f32> = d.iter().map(|x| (x - mid).abs()).collect();
    median(&mut dev)
}

/// The `q` quantile of `v` (reordered); `None` when empty.
pub(crate) fn quantile(v: &mut [f32], q: f32) -> Option<f32> {
    if v.is_empty() {
        return None;
    }
    let k = ((v.len() - 1) as f32 * q).round() as usize;
    Some(*v.select_nth_unstable_by(k, f32::total_cmp).1)
}

/// The normal distance and spread of markers `a` and `b` of `rec` over the sampled frames.
/// The spread is the deviation within stretches of the recording ([`BLOCKS`] of them), the
/// second largest: a pair that moves in any part of the recording is not rigid for being
/// still in the rest (a subject lying still, then running), and one stretch spoiled by an
/// artefact (a marker re-stuck: a step) does not decide.
pub(crate) fn level(rec: &Recording, a: usize, b: usize, stride: usize) -> Option<(f32, f32)> {
    let mut d: Vec<f32> = (0..rec.frames())
        .step_by(stride)
        .filter_map(|f| Some(dist(rec.frame(f)[a]?, rec.frame(f)[b]?)))
        .collect();
    if d.len() < MIN_SEEN {
        return None;
    }
    let mut within = per_stretch(&d, |c| {
        let mid = median(c)?;
        mad(c, mid)
    });
    within.sort_by(|x, y| y.total_cmp(x));
    let typical = within.get(1).or(within.first()).copied()?;
    let mid = median(&mut d)?;
    Some((mid, (1.4826 * typical).max(MIN_SPREAD_MM)))
}

/// Every marker's most rigid partners (smallest spread first, at most [`PARTNERS`]): those
/// of its own segment where `segment_of` (each marker's segment, `None` for none) gives
/// three or more, else its segment's and the most rigid others up to three. A marker's
/// pattern is its segment's: a forearm marker that stood still against the upper arm for
/// most of a tennis serve is no partner of it.
pub fn partners(rec: &Recording, segment_of: &[Option<usize>]) -> Vec<Vec<Partner>> {
    partners_at_least(rec, segment_of, 3)
}

/// [`partners`], with `least` partners (at least 3, at most [`PARTNERS`]) for a marker whose
/// segment has fewer than three others: its segment's first, then the most rigid others.
pub fn partners_at_least(
    rec: &Recording,
    segment_of: &[Option<usize>],
    least: usize,
) -> Vec<Vec<Partner>> {
    let m = rec.markers();
    let stride = rec.frames().div_ceil(SAMPLED).max(1);
    let mut all: Vec<Vec<Partner>> = vec![Vec::new(); m];
    for a in 0..m {
        for b in a + 1..m {
            if let Some((distance, spread)) = level(rec, a, b, stride) {
                all[a].push(Partner {
                    marker: b,
                    distance,
                    spread,
                });
                all[b].push(Partner {
                    marker: a,
                    distance,
                    spread,
                });
            }
        }
    }
    let seg = |i: usize| segment_of.get(i).copied().flatten();
    for (i, p) in all.iter_mut().enumerate() {
        let own = |q: &Partner| seg(i).is_some() && seg(q.marker) == seg(i);
        p.sort_by(|x, y| {
            (!own(x), x.spread, x.marker)
                .partial_cmp(&(!own(y), y.spread, y.marker))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        let mates = p.iter().filter(|q| own(q)).count();
        p.truncate(if mates >= 3 {
            mates.min(PARTNERS)
        } else {
            least.clamp(3, PARTNERS)
        });
    }
    all
}

/// A marker's pattern: partners, reference frame, the residual's normal level (mm).
#[derive(Clone, Debug, PartialEq)]
pub struct Pattern {
    /// The partners' columns.
    pub partners: Vec<u16>,
    /// The reference frame (marker and partners present).
    pub reference: usize,
    /// The residual's normal level (mm).
    pub level: f32,
}

/// The frame where `marker` and most of `partners` are present with their distances nearest
/// the medians (in spreads), among the frames sampled with `stride`.
fn reference(rec: &Recording, marker: usize, partners: &[Partner], stride: usize) -> Option<usize> {
    let cost = |f: usize| {
        let frame = rec.frame(f);
        let at = frame[marker]?;
        let (mut missing, mut cost) = (0usize, 0.0f32);
        for p in partners {
            match frame[p.marker] {
                Some(q) => cost += (dist(at, q) - p.distance).abs() / p.spread,
                None => missing += 1,
            }
        }
        (partners.len() - missing >= 3).then_some((missing, cost))
    };
    (0..rec.frames())
        .step_by(stride)
        .filter_map(|f| Some((cost(f)?, f)))
        .min_by(|a, b| {
            a.0 .0
                .cmp(&b.0 .0)
                .then(a.0 .1.total_cmp(&b.0 .1))
                .then(a.1.cmp(&b.1))
        })
        .map(|(_, f)| f)
}

/// How far `at` (marker `marker`'s position, or another's put in its place) is from where
/// the partners of `p` present in `frame`, less those in `without`, carry it. With fewer
/// than three of them (or three in a line), the largest change of its distance to one of
/// them from the reference frame's (a lower bound of how far it is off); `None` with none.
pub fn residual(
    rec: &Recording,
    marker: usize,
    p: &Pattern,
    frame: &[Option<[f32; 3]>],
    at: [f32; 3],
    without: &[u16],
) -> Option<f32> {
    let set: heapless::Vec<u16, PARTNERS> = p
        .partners
        .iter()
        .copied()
        .filter(|j| !without.contains(j))
        .take(PARTNERS)
        .collect();
    let reference = rec.frame(p.reference);
    let own = reference[marker]?;
    if let Some(pose) = kabsch(&set, reference, frame) {
        return Some((vector(at) - pose.apply(&vector(own))).norm() as f32);
    }
    set.iter()
        .filter_map(|&j| {
            let (q, q0) = (frame[j as usize]?, reference[j as usize]?);
            Some((dist(at, q) - dist(own, q0)).abs())
        })
        .max_by(f32::total_cmp)
}

/// Every marker's pattern (`None` for a marker with fewer than three partners).
pub fn patterns(rec: &Recording, segment_of: &[Option<usize>]) -> Vec<Option<Pattern>> {
    patterns_at_least(rec, segment_of, 3)
}

/// [`patterns`] with [`partners_at_least`] `least`.
pub fn patterns_at_least(
    rec: &Recording,
    segment_of: &[Option<usize>],
    least: usize,
) -> Vec<Option<Pattern>> {
    let stride = rec.frames().div_ceil(SAMPLED).max(1);
    partners_at_least(rec, segment_of, least)
        .into_iter()
        .enumerate()
        .map(|(i, ps)| {
            let reference = reference(rec, i, &ps, stride)?;
            let mut p = Pattern {
                partners: ps.iter().map(|q| q.marker as u16).collect(),
                reference,
                level: 0.0,
            };
            let r: Vec<f32> = (0..rec.frames())
                .step_by(stride)
                .filter_map(|f| residual(rec, i, &p, rec.frame(f), rec.frame(f)[i]?, &[]))
                .collect();
            p.level = typical(&r)?.max(MIN_SPREAD_MM);
            Some(p)
        })
        .collect()
}

/// The median over [`BLOCKS`] stretches of `r` of each stretch's [`WITHIN`] quantile.
fn typical(r: &[f32]) -> Option<f32> {
    if r.len() < MIN_SEEN {
        return None;
    }
    median(&mut per_stretch(r, |c| quantile(c, WITHIN)))
}

/// `of` each of [`BLOCKS`] equal stretches of `v` (a copy; a last stretch under half the
/// others' length left out).
fn per_stretch(v: &[f32], of: impl Fn(&mut [f32]) -> Option<f32>) -> Vec<f32> {
    let size = v.len().div_ceil(BLOCKS).max(1);
    v.chunks(size)
        .filter(|c| c.len() * 2 >= size)
        .filter_map(|c| of(&mut c.to_vec()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::apply::fill::tests::recording;

    #[test]
    fn a_marker_off_its_pattern_stands_out_and_its_partners_do_not() {
        // Five markers riding one body that turns; marker 0 jumps 30 mm at frame 50.
        let rec = recording(100, 5, |f, i| {
            let a = f as f32 * 0.02;
            let x = [0.0, 100.0, 0.0, 80.0, 30.0][i];
            let y = [0.0, 0.0, 120.0, 90.0, 40.0][i];
            let z = [0.0, 0.0, 0.0, 30.0, -50.0][i] + 0.1 * (f % 3) as f32;
            let jump = if f == 50 && i == 0 { 30.0 } else { 0.0 };
            Some([
                x * a.cos() - y * a.sin() + jump,
                x * a.sin() + y * a.cos(),
                z,
            ])
        });
        let p = patterns(&rec, &[]);
        let p0 = p[0].as_ref().unwrap();
        // Without segments: its three most rigid partners.
        assert_eq!(p0.partners.len(), 3);
        let at = |f: usize, i: usize| rec.frame(f)[i].unwrap();
        let r = residual(&rec, 0, p0, rec.frame(50), at(50, 0), &[]).unwrap();
        assert!((r - 30.0).abs() < 1.0, "{r} mm");
        assert!(residual(&rec, 0, p0, rec.frame(49), at(49, 0), &[]).unwrap() < 1.0);
        // A partner of the jumping marker is thrown off by it, and not without it.
        let p1 = p[1].as_ref().unwrap();
        let r1 = residual(&rec, 1, p1, rec.frame(50), at(50, 1), &[]).unwrap();
        let r1_without = residual(&rec, 1, p1, rec.frame(50), at(50, 1), &[0]).unwrap();
        assert!(r1 > 3.0 && r1_without < 1.0, "{r1} {r1_without}");
    }
}
