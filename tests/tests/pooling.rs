//! Several recordings of one subject pooled (`fbm infer walk rom`): a trial with motion at the
//! joints a walk leaves still separates the segments the walk alone merges.

use fbm::infer::document::segments_json;
use fbm::infer::pipeline::{infer, Mode};
use fbm::infer::settings::Settings;
use fbm::prepare::pool::pool;
use fbm::study::eval::score;
use fbm::study::synth::{generate, Motion, SynthOptions};
use fbm_e2e::shared_data;

#[test]
fn a_range_of_motion_trial_separates_what_a_walk_merges() {
    let walk = SynthOptions {
        frames: 3000,
        motion: Motion::Walk,
        seed: 1,
        ..SynthOptions::default()
    };
    let rom = SynthOptions {
        motion: Motion::Full,
        seed: 9,
        ..walk
    };
    let (walk_rec, truth) = generate(&walk);
    let (rom_rec, _) = generate(&rom);
    let run = |rec: &fbm::recording::Recording, mode: Mode| {
        let p = Settings::default().params(rec).unwrap();
        let out = infer(rec, &p, mode).unwrap();
        score(&segments_json(&out.model, rec, "x", &p, mode), &truth)
    };
    let alone = run(&walk_rec, Mode::Exact);
    println!(
        "walk alone: ARI {:.3}, edges {}/{}",
        alone.ari, alone.edges_found, alone.edges_total
    );
    assert!(
        alone.ari < 0.8,
        "the walk alone must merge the still arms: {}",
        alone.ari
    );
    let pooled = pool(
        vec![
            ("walk".into(), walk_rec.clone()),
            ("rom".into(), rom_rec.clone()),
        ],
        &Settings::default(),
    )
    .unwrap();
    for mode in [Mode::Exact, Mode::Streaming] {
        let s = run(&pooled, mode);
        println!(
            "walk + ROM {mode:?}: ARI {:.3}, edges {}/{}",
            s.ari, s.edges_found, s.edges_total
        );
        assert_eq!((s.ari, s.edge_share()), (1.0, 1.0), "{mode:?}");
    }
    // A second walk adds no motion at the still joints: the arms stay merged.
    let (walk2, _) = generate(&SynthOptions { seed: 2, ..walk });
    let two_walks = pool(
        vec![("walk".into(), walk_rec), ("walk2".into(), walk2)],
        &Settings::default(),
    )
    .unwrap();
    assert!(run(&two_walks, Mode::Exact).ari < 0.8);
}

/// Real markers: five walks of one subject (Qualisys clusters, C3D.ORG sample 26). Walks 1
/// and 5 each lose a shank marker occluded in over half their frames; pooled, every marker is
/// kept and every segment and edge is right, in both modes (skipped with a notice without the
/// shared data, failed under CI).
#[test]
fn pooled_walks_of_one_subject_keep_every_marker() {
    use fbm::study::suite::pooled_run;
    let repo = fbm_e2e::repo();
    let Some(data) = shared_data() else {
        return;
    };
    let truths = repo.join("docs/truth");
    let group = fbm::study::truth::pooled_groups(&truths)
        .unwrap()
        .into_iter()
        .find(|g| g.files.len() == 5 && g.files[0].contains("sample_26/Walking_Hybrid_1_1"))
        .expect("the five sample_26 walks in docs/truth/pooled.json");
    let walks = pooled_run(&group, &truths, &data)
        .unwrap()
        .expect("the five walks are in the data folder");
    for (f, r) in &walks.alone {
        println!("{f}: ARI {:.3}, edges {}/{}", r.ari, r.edges.0, r.edges.1);
    }
    let p = &walks.pooled;
    println!(
        "pooled: ARI {:.3}, edges {}/{}",
        p.ari, p.edges.0, p.edges.1
    );
    assert!(
        walks.alone.iter().any(|(_, r)| r.ari < 1.0),
        "a walk alone loses a marker"
    );
    assert_eq!((p.ari, p.edges.0, p.edges.1, p.segments), (1.0, 6, 6, 7));
    let files: Vec<_> = (1..=5)
        .map(|i| {
            data.join(format!(
                "c3d.org-samples/sample_26/Walking_Hybrid_1_{i}.c3d"
            ))
        })
        .collect();
    let recs = files
        .iter()
        .map(|f| Ok((f.display().to_string(), fbm::formats::read_recording(f)?)))
        .collect::<anyhow::Result<Vec<_>>>()
        .unwrap();
    let pooled = pool(recs, &Settings::default()).unwrap();
    let p = Settings::default().params(&pooled).unwrap();
    let exact = infer(&pooled, &p, Mode::Exact).unwrap().model;
    let streaming = infer(&pooled, &p, Mode::Streaming).unwrap().model;
    assert_eq!(exact.markers, 25, "every marker kept");
    assert_eq!(
        exact.segment_of[..exact.markers],
        streaming.segment_of[..streaming.markers]
    );
}

