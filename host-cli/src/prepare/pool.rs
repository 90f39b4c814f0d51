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
//! [`MIN_MOTION_RANGE`] with the user's levels and visibility: [`motion`]) adds its pose but no motion. A marker seen only in such recordings
//! keeps every distance there, so its ranges would tie it to every segment: measured on
//! C3D.ORG sample 26, a walk pooled with its standing trial's 12 extra anatomical markers
//! scored ARI 0.15, without them 1.000. Such markers are left out, each named with its file.

use crate::bail;
use crate::error::{Context, Result};
use crate::infer::motion::{self, motion_p90, MIN_MOTION_RANGE};
use crate::infer::settings::Settings;
use crate::recording::{short_label, Recording};
use fbm_nostd::params::SignedAxis;
use std::collections::{BTreeMap, BTreeSet};

/// Rates within this share of the first recording's count as the same.
const RATE_TOLERANCE: f32 = 0.01;

/// The recordings (with their names for messages) as one; one recording is returned as is.
/// `settings` judge each recording's motion.
pub fn pool(mut recs: Vec<(String, Recording)>, settings: &Settings) -> Result<Recording> {
    if recs.len() == 1 {
        if let Some((_, r)) = recs.pop() {
            return Ok(r);
        }
    }
    check(&recs)?;
    let mut warnings = match_prefixes(&mut recs)?;
    let mut labels: Vec<String> = Vec::new();
    let mut known: BTreeSet<String> = BTreeSet::new();
    for (_, r) in &recs {
        for l in &r.labels {
            if known.insert(l.clone()) {
                labels.push(l.clone());
            }
        }
    }
    let (declared_up, up_warning) = declared_up(&recs);
    warnings.extend(up_warning);
    let (labels, mut dropped, still) = leave_out_still_only(&recs, labels, settings)?;
    warnings.extend(still);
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
    let first = &recs[0].1;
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
        declared_up,
        declared_up_set_aside: recs.iter().find_map(|(_, r)| r.declared_up_set_aside),
        pooled: recs.iter().map(|(_, r)| r.pooled).sum(),
    })
}

/// Refuses recordings that cannot be pooled: no rate, unlabelled markers, another rate or
/// another axis convention than the first's.
fn check(recs: &[(String, Recording)]) -> Result<()> {
    let Some((first_name, first)) = recs.first() else {
        bail!("no recording to pool");
    };
    for (name, r) in recs {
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
    }
    Ok(())
}

/// When two recordings share no label as written but do without their subject prefixes
/// (`A22:LKNE`, `S1:LKNE`), every label is read without its prefix (and said so); when they
/// share none either way, pooling is refused.
fn match_prefixes(recs: &mut [(String, Recording)]) -> Result<Vec<String>> {
    let shares = |a: &Recording, b: &Recording, f: fn(&str) -> &str| {
        let set: BTreeSet<&str> = a.labels.iter().map(|l| f(l)).collect();
        b.labels.iter().any(|l| set.contains(f(l)))
    };
    let Some((first, rest)) = recs.split_first_mut() else {
        return Ok(Vec::new());
    };
    if rest.iter().all(|(_, r)| shares(&first.1, r, |l| l)) {
        return Ok(Vec::new());
    }
    let unique = |r: &Recording| {
        let set: BTreeSet<&str> = r.labels.iter().map(|l| short_label(l)).collect();
        set.len() == r.labels.len()
    };
    let all = std::iter::once(&*first).chain(rest.iter());
    let bare_ok = rest.iter().all(|(_, r)| shares(&first.1, r, short_label))
        && all.clone().all(|(_, r)| unique(r));
    let names: Vec<&str> = all.map(|(n, _)| n.as_str()).collect();
    if !bare_ok {
        bail!(
            "{}: these recordings share no marker labels, with or without a subject prefix; pool recordings of one subject's marker set",
            names.join(", ")
        );
    }
    let warning = format!(
        "{}: their labels differ only in the subject prefix (`{}`); markers are matched without it",
        names.join(", "),
        first.1.labels.first().map_or("", |l| l.as_str())
    );
    for (_, r) in std::iter::once(first).chain(rest.iter_mut()) {
        r.labels = r
            .labels
            .iter()
            .map(|l| short_label(l).to_string())
            .collect();
    }
    Ok(vec![warning])
}

