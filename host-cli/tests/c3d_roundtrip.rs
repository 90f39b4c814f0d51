//! Files the project writes read back: by its own reader in every encoding (Intel/DEC/MIPS,
//! float/integer, > 255 points, > 65 535 frames), and by ezc3d (skipped with a notice when
//! Python or ezc3d is unavailable).

use fbm::formats::c3d::{self, Processor};
use fbm::formats::c3d_write::{render, Encoding};
use fbm::recording::Recording;
use fbm::study::synth::{generate, SynthOptions};
use fbm_nostd::params::SignedAxis;

fn recording(frames: usize, markers: usize) -> Recording {
    let samples = (0..frames * markers)
        .map(|i| {
            let (f, k) = (i / markers, i % markers);
            ((f + 3 * k) % 7 != 0).then(|| {
                [
                    k as f32 * 10.0 + 0.25,
                    (f as f32 * 0.01).sin() * 500.0,
                    900.0 - f as f32 * 0.5,
                ]
            })
        })
        .collect();
    Recording::new(
        (0..markers).map(|k| format!("M{k:03}")).collect(),
        120.0,
        samples,
        SignedAxis::Z,
    )
}

fn assert_round_trip(rec: &Recording, e: Encoding) {
    let back =
        c3d::parse(&render(rec, e), "mem.c3d").unwrap_or_else(|err| panic!("{e:?}: {err:#}"));
    assert_eq!(back.labels, rec.labels, "{e:?}");
    assert_eq!(back.frames(), rec.frames(), "{e:?}");
    assert_eq!(back.rate, rec.rate);
    let tol = if e.float { 0.0 } else { 0.02 };
    for (a, b) in rec.samples.iter().zip(&back.samples) {
        match (a, b) {
            (None, None) => {}
            (Some(a), Some(b)) => assert!(
                a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol),
                "{e:?}: {a:?} vs {b:?}"
            ),
            _ => panic!("{e:?}: missing mask differs: {a:?} vs {b:?}"),
        }
    }
}

#[test]
fn every_encoding_round_trips_with_missing_samples() {
    let rec = recording(300, 20);
    for processor in [Processor::Intel, Processor::Dec, Processor::Mips] {
        for float in [true, false] {
            assert_round_trip(&rec, Encoding { processor, float });
        }
    }
}

#[test]
fn many_points_and_many_frames_round_trip() {
    assert_round_trip(&recording(40, 300), Encoding::DEFAULT);
    assert_round_trip(&recording(70_000, 3), Encoding::DEFAULT);
}

#[test]
fn ezc3d_reads_written_files() {
    let ok = std::process::Command::new("python3")
        .args(["-c", "import ezc3d"])
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        println!(
            "NOTICE: python3 with ezc3d not available (pip install ezc3d); ezc3d test skipped"
        );
        return;
    }
    let (rec, _) = generate(&SynthOptions {
        frames: 500,
        gaps: 0.1,
        ..SynthOptions::default()
    });
    let dir = std::env::temp_dir().join(format!("fbm-ezc3d-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, e) in [
        ("intel.c3d", Encoding::DEFAULT),
        (
            "int.c3d",
            Encoding {
                processor: Processor::Intel,
                float: false,
            },
        ),
        (
            "dec.c3d",
            Encoding {
                processor: Processor::Dec,
                float: true,
            },
        ),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, render(&rec, e)).unwrap();
        // ezc3d: labels, frame count, and the missing mask (NaN) of every sample.
        let script = format!(
            "import ezc3d, numpy as np, json\nc = ezc3d.c3d({:?})\np = c['data']['points']\nprint(json.dumps({{'labels': c['parameters']['POINT']['LABELS']['value'], 'frames': int(p.shape[2]), 'missing': np.isnan(p[0]).T.astype(int).tolist(), 'x': np.nan_to_num(p[0]).T.tolist()}}))",
            path.to_str().unwrap()
        );
        let out = std::process::Command::new("python3")
            .args(["-c", &script])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let labels: Vec<String> = v["labels"]
            .as_array()
            .unwrap()
            .iter()
            .map(|l| l.as_str().unwrap().trim().to_string())
            .collect();
        assert_eq!(labels, rec.labels, "{name}");
        assert_eq!(v["frames"], rec.frames());
        let m = rec.markers();
        for (f, row) in v["missing"].as_array().unwrap().iter().enumerate() {
            for (k, miss) in row.as_array().unwrap().iter().enumerate() {
                let s = rec.samples[f * m + k];
                assert_eq!(
                    miss.as_i64() == Some(1),
                    s.is_none(),
                    "{name}: frame {f} marker {k}"
                );
                if let Some(p) = s {
                    let x = v["x"][f][k].as_f64().unwrap();
                    let tol = if e.float { 1e-3 } else { 0.05 };
                    assert!((x - p[0] as f64).abs() <= tol, "{name}: {x} vs {}", p[0]);
                }
            }
        }
    }
}
