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

use super::recording::Recording;
use anyhow::{bail, Result};
use std::collections::BTreeMap;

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
    let mut column: BTreeMap<String, usize> = BTreeMap::new();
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
            if !column.contains_key(l) {
                column.insert(l.clone(), labels.len());
                labels.push(l.clone());
            }
        }
    }
    let m = labels.len();
    let frames: usize = recs.iter().map(|(_, r)| r.frames() + 1).sum();
    let mut samples = Vec::with_capacity(frames * m);
    let mut dropped = Vec::new();
    let mut warnings = Vec::new();
    for (i, (_, r)) in recs.iter().enumerate() {
        if i > 0 {
            samples.extend(std::iter::repeat_n(None, m));
        }
        let cols: Vec<usize> = r.labels.iter().map(|l| column[l]).collect();
        for frame in r.iter_frames() {
            let start = samples.len();
            samples.extend(std::iter::repeat_n(None, m));
            for (&c, &s) in cols.iter().zip(frame) {
                samples[start + c] = s;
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
