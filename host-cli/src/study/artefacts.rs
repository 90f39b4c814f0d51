//! `fbm artefact-bench`: artefacts injected into recordings whose truth is the recording
//! itself (the shared labelled recordings and generated humans), found by
//! [`crate::apply::artefacts`], repaired and filled; precision, recall and the repair's error
//! against the samples as they were, written to `docs/artefacts.md`.
//!
//! Each recording gets, from a fixed seed, on distinct markers: 10 spikes (one frame 20–60
//! mm off), 3 outliers (3–10 frames 20–50 mm off), 2 swaps (two markers of different
//! segments at least 150 mm apart exchanged for 1–2 s) and one marker re-stuck 30–50 mm away
//! on its segment from a frame in the second half to the end (at most 40 % of the recording).
//! A detection is right when it names the injected marker (both markers, as a swap, for a
//! swap) over frames that overlap; artefacts the recording had before injection (found on it
//! untouched) count neither way.

use crate::apply::artefacts::{self, Artefact, Kind};
use crate::apply::fill::{default_model, fill_with, Method};
use crate::error::Result;
use crate::prepare::despike::{despike_at, dist};
use crate::recording::Recording;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;

/// One injected artefact: kind, markers, frames.
#[derive(Clone, Debug)]
pub struct Injected {
    /// What was done.
    pub kind: Kind,
    /// The markers.
    pub markers: Vec<usize>,
    /// First frame.
    pub start: usize,
    /// One past the last.
    pub end: usize,
    /// How far the samples were put off (mm; a swap: the markers' distance where it starts).
    pub mm: f32,
}

/// A random direction scaled to `mm`.
fn offset(rng: &mut ChaCha8Rng, mm: f32) -> [f32; 3] {
    loop {
        let v = [0; 3].map(|_| rng.random_range(-1.0f32..1.0));
        let n = dist(v, [0.0; 3]);
        if (0.2..=1.0).contains(&n) {
            return v.map(|c| c * mm / n);
        }
    }
}

/// `at` moved by `o`.
fn plus(at: [f32; 3], o: [f32; 3]) -> [f32; 3] {
    [at[0] + o[0], at[1] + o[1], at[2] + o[2]]
}

