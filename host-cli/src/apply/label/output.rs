//! What labelling hands back: the labelled recording and the `fbm-label/1` report.

use super::{Labelling, Unlabelled};
use crate::infer::subject::Subject;
use crate::recording::Recording;
use serde::Serialize;

/// Format string of the report.
pub const FORMAT: &str = "fbm-label/1";

/// `rec` relabelled: the subject's markers in its order (each sample from the fragment
/// holding the label), then every fragment left unlabelled, packed into channels `*0`, `*1`
/// … (a channel takes fragments that do not overlap in time).
pub fn labelled(rec: &Recording, subject: &Subject, got: &Labelling) -> Recording {
    labelled_with_sources(rec, subject, got).0
}

/// [`labelled`], and per sample of it the column of `rec` it came from (a C3D written over
/// its input copies that channel's words: [`crate::formats::c3d_rewrite::relabel`]).
pub fn labelled_with_sources(
    rec: &Recording,
    subject: &Subject,
    got: &Labelling,
) -> (Recording, Vec<Option<u32>>) {
    let (n, m) = (rec.frames(), subject.markers.len());
    let mut columns: Vec<Vec<usize>> = vec![Vec::new(); m];
    let mut loose: Vec<usize> = Vec::new();
    for (k, l) in got.label.iter().enumerate() {
        match l {
            Some(l) => columns[*l].push(k),
            None => loose.push(k),
        }
    }
    // Unlabelled fragments, first-fit by start frame.
    loose.sort_by_key(|&k| (got.fragments[k].start, k));
    let mut packed: Vec<(usize, Vec<usize>)> = Vec::new();
    for k in loose {
        let g = got.fragments[k];
        match packed.iter_mut().find(|(end, _)| *end <= g.start) {
            Some((end, v)) => {
                *end = g.end;
                v.push(k);
            }
            None => packed.push((g.end, vec![k])),
        }
    }
    let mut labels = subject.markers.clone();
    labels.extend((0..packed.len()).map(|i| format!("*{i}")));
    columns.extend(packed.into_iter().map(|(_, v)| v));
    let width = columns.len();
    let mut samples = vec![None; n * width];
    let mut sources = vec![None; n * width];
    for (c, frags) in columns.iter().enumerate() {
        for &k in frags {
            let g = got.fragments[k];
            for f in g.frames() {
                samples[f * width + c] = rec.frame(f)[g.channel];
                sources[f * width + c] = Some(g.channel as u32);
            }
        }
    }
    (rec.with_channels(labels, samples), sources)
}

/// One fragment in the report.
#[derive(Clone, Debug, Serialize)]
pub struct FragmentJson {
    /// The channel it came from, as the file labels it.
    pub channel: String,
    /// First frame, numbered as the file numbers them.
    pub first: u32,
    /// Last frame.
    pub last: u32,
    /// The label it was given.
    pub label: Option<String>,
    /// 0–1.
    pub confidence: f32,
    /// Why it has no label.
    pub why: Option<Unlabelled>,
    /// The channel's own label disagrees with the one given (`--check`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub disagrees: Option<bool>,
}

/// The `fbm-label/1` report.
#[derive(Clone, Debug, Serialize)]
pub struct LabelReport {
    /// `fbm-label/1`.
    pub format: String,
    /// The trial.
    pub file: String,
    /// The trials the subject was learnt from.
    pub subject: Vec<String>,
    /// The scale the subject was sized by.
    pub scale: f32,
    /// Frames labelled from scratch (numbered as the file).
    pub key_frames: Vec<u32>,
    /// Fragments of the trial.
    pub fragments_total: usize,
    /// Of them labelled.
    pub fragments_labelled: usize,
    /// Samples of the trial.
    pub samples_total: usize,
    /// Of them labelled.
    pub samples_labelled: usize,
    /// Subject markers given no sample.
    pub markers_never_found: Vec<String>,
    /// Every fragment.
    pub fragments: Vec<FragmentJson>,
}

