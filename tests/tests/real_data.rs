//! Every labelled recording in `../shared/data/` (skipped with a notice when absent): it loads,
//! inference completes (or, for the static trial, refuses with the no-motion error), and the
//! ARI against its label map is printed (the figures in docs/accuracy.md).

use fbm_host::accuracy::Prepared;
use fbm_host::docs::{labelled_recordings, read_truth};
use fbm_host::io::read_recording;
use fbm_host::pipeline::Mode;
use fbm_nostd::{Error, Params};
use std::path::Path;

#[test]
fn labelled_recordings_load_and_infer() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/data");
    if !data.is_dir() {
        println!(
            "NOTICE: {} not found; real-recording test skipped",
            data.display()
        );
        return;
    }
    let files = labelled_recordings(&data);
    assert!(
        !files.is_empty(),
        "no labelled recordings under {}",
        data.display()
    );
    for (rec_path, truth_path) in files {
        let rec = read_recording(&rec_path).unwrap_or_else(|e| panic!("{e:#}"));
        assert!(
            rec.markers() >= 3 && rec.frames() > 0,
            "{}",
            rec_path.display()
        );
        let truth = read_truth(&truth_path).unwrap();
        let prep = Prepared::new(rec, Mode::Exact).unwrap();
        let name = rec_path.file_name().unwrap().to_string_lossy().to_string();
        match prep.score(&Params::default(), &truth) {
            Ok((s, n)) => println!(
                "{name}: ARI {:.3}, edges {}/{}, {n} segments",
                s.ari, s.edges_found, s.edges_total
            ),
            Err(e) => {
                let static_trial = name.to_ascii_lowercase().contains("static");
                let no_motion = matches!(e.downcast_ref::<Error>(), Some(Error::NoMotion { .. }));
                assert!(static_trial && no_motion, "{name}: {e:#}");
                println!("{name}: refused as expected: {e}");
            }
        }
    }
}
