//! From the seeds to every fragment: each unlabelled fragment is judged against the predicted
//! places of the labels free in its frames and takes the one it follows; each labelled one is
//! judged against its own label's place and cut where it leaves it (a swap, a tracker's
//! jump), its pieces judged again. Last, a fragment that follows a free label's place at a
//! steady offset (a marker re-stuck a little away) takes that label, with less confidence.

use super::predict::{predict, Prepared};
use super::{Scene, Unlabelled, FREE};
use crate::prepare::despike::dist;
use rayon::prelude::*;

/// Rounds of taking and checking at most (each round labels what the last made predictable).
const ROUNDS: usize = 6;

/// Frames judged per fragment at most (evenly spread).
const JUDGED: usize = 240;

/// A fragment takes a label when on its place in this share of the frames it was judged on.
const ON_SHARE: f32 = 0.8;

/// … and at least this many frames (fewer for a shorter fragment).
const MIN_ON: usize = 3;

/// A second label fitting this share of the best's frames makes the choice ambiguous.
const RIVAL: f32 = 0.5;

/// A labelled fragment off its place for this many judged frames in a row is cut there.
const RUN: usize = 3;

/// A re-stuck marker: its offset from its place steady within half its threshold, at most
/// this far (mm: a marker re-stuck by hand lands near its old place; a marker of the same
/// rigid segment, or its mirror on the other side, rides at a steady offset too, but further)
/// over at least [`STEADY_FRAMES`] judged frames.
const STEADY_MM: f32 = 20.0;

/// See [`STEADY_MM`].
const STEADY_FRAMES: usize = 20;

/// What the labelling settled on each fragment.
pub struct Judged {
    /// Confidence per fragment (0 unlabelled).
    pub confidence: Vec<f32>,
    /// Why each unlabelled fragment is.
    pub why: Vec<Option<Unlabelled>>,
}

/// How one fragment fits one label.
#[derive(Clone, Copy, Debug, Default)]
struct Tally {
    judged: usize,
    on: usize,
    sum: f32,
}

/// The frames of fragment `k` it is judged on.
fn judged_frames(scene: &Scene, k: u32) -> impl Iterator<Item = usize> {
    let g = scene.fragments[k as usize];
    let step = g.len().div_ceil(JUDGED).max(1);
    g.frames().step_by(step)
}

/// Grows the seeds of `scene` to every fragment it can label, the subject sized by `s`.
pub fn grow(scene: &mut Scene, prep: &Prepared, s: f32) -> Judged {
    for _ in 0..ROUNDS {
        let split = split_mixed(scene, prep, s);
        let took = take(scene, prep, s);
        let swapped = super::swaps::repair(scene, prep, s);
        let cut = check(scene, prep, s);
        let found = reseed(scene, prep, s);
        if !split && !took && !swapped && !cut && !found {
            break;
        }
    }
    steady(scene, prep, s);
    // A label no frame can verify is a guess: left out (measured on docs/label.md's cases:
    // the wrong samples at the default faults halved and no left taken for right, for 1–5
    // points of right; a trial of another marker set gets no label instead of 30–75 %).
    drop_unverified(scene, prep, s);
    judge(scene, prep, s)
}

/// Takes the label from every fragment that no frame can verify: none of its frames has
/// enough of its label's partners labelled to predict the label's place.
fn drop_unverified(scene: &mut Scene, prep: &Prepared, s: f32) {
    let labelled = scene.pieces(true);
    let view: &Scene = scene;
    let unseen: Vec<u32> = labelled
        .par_iter()
        .copied()
        .filter(|&k| offs(view, prep, k, s).is_empty())
        .collect();
    for k in unseen {
        scene.unassign(k);
    }
}

/// Every label free in frame `f` with its predicted place.
fn free_places(scene: &Scene, prep: &Prepared, f: usize, s: f32) -> Vec<(usize, [f32; 3])> {
    (0..scene.labels)
        .filter(|&l| scene.held(f, l).is_none())
        .filter_map(|l| Some((l, predict(scene, prep, l, f, s, FREE)?)))
        .collect()
}

