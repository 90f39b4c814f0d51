//! Artefacts injected (spikes, outliers, swaps, a re-stuck marker: `fbm::study::artefacts`)
//! into generated humans and every labelled motion recording, found, repaired and filled.
//! The goal is precision and recall ≥ 0.95; measured when the finder came (k = 3,
//! `docs/artefacts.md`): on the real recordings recall 0.86 of the injected artefacts that
//! break their marker's pattern by the definition (0.69 of all), precision 0.86; on the
//! generated humans 0.93 and 0.64. Held there, so that they can only get better.

use fbm::apply::artefacts::K;
use fbm::study::artefacts::{outcomes, Totals};

fn ratio((n, k): (usize, usize)) -> f64 {
    k as f64 / n.max(1) as f64
}

#[test]
fn injected_artefacts_are_found_and_repaired() {
    let Some(data) = fbm_e2e::shared_data() else {
        return;
    };
    let (real, generated) = outcomes(&fbm_e2e::repo().join("docs"), &data, K).unwrap();
    assert!(real.len() >= 22, "{} recordings", real.len());
    let (r, g) = (Totals::of(&real), Totals::of(&generated));
    for (name, t, recall, precision) in [("real", &r, 0.85, 0.85), ("generated", &g, 0.92, 0.62)] {
        let (found, right) = (ratio(t.found(true)), ratio(t.precision));
        println!("{name}: recall {found:.3} (all {:.3}), precision {right:.3}, swapped back {:.3}, repair median {:.1} mm", ratio(t.found(false)), ratio(t.swapped), t.error(0.5));
        assert!(found >= recall, "{name}: recall {found:.3}");
        assert!(right >= precision, "{name}: precision {right:.3}");
    }
    // Every injected swap on the generated humans is found, and nearly every swapped sample
    // is put back exactly; the repaired and filled samples are within 5 mm (median) on the
    // real recordings.
    assert_eq!(g.recall[3].0, g.recall[3].1, "swaps on generated humans");
    assert!(ratio(g.swapped) >= 0.99, "{:?}", g.swapped);
    assert!(r.error(0.5) <= 5.0, "repair median {} mm", r.error(0.5));
}
