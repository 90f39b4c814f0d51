//! Artefacts (issue 22, item 2): samples that are not where their marker was, found before a
//! recording is filled and repaired so that the filler rebuilds them.
//!
//! - **spike**: one frame thrown off and back ([`crate::prepare::despike`], read as missing
//!   when the recording is read); reported here with its frame;
//! - **outlier**: frames where the marker breaks its rigid pattern ([`pattern`]: how far it
//!   is from where its most rigid partners carry it) by more than [`K`] × the pattern's
//!   normal level and [`FLOOR_MM`]; removed;
//! - **moved**: the same for at least [`MOVED_S`] (a marker that slipped or was re-stuck
//!   elsewhere); removed, so the filler puts it back where its partners carry it;
//! - **swap**: two markers breaking their patterns over the same frames that each fit the
//!   other's (a labelling that gave each the other's trajectory); exchanged back.

pub mod pattern;

use crate::infer::pipeline::HostModel;
use crate::recording::Recording;
use pattern::{residual, Pattern};
use serde::{Deserialize, Serialize};

/// A sample breaks its pattern when its residual exceeds this many times its normal level …
pub const K: f32 = 3.0;

/// … and this many millimetres.
pub const FLOOR_MM: f32 = 5.0;

/// An artefact lasting this long (s) or longer is a marker that moved on its segment.
pub const MOVED_S: f32 = 0.5;

/// Broken frames this close (present, unbroken frames between them) are one artefact.
const JOIN: usize = 3;

/// An artefact this many frames long or longer may be a swap.
const SWAP_MIN: usize = 2;

/// What happened to the samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// One frame off and back.
    Spike,
    /// Frames off the marker's rigid pattern.
    Outlier,
    /// The marker off its pattern for [`MOVED_S`] or longer: slipped or re-stuck.
    Moved,
    /// Two markers' trajectories exchanged.
    Swap,
}

impl Kind {
    /// The kind's name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Spike => "spike",
            Kind::Outlier => "outlier",
            Kind::Moved => "moved",
            Kind::Swap => "swap",
        }
    }
}

/// One artefact: markers (one, two for a swap), frames `start..end` (indices from 0), and
/// how far off the pattern its samples were (median, mm; 0 for a spike).
#[derive(Clone, Debug, PartialEq)]
pub struct Artefact {
    /// What it is.
    pub kind: Kind,
    /// The marker columns.
    pub markers: Vec<usize>,
    /// First frame.
    pub start: usize,
    /// One past the last frame.
    pub end: usize,
    /// Median deviation from the rigid pattern (mm).
    pub size_mm: f32,
}

/// Whether each marker's sample in each frame breaks its pattern: residual above `k` × its
/// level and [`FLOOR_MM`]; with each residual. A marker thrown off throws off the
/// predictions of the markers it carries, so within a frame the markers breaking their
/// patterns are blamed one at a time: first the one whose removal puts most of the others
/// back within their patterns, then the others judged again without the blamed ones (not
/// judged when fewer than three partners are left).
fn broken(rec: &Recording, p: &[Option<Pattern>], k: f32) -> Vec<Vec<(usize, f32)>> {
    use rayon::prelude::*;
    let per_frame: Vec<Vec<(usize, f32)>> = (0..rec.frames())
        .into_par_iter()
        .map(|f| blamed_in(rec, p, k, f))
        .collect();
    let mut out = vec![Vec::new(); rec.markers()];
    for (f, blamed) in per_frame.into_iter().enumerate() {
        for (i, r) in blamed {
            out[i].push((f, r));
        }
    }
    out
}

/// One frame judged against every marker's pattern.
struct Judge<'a> {
    rec: &'a Recording,
    p: &'a [Option<Pattern>],
    k: f32,
    frame: &'a [Option<[f32; 3]>],
}