/// Each label's tally against unlabelled fragment `k`.
fn tallies(scene: &Scene, prep: &Prepared, k: u32, s: f32) -> Vec<(usize, Tally)> {
    let mut t: std::collections::BTreeMap<usize, Tally> = std::collections::BTreeMap::new();
    for f in judged_frames(scene, k) {
        let Some(x) = scene.point(k, f) else { continue };
        for (l, at) in free_places(scene, prep, f, s) {
            let d = dist(x, at);
            let e = t.entry(l).or_default();
            e.judged += 1;
            e.sum += d;
            if d <= prep.threshold(l, s) {
                e.on += 1;
            }
        }
    }
    t.into_iter().collect()
}

/// The label unlabelled fragment `k` follows, or why none.
fn choice(scene: &Scene, prep: &Prepared, k: u32, s: f32) -> Result<(usize, f32), Unlabelled> {
    let t = tallies(scene, prep, k, s);
    let mut ranked: Vec<&(usize, Tally)> = t.iter().filter(|(_, x)| x.on > 0).collect();
    ranked.sort_by(|a, b| {
        b.1.on
            .cmp(&a.1.on)
            .then((a.1.sum / a.1.judged as f32).total_cmp(&(b.1.sum / b.1.judged as f32)))
            .then(a.0.cmp(&b.0))
    });
    let Some(&&(l, best)) = ranked.first() else {
        return Err(if t.is_empty() {
            Unlabelled::Unseen
        } else {
            Unlabelled::FitsNoMarker
        });
    };
    let len = scene.fragments[k as usize].len();
    if best.on < MIN_ON.min(len) || (best.on as f32) < ON_SHARE * best.judged as f32 {
        return Err(Unlabelled::FitsNoMarker);
    }
    if ranked
        .get(1)
        .is_some_and(|r| r.1.on as f32 >= RIVAL * best.on as f32)
    {
        return Err(Unlabelled::Ambiguous);
    }
    if !scene.free_over(k, l) {
        return Err(Unlabelled::LabelTaken);
    }
    Ok((l, best.on as f32 / best.judged as f32))
}

/// An unlabelled fragment on one free label's place in its first frames and another's in
/// the rest (two markers a tracker swapped, neither labelled yet) is cut where it changes;
/// whether any was.
fn split_mixed(scene: &mut Scene, prep: &Prepared, s: f32) -> bool {
    let mut open = scene.pieces(false);
    open.retain(|&k| scene.fragments[k as usize].len() >= 2 * RUN);
    let view: &Scene = scene;
    let cuts: Vec<(u32, usize)> = open
        .par_iter()
        .filter_map(|&k| change(view, prep, s, k).map(|f| (k, f)))
        .collect();
    for &(k, f) in &cuts {
        scene.cut(k, f);
    }
    !cuts.is_empty()
}

/// The frame where unlabelled fragment `k` goes from one free label's place to another's
/// (each held for [`RUN`] frames or more, nothing else in between), if it does.
fn change(scene: &Scene, prep: &Prepared, s: f32, k: u32) -> Option<usize> {
    let g = scene.fragments[k as usize];
    let on: Vec<(usize, usize)> = g
        .frames()
        .filter_map(|f| {
            let x = scene.point(k, f)?;
            free_places(scene, prep, f, s)
                .into_iter()
                .map(|(l, at)| (dist(x, at), l))
                .filter(|&(d, l)| d <= prep.threshold(l, s))
                .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
                .map(|(_, l)| (f, l))
        })
        .collect();
    let first = on.first()?.1;
    let turn = on.iter().position(|x| x.1 != first)?;
    let second = on[turn].1;
    let (before, after) = on.split_at(turn);
    let clean = after.iter().all(|x| x.1 == second);
    (clean && before.len() >= RUN && after.len() >= RUN && on[turn].0 > g.start)
        .then_some(on[turn].0)
}

