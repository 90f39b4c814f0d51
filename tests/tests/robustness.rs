//! Where inference holds and where it breaks on damaged recordings (`fbm::study::robustness`,
//! the table in `docs/robustness.md`): a generated human with one kind of damage at a time.

use fbm::study::robustness::{run, Case, Damage};

fn case(d: Damage) -> Case {
    let c = run(d, 1).unwrap_or_else(|e| panic!("{d:?}: {e:#}"));
    println!(
        "{d:?}: ARI {:.3}, edges {}/{}, warnings {:?}",
        c.score.ari, c.score.edges_found, c.score.edges_total, c.warnings
    );
    c
}

fn exact(c: &Case) -> bool {
    c.score.ari > 0.999 && c.score.edges_found == c.score.edges_total
}

#[test]
fn gaps_and_noise_within_what_labs_record_change_nothing() {
    for d in [Damage::Gaps(0.4), Damage::Noise(5.0), Damage::Short(1000)] {
        assert!(exact(&case(d)), "{d:?}");
    }
}

#[test]
fn phantoms_are_excluded_and_props_are_their_own_segment_never_the_root() {
    let c = case(Damage::Phantoms(20));
    assert!(exact(&c));
    assert_eq!(
        c.excluded.len(),
        20,
        "every phantom excluded: {:?}",
        c.excluded
    );
    for d in [Damage::StillProp, Damage::MovingProp, Damage::Reflection] {
        let c = case(d);
        assert!(exact(&c), "{d:?}");
        assert!(!c.added_root, "{d:?}: the root is on the body");
        assert_eq!(
            c.segments.0,
            c.segments.1 + 1,
            "{d:?}: the added object is one more segment"
        );
    }
}

#[test]
fn spikes_are_read_as_missing_and_would_otherwise_ruin_the_ranges() {
    let c = case(Damage::Spikes(0.01));
    assert!(exact(&c), "1 % spikes, default");
    assert!(c.warnings.iter().any(|w| w.contains("single-frame spikes")));
    let kept = case(Damage::SpikesKept(0.01));
    assert!(
        kept.score.ari < 0.5,
        "kept, they break the segments: {}",
        kept.score.ari
    );
}

#[test]
fn a_label_swap_is_named_and_joints_that_hardly_move_merge() {
    // Half a recording with two hand markers swapped: both leave their hands (ARI 0.95).
    let c = case(Damage::LabelSwap);
    assert!(c.score.ari > 0.9 && c.score.ari < 1.0, "{}", c.score.ari);
    assert!(
        c.warnings
            .iter()
            .any(|w| w.contains("markers LHDA and RHDA exchange places at frame 1501")),
        "the swap is named: {:?}",
        c.warnings
    );
    // ± 10° at every joint is enough; ± 5° merges segments.
    assert!(exact(&case(Damage::Rom(10.0))));
    assert!(case(Damage::Rom(5.0)).score.ari < 0.9);
}

#[test]
fn skin_that_follows_the_joints_keeps_segments_where_independent_wobble_breaks_them() {
    use fbm::study::synth::Skin;
    // 15 mm of wobble each marker on its own looks like joints inside segments …
    assert!(case(Damage::Soft(Skin::Independent, 15.0)).score.ari < 0.8);
    // … the same size moving with the joints, as soft-tissue artefact does, does not.
    assert!(exact(&case(Damage::Soft(Skin::Locked, 15.0))));
    assert!(case(Damage::Soft(Skin::Locked, 25.0)).score.ari > 0.999);
}
