//! A rigid prop held above the body (a box on a shelf, a racket overhead) is at the top of the
//! TDCB order, yet the tree is rooted on the body.

use fbm::infer::pipeline::{infer, Mode};
use fbm::infer::settings::Settings;
use fbm::study::synth::{generate, SynthOptions};
use fbm_nostd::params::{SignedAxis, Up};

#[test]
fn a_rigid_prop_at_the_top_is_never_the_root() {
    let (mut rec, _) = generate(&SynthOptions {
        frames: 3000,
        seed: 4,
        ..SynthOptions::default()
    });
    let m = rec.markers();
    let frames = rec.frames();
    // Four markers of one rigid box above the head, sliding and turning, with 0.3 mm of
    // camera noise (a deterministic sequence).
    let mut seed = 12345u32;
    let mut noise = move || {
        seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (seed >> 8) as f32 / (1u32 << 24) as f32 * 0.6 - 0.3
    };
    let corners = [
        [0.0, 0.0, 0.0],
        [300.0, 0.0, 0.0],
        [0.0, 200.0, 0.0],
        [0.0, 0.0, 150.0],
    ];
    let mut samples = Vec::with_capacity(frames * (m + 4));
    for f in 0..frames {
        samples.extend_from_slice(rec.frame(f));
        let t = f as f32 / 100.0;
        let (c, s) = ((0.3 * t).cos(), (0.3 * t).sin());
        for k in corners {
            let (x, y) = (c * k[0] - s * k[1], s * k[0] + c * k[1]);
            samples.push(Some([
                x + 400.0 * (0.2 * t).sin() + noise(),
                y + noise(),
                k[2] + 3000.0 + noise(),
            ]));
        }
    }
    rec.samples = samples;
    rec.labels
        .extend(["BOX1", "BOX2", "BOX3", "BOX4"].map(String::from));
    // Up fixed: a prop held at one height fools `--up auto`'s floor rule (a known fault).
    let p = Settings {
        up: Up::Fixed(SignedAxis::Z),
        ..Settings::default()
    }
    .params(&rec)
    .unwrap();
    let model = infer(&rec, &p, Mode::Exact).unwrap().model;
    let box_segment = model.segment(m).unwrap();
    assert!(
        (m..m + 4).all(|i| model.segment(i) == Some(box_segment)),
        "the box is one segment"
    );
    assert_eq!(box_segment, 0, "the box is the top of the TDCB order");
    let roots: Vec<usize> = (0..model.segments.len())
        .filter(|&g| model.segments[g].parent.is_none())
        .collect();
    assert_eq!(roots.len(), 1);
    assert_ne!(roots[0], box_segment as usize, "the root is on the body");
    let root_markers: Vec<&str> = model
        .members(roots[0] as u16)
        .map(|i| rec.labels[i as usize].as_str())
        .collect();
    println!("root: {root_markers:?}");
}