/// Gives every unlabelled fragment the label it follows (the surest first); whether any.
fn take(scene: &mut Scene, prep: &Prepared, s: f32) -> bool {
    let open = scene.pieces(false);
    let view: &Scene = scene;
    let mut chosen: Vec<(u32, usize, f32)> = open
        .par_iter()
        .filter_map(|&k| choice(view, prep, k, s).ok().map(|(l, c)| (k, l, c)))
        .collect();
    chosen.sort_by(|a, b| {
        b.2.total_cmp(&a.2)
            .then(
                scene.fragments[b.0 as usize]
                    .len()
                    .cmp(&scene.fragments[a.0 as usize].len()),
            )
            .then(a.0.cmp(&b.0))
    });
    let mut any = false;
    for (k, l, _) in chosen {
        if scene.free_over(k, l) {
            scene.assign(k, l);
            any = true;
        }
    }
    any
}

/// A fragment found by searching a frame again must span this many frames (a shorter one
/// is judged by its label's prediction only).
const RESEED_FRAMES: usize = 10;

/// Frames searched again per round at most ([`reseed`]).
const RESEEDS: usize = 8;

/// Searches the frames with the most unlabelled fragments again for the labels free there
/// (those held kept), and gives the fragments found the labels; whether any.
fn reseed(scene: &mut Scene, prep: &Prepared, s: f32) -> bool {
    let open = |f: usize| {
        scene.at[f]
            .iter()
            .filter(|&&k| scene.label[k as usize].is_none())
            .count()
    };
    let mut frames: Vec<(usize, usize)> = (0..scene.at.len())
        .map(|f| (open(f), f))
        .filter(|x| x.0 > 0)
        .collect();
    frames.sort_by_key(|&(n, f)| (std::cmp::Reverse(n), f));
    // Spread over the recording: no two within a tenth of a second of frames of each other.
    let mut picked: Vec<usize> = Vec::new();
    for (_, f) in frames {
        if picked.len() == RESEEDS {
            break;
        }
        if picked.iter().all(|&p| p.abs_diff(f) >= 24) {
            picked.push(f);
        }
    }
    let view: &Scene = scene;
    let found: Vec<Vec<(usize, u32)>> = picked
        .par_iter()
        .map(|&f| super::seed::search_free(view, prep, f, s))
        .collect();
    let mut any = false;
    for (l, k) in found.into_iter().flatten() {
        let long = scene.fragments[k as usize].len() >= RESEED_FRAMES;
        if long && scene.label[k as usize].is_none() && scene.free_over(k, l) {
            scene.assign(k, l);
            any = true;
        }
    }
    any
}

/// Per judged frame of labelled fragment `k`: (frame, whether it is off its place), frames
/// with no prediction left out.
fn offs(scene: &Scene, prep: &Prepared, k: u32, s: f32) -> Vec<(usize, bool)> {
    let Some(l) = scene.label[k as usize] else {
        return Vec::new();
    };
    let g = scene.fragments[k as usize];
    let t = prep.threshold(l, s);
    g.frames()
        .filter_map(|f| {
            let at = predict(scene, prep, l, f, s, k)?;
            Some((f, dist(scene.point(k, f)?, at) > t))
        })
        .collect()
}

/// Where labelled fragment `k` should be cut: the first frame of the first run of [`RUN`]
/// off frames after an on one, or of the first on frame after an opening run of off ones;
/// `Err(())` when it is off more than on with no such change (its label taken away).
fn cut_at(flags: &[(usize, bool)]) -> Result<Option<usize>, ()> {
    let run = |i: usize, off: bool| flags[i..].iter().take(RUN).all(|x| x.1 == off);
    let long = |i: usize, off: bool| flags.len() - i >= RUN && run(i, off);
    let Some(first_on) = (0..flags.len()).find(|&i| !flags[i].1) else {
        return if flags.is_empty() { Ok(None) } else { Err(()) };
    };
    if first_on >= RUN && long(0, true) {
        return Ok(Some(flags[first_on].0));
    }
    Ok((first_on..flags.len())
        .find(|&i| long(i, true))
        .map(|i| flags[i].0))
}

