//! Several recordings of one subject pooled (`fbm infer walk rom`): a trial with motion at the
//! joints a walk leaves still separates the segments the walk alone merges.

use fbm::formats::pool::pool;
use fbm::infer::document::segments_json;
use fbm::infer::pipeline::{infer, Mode};
use fbm::infer::settings::Settings;
use fbm::study::eval::score;
use fbm::study::synth::{generate, Motion, SynthOptions};

#[test]
fn a_range_of_motion_trial_separates_what_a_walk_merges() {
    let walk = SynthOptions {
        frames: 3000,
        motion: Motion::Walk,
        seed: 1,
        ..SynthOptions::default()
    };
    let rom = SynthOptions {
        motion: Motion::Full,
        seed: 9,
        ..walk
    };
    let (walk_rec, truth) = generate(&walk);
    let (rom_rec, _) = generate(&rom);
    let run = |rec: &fbm::formats::recording::Recording, mode: Mode| {
        let p = Settings::default().params(rec).unwrap();
        let out = infer(rec, &p, mode).unwrap();
        score(&segments_json(&out.model, rec, "x", &p, mode), &truth)
    };
    let alone = run(&walk_rec, Mode::Exact);
    println!(
        "walk alone: ARI {:.3}, edges {}/{}",
        alone.ari, alone.edges_found, alone.edges_total
    );
    assert!(
        alone.ari < 0.8,
        "the walk alone must merge the still arms: {}",
        alone.ari
    );
    let pooled = pool(vec![
        ("walk".into(), walk_rec.clone()),
        ("rom".into(), rom_rec.clone()),
    ])
    .unwrap();
    for mode in [Mode::Exact, Mode::Streaming] {
        let s = run(&pooled, mode);
        println!(
            "walk + ROM {mode:?}: ARI {:.3}, edges {}/{}",
            s.ari, s.edges_found, s.edges_total
        );
        assert_eq!((s.ari, s.edge_share()), (1.0, 1.0), "{mode:?}");
    }
    // A second walk adds no motion at the still joints: the arms stay merged.
    let (walk2, _) = generate(&SynthOptions { seed: 2, ..walk });
    let two_walks = pool(vec![("walk".into(), walk_rec), ("walk2".into(), walk2)]).unwrap();
    assert!(run(&two_walks, Mode::Exact).ari < 0.8);
}
