//! The trees of every labelled recording (the shared trials and the further recordings of
//! other labs that `docs/truth` labels; skipped with a notice when absent, failed under CI),
//! exact and streaming: the share of true edges found holds its floor, and no edge crosses a
//! branching segment (a limb hung from another limb, or from the other side's shoulder or
//! hip: `fbm::study::eval::Score::crossings`) beyond the few listed below, each with why.

use fbm::formats::read_recording;
use fbm::infer::pipeline::Mode;
use fbm::infer::settings::Settings;
use fbm::study::accuracy::Prepared;
use fbm::study::truth::{kept_label_maps, labelled_recordings, read_truth};
use fbm_e2e::shared_data;

/// True edges found over every labelled motion recording, measured when the tree by function
/// came (160 of 214; the tree by ranges found 150), less a margin of two edges.
const EDGES_FLOOR: usize = 158;

/// The crossing edges left (recording, child, parent), all on recordings whose segments or
/// motion cannot tell the two apart: the pelvis and the thorax barely move apart in a walk,
/// so a thigh's two markers fit a centre in either frame (Vicon_analysis, vicon_zerowire); a
/// head and a right upper arm that the segments confuse (PronetoRun01, a prone start).
const KNOWN: [(&str, &str, &str); 4] = [
    ("PronetoRun01.c3d", "humerus_r", "head"),
    ("Vicon_analysis.c3d", "r_thigh", "thorax"),
    ("vicon_zerowire.c3d", "l_upperarm", "r_upperarm"),
    ("vicon_zerowire.c3d", "l_thigh", "thorax"),
];

#[test]
fn trees_find_their_edges_and_cross_no_branching_segment() {
    let Some(data) = shared_data() else {
        return;
    };
    let repo = fbm_e2e::repo();
    let further = kept_label_maps(&repo.join("docs/truth"), &data);
    let all: Vec<_> = labelled_recordings(&data)
        .into_iter()
        .chain(further)
        .collect();
    for mode in [Mode::Exact, Mode::Streaming] {
        let (mut found, mut total, mut crossings) = (0, 0, Vec::new());
        for (path, truth) in &all {
            let name = path.file_name().unwrap().to_string_lossy().to_string();
            if name.to_ascii_lowercase().contains("static") {
                continue;
            }
            let rec = read_recording(path).unwrap_or_else(|e| panic!("{e:#}"));
            let truth = read_truth(truth).unwrap();
            let settings = Settings {
                mode,
                ..Settings::default()
            };
            let (s, _) = Prepared::new(rec, mode)
                .unwrap()
                .score(&settings, &truth)
                .unwrap_or_else(|e| panic!("{name}: {e:#}"));
            println!(
                "{mode:?} {name}: edges {}/{}, crossing {:?}",
                s.edges_found, s.edges_total, s.crossings
            );
            found += s.edges_found;
            total += s.edges_total;
            for (c, p) in s.crossings {
                crossings.push((name.clone(), c, p));
            }
        }
        println!(
            "{mode:?}: {found}/{total} edges, {} crossing",
            crossings.len()
        );
        assert!(
            found >= EDGES_FLOOR,
            "{mode:?}: {found}/{total} true edges, below the floor of {EDGES_FLOOR}"
        );
        let new: Vec<_> = crossings
            .iter()
            .filter(|(f, c, p)| !KNOWN.contains(&(f.as_str(), c.as_str(), p.as_str())))
            .collect();
        assert!(
            new.is_empty(),
            "{mode:?}: edges across a branching segment: {new:?}"
        );
    }
}
