//! Several recordings of one subject as one: `fbm infer walk.c3d rom.c3d` pools their pair
//! statistics, so that a trial with motion at a joint separates the segments another trial
//! leaves merged (`../shared/SEGMENTATION.md`: joints that hardly moved are what merges
//! segments, and no statistic of that trial can separate them).
//!
//! The frames follow each other in the order given, one all-missing frame between two
//! recordings, so that no gradient (R^C) spans the cut and every pair statistic is taken
//! over the union of the frames. Markers are matched by label; a marker missing from one
//! recording is missing in its frames. Rates and axes must agree: R^C is measured per frame,
//! and coordinates in other axes would be another shape.
//!
//! A recording without motion (a static trial, judged by the core's own rule,
//! [`MIN_MOTION_RANGE`]) adds its pose but no motion. A marker seen only in such recordings
//! keeps every distance there, so its ranges would tie it to every segment: measured on
//! C3D.ORG sample 26, a walk pooled with its standing trial's 12 extra anatomical markers
//! scored ARI 0.15, without them 1.000. Such markers are left out, each named with its file.

use super::recording::Recording;
use crate::infer::exact::exact_ranges;
use crate::infer::pipeline::marker_pass;
use anyhow::{bail, Result};
use fbm_nostd::infer::{motion_p90, MIN_MOTION_RANGE};
use fbm_nostd::params::Params;
use std::collections::{BTreeMap, BTreeSet};

/// Rates within this share of the first recording's count as the same.
const RATE_TOLERANCE: f32 = 0.01;

/// The recordings (with their names for messages) as one; one recording is returned as is.
pub fn pool(mut recs: Vec<(String, Recording)>) -> Result<Recording> {
    if recs.len() == 1 {
        if let Some((_, r)) = recs.pop() {
            return Ok(r);
        }
    }
    let Some((first_name, first)) = recs.first() else {
        bail!("no recording to pool");
    };
    let mut labels: Vec<String> = Vec::new();
    let mut known: BTreeSet<String> = BTreeSet::new();
    for (name, r) in &recs {
        if !(r.rate.is_finite() && r.rate > 0.0) {
            bail!(
                "{name}: frame rate {} Hz; pooling needs each recording's rate",
                r.rate
            );
        }
        if let Some((file_label, used)) = r.renamed.first() {
            bail!(
                "{name}: pooling matches markers by label, but this file has unlabelled or repeated labels (`{file_label}` is read as `{used}`); label them in the file first, or infer it alone"
            );
        }
        if (r.rate - first.rate).abs() > RATE_TOLERANCE * first.rate {
            bail!(
                "{name}: recorded at {} Hz, {first_name} at {} Hz; pool recordings of one frame rate (resample one of them first)",
                r.rate,
                first.rate
            );
        }
        if r.convention_up != first.convention_up {
            bail!(
                "{name}: its axes follow another convention than {first_name}'s (one is C3D, Z up, the other TRC, Y up); pool recordings of one format, or export them in the same axes"
            );
        }
        for l in &r.labels {
            if known.insert(l.clone()) {
                labels.push(l.clone());
            }
        }
    }
    let (labels, column, mut dropped, mut warnings) = leave_out_still_only(&recs, labels);
    let m = labels.len();
    let frames: usize = recs.iter().map(|(_, r)| r.frames() + 1).sum();
    let mut samples = Vec::with_capacity(frames * m);
    for (i, (_, r)) in recs.iter().enumerate() {
        if i > 0 {
            samples.extend(std::iter::repeat_n(None, m));
        }
        let cols: Vec<Option<usize>> = r.labels.iter().map(|l| column.get(l).copied()).collect();
        for frame in r.iter_frames() {
            let start = samples.len();
            samples.extend(std::iter::repeat_n(None, m));
            for (&c, &s) in cols.iter().zip(frame) {
                if let Some(c) = c {
                    samples[start + c] = s;
                }
            }
        }
        for d in &r.dropped {
            if !dropped.contains(d) {
                dropped.push(d.clone());
            }
        }
        warnings.extend(r.warnings.iter().cloned());
    }
    Ok(Recording {
        labels,
        rate: first.rate,
        samples,
        convention_up: first.convention_up,
        dropped,
        renamed: Vec::new(),
        units: first.units.clone(),
        first_frame: first.first_frame,
        warnings,
        declared_up: first.declared_up,
    })
}

