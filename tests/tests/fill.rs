//! The gap fillers on a generated human whose clean trajectories are known: the same rig,
//! seed and motion (rigid segments, no soft tissue) written once without noise (the truth)
//! and once with 1 mm of noise (what is filled). FBM's filler keeps the median error of the removed samples within the issue's
//! 2 mm, and every present sample is left exactly as recorded.

use fbm::apply::fill::{fill, Method};
use fbm::study::synth::{generate, SynthOptions};

#[test]
fn the_rigid_fill_of_a_generated_human_is_within_two_millimetres() {
    let o = SynthOptions {
        frames: 2000,
        noise: 1.0,
        soft: 0.0,
        ..SynthOptions::default()
    };
    let (noisy, _) = generate(&o);
    let (clean, _) = generate(&SynthOptions { noise: 0.0, ..o });
    let m = noisy.markers();
    // The two share their motion: the noise is all that differs.
    let d = |a: [f32; 3], b: [f32; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f32>().sqrt();
    let shared = (0..m)
        .filter_map(|i| Some(d(noisy.frame(100)[i]?, clean.frame(100)[i]?)))
        .fold(0.0f32, f32::max);
    assert!(shared < 6.0, "the noisy copy moves otherwise: {shared} mm");
    // Gaps: markers 3, 20 and 40 for half a second each, marker 7 at the start.
    let cut: Vec<(usize, usize)> = [(3, 500), (20, 900), (40, 1400)]
        .iter()
        .flat_map(|&(i, s)| (s..s + 50).map(move |f| (f, i)))
        .chain((0..40).map(|f| (f, 7)))
        .collect();
    let mut gapped = noisy.clone();
    for &(f, i) in &cut {
        gapped.samples[f * m + i] = None;
    }
    let out = fill(&gapped, Method::Rigid).unwrap();
    let mut errors: Vec<f32> = cut
        .iter()
        .filter_map(|&(f, i)| Some(d(out.frame(f)[i]?, clean.frame(f)[i]?)))
        .collect();
    assert_eq!(errors.len(), cut.len(), "every removed sample is filled");
    errors.sort_by(f32::total_cmp);
    let median = errors[errors.len() / 2];
    println!(
        "median {median:.2} mm, worst {:.2} mm",
        errors[errors.len() - 1]
    );
    assert!(median <= 2.0, "median error {median:.2} mm");
    for (a, b) in out.samples.iter().zip(&gapped.samples) {
        if b.is_some() {
            assert_eq!(a, b, "a present sample changed");
        }
    }
}

/// Every labelled recording filled (FBM's default) and inferred again: how many keep their
/// segments, and the ARI against the label map before and after (skipped with a notice when
/// the shared data are absent, failed under CI). The issue asks for the same segments on
/// every trial; measured when the filler came, 16 of 22 keep them (17 since the rigid fill
/// places a marker by the 3 frames nearest a gap) and the mean ARI falls from
/// 0.709 to 0.688 (Vicon_analysis 1.0 to 0.745, codamotion 0.58 to 0.41, sample14 0.52 to
/// 0.44: long gaps at a recording's start filled rigidly from one side). Held there, so that it
/// can only get better.
#[test]
fn a_filled_recording_infers_segments_as_good() {
    use fbm::formats::read_recording;
    use fbm::infer::pipeline::Mode;
    use fbm::infer::settings::Settings;
    use fbm::study::accuracy::Prepared;
    use fbm::study::truth::{kept_label_maps, labelled_recordings, read_truth};
    let Some(data) = fbm_e2e::shared_data() else {
        return;
    };
    let further = kept_label_maps(&fbm_e2e::repo().join("docs/truth"), &data);
    let (mut same, mut n, mut before_sum, mut after_sum) = (0, 0, 0.0, 0.0);
    for (path, truth) in labelled_recordings(&data).into_iter().chain(further) {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if name.to_ascii_lowercase().contains("static") {
            continue;
        }
        let truth = read_truth(&truth).unwrap();
        let rec = read_recording(&path).unwrap();
        let filled = fill(&rec, Method::Auto).unwrap();
        let settings = Settings::default();
        let score = |r| {
            Prepared::new(r, Mode::Exact)
                .unwrap()
                .score(&settings, &truth)
                .unwrap()
                .0
        };
        let (a, b) = (score(rec), score(filled));
        same += usize::from(a.ari == b.ari);
        n += 1;
        before_sum += a.ari;
        after_sum += b.ari;
        println!("{name}: ARI {:.3} -> {:.3}", a.ari, b.ari);
    }
    let (before, after) = (before_sum / n as f64, after_sum / n as f64);
    println!("{same} of {n} score the same once filled; mean ARI {before:.3} -> {after:.3}");
    assert!(n >= 22, "{n} recordings");
    assert!(
        same >= 17,
        "{same} of {n} keep their segments, 17 when measured"
    );
    assert!(
        after >= 0.685,
        "mean ARI {before:.3} -> {after:.3}, 0.688 when measured"
    );
}

/// A marker a trial lacks altogether, carried in from the subject learnt from another trial
/// of the same person (`fbm fill --subject`): a thigh and a shank cluster marker land within
/// 2 mm (median) of where they were recorded (measured: 1.1 and 1.0 mm).
#[test]
fn a_marker_the_trial_lacks_is_carried_in_from_the_subject() {
    let Some(data) = fbm_e2e::shared_data() else {
        return;
    };
    let d = data.join("aclouthier-auto-marker-label");
    let read = |f: &str| fbm::formats::read_recording(&d.join(f)).unwrap();
    let subject = fbm::study::label::learn_recording(
        &read("KneeltoProne01.c3d"),
        &["KneeltoProne01.c3d".into()],
    )
    .unwrap();
    let trial = read("PronetoRun01.c3d");
    for gone in ["RTHPA", "RSHDA"] {
        let c = trial.labels.iter().position(|l| l == gone).unwrap();
        let m = trial.markers();
        let keep: Vec<usize> = (0..m).filter(|&i| i != c).collect();
        let without = trial.with_channels(
            keep.iter().map(|&i| trial.labels[i].clone()).collect(),
            trial
                .iter_frames()
                .flat_map(|row| keep.iter().map(|&i| row[i]).collect::<Vec<_>>())
                .collect(),
        );
        let (with, carried) = fbm::apply::fill::subject::carry_in(&without, &subject);
        assert_eq!(carried.len(), 1, "{carried:?}");
        assert!(carried[0].added && carried[0].marker == gone);
        let back = with.labels.iter().position(|l| l == gone).unwrap();
        let mut e: Vec<f32> = (0..trial.frames())
            .filter_map(|f| {
                let (a, b) = (with.frame(f)[back]?, trial.frame(f)[c]?);
                Some((0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f32>().sqrt())
            })
            .collect();
        assert!(
            e.len() * 10 >= trial.frames() * 9,
            "{gone}: placed in {} frames",
            e.len()
        );
        e.sort_by(f32::total_cmp);
        let median = e[e.len() / 2];
        println!(
            "{gone}: carried in, median {median:.2} mm over {} frames",
            e.len()
        );
        assert!(median <= 2.0, "{gone}: median {median:.2} mm");
        // The markers the trial has are untouched.
        for f in 0..trial.frames() {
            assert_eq!(&with.frame(f)[..m - 1], without.frame(f));
        }
    }
}
