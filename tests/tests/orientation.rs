//! `--up auto`: the file's convention unless the data clearly say otherwise. Rigs are recorded
//! with Y up and with Z up and read as TRC (convention +Y) and as C3D would be (+Z).

use fbm::infer::document::segments_json;
use fbm::infer::pipeline::{infer, Mode};
use fbm::study::accuracy::rig_name;
use fbm::study::eval::score;
use fbm::study::synth::{generate, RigKind, SynthOptions};
use fbm_nostd::params::{Params, SignedAxis};

#[test]
fn auto_up_finds_the_recorded_up_axis_under_either_convention() {
    for rig in [RigKind::Human, RigKind::Quadruped] {
        for recorded in [SignedAxis::Y, SignedAxis::Z] {
            for convention in [SignedAxis::Y, SignedAxis::Z] {
                let o = SynthOptions {
                    rig,
                    frames: 4000,
                    gaps: 0.05,
                    seed: 11,
                    up: recorded,
                    ..SynthOptions::default()
                };
                let (rec, truth) = generate(&o);
                let p = Params {
                    convention_up: convention,
                    ..Params::default()
                };
                let out = infer(&rec, &p, Mode::Exact).expect("inference runs");
                let m = &out.model;
                println!(
                    "{} recorded {:?}-up, convention {:?}: up {:?} (from data: {}), horizontal {}",
                    rig_name(rig),
                    recorded.axis,
                    convention.axis,
                    m.axis.up,
                    m.axis.up_from_data,
                    m.axis.horizontal
                );
                assert_eq!(m.axis.up, recorded, "up axis");
                assert_eq!(m.axis.up_from_data, recorded != convention);
                if rig == RigKind::Human {
                    assert!(!m.axis.horizontal);
                }
                let s = score(&segments_json(m, &rec, "x", &p, Mode::Exact), &truth);
                assert!(
                    s.ari > 0.95 && s.edge_share() > 0.95,
                    "ARI {} edges {}",
                    s.ari,
                    s.edge_share()
                );
                // The top of the body comes first: the head for both rigs.
                let top = &rec.labels[m.axis.top as usize];
                assert!(truth.segments["head"].contains(top), "top marker {top}");
            }
        }
    }
}

#[test]
fn a_fixed_up_axis_is_used_as_given() {
    let (rec, _) = generate(&SynthOptions {
        frames: 2000,
        up: SignedAxis::Z,
        ..SynthOptions::default()
    });
    let down = SignedAxis {
        axis: 2,
        negative: true,
    };
    let p = Params {
        up: fbm_nostd::params::Up::Fixed(down),
        ..Params::default()
    };
    let m = infer(&rec, &p, Mode::Exact).unwrap().model;
    assert_eq!(m.axis.up, down);
    assert!(!m.axis.up_from_data);
    // Upside down, the feet are the top of the body.
    assert!(
        rec.labels[m.axis.top as usize].ends_with("TOE")
            || rec.labels[m.axis.top as usize].ends_with("HEE")
            || rec.labels[m.axis.top as usize].ends_with("MT5")
    );
}

/// A generated rig written as C3D (+Z up) whose `POINT:Y_SCREEN` says `declared`, read back.
fn c3d_declaring(
    rig: RigKind,
    recorded: SignedAxis,
    declared: SignedAxis,
) -> fbm::recording::Recording {
    let (mut rec, _) = generate(&SynthOptions {
        rig,
        frames: 2000,
        gaps: 0.05,
        seed: 5,
        up: recorded,
        ..SynthOptions::default()
    });
    rec.declared_up = Some(declared);
    let bytes = fbm::formats::c3d_write::render(&rec, fbm::formats::c3d_write::Encoding::DEFAULT);
    fbm::formats::c3d::parse(&bytes, "declared.c3d").expect("reads back")
}

#[test]
fn a_declared_up_that_points_down_is_set_aside_and_one_that_points_up_is_kept() {
    use fbm::recording::Contradiction;
    const DOWN: SignedAxis = SignedAxis {
        axis: 2,
        negative: true,
    };
    for rig in [RigKind::Human, RigKind::Quadruped] {
        // Standing on z = 0, declared -Z: upside down.
        let rec = c3d_declaring(rig, SignedAxis::Z, DOWN);
        assert_eq!(rec.declared_up, None, "{}", rig_name(rig));
        assert_eq!(
            rec.declared_up_set_aside,
            Some((DOWN, Contradiction::UpsideDown))
        );
        let p = fbm::infer::settings::Settings::default()
            .params(&rec)
            .unwrap();
        let out = infer(&rec, &p, Mode::Exact).expect("inference runs");
        assert_eq!(out.model.axis.up, SignedAxis::Z, "{}", rig_name(rig));
        let (_, truth) = generate(&SynthOptions {
            rig,
            frames: 2000,
            gaps: 0.05,
            seed: 5,
            ..SynthOptions::default()
        });
        let top = &rec.labels[out.model.axis.top as usize];
        assert!(truth.segments["head"].contains(top), "top marker {top}");
        // Written with -Z up and declared so: kept. Declared +Z as written: kept.
        let kept = c3d_declaring(rig, DOWN, DOWN);
        assert_eq!(kept.declared_up, Some(DOWN), "{}", rig_name(rig));
        let same = c3d_declaring(rig, SignedAxis::Z, SignedAxis::Z);
        assert_eq!(same.declared_up, Some(SignedAxis::Z));
    }
}