/// The 90th percentile of `rec`'s exact pair ranges (R^E, default levels), the core's motion
/// figure; NaN when it has no known pair.
fn motion(rec: &Recording) -> f32 {
    let p = Params::default();
    let Ok((_, samples)) = marker_pass(rec, &p) else {
        return f32::NAN;
    };
    let mut e: Vec<f32> = exact_ranges(&samples, rec.markers(), &p)
        .iter()
        .map(|r| r.e)
        .filter(|e| e.is_finite())
        .collect();
    motion_p90(&mut e)
}

/// Labels mapped to their pooled columns, after leaving out the markers seen only in
/// recordings without motion (when another recording moves), with the reasons and warnings.
#[allow(clippy::type_complexity)]
fn leave_out_still_only(
    recs: &[(String, Recording)],
    labels: Vec<String>,
) -> (
    Vec<String>,
    BTreeMap<String, usize>,
    Vec<(String, String)>,
    Vec<String>,
) {
    let p90: Vec<f32> = recs.iter().map(|(_, r)| motion(r)).collect();
    let still = |i: usize| p90[i] < MIN_MOTION_RANGE;
    let mut dropped = Vec::new();
    let mut warnings = Vec::new();
    let mut seen_moving: BTreeSet<&str> = BTreeSet::new();
    for (_, (_, r)) in recs.iter().enumerate().filter(|(i, _)| !still(*i)) {
        for (c, l) in r.labels.iter().enumerate() {
            if r.iter_frames().any(|f| f[c].is_some()) {
                seen_moving.insert(l);
            }
        }
    }
    let keep_all = seen_moving.is_empty();
    let mut kept = Vec::new();
    for l in labels {
        if keep_all || seen_moving.contains(l.as_str()) {
            kept.push(l);
            continue;
        }
        let only: Vec<&str> = recs
            .iter()
            .filter(|(_, r)| r.labels.contains(&l))
            .map(|(n, _)| n.as_str())
            .collect();
        let reason = format!(
            "seen only in {}, without motion: its distances never change there, so they cannot tell its segment",
            only.join(", ")
        );
        dropped.push((l, reason));
    }
    for (i, (name, _)) in recs.iter().enumerate() {
        if still(i) && !keep_all {
            let only: Vec<&str> = dropped
                .iter()
                .filter(|(l, _)| recs[i].1.labels.contains(l))
                .map(|(l, _)| l.as_str())
                .collect();
            let left = if only.is_empty() {
                String::new()
            } else {
                format!(
                    "; {} marker(s) seen only in still recordings are left out: {}",
                    only.len(),
                    only.join(" ")
                )
            };
            warnings.push(format!(
                "{name}: no motion (90 % of its marker pairs change distance by less than {:.1} mm: a static trial); pooled, it adds its pose but no motion{left}",
                p90[i]
            ));
        }
    }
    let column = kept
        .iter()
        .enumerate()
        .map(|(i, l)| (l.clone(), i))
        .collect();
    (kept, column, dropped, warnings)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fbm_nostd::params::SignedAxis;

    fn rec(labels: &[&str], frames: usize, rate: f32) -> Recording {
        let m = labels.len();
        Recording::new(
            labels.iter().map(|s| s.to_string()).collect(),
            rate,
            (0..frames * m)
                .map(|i| Some([i as f32, 0.0, 0.0]))
                .collect(),
            SignedAxis::Z,
        )
    }

    #[test]
    fn frames_follow_each_other_with_a_gap_and_markers_match_by_label() {
        let a = rec(&["A", "B"], 2, 100.0);
        let b = rec(&["B", "C"], 1, 100.0);
        let p = pool(vec![("a".into(), a), ("b".into(), b)]).unwrap();
        assert_eq!(p.labels, ["A", "B", "C"]);
        assert_eq!(p.frames(), 2 + 1 + 1);
        let x = |v: f32| Some([v, 0.0, 0.0]);
        assert_eq!(p.frame(0), [x(0.0), x(1.0), None]);
        assert_eq!(p.frame(1), [x(2.0), x(3.0), None]);
        assert_eq!(p.frame(2), [None, None, None], "the cut");
        assert_eq!(p.frame(3), [None, x(0.0), x(1.0)], "B and C of the second");
    }

    /// `labels` over `frames` frames at 100 Hz, marker `i` at x = `at(i, frame)`.
    fn moving(labels: &[&str], frames: usize, at: impl Fn(usize, usize) -> f32) -> Recording {
        let m = labels.len();
        Recording::new(
            labels.iter().map(|s| s.to_string()).collect(),
            100.0,
            (0..frames * m)
                .map(|k| Some([at(k % m, k / m), 0.0, 0.0]))
                .collect(),
            SignedAxis::Z,
        )
    }

    #[test]
    fn markers_seen_only_in_a_still_recording_are_left_out_by_name() {
        let walk = moving(&["A", "B", "C"], 100, |i, f| {
            100.0 * i as f32
                + if i == 2 {
                    100.0 * (f as f32 / 5.0).sin()
                } else {
                    0.0
                }
        });
        let stand = moving(&["A", "B", "C", "D"], 100, |i, _| 100.0 * i as f32);
        let p = pool(vec![
            ("walk.c3d".into(), walk),
            ("stand.c3d".into(), stand.clone()),
        ])
        .unwrap();
        assert_eq!(p.labels, ["A", "B", "C"]);
        assert_eq!(p.frame(101).len(), 3);
        assert!(p
            .dropped
            .iter()
            .any(|(l, why)| l == "D" && why.contains("stand.c3d")));
        let w = p.warnings.join("\n");
        assert!(
            w.contains("stand.c3d: no motion") && w.ends_with(": D"),
            "{w}"
        );
        // With nothing that moves, every marker stays (the core refuses the whole).
        let both = pool(vec![("a".into(), stand.clone()), ("b".into(), stand)]).unwrap();
        assert_eq!(both.labels, ["A", "B", "C", "D"]);
        assert!(both.warnings.is_empty());
    }

    #[test]
    fn other_rates_or_axes_are_refused_by_name() {
        let e = pool(vec![
            ("walk.c3d".into(), rec(&["A"], 2, 100.0)),
            ("rom.c3d".into(), rec(&["A"], 2, 120.0)),
        ])
        .unwrap_err()
        .to_string();
        assert!(e.contains("rom.c3d") && e.contains("120 Hz"), "{e}");
        let mut y = rec(&["A"], 2, 100.0);
        y.convention_up = SignedAxis::Y;
        let e = pool(vec![
            ("walk.c3d".into(), rec(&["A"], 2, 100.0)),
            ("rom.trc".into(), y),
        ])
        .unwrap_err()
        .to_string();
        assert!(e.contains("rom.trc") && e.contains("convention"), "{e}");
        let mut unnamed = rec(&["A"], 2, 100.0);
        unnamed.renamed = vec![(String::new(), "M1".into())];
        let e = pool(vec![
            ("walk.c3d".into(), rec(&["A"], 2, 100.0)),
            ("rom.c3d".into(), unnamed),
        ])
        .unwrap_err()
        .to_string();
        assert!(e.contains("rom.c3d") && e.contains("`M1`"), "{e}");
        let e = pool(vec![
            ("a".into(), rec(&["A"], 2, f32::NAN)),
            ("b".into(), rec(&["A"], 2, 100.0)),
        ])
        .unwrap_err()
        .to_string();
        assert!(e.contains("frame rate"), "{e}");
    }
}
