//! Every file of the C3D.ORG sample suite (`../shared/data/c3d.org-samples/`; skipped with a
//! notice when absent, failed under CI) read by `fbm`'s C3D reader and checked against values
//! derived without it (`tests/data/c3d_suite.tsv`, written by `tests/data/c3d_suite.py` from
//! the raw bytes with numpy, and the labels from ezc3d or the `c3d` package): frame count,
//! point channels, the missing samples of every labelled channel, the refusal of files without
//! marker data, and exactly the files that warn (each for its documented reason, `docs/c3d.md`).

use fbm::formats::c3d;
use std::collections::BTreeMap;

mod common;

/// One row of the expected table.
struct Expected {
    file: String,
    frames: usize,
    channels: usize,
    source: String,
    missing: BTreeMap<String, usize>,
}

fn table() -> Vec<Expected> {
    let text = include_str!("data/c3d_suite.tsv");
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let c: Vec<&str> = l.split('\t').collect();
            let missing = c[4]
                .split(',')
                .filter(|s| !s.is_empty())
                .map(|s| {
                    let (label, n) = s.rsplit_once('=').expect("label=count");
                    (label.to_string(), n.parse().expect("a count"))
                })
                .collect();
            Expected {
                file: c[0].into(),
                frames: c[1].parse().unwrap(),
                channels: c[2].parse().unwrap(),
                source: c[3].into(),
                missing,
            }
        })
        .collect()
}

/// The files that warn, and a word of each warning.
const WARN: [(&str, &str); 7] = [
    ("sample_06/MACsample.c3d", "point scale"),
    ("sample_16/basketball.c3d", "residual"),
    ("sample_16/giant.c3d", "residual"),
    ("sample_16/golf.c3d", "residual"),
    (
        "sample_17/128analogchannels.c3d",
        "no point channel has a label",
    ),
    (
        "sample_20/phasespace_sample.c3d",
        "no point channel has a label",
    ),
    ("sample_27/kyowadengyo.c3d", "POINT:USED"),
];

#[test]
fn every_sample_file_reads_as_derived_independently() {
    let Some(root) = common::shared_data("c3d.org-samples") else {
        return;
    };
    let rows = table();
    assert!(rows.len() >= 80, "the table lists the suite");
    let mut compared = 0usize;
    for row in &rows {
        let path = root.join(&row.file);
        let got = c3d::parse(&std::fs::read(&path).unwrap(), &row.file);
        if row.source == "no-points" {
            let err = format!("{:#}", got.expect_err("a file without points is refused"));
            assert!(err.contains("holds no marker data"), "{}: {err}", row.file);
            continue;
        }
        let rec = got.unwrap_or_else(|e| panic!("{}: {e:#}", row.file));
        assert_eq!(rec.frames(), row.frames, "{}: frames", row.file);
        assert_eq!(
            rec.markers() + rec.dropped.len(),
            row.channels,
            "{}: point channels",
            row.file
        );
        let mut lost = vec![0usize; rec.markers()];
        for frame in rec.iter_frames() {
            for (k, s) in frame.iter().enumerate() {
                lost[k] += s.is_none() as usize;
            }
        }
        if let Some(&all) = row.missing.get("*") {
            assert!(rec.dropped.is_empty(), "{}", row.file);
            assert_eq!(lost.iter().sum::<usize>(), all, "{}: missing", row.file);
            compared += 1;
        } else {
            let mut matched = 0;
            for (label, n) in rec.labels.iter().zip(&lost) {
                if let Some(want) = row.missing.get(label) {
                    assert_eq!(n, want, "{}: missing samples of {label}", row.file);
                    matched += 1;
                }
            }
            assert!(matched > 0, "{}: no label compared", row.file);
            compared += matched;
        }
        let warn = WARN.iter().find(|(f, _)| *f == row.file);
        match warn {
            Some((_, word)) => assert!(
                rec.warnings.iter().any(|w| w.contains(word)),
                "{}: expected a warning about {word}: {:?}",
                row.file,
                rec.warnings
            ),
            None => assert!(rec.warnings.is_empty(), "{}: {:?}", row.file, rec.warnings),
        }
    }
    println!("{} files, {compared} channels compared", rows.len());
}