impl Judge<'_> {
    /// Marker `i`'s residual without the partners `without` (`None`: not judged) and
    /// whether it breaks the pattern; `rigid`: by the partners' fit only (fewer than three
    /// left: not judged; a distance is no measure of a posture).
    fn judge(&self, i: usize, without: &[u16], rigid: bool) -> Option<(f32, bool)> {
        let q = self.p[i].as_ref()?;
        let left = q.partners.iter().filter(|j| !without.contains(j));
        if rigid && left.filter(|&&j| self.frame[j as usize].is_some()).count() < 3 {
            return None;
        }
        let r = residual(self.rec, i, q, self.frame, self.frame[i]?, without)?;
        Some((r, r > self.k * q.level && r > FLOOR_MM))
    }

    /// Marker `i`'s residual where it breaks its pattern without `without`.
    fn beyond(&self, i: usize, without: &[u16]) -> Option<f32> {
        self.judge(i, without, true).filter(|j| j.1).map(|j| j.0)
    }

    /// How many of `suspects` are back within their patterns without `c` and `blamed`.
    fn explains(&self, c: usize, blamed: &[u16], suspects: &[(usize, f32)]) -> usize {
        let mut without = blamed.to_vec();
        without.push(c as u16);
        suspects
            .iter()
            .filter(|&&(x, _)| x != c && self.judge(x, &without, false).is_some_and(|j| !j.1))
            .count()
    }

    /// The marker to blame next, with its residual: the suspect that puts most of the others
    /// back, unless a partner of the suspects, itself within its pattern's level (a marker
    /// re-stuck a little away on soft tissue), puts back more.
    fn culprit(&self, blamed: &[u16], suspects: &[(usize, f32)]) -> (usize, f32) {
        let explains = |c| self.explains(c, blamed, suspects);
        let (c, r) = *suspects
            .iter()
            .max_by_key(|&&(c, r)| (explains(c), (r * 1000.0) as u64, usize::MAX - c))
            .expect("suspects is not empty");
        let partner = suspects
            .iter()
            .filter_map(|&(x, _)| self.p[x].as_ref())
            .flat_map(|q| q.partners.iter().map(|&j| j as usize))
            .filter(|&j| self.frame[j].is_some() && !suspects.iter().any(|s| s.0 == j))
            .filter(|&j| !blamed.contains(&(j as u16)))
            .map(|j| (explains(j), usize::MAX - j))
            .max()
            .filter(|&(n, _)| n > explains(c) + 1)
            .map(|(_, j)| usize::MAX - j);
        match partner {
            Some(j) => (j, self.judge(j, blamed, false).map_or(0.0, |x| x.0)),
            None => (c, r),
        }
    }
}

/// The markers [`broken`] blames in frame `f`, with their residuals.
fn blamed_in(rec: &Recording, p: &[Option<Pattern>], k: f32, f: usize) -> Vec<(usize, f32)> {
    let j = Judge {
        rec,
        p,
        k,
        frame: rec.frame(f),
    };
    let mut suspects: Vec<(usize, f32)> = (0..p.len())
        .filter_map(|i| Some((i, j.beyond(i, &[])?)))
        .collect();
    let mut blamed: Vec<u16> = Vec::new();
    let mut out = Vec::new();
    while !suspects.is_empty() {
        let (c, r) = j.culprit(&blamed, &suspects);
        out.push((c, r));
        blamed.push(c as u16);
        suspects = suspects
            .iter()
            .filter(|&&(x, _)| x != c)
            .filter_map(|&(x, _)| Some((x, j.beyond(x, &blamed)?)))
            .collect();
    }
    out
}

/// A stretch of one marker's broken frames: start, end, the residuals (mm).
type Run = (usize, usize, Vec<f32>);

/// One marker's broken frames (`frames`: frame, residual) joined into runs: (start, end,
/// the residuals), broken frames with at most [`JOIN`] present, unbroken frames between.
fn runs(rec: &Recording, marker: usize, frames: &[(usize, f32)]) -> Vec<Run> {
    let mut out: Vec<Run> = Vec::new();
    for &(f, r) in frames {
        let joined = out.last().is_some_and(|last| {
            (last.1..f)
                .filter(|&g| rec.frame(g)[marker].is_some())
                .count()
                <= JOIN
        });
        match out.last_mut() {
            Some(last) if joined => {
                last.1 = f + 1;
                last.2.push(r);
            }
            _ => out.push((f, f + 1, vec![r])),
        }
    }
    out
}

/// `runs` with neighbours joined where the broken frames fill at least half of what they
/// span: a marker re-stuck a little away on soft tissue breaks its pattern on most frames,
/// not all, and is one artefact, not dozens.
fn dense(runs: Vec<Run>) -> Vec<Run> {
    let mut out: Vec<Run> = Vec::new();
    for r in runs {
        match out.last_mut() {
            Some(last) if r.0 - last.1 <= last.2.len() + r.2.len() => {
                last.1 = r.1;
                last.2.extend(r.2);
            }
            _ => out.push(r),
        }
    }
    out
}

