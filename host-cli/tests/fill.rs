//! `fbm fill` as a user runs it: a generated recording with gaps filled, every present sample
//! written back exactly as read (TRC and CSV), the gaps and what was filled in the report.

mod common;
use common::{fbm, tmp};
use fbm::formats::read_recording;

#[test]
fn fill_keeps_every_present_sample_and_reports_every_gap() {
    let rec = tmp("gappy.trc");
    let synth = fbm(&[
        "synth",
        "--frames",
        "1500",
        "--gaps",
        "0.05",
        "--seed",
        "4",
        "-o",
        rec.to_str().unwrap(),
        "--truth",
        tmp("gappy.truth.json").to_str().unwrap(),
        "-q",
    ]);
    assert!(
        synth.status.success(),
        "{}",
        String::from_utf8_lossy(&synth.stderr)
    );
    let before = read_recording(&rec).unwrap();
    for ext in ["trc", "csv"] {
        let out = tmp(&format!("gappy.filled.{ext}"));
        let report = tmp(&format!("gappy.fill.{ext}.json"));
        let run = fbm(&[
            "fill",
            rec.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--report",
            report.to_str().unwrap(),
            "-q",
        ]);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(run.status.success(), "{stderr}");
        let stdout = String::from_utf8_lossy(&run.stdout);
        assert!(stdout.contains("gaps,"), "{stdout}");
        let after = read_recording(&out).unwrap();
        assert_eq!(after.labels, before.labels);
        let r: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
        // The samples of the artefacts found were removed and filled; no other changes.
        let m = before.markers();
        let mut repaired = std::collections::BTreeSet::new();
        for a in r["artefacts"].as_array().unwrap() {
            let (f0, f1) = (
                a["first_frame"].as_u64().unwrap(),
                a["last_frame"].as_u64().unwrap(),
            );
            for l in a["markers"].as_array().unwrap() {
                let i = before
                    .labels
                    .iter()
                    .position(|x| x == l.as_str().unwrap())
                    .unwrap();
                let first = u64::from(before.first_frame);
                repaired.extend((f0..=f1).map(|f| (f - first) as usize * m + i));
            }
        }
        // Measured: one outlier of one frame on this generated recording.
        assert!(repaired.len() <= 10, "{} samples repaired", repaired.len());
        let (mut missing, mut filled) = (0, 0);
        for (k, (a, b)) in after.samples.iter().zip(&before.samples).enumerate() {
            match b {
                Some(_) if repaired.contains(&k) => {}
                Some(b) => assert_eq!(a.map(|p| p.map(f32::to_bits)), Some(b.map(f32::to_bits))),
                None => {
                    missing += 1;
                    filled += usize::from(a.is_some());
                }
            }
        }
        assert!(missing > 1000, "{missing} missing samples");
        // Measured: 86 % (the rest are long gaps where the marker rode no partners rigidly
        // enough and R2 found no complete frames to learn from).
        assert!(filled * 100 >= missing * 85, "{filled} of {missing} filled");
        assert_eq!(r["format"], "fbm-fill/1");
        assert_eq!(r["method"], "auto");
        let gaps = r["gaps"].as_array().unwrap();
        let frames: u64 = gaps.iter().map(|g| g["frames"].as_u64().unwrap()).sum();
        let removed = repaired
            .iter()
            .filter(|&&k| before.samples[k].is_some())
            .count();
        assert_eq!(frames as usize, missing + removed);
        let done: u64 = gaps.iter().map(|g| g["filled"].as_u64().unwrap()).sum();
        let refilled = repaired
            .iter()
            .filter(|&&k| before.samples[k].is_some() && after.samples[k].is_some());
        assert_eq!(done as usize, filled + refilled.count());
    }
    // --max-gap leaves longer gaps as they were; --no-repair leaves the artefacts.
    let out = tmp("gappy.short.trc");
    let run = fbm(&[
        "fill",
        rec.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--max-gap",
        "0.001",
        "--no-repair",
        "-q",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert_eq!(read_recording(&out).unwrap().samples, before.samples);
    let bad = fbm(&[
        "fill",
        rec.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--max-gap",
        "0",
    ]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--max-gap"));
}

#[test]
fn a_recording_without_motion_is_filled_without_a_model() {
    // No joint turns: no structure is inferred, and the gaps are still filled.
    let rec = tmp("still.trc");
    let args = [
        "synth",
        "--frames",
        "400",
        "--amplitude",
        "0",
        "--gaps",
        "0.05",
        "--seed",
        "2",
    ];
    let synth = fbm(&[&args[..], &["-o", rec.to_str().unwrap(), "-q"]].concat());
    assert!(
        synth.status.success(),
        "{}",
        String::from_utf8_lossy(&synth.stderr)
    );
    let out = tmp("still.filled.trc");
    let run = fbm(&[
        "fill",
        rec.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--no-repair",
    ]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert!(
        stderr.contains("no motion") && stderr.contains("without a model"),
        "{stderr}"
    );
    let (before, after) = (read_recording(&rec).unwrap(), read_recording(&out).unwrap());
    let missing = before.samples.iter().filter(|s| s.is_none()).count();
    let left = after.samples.iter().filter(|s| s.is_none()).count();
    // Measured: 1042 of 1080 filled.
    assert!(
        missing > 500 && left * 10 < missing,
        "{left} of {missing} left"
    );
}
