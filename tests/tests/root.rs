//! Which segment the tree hangs from (issue 21, root): by default its hub (a human's trunk or
//! pelvis, a quadruped's trunk), `root = top` the top of the body, and `root_marker` the
//! segment holding that marker, the tree re-hung from it with the same edges.

use fbm::infer::pipeline::{infer, HostModel, Mode};
use fbm::recording::Recording;
use fbm::study::synth::{generate, RigKind, SynthOptions};
use fbm_nostd::params::{Params, Root};
use std::collections::BTreeSet;

fn model(rec: &Recording, p: &Params) -> Box<HostModel> {
    infer(rec, p, Mode::Exact).expect("inference runs").model
}

/// The labels of the root segment.
fn root_labels(m: &HostModel, rec: &Recording) -> Vec<String> {
    let root = m.segments.iter().position(|s| s.parent.is_none()).unwrap();
    m.members(root as u16)
        .map(|i| rec.labels[i as usize].clone())
        .collect()
}

/// The tree's edges as unordered pairs of segment ids.
fn edges(m: &HostModel) -> BTreeSet<(u16, u16)> {
    m.segments
        .iter()
        .enumerate()
        .filter_map(|(c, s)| s.parent.map(|p| (p.min(c as u16), p.max(c as u16))))
        .collect()
}

#[test]
fn the_tree_hangs_from_its_hub_the_top_or_the_named_marker() {
    for rig in [RigKind::Human, RigKind::Quadruped] {
        let (rec, truth) = generate(&SynthOptions {
            rig,
            frames: 3000,
            ..SynthOptions::default()
        });
        let p = Params {
            convention_up: rec.convention_up,
            ..Params::default()
        };
        let hub = model(&rec, &p);
        let trunk: Vec<&String> = truth.segments["thorax"]
            .iter()
            .chain(&truth.segments["pelvis"])
            .collect();
        // Joint markers (a shoulder's) may ride either side: the truth does not score them.
        let scored = |l: &&String| !truth.ignore.contains(*l);
        let at_hub = root_labels(&hub, &rec);
        assert!(
            at_hub.iter().filter(scored).all(|l| trunk.contains(&l)),
            "hub {at_hub:?}"
        );

        let top = model(
            &rec,
            &Params {
                root: Root::Top,
                ..p
            },
        );
        let at_top = root_labels(&top, &rec);
        assert!(
            at_top
                .iter()
                .filter(scored)
                .all(|l| truth.segments["head"].contains(l)),
            "top {at_top:?}"
        );
        assert_eq!(edges(&top), edges(&hub), "the same edges, hung elsewhere");

        // A pelvis marker named: its segment is the root, whatever `root` says.
        let pelvis = &truth.segments["pelvis"][0];
        let k = rec.labels.iter().position(|l| l == pelvis).unwrap() as u16;
        for root in [Root::Hub, Root::Top] {
            let named = model(
                &rec,
                &Params {
                    root_marker: Some(k),
                    root,
                    ..p
                },
            );
            let at = root_labels(&named, &rec);
            assert!(at.contains(pelvis), "{pelvis} named: root {at:?}");
            assert_eq!(edges(&named).len(), edges(&hub).len());
        }
    }
}