/// The report of `got` on `rec` (read from `file`); with `check`, each fragment whose channel
/// is labelled with a subject marker says whether its given label disagrees.
pub fn report(
    rec: &Recording,
    subject: &Subject,
    got: &Labelling,
    file: &str,
    check: bool,
) -> LabelReport {
    let number = |f: usize| rec.first_frame + f as u32;
    let mut found = vec![false; subject.markers.len()];
    let fragments: Vec<FragmentJson> = got
        .fragments
        .iter()
        .enumerate()
        .map(|(k, g)| {
            let label = got.label[k];
            if let Some(l) = label {
                found[l] = true;
            }
            let own = &rec.labels[g.channel];
            let disagrees = (check && subject.markers.contains(own))
                .then(|| label.is_some_and(|l| &subject.markers[l] != own));
            FragmentJson {
                channel: own.clone(),
                first: number(g.start),
                last: number(g.end - 1),
                label: label.map(|l| subject.markers[l].clone()),
                confidence: (got.confidence[k] * 1000.0).round() / 1000.0,
                why: got.why[k],
                disagrees,
            }
        })
        .collect();
    let samples = |pick: &dyn Fn(usize) -> bool| -> usize {
        got.fragments
            .iter()
            .enumerate()
            .filter(|(k, _)| pick(*k))
            .map(|(_, g)| g.len())
            .sum()
    };
    LabelReport {
        format: FORMAT.to_string(),
        file: file.to_string(),
        subject: subject.files.clone(),
        scale: got.scale,
        key_frames: got.key_frames.iter().map(|&f| number(f)).collect(),
        fragments_total: got.fragments.len(),
        fragments_labelled: got.label.iter().filter(|l| l.is_some()).count(),
        samples_total: samples(&|_| true),
        samples_labelled: samples(&|k| got.label[k].is_some()),
        markers_never_found: found
            .iter()
            .enumerate()
            .filter(|(_, f)| !**f)
            .map(|(l, _)| subject.markers[l].clone())
            .collect(),
        fragments,
    }
}

/// The pieces left unlabelled, channel by channel (most samples first, at most ten
/// channels): how many pieces and samples, their frames and their commonest reason.
fn left_unlabelled(r: &LabelReport) -> String {
    use std::collections::BTreeMap;
    let mut by: BTreeMap<&str, Left> = BTreeMap::new();
    for f in r.fragments.iter().filter(|f| f.label.is_none()) {
        let e = by.entry(&f.channel).or_insert(Left {
            first: u32::MAX,
            ..Left::default()
        });
        let n = f.last + 1 - f.first;
        e.pieces += 1;
        e.samples += n;
        e.first = e.first.min(f.first);
        e.last = e.last.max(f.last);
        *e.why.entry(f.why.map_or("", Unlabelled::text)).or_default() += n;
    }
    let mut rows: Vec<(&str, Left)> = by.into_iter().collect();
    rows.sort_by_key(|(c, e)| (std::cmp::Reverse(e.samples), *c));
    let mut s = String::new();
    for (channel, e) in rows.iter().take(SHOWN) {
        let reason = e
            .why
            .iter()
            .max_by_key(|x| (*x.1, std::cmp::Reverse(*x.0)))
            .map_or("", |x| *x.0);
        let pieces = if e.pieces == 1 {
            String::new()
        } else {
            format!("{} pieces, ", e.pieces)
        };
        s += &format!(
            "  left unlabelled: {channel} ({pieces}{} samples in frames {}–{}): {reason}\n",
            e.samples, e.first, e.last
        );
    }
    if rows.len() > SHOWN {
        let rest: u32 = rows[SHOWN..].iter().map(|x| x.1.samples).sum();
        s += &format!(
            "  … and {} more channels with {rest} samples left unlabelled (see the report)\n",
            rows.len() - SHOWN
        );
    }
    s
}

/// One channel's pieces left unlabelled, for the summary.
#[derive(Default)]
struct Left {
    pieces: usize,
    samples: u32,
    first: u32,
    last: u32,
    /// Samples per reason.
    why: std::collections::BTreeMap<&'static str, u32>,
}

/// Channels the summary lists at most.
const SHOWN: usize = 10;

/// The report in a few lines for a person.
pub fn summary(r: &LabelReport) -> String {
    let pct = |a: usize, b: usize| 100.0 * a as f64 / b.max(1) as f64;
    let mut s = format!(
        "{}: {} of {} trajectory pieces labelled ({:.1} % of the samples){}\n",
        r.file,
        r.fragments_labelled,
        r.fragments_total,
        pct(r.samples_labelled, r.samples_total),
        if (r.scale - 1.0).abs() > 1e-6 {
            format!(", the subject sized by {:.3}", r.scale)
        } else {
            String::new()
        }
    );
    if !r.markers_never_found.is_empty() {
        s += &format!(
            "  never found: {}\n",
            crate::recording::some_labels(&r.markers_never_found, 12)
        );
    }
    s += &left_unlabelled(r);
    let odd: Vec<&FragmentJson> = r
        .fragments
        .iter()
        .filter(|f| f.disagrees == Some(true))
        .collect();
    for f in odd.iter().take(20) {
        s += &format!(
            "  disagrees: {} frames {}–{} rides where {} should be (confidence {:.2})\n",
            f.channel,
            f.first,
            f.last,
            f.label.as_deref().unwrap_or("?"),
            f.confidence
        );
    }
    s
}