/// The frame of three markers (origin the first, x to the second, z normal to the three) in
/// `frame`: its axes, or `None` when one is missing or they are in a line.
fn axes(frame: &[Option<[f32; 3]>], t: [usize; 3]) -> Option<[[f32; 3]; 3]> {
    let (a, b, c) = (frame[t[0]]?, frame[t[1]]?, frame[t[2]]?);
    let sub = |p: [f32; 3], q: [f32; 3]| [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
    let cross = |p: [f32; 3], q: [f32; 3]| {
        [
            p[1] * q[2] - p[2] * q[1],
            p[2] * q[0] - p[0] * q[2],
            p[0] * q[1] - p[1] * q[0],
        ]
    };
    let unit = |p: [f32; 3]| {
        let n = dist(p, [0.0; 3]);
        (n > 1e-3).then(|| p.map(|c| c / n))
    };
    let x = unit(sub(b, a))?;
    let z = unit(cross(x, sub(c, a)))?;
    Some([x, cross(z, x), z])
}

/// Whether marker `i` is present in frame `f`.
fn present_at(rec: &Recording, i: usize, f: usize) -> bool {
    rec.frame(f)[i].is_some()
}

/// `rec` with the artefacts of the module's description injected (seed `seed`; `segment_of`
/// the clean recording's segments), and what was injected.
pub fn inject(
    rec: &Recording,
    segment_of: &[Option<usize>],
    seed: u64,
) -> (Recording, Vec<Injected>) {
    let (n, m) = (rec.frames(), rec.markers());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = rec.clone();
    let mut free: Vec<usize> = (0..m)
        .filter(|&i| segment_of.get(i).copied().flatten().is_some())
        .collect();
    let mut done = Vec::new();
    let take = |rng: &mut ChaCha8Rng, free: &mut Vec<usize>| -> Option<usize> {
        (!free.is_empty()).then(|| free.swap_remove(rng.random_range(0..free.len())))
    };
    for burst in [
        (1, 10, 20.0, 60.0, Kind::Spike),
        (3, 3, 20.0, 50.0, Kind::Outlier),
    ] {
        let (len_lo, count, lo, hi, kind) = burst;
        for _ in 0..count {
            let Some(i) = take(&mut rng, &mut free) else {
                break;
            };
            let len = if kind == Kind::Spike {
                1
            } else {
                rng.random_range(len_lo..=10)
            };
            let start = rng.random_range(1..n.saturating_sub(len + 1).max(2));
            if !(start - 1..(start + len + 1).min(n)).all(|f| present_at(rec, i, f)) {
                continue;
            }
            let mm = rng.random_range(lo..hi);
            let o = offset(&mut rng, mm);
            for f in start..start + len {
                out.samples[f * m + i] = out.samples[f * m + i].map(|p| plus(p, o));
            }
            done.push(Injected {
                kind,
                markers: vec![i],
                start,
                end: start + len,
                mm,
            });
        }
    }
    inject_swaps(rec, &mut out, segment_of, &mut rng, &mut free, &mut done);
    inject_moved(rec, &mut out, segment_of, &mut rng, &mut free, &mut done);
    (out, done)
}

/// Two swaps of markers of different segments at least 150 mm apart, 1–2 s each.
fn inject_swaps(
    rec: &Recording,
    out: &mut Recording,
    seg: &[Option<usize>],
    rng: &mut ChaCha8Rng,
    free: &mut Vec<usize>,
    done: &mut Vec<Injected>,
) {
    let (n, m) = (rec.frames(), rec.markers());
    for _ in 0..2 {
        let len = rng
            .random_range(rec.rate as usize..=(2.0 * rec.rate) as usize)
            .min(n / 4);
        let start = rng.random_range(1..n.saturating_sub(len).max(2));
        let apart = |a: usize, b: usize| match (rec.frame(start)[a], rec.frame(start)[b]) {
            (Some(p), Some(q)) => dist(p, q) >= 150.0,
            _ => false,
        };
        let pairs: Vec<(usize, usize)> = free
            .iter()
            .flat_map(|&a| free.iter().map(move |&b| (a, b)))
            .filter(|&(a, b)| a < b && seg[a] != seg[b] && apart(a, b))
            .collect();
        if pairs.is_empty() || len == 0 {
            return;
        }
        let (a, b) = pairs[rng.random_range(0..pairs.len())];
        let (Some(pa), Some(pb)) = (rec.frame(start)[a], rec.frame(start)[b]) else {
            return;
        };
        free.retain(|&x| x != a && x != b);
        for f in start..start + len {
            out.samples[f * m..(f + 1) * m].swap(a, b);
        }
        done.push(Injected {
            kind: Kind::Swap,
            markers: vec![a, b],
            start,
            end: start + len,
            mm: dist(pa, pb),
        });
    }
}

/// One marker re-stuck 30–50 mm away on its segment (three of its segment's markers carry
/// the offset) from a frame in the second half to the end.
fn inject_moved(
    rec: &Recording,
    out: &mut Recording,
    seg: &[Option<usize>],
    rng: &mut ChaCha8Rng,
    free: &mut [usize],
    done: &mut Vec<Injected>,
) {
    let (n, m) = (rec.frames(), rec.markers());
    let start = rng.random_range(n * 3 / 5..=n * 3 / 4);
    for &i in free.iter() {
        let mates: Vec<usize> = (0..m).filter(|&j| j != i && seg[j] == seg[i]).collect();
        if mates.len() < 2 {
            continue;
        }
        let t = [i, mates[0], mates[1]];
        let Some(ax) = axes(rec.frame(start), t) else {
            continue;
        };
        let mm = rng.random_range(30.0..50.0);
        let o = offset(rng, mm);
        // The offset in the three markers' frame at the start, carried with them after.
        let local = [0, 1, 2].map(|k| (0..3).map(|c| ax[k][c] * o[c]).sum::<f32>());
        for f in start..n {
            if let (Some(p), Some(ax)) = (out.samples[f * m + i], axes(rec.frame(f), t)) {
                let w = [0, 1, 2].map(|c| (0..3).map(|k| ax[k][c] * local[k]).sum::<f32>());
                out.samples[f * m + i] = Some(plus(p, w));
            } else {
                out.samples[f * m + i] = None;
            }
        }
        done.push(Injected {
            kind: Kind::Moved,
            markers: vec![i],
            start,
            end: n,
            mm,
        });
        return;
    }
}

/// Whether detection `d` is of injected `i`.
fn matches(d: &Artefact, i: &Injected) -> bool {
    let overlap = d.start < i.end && i.start < d.end;
    let named = if i.kind == Kind::Swap {
        d.kind == Kind::Swap && i.markers.iter().all(|x| d.markers.contains(x))
    } else {
        d.markers.contains(&i.markers[0])
    };
    overlap && named
}

/// One recording's result.
#[derive(Clone, Debug, Default)]
pub struct Outcome {
    /// Injected, per kind (spike, outlier, moved, swap): (injected, found).
    pub recall: [(usize, usize); 4],
    /// The same of those that break their marker's pattern by the definition (further off
    /// than `k` × its normal level on the untouched recording, and [`artefacts::FLOOR_MM`]).
    pub recall_beyond: [(usize, usize); 4],
    /// (injected artefacts found + detections of nothing injected, injected artefacts found).
    pub precision: (usize, usize),
    /// Repaired and filled samples of the injected outliers, spikes and moved stretches:
    /// the distance to the sample as it was (mm).
    pub errors: Vec<f32>,
    /// Samples of injected swaps, (all, put back exactly).
    pub swapped: (usize, usize),
}

/// Injects, finds, repairs and fills on `rec` (seed `seed`).
pub fn outcome(rec: &Recording, seed: u64, k: f32) -> Result<Option<Outcome>> {
    let Some(clean_model) = default_model(rec) else {
        return Ok(None);
    };
    let clean_segments = artefacts::segments(&clean_model);
    let again = |_: &Recording| clean_segments.clone();
    let before = artefacts::detect(rec, &clean_segments, &again, &[], k);
    let (mut bad, injected) = inject(rec, &clean_segments, seed);
    let spikes = despike_at(&mut bad);
    let inferred = artefacts::inferred_segments(&bad);
    let found = artefacts::detect(&bad, &inferred, &artefacts::inferred_segments, &spikes, k);
    let mut o = Outcome::default();
    let normal = artefacts::pattern::patterns(rec, &clean_segments);
    for i in &injected {
        let (kind, hit) = (i.kind as usize, found.iter().any(|d| matches(d, i)));
        o.recall[kind].0 += 1;
        o.recall[kind].1 += usize::from(hit);
        let level = |x: usize| normal[x].as_ref().map_or(f32::INFINITY, |p| p.level);
        if i.markers
            .iter()
            .all(|&x| i.mm > (k * level(x)).max(artefacts::FLOOR_MM))
        {
            o.recall_beyond[kind].0 += 1;
            o.recall_beyond[kind].1 += usize::from(hit);
        }
    }
    let known = |d: &Artefact| {
        before
            .iter()
            .any(|b| b.markers == d.markers && b.start < d.end && d.start < b.end)
    };
    // Right: each injected artefact found (once, however many pieces it was found in);
    // wrong: each detection of no injected artefact, the untouched recording's own aside.
    let wrong = found
        .iter()
        .filter(|d| !known(d) && !injected.iter().any(|i| matches(d, i)))
        .count();
    let right: usize = o.recall.iter().map(|r| r.1).sum();
    o.precision = (right + wrong, right);
    artefacts::repair(&mut bad, &found);
    let model = default_model(&bad);
    let filled = fill_with(&bad, model.as_deref(), Method::Auto)?;
    let m = rec.markers();
    for i in &injected {
        for f in i.start..i.end {
            for &x in &i.markers {
                let (Some(t), got) = (rec.samples[f * m + x], filled.samples[f * m + x]) else {
                    continue;
                };
                if i.kind == Kind::Swap {
                    o.swapped.0 += 1;
                    o.swapped.1 += usize::from(got == Some(t));
                } else if let Some(g) = got {
                    o.errors.push(dist(g, t));
                }
            }
        }
    }
    Ok(Some(o))
}

/// The outcomes of several recordings summed.
#[derive(Clone, Debug, Default)]
pub struct Totals {
    /// Per kind (spike, outlier, moved, swap): (injected, found).
    pub recall: [(usize, usize); 4],
    /// The same of those beyond k × their marker's normal level.
    pub recall_beyond: [(usize, usize); 4],
    /// (artefacts found + wrong detections, artefacts found).
    pub precision: (usize, usize),
    /// (swapped samples, put back exactly).
    pub swapped: (usize, usize),
    /// Every repaired and filled sample's error (mm), sorted.
    pub errors: Vec<f32>,
}

impl Totals {
    /// `all` summed.
    pub fn of(all: &[Outcome]) -> Self {
        let mut t = Totals::default();
        let add = |a: &mut (usize, usize), b: (usize, usize)| *a = (a.0 + b.0, a.1 + b.1);
        for o in all {
            for k in 0..4 {
                add(&mut t.recall[k], o.recall[k]);
                add(&mut t.recall_beyond[k], o.recall_beyond[k]);
            }
            add(&mut t.precision, o.precision);
            add(&mut t.swapped, o.swapped);
            t.errors.extend_from_slice(&o.errors);
        }
        t.errors.sort_by(f32::total_cmp);
        t
    }

    /// (injected, found) over every kind, of all or of those beyond k × the normal level.
    pub fn found(&self, beyond: bool) -> (usize, usize) {
        let r = if beyond {
            &self.recall_beyond
        } else {
            &self.recall
        };
        r.iter().fold((0, 0), |a, r| (a.0 + r.0, a.1 + r.1))
    }

    /// The `q` quantile of the repair's errors (mm).
    pub fn error(&self, q: f64) -> f32 {
        let at = ((self.errors.len() as f64 - 1.0) * q).round().max(0.0) as usize;
        self.errors.get(at).copied().unwrap_or(0.0)
    }
}

/// `(n, k)` as "k/n" with its share.
fn share((n, k): (usize, usize)) -> String {
    match n {
        0 => "–".to_string(),
        _ => format!("{:.2} ({k}/{n})", k as f64 / n as f64),
    }
}

/// One table row's cells of `t`: recall per kind and in all, precision, repair.
fn row(t: &Totals, beyond: bool) -> String {
    let r = if beyond { &t.recall_beyond } else { &t.recall };
    format!(
        "| {} | {} | {} | {} | {} | {} | {:.1} mm, {:.1} mm | {} |",
        share(r[0]),
        share(r[1]),
        share(r[3]),
        share(r[2]),
        share(t.found(beyond)),
        share(t.precision),
        t.error(0.5),
        t.error(0.95),
        share(t.swapped)
    )
}

/// The outcomes on the labelled motion recordings of `data` (and those `docs/truth` labels)
/// and on five generated humans, with threshold `k`.
pub fn outcomes(docs: &Path, data: &Path, k: f32) -> Result<(Vec<Outcome>, Vec<Outcome>)> {
    use crate::study::applications::labelled_motion_trials;
    use crate::study::synth::{generate, SynthOptions};
    let mut real = Vec::new();
    for (r, (_, path, _)) in labelled_motion_trials(docs, data).into_iter().enumerate() {
        let rec = crate::prepare::Input::default().load_with(&path, crate::progress::QUIET)?;
        real.extend(outcome(&rec, r as u64, k)?);
        eprintln!("artefact-bench: {}", path.display());
    }
    let mut generated = Vec::new();
    for seed in 0..5 {
        let o = SynthOptions {
            frames: 2000,
            noise: 1.0,
            seed,
            ..SynthOptions::default()
        };
        generated.extend(outcome(&generate(&o).0, 100 + seed, k)?);
    }
    Ok((real, generated))
}

/// `fbm artefact-bench`: `docs/artefacts.md` from [`outcomes`].
pub fn artefact_bench(docs: &Path, data: &Path, k: f32) -> Result<()> {
    use std::fmt::Write as _;
    let (real, generated) = outcomes(docs, data, k)?;
    let (real_t, generated_t) = (Totals::of(&real), Totals::of(&generated));
    let mut out = std::fs::read_to_string(docs.join("artefacts.head.md")).unwrap_or_default();
    let _ = writeln!(out, "k = {k}.\n");
    let _ = writeln!(out, "| recordings | spikes found | outliers found | swaps found | re-stuck found | all found (recall) | detections right (precision) | repaired and filled: median, 95th percentile | swapped samples put back |");
    let _ = writeln!(
        out,
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    for (beyond, what) in [
        (false, "every injected artefact"),
        (true, "those beyond k × the marker's normal level"),
    ] {
        let _ = writeln!(
            out,
            "| {} labelled motion recordings, {what} {}",
            real.len(),
            row(&real_t, beyond)
        );
        let _ = writeln!(
            out,
            "| {} generated humans (1 mm noise, soft tissue), {what} {}",
            generated.len(),
            row(&generated_t, beyond)
        );
    }
    crate::formats::write_atomic(&docs.join("artefacts.md"), out.as_bytes())
}
