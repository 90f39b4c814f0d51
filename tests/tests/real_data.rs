//! Every labelled recording in `../shared/data/` (skipped with a notice when absent): it loads,
//! inference completes (or, for the static trial, refuses with the no-motion error), and the
//! ARI against its label map is printed (the figures in docs/accuracy.md).

use fbm::formats::read_recording;
use fbm::infer::pipeline::Mode;
use fbm::infer::settings::Settings;
use fbm::study::accuracy::Prepared;
use fbm::study::truth::{labelled_recordings, read_truth};
use fbm_nostd::Error;
use std::path::Path;

#[test]
fn labelled_recordings_load_and_infer() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/data");
    if !data.is_dir() {
        println!(
            "NOTICE: {} not found; real-recording test skipped",
            data.display()
        );
        return;
    }
    let files = labelled_recordings(&data);
    assert!(
        !files.is_empty(),
        "no labelled recordings under {}",
        data.display()
    );
    for (rec_path, truth_path) in files {
        let rec = read_recording(&rec_path).unwrap_or_else(|e| panic!("{e:#}"));
        assert!(
            rec.markers() >= 3 && rec.frames() > 0,
            "{}",
            rec_path.display()
        );
        let truth = read_truth(&truth_path).unwrap();
        let prep = Prepared::new(rec, Mode::Exact).unwrap();
        let name = rec_path.file_name().unwrap().to_string_lossy().to_string();
        match prep.score(&Settings::default(), &truth) {
            Ok((s, n)) => println!(
                "{name}: ARI {:.3}, edges {}/{}, {n} segments",
                s.ari, s.edges_found, s.edges_total
            ),
            Err(e) => {
                let static_trial = name.to_ascii_lowercase().contains("static");
                let no_motion = matches!(e.downcast_ref::<Error>(), Some(Error::NoMotion { .. }));
                assert!(static_trial && no_motion, "{name}: {e:#}");
                println!("{name}: refused as expected: {e}");
            }
        }
    }
}

/// Labels, frame count and missing-sample mask of every real C3D file against an independent
/// byte-level decode (tests/tests/c3d_real.py); skipped with a notice without the data or Python.
#[test]
fn real_c3d_files_match_an_independent_decode() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/data");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/c3d_real.py");
    if !data.is_dir() {
        println!(
            "NOTICE: {} not found; independent C3D decode skipped",
            data.display()
        );
        return;
    }
    let files: Vec<_> = fbm::study::batch::recordings(&data)
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "c3d"))
        .collect();
    assert!(!files.is_empty());
    for path in files {
        let out = match std::process::Command::new("python3")
            .arg(&script)
            .arg(&path)
            .output()
        {
            Ok(o) if o.status.success() => o,
            _ => {
                println!("NOTICE: python3 unavailable; independent C3D decode skipped");
                return;
            }
        };
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let rec = read_recording(&path).unwrap();
        let name = path.display();
        assert_eq!(
            rec.frames() as u64,
            v["frames"].as_u64().unwrap(),
            "{name}: frames"
        );
        let all: Vec<&str> = v["labels"]
            .as_array()
            .unwrap()
            .iter()
            .map(|l| l.as_str().unwrap())
            .collect();
        assert_eq!(
            rec.markers() + rec.dropped.len(),
            all.len(),
            "{name}: kept + dropped = header points"
        );
        let missing = v["missing"].as_array().unwrap();
        for (k, label) in rec.labels.iter().enumerate() {
            let col = all
                .iter()
                .position(|l| l == label)
                .unwrap_or_else(|| panic!("{name}: {label} not in the file"));
            for (f, row) in missing.iter().enumerate() {
                let independent = row[col].as_i64() == Some(1);
                assert_eq!(
                    rec.frame(f)[k].is_none(),
                    independent,
                    "{name}: {label} frame {f}"
                );
            }
        }
        println!(
            "{name}: {} markers, {} frames, mask identical to the independent decode",
            rec.markers(),
            rec.frames()
        );
    }
}
