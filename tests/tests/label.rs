//! Labelling (issue 23): a subject learnt from one trial labels another after the published
//! fault models (`fbm::study::label`). Measured when the labeller came (`docs/label.md`); the
//! issue's goal is ≥ 99.5 % right and ≤ 0.1 % wrong on the same subject's next trial at the
//! default faults, not met yet on the real trials: the floors below hold what was measured
//! so that it can only get better.

use fbm::study::label::{learn_recording, run_on, Level, Score};
use fbm::study::synth::{generate, SynthOptions};

fn pct(a: usize, s: &Score) -> f64 {
    100.0 * a as f64 / s.samples.max(1) as f64
}

/// The shared subject of one person learnt from their kneel-to-prone trial, and a reader of
/// that person's trials (`None`, with the notice, without the shared data).
fn aclouthier() -> Option<(
    fbm::infer::subject::Subject,
    impl Fn(&str) -> fbm::recording::Recording,
)> {
    let d = fbm_e2e::shared_data()?.join("aclouthier-auto-marker-label");
    let read = move |f: &str| fbm::formats::read_recording(&d.join(f)).unwrap();
    let subject =
        learn_recording(&read("KneeltoProne01.c3d"), &["KneeltoProne01.c3d".into()]).unwrap();
    Some((subject, read))
}

#[test]
fn a_generated_subject_labels_its_next_trial() {
    let trial = |seed| {
        generate(&SynthOptions {
            frames: 2000,
            noise: 1.0,
            seed,
            ..SynthOptions::default()
        })
        .0
    };
    let subject = learn_recording(&trial(0), &["generated seed 0".to_string()]).unwrap();
    let next = trial(1);
    // (level, right at least, wrong at most, left-right exchanged samples at most).
    for (level, right, wrong, mirrored) in
        [(Level::Clean, 98.5, 0.1, 0), (Level::Default, 96.0, 0.1, 0)]
    {
        let (s, nn, _) = run_on(&next, &subject, level, 7);
        println!(
            "{}: right {:.2} % wrong {:.3} %, mirrored {}, ghosts rejected {}/{}, swaps {}/{}; tracker right {:.2} %",
            level.name(),
            pct(s.right, &s),
            pct(s.wrong, &s),
            s.mirrored,
            s.ghosts_rejected,
            s.ghosts,
            s.swaps_repaired,
            s.swaps,
            pct(nn.right, &nn)
        );
        assert!(
            pct(s.right, &s) >= right,
            "{}: right {:.2} %",
            level.name(),
            pct(s.right, &s)
        );
        assert!(
            pct(s.wrong, &s) <= wrong,
            "{}: wrong {:.3} %",
            level.name(),
            pct(s.wrong, &s)
        );
        assert!(
            s.mirrored <= mirrored,
            "{}: {} samples left and right exchanged",
            level.name(),
            s.mirrored
        );
    }
}

#[test]
fn the_shared_subject_labels_its_other_trial() {
    let Some((subject, read)) = aclouthier() else {
        return;
    };
    let (s, nn, _) = run_on(&read("PronetoRun01.c3d"), &subject, Level::Clean, 23);
    println!(
        "clean: right {:.2} % wrong {:.3} % mirrored {}; tracker {:.2} %",
        pct(s.right, &s),
        pct(s.wrong, &s),
        s.mirrored,
        pct(nn.right, &nn)
    );
    assert!(pct(s.right, &s) >= 97.0, "right {:.2} %", pct(s.right, &s));
    assert!(pct(s.wrong, &s) <= 0.05, "wrong {:.3} %", pct(s.wrong, &s));
    assert_eq!(s.mirrored, 0, "samples left and right exchanged");
}

#[test]
fn unlabelled_channels_are_read_for_labelling_only() {
    let Some(data) = fbm_e2e::shared_data() else {
        return;
    };
    let path = data.join("aclouthier-auto-marker-label/S09_KneeltoRun02.c3d");
    let all = fbm::formats::c3d::read_with_unlabelled(&path, fbm::progress::QUIET).unwrap();
    assert_eq!(all.markers(), 75);
    assert_eq!(all.labels[0], "*0");
    let usual = fbm::formats::read_recording(&path).unwrap();
    assert_eq!(
        usual.samples, all.samples,
        "a file of unlabelled channels only reads the same"
    );
}

