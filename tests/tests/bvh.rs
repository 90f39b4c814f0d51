//! The BVH of every labelled recording (the shared trials and the further recordings that
//! `docs/truth` labels; skipped with a notice when absent, failed under CI): rooted at the
//! model's root, its forward kinematics near the joint TRC it was made with. The table of
//! `docs/applications.md` ("The BVH on the labelled recordings").

use fbm::study::joints::bvh_on;
use fbm::study::truth::{kept_label_maps, labelled_recordings, read_truth};
use fbm_e2e::shared_data;

#[test]
fn bvh_forward_kinematics_follow_the_joint_trajectories() {
    let Some(data) = shared_data() else {
        return;
    };
    let further = kept_label_maps(&fbm_e2e::repo().join("docs/truth"), &data);
    let mut fks = Vec::new();
    for (path, truth) in labelled_recordings(&data).into_iter().chain(further) {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if name.to_ascii_lowercase().contains("static") {
            continue;
        }
        let row = bvh_on(&path, &read_truth(&truth).unwrap()).unwrap_or_else(|e| panic!("{e:#}"));
        println!(
            "{name}: root {} fk {:.2} mm {:?}",
            row.root, row.fk, row.pairs
        );
        assert!(
            row.root_kept,
            "{name}: the BVH is not rooted at the model's root"
        );
        // Measured when the bones were aimed at their joints: 9.6 mm at worst (vicon_zerowire;
        // 554 mm on gait-pig before, from a steady reference pose pieced from several frames).
        assert!(
            row.fk <= 10.0,
            "{name}: forward kinematics {:.1} mm from the joints",
            row.fk
        );
        fks.push(row.fk);
    }
    assert!(fks.len() >= 22, "{} recordings", fks.len());
    fks.sort_by(f64::total_cmp);
    let median = fks[fks.len() / 2];
    assert!(
        median <= 5.0,
        "median forward kinematics {median:.1} mm, 4.1 when measured"
    );
}
