//! The library as another program uses it: typed errors a program can match on (the kind
//! under every context) with the message a person reads, and no terminal output of its own.

use fbm::error::Error;
use fbm::infer::document::ModelJson;
use fbm::infer::pipeline::{infer, Mode};
use fbm::infer::settings::Settings;
use fbm::prepare::pool::pool;
use fbm::recording::Recording;
use fbm_nostd::params::SignedAxis;

fn still(rate: f32) -> Recording {
    let m = 4;
    Recording::new(
        (0..m).map(|i| format!("M{i}")).collect(),
        rate,
        (0..200 * m)
            .map(|k| Some([100.0 * (k % m) as f32, 0.0, 0.0]))
            .collect(),
        SignedAxis::Z,
    )
}

#[test]
fn errors_are_typed_by_what_went_wrong() {
    let e = fbm::formats::c3d::parse(b"not a c3d", "x.c3d").unwrap_err();
    assert!(matches!(e, Error::Format(_)), "{e:?}");
    assert!(e.to_string().starts_with("x.c3d: "), "{e}");

    let e = ModelJson::parse("{}", "m.json").unwrap_err();
    assert!(matches!(e, Error::Format(_)), "{e:?}");
    assert!(
        e.to_string().contains("fbm infer -o"),
        "says what to do: {e}"
    );

    let two = vec![
        ("a".to_string(), still(100.0)),
        ("b".to_string(), still(120.0)),
    ];
    let e = pool(two, &Settings::default()).unwrap_err();
    assert!(matches!(e, Error::Input(_)), "{e:?}");

    let rec = still(100.0);
    let p = Settings::default().params(&rec).unwrap();
    let e = infer(&rec, &p, Mode::Exact).unwrap_err();
    assert!(
        matches!(e.root(), Error::Core(fbm_nostd::Error::NoMotion { .. })),
        "the core's own reason under the context: {e:?}"
    );
    assert!(e.to_string().contains("no motion"), "{e}");

    let e = fbm::formats::read_recording(std::path::Path::new("/no/such/walk.c3d")).unwrap_err();
    assert!(e.to_string().contains("/no/such/walk.c3d"), "{e}");
}

/// The tree by function is the same whether the frames are in memory (their poses found a
/// block at a time on all cores) or walked one by one from a file, on a recording long
/// enough that the fits take every few frames; and it differs from the range tree's parents
/// only by what the fits say (here, on a generated human, it keeps every true edge).
#[test]
fn the_tree_by_function_is_the_same_from_memory_and_from_a_walk() {
    use fbm::infer::linkage::{retree, retree_with};
    use fbm::study::synth::{generate, SynthOptions};
    use fbm_nostd::params::Tree;
    let (rec, truth) = generate(&SynthOptions {
        frames: 2500,
        ..SynthOptions::default()
    });
    assert!(fbm_nostd::linkage::step(2500) > 1);
    let mut p = Settings::default().params(&rec).unwrap();
    p.tree = Tree::Spanning;
    let out = infer(&rec, &p, Mode::Exact).unwrap();
    p.tree = Tree::Function;
    let (mut a, mut b) = (out.model.clone(), out.model.clone());
    retree(&mut a, &out.ranges, &p, &rec).unwrap();
    let reference = fbm::apply::joints::pose_at(&rec, b.steady_frame as usize);
    retree_with(&mut b, &out.ranges, &p, &reference, |f| {
        rec.iter_frames().try_for_each(f)
    })
    .unwrap();
    assert_eq!(a, b);
    let json = fbm::infer::document::segments_json(&a, &rec, "human", &p, Mode::Exact);
    let s = fbm::study::eval::score(&json, &truth);
    assert_eq!(s.edges_found, s.edges_total, "{s:?}");
}
