//! A C3D filled or smoothed and written over its input keeps everything of the input: read
//! back by fbm, every present sample is the input's to the value and every filled one is
//! there; read by ezc3d (tests/tests/c3d_over.py), every analog sample, parameter and event is
//! the input's and the filled samples carry the fourth word 0 (valid, not measured). Shared
//! recordings in every encoding (Intel/DEC, float/integer, 128 analog channels, a frame range
//! cut out); skipped with a notice without the data, failed under CI.

use fbm::apply::fill::{default_model, fill_recording, Method};
use fbm::formats::{read_recording, render_recording_over};
use fbm::recording::Recording;
use fbm_e2e::{missing, shared_data};
use std::path::Path;

const FILES: [&str; 6] = [
    "pyomeca-pyomeca/markers_analogs.c3d",
    "c3d.org-samples/sample_23/Vicon_analysis.c3d",
    "c3d.org-samples/sample_02/dec_int.c3d",
    "c3d.org-samples/sample_02/dec_real.c3d",
    "c3d.org-samples/sample_02/pc_int.c3d",
    "c3d.org-samples/sample_17/128analogchannels.c3d",
];

/// `rec` filled and written over `input` at `out`; returns the filled recording.
fn fill_over(input: &Path, rec: &Recording, out: &Path) -> Recording {
    let model = default_model(rec).unwrap();
    let name = input.display().to_string();
    let (filled, _) = fill_recording(rec, Some(&model), Method::Auto, None, &name).unwrap();
    let made = filled.samples.iter().zip(&rec.samples);
    let made = made.filter(|(f, r)| f.is_some() && r.is_none()).count();
    assert!(made > 0, "{name}: nothing filled, nothing tested");
    let (bytes, note) = render_recording_over(&filled, out, input).unwrap();
    assert_eq!(note, None, "{name}: not written over its input");
    std::fs::write(out, bytes).unwrap();
    filled
}

/// Read back by fbm: present samples the input's, filled ones the filler's.
fn check_read_back(name: &str, rec: &Recording, filled: &Recording, out: &Path) {
    let back = read_recording(out).unwrap();
    assert_eq!(back.labels, rec.labels, "{name}");
    assert_eq!(back.first_frame, rec.first_frame, "{name}");
    for (k, ((b, f), r)) in back
        .samples
        .iter()
        .zip(&filled.samples)
        .zip(&rec.samples)
        .enumerate()
    {
        if r.is_some() {
            assert_eq!(b, r, "{name}: present sample {k} changed");
        } else if let (Some(b), Some(f)) = (b, f) {
            // Integer files store the filled coordinate at the file's scale.
            let d = (0..3).map(|i| (b[i] - f[i]).abs()).fold(0.0, f32::max);
            assert!(d < 1.0, "{name}: filled sample {k} written {d} mm off");
        } else {
            assert_eq!(b.is_some(), f.is_some(), "{name}: sample {k}");
        }
    }
}

/// ezc3d's reading of `out` against `input` (frames `first`, `n` of them).
fn check_with_ezc3d(input: &Path, out: &Path, first: usize, n: usize) -> serde_json::Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/c3d_over.py");
    let run = std::process::Command::new("python3")
        .arg(&script)
        .args([input, out])
        .args([first.to_string(), n.to_string()])
        .output()
        .expect("python3 runs");
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{}: {err}", script.display());
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let name = input.display();
    for key in ["analog_same", "parameters_same", "residuals_kept"] {
        assert_eq!(v[key], true, "{name}: {key} ({v})");
    }
    assert_eq!(v["frames"], n, "{name}");
    v
}

/// [`check_with_ezc3d`] of a filled output: present samples unmoved, filled ones marked 0.
fn check_filled_with_ezc3d(input: &Path, out: &Path, first: usize, n: usize) -> serde_json::Value {
    let v = check_with_ezc3d(input, out, first, n);
    let name = input.display();
    assert_eq!(
        v["largest_change"], 0.0,
        "{name}: a present sample moved ({v})"
    );
    assert_eq!(
        v["filled_residuals"],
        serde_json::json!([0.0]),
        "{name}: {v}"
    );
    v
}

fn ezc3d_available() -> bool {
    let ok = std::process::Command::new("python3")
        .args(["-c", "import ezc3d, numpy"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        missing("python3 with ezc3d and numpy unavailable; the independent reading needs them");
    }
    ok
}

#[test]
fn a_c3d_filled_over_its_input_keeps_every_analog_sample_and_parameter() {
    let Some(data) = shared_data() else {
        return;
    };
    let ezc3d = ezc3d_available();
    let dir = std::env::temp_dir().join(format!("fbm-c3d-over-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for file in FILES {
        let input = data.join(file);
        let rec = read_recording(&input).unwrap();
        let out = dir.join("filled.c3d");
        let filled = fill_over(&input, &rec, &out);
        check_read_back(file, &rec, &filled, &out);
        if ezc3d {
            let v = check_filled_with_ezc3d(&input, &out, 0, rec.frames());
            println!("{file}: {v}");
            assert!(
                v["analog_samples"].as_u64().unwrap() > 0,
                "{file}: no analog data"
            );
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_frame_range_cut_out_keeps_the_analog_samples_of_its_frames() {
    let Some(data) = shared_data() else {
        return;
    };
    let input = data.join(FILES[0]);
    let whole = read_recording(&input).unwrap();
    let (first, n) = (100, 200);
    let m = whole.markers();
    let rec = Recording {
        samples: whole.samples[first * m..(first + n) * m].to_vec(),
        first_frame: whole.first_frame + first as u32,
        ..whole.clone()
    };
    let dir = std::env::temp_dir().join(format!("fbm-c3d-range-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("range.c3d");
    let filled = fill_over(&input, &rec, &out);
    check_read_back(FILES[0], &rec, &filled, &out);
    if ezc3d_available() {
        let v = check_filled_with_ezc3d(&input, &out, first, n);
        assert_eq!(v["first_frame"], first, "{v}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_c3d_smoothed_over_its_input_keeps_its_analog_samples_and_residuals() {
    let Some(data) = shared_data() else {
        return;
    };
    if !ezc3d_available() {
        return;
    }
    let input = data.join(FILES[0]);
    let mut rec = read_recording(&input).unwrap();
    let before = rec.clone();
    let model = default_model(&rec).unwrap();
    let c = fbm_nostd::filter::Cutoffs::DEFAULT;
    fbm::apply::smooth::smooth(&model, &mut rec, c, false).unwrap();
    let dir = std::env::temp_dir().join(format!("fbm-c3d-smooth-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("smooth.c3d");
    let (bytes, note) = render_recording_over(&rec, &out, &input).unwrap();
    assert_eq!(note, None);
    std::fs::write(&out, bytes).unwrap();
    // The samples moved (smoothed), their residual words and every analog sample kept.
    let v = check_with_ezc3d(&input, &out, 0, rec.frames());
    assert!(v["largest_change"].as_f64().unwrap() > 0.1, "{v}");
    assert_eq!(v["filled"], 0, "{v}");
    let back = read_recording(&out).unwrap();
    let d = |a: [f32; 3], b: [f32; 3]| (0..3).map(|k| (a[k] - b[k]).abs()).fold(0.0, f32::max);
    for ((b, r), o) in back.samples.iter().zip(&rec.samples).zip(&before.samples) {
        assert_eq!(b.is_some(), o.is_some(), "gaps stay gaps");
        if let (Some(b), Some(r)) = (b, r) {
            assert!(d(*b, *r) < 1e-3, "written as smoothed");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