/// On how many frames of `start..end` where both are present markers `a` and `b`
/// exchanged fit each other's patterns, of how many.
fn exchanged_fit(
    rec: &Recording,
    p: &[Option<Pattern>],
    (a, b): (usize, usize),
    r: (usize, usize),
    k: f32,
) -> Option<(usize, usize)> {
    let (pa, pb) = (p[a].as_ref()?, p[b].as_ref()?);
    let (mut fits, mut seen) = (0, 0);
    let mut swapped = Vec::with_capacity(rec.markers());
    for f in r.0..r.1 {
        let frame = rec.frame(f);
        let (Some(xa), Some(xb)) = (frame[a], frame[b]) else {
            continue;
        };
        swapped.clear();
        swapped.extend_from_slice(frame);
        swapped.swap(a, b);
        let ok = |m: usize, q: &Pattern, at| {
            residual(rec, m, q, &swapped, at, &[]).is_some_and(|r| r <= (k * q.level).max(FLOOR_MM))
        };
        seen += 1;
        fits += (ok(a, pa, xb) && ok(b, pb, xa)) as usize;
    }
    Some((fits, seen))
}

/// The marker that `a`'s artefact over `span` was exchanged with: the one whose exchange
/// fits both patterns on the most frames (at least four in five).
fn swapped_with(
    rec: &Recording,
    p: &[Option<Pattern>],
    a: usize,
    span: (usize, usize),
    k: f32,
) -> Option<usize> {
    (0..rec.markers())
        .filter(|&b| b != a)
        .filter_map(|b| Some((exchanged_fit(rec, p, (a, b), span, k)?, b)))
        .filter(|&((fits, seen), _)| seen > 0 && fits * 5 >= seen * 4)
        .max_by(|x, y| {
            (x.0 .0 * y.0 .1)
                .cmp(&(y.0 .0 * x.0 .1))
                .then(y.1.cmp(&x.1))
        })
        .map(|(_, b)| b)
}

/// Every artefact of `rec` (spikes at `spikes`, (frame, marker), already read as missing),
/// in frame order. A marker's rigid pattern is made of its segment's markers: `segment_of`
/// gives each marker's segment in `rec`'s model (`None` for none; empty without a model),
/// `again` those of `rec` with its swaps undone; `k` is the number of normal levels a
/// sample's residual must exceed ([`K`] by default).
pub fn detect(
    rec: &Recording,
    segment_of: &[Option<usize>],
    again: &dyn Fn(&Recording) -> Vec<Option<usize>>,
    spikes: &[(usize, usize)],
    k: f32,
) -> Vec<Artefact> {
    let first = detect_once(rec, segment_of, spikes, k);
    if !first.iter().any(|a| a.kind == Kind::Swap) {
        return first;
    }
    // A swap spoils the patterns of both markers' partners: judged again once undone.
    let mut undone = rec.clone();
    let swaps: Vec<Artefact> = first.into_iter().filter(|a| a.kind == Kind::Swap).collect();
    repair(&mut undone, &swaps);
    let mut all = detect_once(&undone, &again(&undone), spikes, k);
    all.extend(swaps);
    all.sort_by_key(|a| (a.start, a.markers.clone()));
    all
}

/// [`detect`] in one pass.
fn detect_once(
    rec: &Recording,
    segment_of: &[Option<usize>],
    spikes: &[(usize, usize)],
    k: f32,
) -> Vec<Artefact> {
    let p = pattern::patterns(rec, segment_of);
    let bad = broken(rec, &p, k);
    let mut found: Vec<(usize, Run)> = bad
        .iter()
        .enumerate()
        .flat_map(|(i, frames)| dense(runs(rec, i, frames)).into_iter().map(move |r| (i, r)))
        .collect();
    found.sort_by_key(|(i, r)| (r.0, *i));
    let mut out: Vec<Artefact> = spikes
        .iter()
        .map(|&(f, i)| Artefact {
            kind: Kind::Spike,
            markers: vec![i],
            start: f,
            end: f + 1,
            size_mm: 0.0,
        })
        .collect();
    let moved = (MOVED_S * rec.rate).ceil() as usize;
    let mut used = vec![false; found.len()];
    for x in 0..found.len() {
        if used[x] {
            continue;
        }
        let (a, ra) = (found[x].0, &found[x].1);
        let partner = (ra.1 - ra.0 >= SWAP_MIN)
            .then(|| swapped_with(rec, &p, a, (ra.0, ra.1), k))
            .flatten();
        let mut mm = ra.2.clone();
        let (kind, markers, start, end) = match partner {
            Some(b) => {
                // The other marker's own run over the same frames is this swap.
                for y in x + 1..found.len() {
                    let rb = &found[y].1;
                    if found[y].0 == b && rb.0 < ra.1 && ra.0 < rb.1 {
                        used[y] = true;
                        mm.extend_from_slice(&rb.2);
                    }
                }
                (Kind::Swap, vec![a.min(b), a.max(b)], ra.0, ra.1)
            }
            None if ra.1 - ra.0 >= moved => (Kind::Moved, vec![a], ra.0, ra.1),
            None => (Kind::Outlier, vec![a], ra.0, ra.1),
        };
        out.push(Artefact {
            kind,
            markers,
            start,
            end,
            size_mm: pattern::median(&mut mm).unwrap_or(0.0),
        });
    }
    out.sort_by_key(|a| (a.start, a.markers.clone()));
    out
}

