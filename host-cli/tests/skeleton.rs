//! Joint centres against the generator's truth, and `fbm skeleton`'s outputs as a user gets
//! them: the joint list, the joint trajectories (TRC) and a BVH that parses back and plays.

mod common;
use common::{fbm, fixture, tmp};
use fbm::formats::{bvh, read_recording};
use fbm::study::joints::score;
use fbm::study::synth::SynthOptions;
use fbm_nostd::skeleton::Method;

fn rig(noise: f64, soft: f64) -> SynthOptions {
    SynthOptions {
        noise,
        soft,
        frames: 3000,
        ..Default::default()
    }
}

#[test]
fn noise_free_centres_and_forward_kinematics_are_exact() {
    for method in [Method::Sphere, Method::Score] {
        let s = score(&rig(0.0, 0.0), method).unwrap();
        assert_eq!((s.found, s.joints), (14, 14), "{method:?} {s:?}");
        assert!(s.worst < 0.05, "{method:?} {s:?}");
        assert!(s.fk < 0.05, "{method:?} {s:?}");
    }
}

#[test]
fn centres_at_1_mm_noise_are_within_2_mm() {
    // Measured (docs/applications.md): sphere 1.45 mm, SCoRE 1.24 mm without soft tissue.
    let sphere = score(&rig(1.0, 0.0), Method::Sphere).unwrap();
    let score_ = score(&rig(1.0, 0.0), Method::Score).unwrap();
    assert_eq!(sphere.found, 14);
    assert_eq!(score_.found, 14);
    assert!(sphere.error <= 2.0, "{sphere:?}");
    assert!(score_.error <= 2.0, "{score_:?}");
    assert!(
        score_.error < sphere.error,
        "SCoRE {score_:?} vs sphere {sphere:?}"
    );
    // With 2 mm of soft tissue on top: 2.16 and 1.92 mm.
    let soft = score(&rig(1.0, 2.0), Method::Score).unwrap();
    assert!(soft.error <= 2.1, "{soft:?}");
}

#[test]
fn every_model_joint_is_filled_on_a_generated_rig() {
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(fixture("human.trc.exact.json")).unwrap()).unwrap();
    for s in m["segments"].as_array().unwrap() {
        let root = s["parent"].is_null();
        assert_eq!(s["joint"].is_null(), root, "{s}");
        if !root {
            let j = &s["joint"];
            assert!(j["residual"].as_f64().unwrap() < 5.0, "{j}");
            assert!(j["motion"].as_f64().unwrap() > 20.0, "{j}");
        }
    }
}

#[test]
fn skeleton_writes_json_trc_and_a_bvh_that_plays_back() {
    let (json, trc, bvh_path) = (tmp("sk.json"), tmp("sk.trc"), tmp("sk.bvh"));
    let rec_path = fixture("human.trc");
    let r = fbm(&[
        "skeleton",
        rec_path.to_str().unwrap(),
        "-o",
        json.to_str().unwrap(),
        "--trc",
        trc.to_str().unwrap(),
        "--with-markers",
        "--bvh",
        bvh_path.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let out = String::from_utf8_lossy(&r.stdout);
    assert!(out.contains("14 joints (score)"), "{out}");
    let doc: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(doc["format"], "fbm-skeleton/1");
    assert_eq!(doc["joints"].as_array().unwrap().len(), 14);
    assert!(!doc["lengths"].as_array().unwrap().is_empty());
    let rec = read_recording(&rec_path).unwrap();
    let joints = read_recording(&trc).unwrap();
    assert_eq!(joints.frames(), rec.frames());
    assert_eq!(joints.markers(), 14 + rec.markers());
    assert!(joints.labels[..14].iter().all(|l| l.starts_with('J')));
    // The BVH: one joint per segment, one row per frame, joint positions close to the TRC's.
    let b = bvh::parse(&std::fs::read_to_string(&bvh_path).unwrap(), "sk.bvh").unwrap();
    assert_eq!(b.names.len(), 15);
    assert_eq!(b.frames.len(), rec.frames());
    assert!((b.frame_time - 0.01).abs() < 1e-9);
    // TRC is +Y up, as the BVH: the axes agree, so positions compare directly.
    let mut d = Vec::new();
    for f in (0..rec.frames()).step_by(10) {
        let fk = b.positions(f);
        for (k, name) in b.names.iter().enumerate().skip(1) {
            let col = joints
                .labels
                .iter()
                .position(|l| *l == format!("J{}", &name[1..]));
            if let Some(p) = col.and_then(|c| joints.frame(f)[c]) {
                let e: f64 = (0..3).map(|i| (fk[k][i] - p[i] as f64).powi(2)).sum();
                d.push(e.sqrt());
            }
        }
    }
    d.sort_by(f64::total_cmp);
    assert!(d[d.len() / 2] < 8.0, "median FK gap {}", d[d.len() / 2]);
}

#[test]
fn skeleton_refuses_a_model_of_another_recording() {
    let r = fbm(&[
        "skeleton",
        fixture("arm.trc").to_str().unwrap(),
        "--model",
        fixture("human.trc.exact.json").to_str().unwrap(),
    ]);
    assert!(!r.status.success());
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("is not in the recording"), "{err}");
}
