//! The committed fixtures (fixtures/regenerate.sh), read through the TRC reader: both modes
//! recover their truth exactly (ARI 1.0, every edge) and agree on the segments.

use fbm::formats::read_recording;
use fbm::infer::document::to_json;
use fbm::infer::pipeline::{infer, Mode};
use fbm::infer::settings::Settings;
use fbm::study::eval::score;
use fbm::study::truth::read_truth;
use std::path::Path;

#[test]
fn fixtures_recover_their_truth_in_both_modes() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures");
    for name in ["human", "quadruped", "arm"] {
        let rec = read_recording(&dir.join(format!("{name}.trc"))).unwrap();
        let truth = read_truth(&dir.join(format!("{name}.truth.json"))).unwrap();
        let p = Settings::default().params(&rec).unwrap();
        let mut segments = Vec::new();
        for mode in [Mode::Exact, Mode::Streaming] {
            let out = infer(&rec, &p, mode).unwrap();
            let json = to_json(&out.model, &rec, name, &p, mode);
            let s = score(&json, &truth);
            println!(
                "{name} {mode:?}: ARI {:.4}, edges {}/{}",
                s.ari, s.edges_found, s.edges_total
            );
            // The fixtures score 1.0 and find every edge; anything less is a regression.
            assert!(
                s.ari == 1.0 && s.edges_found == s.edges_total,
                "{name} {mode:?}: ARI {:.6}, edges {}/{} (every fixture scores 1.0 with every edge)",
                s.ari,
                s.edges_found,
                s.edges_total
            );
            segments.push(
                json.segments
                    .iter()
                    .map(|s| s.markers.clone())
                    .collect::<Vec<_>>(),
            );
        }
        assert_eq!(
            segments[0], segments[1],
            "{name}: exact and streaming segments differ"
        );
    }
}