/// One artefact as `fbm fill --report` lists it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArtefactJson {
    /// `spike`, `outlier`, `moved` or `swap`.
    pub kind: Kind,
    /// The markers' labels (two for a swap).
    pub markers: Vec<String>,
    /// First frame, in the file's numbering.
    pub first_frame: u32,
    /// Last frame, in the file's numbering.
    pub last_frame: u32,
    /// How far off its rigid pattern the marker was (median, mm; 0 for a spike).
    pub size_mm: f32,
    /// What was done.
    pub repair: String,
}

impl Artefact {
    /// The artefact as reported, with `rec`'s labels and frame numbers; `repaired`: whether
    /// [`repair`] was applied.
    pub fn json(&self, rec: &Recording, repaired: bool) -> ArtefactJson {
        let repair = match (self.kind, repaired) {
            (Kind::Spike, _) => "read as missing",
            (Kind::Swap, true) => "exchanged back",
            (_, true) => "removed",
            (_, false) => "left as recorded",
        };
        ArtefactJson {
            kind: self.kind,
            markers: self
                .markers
                .iter()
                .map(|&i| rec.labels[i].clone())
                .collect(),
            first_frame: rec.first_frame + self.start as u32,
            last_frame: rec.first_frame + self.end as u32 - 1,
            size_mm: (self.size_mm * 10.0).round() / 10.0,
            repair: repair.into(),
        }
    }
}

/// The artefacts of `rec` ([`detect`] with the segments of `model`, `rec`'s, none without;
/// spikes at `spikes`), repaired in `rec` where `repair_them`, as reported. With its swaps
/// undone the recording is judged by its own default model where `reinfer` (`model` was
/// inferred from it), else by `model` again (a model the user gave).
pub fn find(
    rec: &mut Recording,
    model: Option<&HostModel>,
    reinfer: bool,
    spikes: &[(usize, usize)],
    k: f32,
    repair_them: bool,
) -> Vec<ArtefactJson> {
    let first = model.map_or_else(Vec::new, segments);
    let again = |r: &Recording| match reinfer {
        true => inferred_segments(r),
        false => first.clone(),
    };
    let found = detect(rec, &first, &again, spikes, k);
    if repair_them {
        repair(rec, &found);
    }
    found.iter().map(|a| a.json(rec, repair_them)).collect()
}

/// Each marker's segment in `rec`'s default model (empty when none can be inferred).
pub fn inferred_segments(rec: &Recording) -> Vec<Option<usize>> {
    crate::apply::fill::default_model(rec).map_or_else(Vec::new, |m| segments(&m))
}

/// Each marker's segment in `model` (`None` where it has none).
pub fn segments(model: &HostModel) -> Vec<Option<usize>> {
    let none = fbm_nostd::cluster::NONE;
    (0..model.markers)
        .map(|i| (model.segment_of[i] != none).then_some(model.segment_of[i] as usize))
        .collect()
}

/// `rec` repaired: outliers and moved stretches read as missing, swaps exchanged back
/// (spikes are missing already).
pub fn repair(rec: &mut Recording, found: &[Artefact]) {
    let m = rec.markers();
    for a in found {
        for f in a.start..a.end {
            let row = &mut rec.samples[f * m..(f + 1) * m];
            match (a.kind, a.markers.as_slice()) {
                (Kind::Swap, &[x, y]) => row.swap(x, y),
                (Kind::Outlier | Kind::Moved, &[x]) => row[x] = None,
                _ => {}
            }
        }
    }
}
