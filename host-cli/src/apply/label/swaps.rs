//! Label swaps repaired by exchanging the two trajectories from the frame they swapped on. A
//! labelled fragment that leaves its label's place (found by [`super::grow`]'s check) is
//! tested against the labelled fragment now on that place: over the frames around, the points'
//! distances from their labels' predicted places as labelled, and with the two labels
//! exchanged from a frame on. Where the exchange fits, both fragments are cut at the frame
//! that fits best and their tails take each other's label.

use super::predict::{predict, predict_exchanged, Prepared};
use super::{Scene, FREE};
use crate::prepare::despike::dist;

/// Frames searched back for the swap from where the fragment was found off (seconds).
const BACK_S: f32 = 0.25;

/// Two markers this close (mm) may have their labels swapped by a tracker.
pub const CLOSE_MM: f32 = 50.0;

/// … once they have been this much further apart since they last met (mm).
pub const HYSTERESIS_MM: f32 = 5.0;

/// Frames judged after that (seconds).
const AFTER_S: f32 = 0.1;

/// The exchange must fit this many times better than the labels as they are, and the labels
/// as they are must be off their places by their thresholds on average.
const BETTER: f32 = 2.0;

/// Tries to repair a swap of fragment `k`, off its label's place from frame `t` on: the
/// fragment it exchanged labels with, if it did.
pub fn exchange(scene: &mut Scene, prep: &Prepared, s: f32, k: u32, t: usize) -> Option<u32> {
    let a = scene.label[k as usize]?;
    let other = rival(scene, prep, s, k, a, t)?;
    let rate = scene.rec.rate.max(1.0);
    let lo = t.saturating_sub((BACK_S * rate) as usize);
    exchange_between(scene, prep, s, (k, other), lo..t + 1, t).then_some(other)
}

/// Where two labelled fragments come within [`CLOSE_MM`] of each other (from further than
/// that plus [`HYSTERESIS_MM`]), their labels may have swapped: each such meeting is tested;
/// whether any swap was repaired.
pub fn repair(scene: &mut Scene, prep: &Prepared, s: f32) -> bool {
    let meetings = meetings(scene, s);
    let mut touched = std::collections::BTreeSet::new();
    let mut any = false;
    for (ka, kb, enter, leave) in meetings {
        if touched.contains(&ka) || touched.contains(&kb) {
            continue;
        }
        if exchange_between(scene, prep, s, (ka, kb), enter..leave + 1, leave) {
            touched.extend([ka, kb]);
            any = true;
        }
    }
    any
}

/// Labelled fragments coming within [`CLOSE_MM`]: (fragment, fragment, first close frame,
/// last close frame). A pair is taken as apart before it is first seen (only the pairs close
/// now are followed, so a frame costs its distances and nothing more).
fn meetings(scene: &Scene, s: f32) -> Vec<(u32, u32, usize, usize)> {
    let (close, apart) = (CLOSE_MM * s, (CLOSE_MM + HYSTERESIS_MM) * s);
    // The pairs met and not yet apart again: first and last close frame.
    let mut open: std::collections::BTreeMap<(u32, u32), (usize, usize)> = Default::default();
    let mut out = Vec::new();
    for f in 0..scene.at.len() {
        let here: Vec<(u32, [f32; 3])> = scene.at[f]
            .iter()
            .filter(|&&k| scene.label[k as usize].is_some())
            .filter_map(|&k| Some((k, scene.point(k, f)?)))
            .collect();
        for (i, &(ka, xa)) in here.iter().enumerate() {
            for &(kb, xb) in &here[i + 1..] {
                let d = dist(xa, xb);
                if d >= close && d <= apart {
                    continue;
                }
                let key = (ka.min(kb), ka.max(kb));
                if d < close {
                    open.entry(key).or_insert((f, f)).1 = f;
                } else if let Some((a, b)) = open.remove(&key) {
                    out.push((key.0, key.1, a, b));
                }
            }
        }
    }
    out.extend(open.into_iter().map(|(k, (a, b))| (k.0, k.1, a, b)));
    out.sort_by_key(|x| (x.2, x.0, x.1));
    out
}

