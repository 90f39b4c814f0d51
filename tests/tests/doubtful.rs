//! Joints that are no result are said so (issue 21, honest joints): a joint whose segment has
//! a single marker is `doubtful` in the model, named in a warning and given no trajectory in
//! the skeleton's exports; the joints of generated rigs are never doubtful.

use fbm::apply::{export, joints};
use fbm::infer::document::to_json;
use fbm::infer::pipeline::{infer, Mode};
use fbm::infer::settings::Settings;
use fbm::study::synth::{generate, RigKind, SynthOptions};

#[test]
fn generated_joints_are_never_doubtful() {
    for rig in [RigKind::Human, RigKind::Quadruped] {
        for noise in [1.0, 3.0] {
            let (rec, _) = generate(&SynthOptions {
                rig,
                noise,
                frames: 3000,
                ..SynthOptions::default()
            });
            let p = Settings::default().params(&rec).unwrap();
            let model = infer(&rec, &p, Mode::Exact).unwrap().model;
            let doc = to_json(&model, &rec, "rig", &p, Mode::Exact);
            let doubtful: Vec<_> = doc
                .segments
                .iter()
                .filter_map(|s| s.joint_doubt.as_ref())
                .collect();
            assert!(doubtful.is_empty(), "{doubtful:?}");
        }
    }
}

#[test]
fn a_single_marker_segments_joint_is_doubtful_and_has_no_trajectory() {
    let (mut rec, truth) = generate(&SynthOptions {
        frames: 3000,
        ..SynthOptions::default()
    });
    // The right hand keeps one of its three markers.
    let hand = &truth.segments["r_hand"];
    let m = rec.markers();
    let gone: Vec<usize> = hand[1..]
        .iter()
        .map(|l| rec.labels.iter().position(|x| x == l).unwrap())
        .collect();
    for f in 0..rec.frames() {
        for &k in &gone {
            rec.samples[f * m + k] = None;
        }
    }
    let p = Settings::default().params(&rec).unwrap();
    let model = infer(&rec, &p, Mode::Exact).unwrap().model;
    let doc = to_json(&model, &rec, "rig", &p, Mode::Exact);
    let seg = doc
        .segments
        .iter()
        .find(|s| s.markers == [hand[0].clone()])
        .expect("the hand's one marker is a segment of its own");
    let why = seg.joint_doubt.as_deref().expect("its joint is doubtful");
    assert!(why.contains("single marker"), "{why}");
    assert!(
        doc.warnings
            .iter()
            .any(|w| w.contains("is doubtful") && w.contains(&hand[0])),
        "{:?}",
        doc.warnings
    );
    let (json, motion) = export::skeleton(&model, &rec, joints::MODEL_METHOD, "rig").unwrap();
    let entry = json.joints.iter().find(|e| e.child == seg.id).unwrap();
    assert!(entry.doubtful.is_some());
    assert!(json
        .lengths
        .iter()
        .all(|l| l.to != seg.id && l.segment != seg.id));
    assert!(motion
        .joints
        .iter()
        .all(|row| row[seg.id as usize].is_none()));
    // The other joints keep their trajectories.
    let others = motion.joints[0].iter().filter(|j| j.is_some()).count();
    assert!(others >= 10, "{others}");
}