/// The up axis the recordings declare, when they all declare the same; otherwise none (up is
/// judged from the frames) and a warning naming each declaration.
fn declared_up(recs: &[(String, Recording)]) -> (Option<SignedAxis>, Option<String>) {
    let first = recs.first().and_then(|(_, r)| r.declared_up);
    if recs.iter().all(|(_, r)| r.declared_up == first) {
        return (first, None);
    }
    let each: Vec<String> = recs
        .iter()
        .map(|(n, r)| match r.declared_up {
            Some(a) => format!("{n} {a}"),
            None => format!("{n} none"),
        })
        .collect();
    let w = format!(
        "the pooled recordings declare different up axes ({}); each declaration is set aside and up is judged from the frames (give --up to choose it)",
        each.join(", ")
    );
    (None, Some(w))
}

/// Whether column `c` of `rec` is present in at least `need` frames.
fn seen(rec: &Recording, c: usize, need: usize) -> bool {
    rec.iter_frames()
        .filter(|f| f[c].is_some())
        .take(need)
        .count()
        >= need
}

/// The labels kept, the labels left out with their reasons, and the warnings.
type StillOnly = (Vec<String>, Vec<(String, String)>, Vec<String>);

/// The labels left after leaving out the markers present only in recordings without motion
/// (when another recording moves), with the reasons and warnings.
fn leave_out_still_only(
    recs: &[(String, Recording)],
    labels: Vec<String>,
    settings: &Settings,
) -> Result<StillOnly> {
    let mut p90 = Vec::with_capacity(recs.len());
    for (name, r) in recs {
        let p = settings.motion_params(r).with_context(|| name.clone())?;
        p90.push(motion_p90(r, &p));
    }
    let need = settings.min_common as usize;
    let moves = |i: usize| motion::moves(p90[i]);
    // Labels seen in a moving recording, and the still recordings each other label has data in.
    let mut seen_moving: BTreeSet<&str> = BTreeSet::new();
    let mut still_in: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for (i, (name, r)) in recs.iter().enumerate() {
        for (c, l) in r.labels.iter().enumerate() {
            if moves(i) && seen(r, c, need) {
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
                    "present only in {} (no motion; in no moving recording in {need} frames or more, min_common): its distances never change there, so they cannot tell its segment",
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
    Ok((kept, dropped, warnings))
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
        let p = pool(vec![("a".into(), a), ("b".into(), b)], &Settings::default()).unwrap();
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
        let p = pool(
            vec![
                ("walk.c3d".into(), walk),
                ("stand.c3d".into(), stand.clone()),
            ],
            &Settings::default(),
        )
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
        let p = pool(
            vec![("walk.c3d".into(), walk_d), ("short.c3d".into(), short)],
            &Settings::default(),
        )
        .unwrap();
        assert_eq!(p.labels, ["A", "B", "C"]);
        assert!(p
            .warnings
            .join("\n")
            .contains("short.c3d: no motion (too few frames"));
        // With nothing that moves, every marker stays (the core refuses the whole).
        let both = pool(
            vec![("a".into(), stand.clone()), ("b".into(), stand)],
            &Settings::default(),
        )
        .unwrap();
        assert_eq!(both.labels, ["A", "B", "C", "D"]);
        assert!(both.warnings.is_empty());
    }

    #[test]
    fn other_rates_or_axes_are_refused_by_name() {
        // The message of pooling two named recordings, which must be refused.
        let refused = |first: (&str, Recording), second: (&str, Recording)| {
            let two = vec![(first.0.into(), first.1), (second.0.into(), second.1)];
            pool(two, &Settings::default()).unwrap_err().to_string()
        };
        let walk = || ("walk.c3d", rec(&["A"], 2, 100.0));
        let e = refused(walk(), ("rom.c3d", rec(&["A"], 2, 120.0)));
        assert!(e.contains("rom.c3d") && e.contains("120 Hz"), "{e}");
        let mut y = rec(&["A"], 2, 100.0);
        y.convention_up = SignedAxis::Y;
        let e = refused(walk(), ("rom.trc", y));
        assert!(e.contains("rom.trc") && e.contains("convention"), "{e}");
        let mut unnamed = rec(&["A"], 2, 100.0);
        unnamed.renamed = vec![(String::new(), "M1".into())];
        let e = refused(walk(), ("rom.c3d", unnamed));
        assert!(e.contains("rom.c3d") && e.contains("`M1`"), "{e}");
        let e = refused(
            ("a", rec(&["A"], 2, f32::NAN)),
            ("b", rec(&["A"], 2, 100.0)),
        );
        assert!(e.contains("frame rate"), "{e}");
    }

    #[test]
    fn labels_that_differ_only_in_the_subject_prefix_are_matched_without_it() {
        let a = walking(&["S1:A", "S1:B", "S1:C"]);
        let b = walking(&["S2:A", "S2:B", "S2:C"]);
        let two = vec![("a.c3d".into(), a), ("b.c3d".into(), b)];
        let p = pool(two, &Settings::default()).unwrap();
        assert_eq!(p.labels, ["A", "B", "C"]);
        assert!(
            p.frame(101).iter().all(Option::is_some),
            "b's frames fill A B C"
        );
        let w = p.warnings.join("\n");
        assert!(
            w.contains("a.c3d, b.c3d: their labels differ only in the subject prefix"),
            "{w}"
        );
        assert!(!w.contains("too few frames"), "{w}");
    }

    #[test]
    fn recordings_that_share_no_label_are_refused_in_one_message() {
        let a = walking(&["S1:A", "S1:B", "S1:C"]);
        let b = walking(&["X", "Y", "Z"]);
        let e = pool(
            vec![("a.c3d".into(), a), ("b.c3d".into(), b)],
            &Settings::default(),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("a.c3d, b.c3d: these recordings share no marker labels"),
            "{e}"
        );
        // Repeated short labels cannot be matched without the prefix either.
        let a = walking(&["S1:A", "S2:A", "S1:C"]);
        let b = walking(&["S3:A", "S3:B", "S3:C"]);
        assert!(pool(vec![("a".into(), a), ("b".into(), b)], &Settings::default()).is_err());
    }

    #[test]
    fn declared_up_axes_that_disagree_are_set_aside_and_said() {
        let mut a = walking(&["A", "B", "C"]);
        let mut b = walking(&["A", "B", "C"]);
        a.declared_up = Some(SignedAxis::Y);
        b.declared_up = Some(SignedAxis::Z);
        let same = pool(
            vec![("a".into(), a.clone()), ("a2".into(), a.clone())],
            &Settings::default(),
        )
        .unwrap();
        assert_eq!(same.declared_up, Some(SignedAxis::Y));
        let p = pool(vec![("a".into(), a), ("b".into(), b)], &Settings::default()).unwrap();
        assert_eq!(p.declared_up, None);
        let w = p.warnings.join("\n");
        assert!(w.contains("declare different up axes (a +y, b +z)"), "{w}");
    }

    #[test]
    fn the_motion_check_takes_the_users_parameters() {
        // D is seen in the walk in 50 frames: with min_common 16 it is seen moving and kept;
        // with min_common 64 it is not, and as the stand has it, it is left out.
        let walk = moving(&["A", "B", "C", "D"], 100, |i, f| {
            100.0 * i as f32
                + if i == 2 {
                    100.0 * (f as f32 / 5.0).sin()
                } else {
                    0.0
                }
        });
        let mut walk = walk;
        for f in 50..100 {
            walk.samples[f * 4 + 3] = None;
        }
        let stand = moving(&["A", "B", "C", "D"], 100, |i, _| 100.0 * i as f32);
        let recs = vec![("walk".into(), walk), ("stand".into(), stand)];
        let kept = pool(recs.clone(), &Settings::default()).unwrap();
        assert_eq!(kept.labels, ["A", "B", "C", "D"]);
        let strict = Settings {
            min_common: 64,
            ..Settings::default()
        };
        let p = pool(recs, &strict).unwrap();
        assert_eq!(p.labels, ["A", "B", "C"]);
        assert!(p
            .dropped
            .iter()
            .any(|(l, why)| l == "D" && why.contains("64 frames")));
    }
}
