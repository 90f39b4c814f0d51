//! FBM's joint centres against the Plug-in Gait model's own bone points on the shared
//! Plug-in Gait recordings (skipped with a notice when absent, failed under CI): the table of
//! `docs/applications.md`, held to the medians measured when it was made.

use fbm::study::bones::bone_points;
use fbm::study::truth::{labelled_recordings, read_truth};
use fbm_e2e::shared_data;

#[test]
fn joint_centres_lie_near_plug_in_gaits_bone_points() {
    let Some(data) = shared_data() else {
        return;
    };
    let mut compared = 0;
    let mut medians = Vec::new();
    for (path, truth) in labelled_recordings(&data) {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if name.contains("Static") {
            continue;
        }
        let rows = bone_points(&path, &read_truth(&truth).unwrap()).unwrap();
        for r in &rows {
            println!(
                "{name}: {} ({}): {:?}{}",
                r.joint,
                r.point,
                r.median,
                if r.doubtful { " doubtful" } else { "" }
            );
            if let Ok(d) = r.median {
                compared += 1;
                medians.push(d);
            }
        }
    }
    println!("{compared} joints compared");
    // Measured when the table was made: 6 joints with a centre (hips, knees and ankles of
    // the two files; elbows and wrists have no edge of their own), their median distance
    // 88 mm, far from the 25 mm goal: held, so that it can only get better.
    assert!(compared >= 6, "{compared} joints compared, 6 when measured");
    medians.sort_by(f64::total_cmp);
    let median = medians[medians.len() / 2];
    assert!(
        median <= 95.0,
        "median distance {median:.1} mm, 88 when measured"
    );
}