/// Tests the labels of fragments `k` and `other` exchanged from a frame in `cuts` on, judged
/// over `cuts` and [`AFTER_S`] after `judged_from`; exchanges them where that fits
/// [`BETTER`] times better after `judged_from`. Whether it did.
fn exchange_between(
    scene: &mut Scene,
    prep: &Prepared,
    s: f32,
    (k, other): (u32, u32),
    cuts: std::ops::Range<usize>,
    judged_from: usize,
) -> bool {
    let (Some(a), Some(b)) = (scene.label[k as usize], scene.label[other as usize]) else {
        return false;
    };
    let (gk, go) = (scene.fragments[k as usize], scene.fragments[other as usize]);
    let rate = scene.rec.rate.max(1.0);
    let lo = cuts.start.max(gk.start).max(go.start);
    let hi = (judged_from + (AFTER_S * rate).max(3.0) as usize)
        .min(gk.end)
        .min(go.end);
    if hi <= judged_from + 2 || lo > judged_from || lo >= cuts.end {
        return false;
    }
    // Per frame: (as labelled, exchanged), where both are predicted.
    let costs: Vec<Option<(f32, f32)>> = (lo..hi)
        .map(|f| {
            let (xa, xb) = (scene.point(k, f)?, scene.point(other, f)?);
            let now = dist(xa, predict(scene, prep, a, f, s, k)?)
                + dist(xb, predict(scene, prep, b, f, s, other)?);
            let swapped = dist(xb, predict_exchanged(scene, prep, a, f, s, (a, b))?)
                + dist(xa, predict_exchanged(scene, prep, b, f, s, (a, b))?);
            Some((now, swapped))
        })
        .collect();
    let after: Vec<(f32, f32)> = costs[judged_from - lo..]
        .iter()
        .flatten()
        .copied()
        .collect();
    let (now, swapped) = after
        .iter()
        .fold((0.0, 0.0), |acc, x| (acc.0 + x.0, acc.1 + x.1));
    let floor = (prep.threshold(a, s) + prep.threshold(b, s)) * after.len() as f32 / 2.0;
    if after.len() < 3 || swapped * BETTER > now || now < floor {
        return false;
    }
    // The swap frame: where labelled-before and exchanged-after fit best.
    let total = |cut: usize| -> f32 {
        costs
            .iter()
            .enumerate()
            .filter_map(|(i, c)| c.map(|(n, x)| if i < cut { n } else { x }))
            .sum()
    };
    let last = cuts.end.min(hi) - lo;
    let Some(cut) = (0..last).min_by(|&x, &y| total(x).total_cmp(&total(y)).then(x.cmp(&y))) else {
        return false;
    };
    let at = lo + cut;
    let tail = |scene: &mut Scene, g: u32| {
        if at > scene.fragments[g as usize].start {
            scene.cut(g, at)
        } else {
            scene.unassign(g);
            g
        }
    };
    let (ta, tb) = (tail(scene, k), tail(scene, other));
    if scene.free_over(ta, b) {
        scene.assign(ta, b);
    }
    if scene.free_over(tb, a) {
        scene.assign(tb, a);
    }
    true
}

/// The labelled fragment nearest label `a`'s predicted place in frame `t` (within its
/// threshold), other than `k`.
fn rival(scene: &Scene, prep: &Prepared, s: f32, k: u32, a: usize, t: usize) -> Option<u32> {
    let place = predict(scene, prep, a, t, s, k)?;
    scene.at[t]
        .iter()
        .copied()
        .filter(|&o| o != k && o != FREE && scene.label[o as usize].is_some())
        .filter_map(|o| Some((dist(scene.point(o, t)?, place), o)))
        .filter(|&(d, _)| d <= prep.threshold(a, s))
        .min_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)))
        .map(|x| x.1)
}
