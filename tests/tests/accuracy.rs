//! Accuracy with default parameters over many generated rigs: every one of the 54 cases
//! (human and quadruped × noise 0.5–2 mm × gaps 0–20 % × 3 subjects) recovered exactly, ARI 1
//! and every tree edge, with no per-file tuning.

use fbm::study::accuracy::{grid, rig_name, run_case};
use fbm::study::synth::RigKind;

#[test]
fn default_parameters_recover_every_rig() {
    let cases = grid(
        &[RigKind::Human, RigKind::Quadruped],
        &[0.5, 1.0, 2.0],
        &[0.0, 0.1, 0.2],
        1..4,
        5000,
    );
    let mut worst_ari: f64 = 1.0;
    let mut worst_edges: f64 = 1.0;
    let mut failures = Vec::new();
    for s in &cases {
        let (score, segments) = run_case(s).expect("inference runs");
        println!(
            "{:<9} noise {:.1} gaps {:.2} seed {}: ARI {:.4} edges {}/{} segments {}",
            rig_name(s.rig),
            s.noise,
            s.gaps,
            s.seed,
            score.ari,
            score.edges_found,
            score.edges_total,
            segments
        );
        worst_ari = worst_ari.min(score.ari);
        worst_edges = worst_edges.min(score.edge_share());
        if score.ari < 1.0 || score.edge_share() < 1.0 {
            failures.push(format!(
                "{s:?}: ARI {:.3}, edges {:.3}",
                score.ari,
                score.edge_share()
            ));
        }
    }
    println!(
        "{} cases: worst ARI {worst_ari:.4}, worst edge share {worst_edges:.4}",
        cases.len()
    );
    assert!(
        failures.is_empty(),
        "cases below the goal:\n{}",
        failures.join("\n")
    );
}