#[test]
fn a_labelled_trial_is_written_read_back_and_inferred_as_the_original() {
    let Some((subject, read)) = aclouthier() else {
        return;
    };
    let original = read("PronetoRun01.c3d");
    let faulted = fbm::study::label::faults(&original, Level::Clean, 23);
    let got = fbm::apply::label::label(&faulted.rec, &subject, fbm::apply::label::Scale::Same);
    let out = fbm::apply::label::output::labelled(&faulted.rec, &subject, &got);
    assert_eq!(out.labels[..subject.markers.len()], subject.markers[..]);
    // Written as C3D, read back by fbm and by ezc3d with the labels in order.
    let path = std::env::temp_dir().join(format!("fbm-labelled-{}.c3d", std::process::id()));
    std::fs::write(&path, fbm::formats::render_recording(&out, &path).unwrap()).unwrap();
    let back = fbm::formats::c3d::read_with_unlabelled(&path, fbm::progress::QUIET).unwrap();
    assert_eq!(back.labels, out.labels);
    assert_eq!(back.samples, out.samples);
    let script = "import ezc3d, json, sys; c = ezc3d.c3d(sys.argv[1]); print(json.dumps(c['parameters']['POINT']['LABELS']['value']))";
    let labels: Vec<String> = serde_json::from_slice(&python(script, &[&path])).unwrap();
    let _ = std::fs::remove_file(&path);
    assert_eq!(labels, out.labels, "ezc3d reads the labels in order");
    // The subject's markers of the labelled trial infer the segments the original infers.
    let m = subject.markers.len();
    let markers_only = out.with_channels(
        out.labels[..m].to_vec(),
        out.iter_frames()
            .flat_map(|row| row[..m].to_vec())
            .collect(),
    );
    let (a, b) = (
        fbm::apply::artefacts::inferred_segments(&original),
        fbm::apply::artefacts::inferred_segments(&markers_only),
    );
    let both: Vec<(usize, usize)> = subject
        .markers
        .iter()
        .enumerate()
        .filter_map(|(i, l)| {
            let j = original.labels.iter().position(|x| x == l)?;
            Some((a.get(j).copied().flatten()?, b.get(i).copied().flatten()?))
        })
        .collect();
    let (x, y): (Vec<usize>, Vec<usize>) = both.into_iter().unzip();
    let ari = fbm::study::eval::adjusted_rand_index(&x, &y);
    println!(
        "segments of the labelled trial against the original's: ARI {ari:.3} over {} markers",
        x.len()
    );
    let in_original = a.iter().filter(|s| s.is_some()).count();
    assert!(
        x.len() + 1 >= in_original,
        "{} of the original's {in_original} markers in segments",
        x.len()
    );
    assert!(ari >= 0.97, "ARI {ari:.3}");
}

#[test]
fn check_finds_two_labels_exchanged_in_a_labelled_trial() {
    let Some((subject, read)) = aclouthier() else {
        return;
    };
    // The trial as labelled, with two markers of the right thigh exchanged from frame 600 on.
    let mut trial = read("PronetoRun01.c3d");
    let col = |l: &str| trial.labels.iter().position(|x| x == l).unwrap();
    let (a, b) = (col("RTHPA"), col("RTHDP"));
    let m = trial.markers();
    for f in 600..trial.frames() {
        trial.samples.swap(f * m + a, f * m + b);
    }
    let got = fbm::apply::label::label(&trial, &subject, fbm::apply::label::Scale::Same);
    let report = fbm::apply::label::output::report(&trial, &subject, &got, "trial", true);
    let odd: Vec<_> = report
        .fragments
        .iter()
        .filter(|f| f.disagrees == Some(true))
        .collect();
    for f in &odd {
        println!(
            "{} frames {}–{} rides where {:?} should be",
            f.channel, f.first, f.last, f.label
        );
    }
    // The two channels after the exchange are found, named as each other, and little else
    // (when measured: the head of one channel, 600 frames that no prediction could judge,
    // was given the other's label too, and 12 frames of a forearm marker at the end).
    let flagged = |ch: &str, as_: &str| {
        odd.iter()
            .filter(|f| f.channel == ch && f.label.as_deref() == Some(as_) && f.first >= 590)
            .map(|f| f.last + 1 - f.first)
            .sum::<u32>()
    };
    let after = (trial.frames() - 600) as u32;
    assert!(
        flagged("RTHPA", "RTHDP") * 10 >= after * 9,
        "{}",
        flagged("RTHPA", "RTHDP")
    );
    assert!(
        flagged("RTHDP", "RTHPA") * 10 >= after * 9,
        "{}",
        flagged("RTHDP", "RTHPA")
    );
    let others: u32 = odd
        .iter()
        .filter(|f| !["RTHPA", "RTHDP"].contains(&f.channel.as_str()))
        .map(|f| f.last + 1 - f.first)
        .sum();
    assert!(others <= 20, "{others} other samples flagged");
    let heads: u32 = odd
        .iter()
        .filter(|f| ["RTHPA", "RTHDP"].contains(&f.channel.as_str()) && f.last <= 600)
        .map(|f| f.last + 1 - f.first)
        .sum();
    assert!(heads <= 600, "{heads} samples before the exchange flagged");
}

