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
