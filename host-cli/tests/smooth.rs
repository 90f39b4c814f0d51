//! Structure-controlled smoothing against the generator's noise-free trajectories, the
//! zero-phase pass against independent expectations, and `fbm smooth` as a user runs it.

mod common;
use common::{fbm, fixture, tmp};
use fbm::apply::smooth::{filtfilt, smooth};
use fbm::formats::read_recording;
use fbm::infer::pipeline::{self, Mode};
use fbm::infer::settings::Settings;
use fbm::study::synth::{generate, SynthOptions};
use fbm_nostd::filter::{lowpass_f64, Cutoffs};

fn rms(a: &[Option<[f32; 3]>], b: &[Option<[f32; 3]>]) -> f64 {
    let (mut s, mut n) = (0.0, 0);
    for (x, y) in a.iter().zip(b) {
        if let (Some(x), Some(y)) = (x, y) {
            s += (0..3).map(|i| ((x[i] - y[i]) as f64).powi(2)).sum::<f64>();
            n += 3;
        }
    }
    (s / n as f64).sqrt()
}

#[test]
fn smoothing_a_noisy_rig_brings_it_a_third_closer_to_the_truth() {
    let o = SynthOptions {
        noise: 2.0,
        gaps: 0.1,
        frames: 2000,
        seed: 5,
        ..Default::default()
    };
    let (mut rec, _) = generate(&o);
    // The generator draws the same random numbers at any noise: noise 0 is the same motion
    // and the same gaps without the noise.
    let (clean, _) = generate(&SynthOptions { noise: 0.0, ..o });
    let before = rms(&rec.samples, &clean.samples);
    let p = Settings::default().params(&rec).unwrap();
    let model = pipeline::infer(&rec, &p, Mode::Exact).unwrap().model;
    let gaps: Vec<bool> = rec.samples.iter().map(Option::is_none).collect();
    let report = smooth(&model, &mut rec, Cutoffs::DEFAULT, false).unwrap();
    let after = rms(&rec.samples, &clean.samples);
    assert!(after <= 0.7 * before, "RMS {before:.3} -> {after:.3} mm");
    let still: Vec<bool> = rec.samples.iter().map(Option::is_none).collect();
    assert_eq!(gaps, still, "a missing sample changed");
    // More variance on its segment, a lower cut-off.
    let mut rows: Vec<(f32, f32)> = report
        .markers
        .iter()
        .filter_map(|m| Some((m.variance?, m.cutoff?)))
        .collect();
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert!(rows.len() > 40);
    assert!(rows.windows(2).all(|w| w[1].1 <= w[0].1), "{rows:?}");
    assert_eq!(rows[0].1, 12.0);
    assert_eq!(rows[rows.len() - 1].1, 4.0);
}

#[test]
fn zero_phase_pass_keeps_ramps_and_halves_the_cut_off_frequency() {
    let c = lowpass_f64(100.0, 5.0).unwrap();
    let ramp: Vec<f64> = (0..300).map(|t| 3.0 * t as f64 - 40.0).collect();
    let y = filtfilt(&c, &ramp);
    let worst = ramp
        .iter()
        .zip(&y)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let middle = ramp[50..250]
        .iter()
        .zip(&y[50..250])
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(
        middle < 1e-4 && worst < 1.0,
        "ramp error {middle} in the middle, {worst} at worst"
    );
    // A sine at the cut-off comes out at half its amplitude (−6.02 dB) and in phase.
    let w = 2.0 * std::f64::consts::PI * 5.0 / 100.0;
    let sine: Vec<f64> = (0..2000).map(|t| (w * t as f64).sin()).collect();
    let y = filtfilt(&c, &sine);
    for t in 800..1200 {
        assert!(
            (y[t] - 0.5 * sine[t]).abs() < 2e-3,
            "t {t}: {} vs {}",
            y[t],
            0.5 * sine[t]
        );
    }
}

#[test]
fn smooth_keeps_labels_rate_frames_and_gaps() {
    let (out, report) = (tmp("smooth.trc"), tmp("smooth.json"));
    let src = fixture("quadruped.trc");
    let r = fbm(&[
        "smooth",
        src.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = String::from_utf8_lossy(&r.stdout);
    assert!(text.contains("zero-phase low-pass, 4–12 Hz"), "{text}");
    let (a, b) = (read_recording(&src).unwrap(), read_recording(&out).unwrap());
    assert_eq!(
        (a.labels.clone(), a.rate, a.frames()),
        (b.labels.clone(), b.rate, b.frames())
    );
    for (x, y) in a.samples.iter().zip(&b.samples) {
        assert_eq!(x.is_none(), y.is_none());
    }
    assert_ne!(a.samples, b.samples, "nothing was smoothed");
    let rep: serde_json::Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    assert_eq!(rep["markers"].as_array().unwrap().len(), a.markers());
    // Bad cut-offs are refused before anything is written.
    let bad = tmp("bad.trc");
    let r = fbm(&[
        "smooth",
        src.to_str().unwrap(),
        "-o",
        bad.to_str().unwrap(),
        "--cutoff-min",
        "9",
        "--cutoff-max",
        "3",
    ]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("--cutoff-min"));
    assert!(!bad.exists());
}

#[test]
fn frame_numbers_survive_a_trimmed_smoothed_copy_in_every_format() {
    let src = fixture("human.trc");
    for ext in ["trc", "c3d", "csv"] {
        let out = tmp(&format!("trimmed.{ext}"));
        let r = fbm(&[
            "smooth",
            src.to_str().unwrap(),
            "--frames",
            "101..800",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let back = read_recording(&out).unwrap();
        assert_eq!((back.first_frame, back.frames()), (101, 700), "{ext}");
        // And once more through the same format: still numbered from 101.
        let again = tmp(&format!("again.{ext}"));
        let r = fbm(&[
            "smooth",
            out.to_str().unwrap(),
            "-o",
            again.to_str().unwrap(),
        ]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        assert_eq!(read_recording(&again).unwrap().first_frame, 101, "{ext}");
    }
}