#[test]
fn a_labelled_c3d_that_fits_its_input_keeps_the_analog_data() {
    let Some(data) = fbm_e2e::shared_data() else {
        return;
    };
    let input = data.join("pyomeca-pyomeca/markers_analogs.c3d");
    let rec = fbm::formats::c3d::read_with_unlabelled(&input, fbm::progress::QUIET).unwrap();
    let subject = learn_recording(&rec, &["markers_analogs.c3d".into()]).unwrap();
    let got = fbm::apply::label::label(&rec, &subject, fbm::apply::label::Scale::Same);
    let (out, sources) = fbm::apply::label::output::labelled_with_sources(&rec, &subject, &got);
    // The subject's markers only (the unlabelled pieces need a channel the file lacks).
    let m = subject.markers.len();
    let w = out.markers();
    let named = out.with_channels(out.labels[..m].to_vec(), first_columns(&out.samples, w, m));
    let bytes = std::fs::read(&input).unwrap();
    let written = fbm::formats::c3d_rewrite::relabel(
        &bytes,
        "markers_analogs.c3d",
        &named,
        &first_columns(&sources, w, m),
    )
    .unwrap();
    let path = std::env::temp_dir().join(format!("fbm-relabel-{}.c3d", std::process::id()));
    std::fs::write(&path, &written).unwrap();
    let back = fbm::formats::c3d::read_with_unlabelled(&path, fbm::progress::QUIET).unwrap();
    assert_eq!(back.labels[..m], named.labels[..]);
    assert_eq!(back.frames(), named.frames());
    for (f, row) in named.iter_frames().enumerate() {
        assert_eq!(&back.frame(f)[..m], row, "frame {f}");
    }
    let script = "import ezc3d, json, sys, numpy as np; a = ezc3d.c3d(sys.argv[1]); b = ezc3d.c3d(sys.argv[2]); print(json.dumps([b['parameters']['POINT']['LABELS']['value'], bool(np.array_equal(a['data']['analogs'], b['data']['analogs']))]))";
    let (labels, analog_same): (Vec<String>, bool) =
        serde_json::from_slice(&python(script, &[&input, &path])).unwrap();
    let _ = std::fs::remove_file(&path);
    assert_eq!(
        labels[..m],
        named.labels[..],
        "ezc3d reads the labels in order"
    );
    assert!(analog_same, "every analog sample of the input is kept");
}

/// The first `m` of every row of `w` values.
fn first_columns<T: Clone>(v: &[T], w: usize, m: usize) -> Vec<T> {
    v.chunks(w).flat_map(|r| r[..m].to_vec()).collect()
}

/// What the Python `script` (ezc3d, an independent reader) prints for the files `args`.
fn python(script: &str, args: &[&std::path::Path]) -> Vec<u8> {
    let py = std::process::Command::new("python3")
        .args(["-c", script])
        .args(args)
        .output()
        .unwrap();
    assert!(
        py.status.success(),
        "ezc3d: {}",
        String::from_utf8_lossy(&py.stderr)
    );
    py.stdout
}

#[test]
fn a_trial_of_another_marker_set_gets_no_guessed_labels() {
    let Some((subject, _)) = aclouthier() else {
        return;
    };
    let data = fbm_e2e::shared_data().unwrap();
    // Plug-in Gait's walk, and a 26-marker set of clusters on the legs: the subject's
    // markers are not there, so a label would be a guess (measured: 5.0 % and 0 %; before
    // unverifiable labels were left out, 31.9 % and 74.3 %).
    for (file, most) in [
        ("cadop-pyCGM/Movement_trial.c3d", 10.0),
        ("c3d.org-samples/sample_01/Eb015pi.c3d", 5.0),
    ] {
        let rec = fbm::formats::c3d::read_with_unlabelled(&data.join(file), fbm::progress::QUIET)
            .unwrap();
        let got = fbm::apply::label::label(&rec, &subject, fbm::apply::label::Scale::Same);
        let r = fbm::apply::label::output::report(&rec, &subject, &got, file, false);
        let share = 100.0 * r.samples_labelled as f64 / r.samples_total.max(1) as f64;
        println!("{file}: {share:.1} % of the samples labelled");
        assert!(share <= most, "{file}: {share:.1} % labelled");
    }
}