/// Cuts every labelled fragment where it leaves its label's place; whether any was.
fn check(scene: &mut Scene, prep: &Prepared, s: f32) -> bool {
    let labelled = scene.pieces(true);
    let view: &Scene = scene;
    let verdicts: Vec<(u32, Result<Option<usize>, ()>)> = labelled
        .par_iter()
        .map(|&k| (k, cut_at(&offs(view, prep, k, s))))
        .collect();
    let mut any = false;
    let mut touched = std::collections::BTreeSet::new();
    for (k, v) in verdicts {
        if touched.contains(&k) {
            continue;
        }
        if let Ok(Some(f)) = v {
            if let Some(other) = super::swaps::exchange(scene, prep, s, k, f) {
                touched.extend([k, other]);
                any = true;
                continue;
            }
        }
        match v {
            Err(()) => {
                scene.unassign(k);
                any = true;
            }
            Ok(Some(f)) if f > scene.fragments[k as usize].start => {
                let l = scene.label[k as usize];
                let tail = scene.cut(k, f);
                // The piece that was off loses the label: the head when the fragment came on
                // only at `f`.
                let head = offs(scene, prep, k, s);
                let head_off = head.iter().filter(|x| x.1).count() * 2 > head.len();
                if head_off {
                    scene.unassign(k);
                    if let Some(l) = l.filter(|&l| scene.free_over(tail, l)) {
                        scene.assign(tail, l);
                    }
                }
                any = true;
            }
            _ => {}
        }
    }
    any
}

/// Gives an unlabelled fragment the free label whose place it follows at a steady offset
/// (a marker re-stuck a little away from where it was when the subject was learnt).
fn steady(scene: &mut Scene, prep: &Prepared, s: f32) {
    let open = scene.pieces(false);
    for k in open {
        let mut by_label: std::collections::BTreeMap<usize, Vec<f32>> = Default::default();
        for f in judged_frames(scene, k) {
            let Some(x) = scene.point(k, f) else { continue };
            for (l, at) in free_places(scene, prep, f, s) {
                by_label.entry(l).or_default().push(dist(x, at));
            }
        }
        let mut fits = Vec::new();
        for (l, d) in by_label.iter_mut() {
            let t = prep.threshold(*l, s);
            let n = d.len();
            let Some(mid) = crate::apply::artefacts::pattern::median(d) else {
                continue;
            };
            if n >= STEADY_FRAMES
                && mid <= STEADY_MM * s
                && d.iter().all(|x| (x - mid).abs() <= t / 2.0)
            {
                fits.push(*l);
            }
        }
        if let [l] = fits[..] {
            if scene.free_over(k, l) {
                scene.assign(k, l);
            }
        }
    }
}

/// Confidence of every labelled fragment, and the reason of every unlabelled one.
fn judge(scene: &Scene, prep: &Prepared, s: f32) -> Judged {
    let n = scene.fragments.len() as u32;
    let out: Vec<(f32, Option<Unlabelled>)> = (0..n)
        .into_par_iter()
        .map(|k| match scene.label[k as usize] {
            Some(_) => {
                let f = offs(scene, prep, k, s);
                let on = f.iter().filter(|x| !x.1).count();
                (
                    if f.is_empty() {
                        0.5
                    } else {
                        on as f32 / f.len() as f32
                    },
                    None,
                )
            }
            None => (
                0.0,
                Some(
                    choice(scene, prep, k, s)
                        .err()
                        .unwrap_or(Unlabelled::LabelTaken),
                ),
            ),
        })
        .collect();
    Judged {
        confidence: out.iter().map(|x| x.0).collect(),
        why: out.into_iter().map(|x| x.1).collect(),
    }
}
