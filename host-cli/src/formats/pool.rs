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
//! A recording without motion (a static trial, judged as the core judges a recording, by
//! [`MIN_MOTION_RANGE`] with default levels) adds its pose but no motion. A marker seen only in such recordings
//! keeps every distance there, so its ranges would tie it to every segment: measured on
//! C3D.ORG sample 26, a walk pooled with its standing trial's 12 extra anatomical markers
//! scored ARI 0.15, without them 1.000. Such markers are left out, each named with its file.

use super::recording::Recording;
use crate::infer::exact::exact_ranges;
use crate::infer::pipeline::marker_pass;
use crate::error::Result;
use crate::bail;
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
    let (labels, mut dropped, mut warnings) = leave_out_still_only(&recs, labels);
    let column: BTreeMap<&str, usize> = labels
        .iter()
        .enumerate()
        .map(|(i, l)| (l.as_str(), i))
        .collect();
    let m = labels.len();
    let frames: usize = recs.iter().map(|(_, r)| r.frames() + 1).sum();
    let mut samples = Vec::with_capacity(frames * m);
    for (i, (_, r)) in recs.iter().enumerate() {
        if i > 0 {
            samples.extend(std::iter::repeat_n(None, m));
        }
        let cols: Vec<Option<usize>> = r
            .labels
            .iter()
            .map(|l| column.get(l.as_str()).copied())
            .collect();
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
        declared_up_set_aside: first.declared_up_set_aside,
    })
}

/// Frames of each recording the motion check takes at most (evenly spaced): a 90th
/// percentile judged against 20 mm needs no more, and a long recording costs no more.
const MOTION_FRAMES: usize = 2000;

/// Frames a marker must be present in a moving recording to count as seen moving (the
/// core's fewest common samples for a known range).
const SEEN_FRAMES: usize = Params::DEFAULT.min_common as usize;

/// The 90th percentile of `rec`'s exact R^E (default levels) over the pairs of its markers
/// present in at least the default visibility share of [`MOTION_FRAMES`] evenly spaced frames:
/// the figure the core judges a recording's motion by. NaN when no pair is known (too few
/// frames or markers), which counts as no motion.
fn motion(rec: &Recording) -> f32 {
    let p = Params::default();
    let m = rec.markers();
    let step = rec.frames().div_ceil(MOTION_FRAMES).max(1);
    let frames: Vec<&[Option<[f32; 3]>]> = rec.iter_frames().step_by(step).collect();
    let shown = |c: usize| frames.iter().filter(|f| f[c].is_some()).count();
    let used: Vec<bool> = (0..m)
        .map(|c| shown(c) as f32 >= p.min_visibility * frames.len() as f32)
        .collect();
    let thin = Recording {
        samples: frames.iter().flat_map(|f| f.iter().copied()).collect(),
        ..Recording::new(rec.labels.clone(), rec.rate, Vec::new(), rec.convention_up)
    };
    let Ok((_, samples)) = marker_pass(&thin, &p) else {
        return f32::NAN;
    };
    let ranges = exact_ranges(&samples, m, &p);
    let mut e = Vec::new();
    let mut k = 0;
    for a in 0..m {
        for b in a + 1..m {
            let r = ranges[k].e;
            k += 1;
            if used[a] && used[b] && r.is_finite() {
                e.push(r);
            }
        }
    }
    motion_p90(&mut e)
}

/// Whether column `c` of `rec` is present in at least [`SEEN_FRAMES`] frames.
fn seen(rec: &Recording, c: usize) -> bool {
    rec.iter_frames()
        .filter(|f| f[c].is_some())
        .take(SEEN_FRAMES)
        .count()
        >= SEEN_FRAMES
}

/// The labels left after leaving out the markers present only in recordings without motion
/// (when another recording moves), with the reasons and warnings.
fn leave_out_still_only(
    recs: &[(String, Recording)],
    labels: Vec<String>,
) -> (Vec<String>, Vec<(String, String)>, Vec<String>) {
    let p90: Vec<f32> = recs.iter().map(|(_, r)| motion(r)).collect();
    let moves = |i: usize| p90[i] >= MIN_MOTION_RANGE;
    // Labels seen in a moving recording, and the still recordings each other label has data in.
    let mut seen_moving: BTreeSet<&str> = BTreeSet::new();
    let mut still_in: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for (i, (name, r)) in recs.iter().enumerate() {
        for (c, l) in r.labels.iter().enumerate() {
            if moves(i) && seen(r, c) {
                seen_moving.insert(l);
            } else if !moves(i) && r.iter_frames().any(|f| f[c].is_some()) {
                still_in.entry(l).or_default().push(name);
            }
        }
    }
    // Nothing moves: every marker stays, and the core refuses the whole as motionless.
    let judge = !seen_moving.is_empty();
    let mut kept = Vec::new();
    let mut dropped = Vec::new();
    for l in labels {
        match still_in.get(l.as_str()) {
            Some(files) if judge && !seen_moving.contains(l.as_str()) => {
                let reason = format!(
                    "present only in {} (no motion; in no moving recording in {SEEN_FRAMES} frames or more): its distances never change there, so they cannot tell its segment",
                    files.join(", ")
                );
                dropped.push((l, reason));
            }
            _ => kept.push(l),
        }
    }
    let warnings = recs
        .iter()
        .enumerate()
        .filter(|(i, _)| judge && !moves(*i))
        .map(|(i, (name, r))| still_warning(name, p90[i], r, &dropped))
        .collect();
    (kept, dropped, warnings)
}

/// The warning for a pooled recording without motion, naming the markers left out with it.
fn still_warning(name: &str, p90: f32, r: &Recording, dropped: &[(String, String)]) -> String {
    let why = if p90.is_finite() {
        format!("90 % of its marker pairs change distance by less than {p90:.1} mm, where fbm needs {MIN_MOTION_RANGE:.0} mm: a static trial")
    } else {
        "too few frames or markers to measure any distance change".to_string()
    };
    let only: Vec<&str> = dropped
        .iter()
        .filter(|(l, _)| r.labels.contains(l))
        .map(|(l, _)| l.as_str())
        .collect();
    let left = if only.is_empty() {
        String::new()
    } else {
        format!(
            "; {} marker(s) present only in still recordings are left out (record them in a motion trial to model them): {}",
            only.len(),
            only.join(" ")
        )
    };
    format!("{name}: no motion ({why}); pooled, it adds its pose but no motion{left}")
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

    /// `labels` 100 mm apart over 100 frames, the third swinging ±100 mm: a recording that moves.
    fn walking(labels: &[&str]) -> Recording {
        moving(labels, 100, |i, f| {
            100.0 * i as f32
                + if i == 2 {
                    100.0 * (f as f32 / 5.0).sin()
                } else {
                    0.0
                }
        })
    }

    #[test]
    fn markers_seen_only_in_a_still_recording_are_left_out_by_name() {
        let walk = walking(&["A", "B", "C"]);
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
        // A static export of a few frames (no range measurable) is no motion either, and a
        // marker in a handful of the walk's frames is not seen moving.
        let short = moving(&["A", "B", "C", "D"], 5, |i, _| 100.0 * i as f32);
        let mut walk_d = walking(&["A", "B", "C", "D"]);
        for f in 3..100 {
            walk_d.samples[f * 4 + 3] = None;
        }
        let p = pool(vec![
            ("walk.c3d".into(), walk_d),
            ("short.c3d".into(), short),
        ])
        .unwrap();
        assert_eq!(p.labels, ["A", "B", "C"]);
        assert!(p
            .warnings
            .join("\n")
            .contains("short.c3d: no motion (too few frames"));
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