/// Real markers: a walk pooled with its subject's standing trial (C3D.ORG sample 26), which
/// adds 12 anatomical markers the walk never has. Seen only without motion, they would tie
/// every segment together (ARI 0.15); they are left out by name and the walk's segments stay
/// whole, now with the shank marker the walk alone loses (skipped without the shared data, failed
/// under CI).
#[test]
fn a_standing_trial_adds_its_pose_but_not_its_still_only_markers() {
    let Some(data) = shared_data() else {
        return;
    };
    let dir = data.join("c3d.org-samples/sample_26");
    let read = |f: &str| {
        let p = dir.join(f);
        (f.to_string(), fbm::formats::read_recording(&p).unwrap())
    };
    let pooled = pool(
        vec![
            read("Walking_Hybrid_1_1.c3d"),
            read("Standing_Hybrid_1.c3d"),
        ],
        &Settings::default(),
    )
    .unwrap();
    assert_eq!(pooled.markers(), 25, "the walk's markers only");
    let w = pooled.warnings.join("\n");
    assert!(
        w.contains("Standing_Hybrid_1.c3d: no motion")
            && w.contains("12 marker(s)")
            && w.contains("R_KNEE_LAT"),
        "{w}"
    );
    let truth = fbm::study::truth::read_truth(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../docs/truth/c3d.org-samples/sample_26/Walking_Hybrid_1_1.c3d.truth.json"),
    )
    .unwrap();
    let p = Settings::default().params(&pooled).unwrap();
    let out = infer(&pooled, &p, Mode::Exact).unwrap();
    let s = score(
        &segments_json(&out.model, &pooled, "x", &p, Mode::Exact),
        &truth,
    );
    println!(
        "walk + standing: ARI {:.3}, edges {}/{}",
        s.ari, s.edges_found, s.edges_total
    );
    assert_eq!((s.ari, s.edge_share()), (1.0, 1.0));
}

/// Two trials of one subject pooled (aclouthier-auto-marker-label): no warning advises pooling
/// a trial, and none says a segment "may hold two": that warning, which told a recording alone
/// to pool one, was right 1 time in 5 and is retired (`docs/EVALUATION.md`).
#[test]
fn no_warning_of_pooled_recordings_advises_pooling() {
    let Some(data) = shared_data() else {
        return;
    };
    let dir = data.join("aclouthier-auto-marker-label");
    let files = [dir.join("KneeltoProne01.c3d"), dir.join("PronetoRun01.c3d")];
    let settings = Settings::default();
    let pooled = fbm::prepare::Input::default()
        .load_all(&files, &settings, || fbm::progress::Quiet)
        .unwrap();
    let got = fbm::infer::run::infer(&files, &pooled, &settings, fbm::progress::QUIET).unwrap();
    assert!(
        !got.model.warnings.is_empty(),
        "the pooled model has warnings to read"
    );
    for w in &got.model.warnings {
        assert!(
            !w.contains("pool a") && !w.contains("fbm infer this"),
            "{w}"
        );
        assert!(!w.contains("may hold two"), "{w}");
    }
    // The ratio stays in the model, a measure.
    assert!(got.model.segments.iter().any(|s| s.merge_ratio.is_some()));
}
