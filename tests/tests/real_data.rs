//! Every labelled recording in `../shared/data/` (skipped with a notice when absent, failed
//! under CI: `fbm_e2e::shared_data`): it loads,
//! inference completes (or, for the static trial, refuses with the no-motion error), and the
//! ARI against its label map is at least the floor below (the figures in docs/accuracy.md).

/// ARI floors of the default method: the value measured when the floor was set, less
/// [`MARGIN`], so that a regression fails and an improvement is free to raise them. A recording
/// without a floor is reported, not judged.
const FLOORS: [(&str, f64); 7] = [
    ("PiG_Motion-FlatFoot-Full.c3d", 0.623),
    ("SprintMotion.trc", 0.778),
    ("ballet_reduced.trc", 0.759),
    ("Movement_trial.c3d", 0.685),
    ("kinematics_racing_propulsion.c3d", 0.892),
    ("kinematics_tennis_serve.c3d", 0.728),
    ("markers_analogs.c3d", 0.544),
];

/// ARI floors of the default method on the further recordings of other labs scored with the
/// label maps in `docs/truth` (the second table of docs/EVALUATION.md), set as [`FLOORS`] are.
const FURTHER_FLOORS: [(&str, f64); 13] = [
    ("codamotion_gaitwands_20150204.c3d", 0.582),
    ("Gait_with_EMG.c3d", 0.650),
    ("Sample_Jump2.c3d", 0.643),
    ("Walk1.c3d", 0.609),
    ("gait-pig.c3d", 0.750),
    ("2198928.c3d", 0.723),
    ("evart.c3d", 0.595),
    ("sample14.c3d", 0.519),
    ("Vicon_analysis.c3d", 1.000),
    ("analogfpscale03.c3d", 0.470),
    ("Walking_Hybrid_1_1.c3d", 0.947),
    ("vicon_zerowire.c3d", 0.636),
    ("ART-Human_real.c3d", 0.883),
];

/// How far below its measured ARI a recording may fall before the test fails.
const MARGIN: f64 = 0.03;

use fbm::formats::read_recording;
use fbm::infer::pipeline::Mode;
use fbm::infer::settings::Settings;
use fbm::study::accuracy::Prepared;
use fbm::study::truth::{labelled_recordings, read_truth};
use fbm_e2e::{missing, shared_data};
use fbm_nostd::Error;
use std::path::Path;

#[test]
fn labelled_recordings_load_and_infer() {
    let Some(data) = shared_data() else {
        return;
    };
    let files = labelled_recordings(&data);
    assert!(
        !files.is_empty(),
        "no labelled recordings under {}",
        data.display()
    );
    let mut judged = 0;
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
        match prep.score(&Settings::default(), &truth) {
            Ok((s, n)) => {
                let floor = FLOORS
                    .iter()
                    .find(|(f, _)| *f == name)
                    .map(|f| f.1 - MARGIN);
                println!(
                    "{name}: ARI {:.3} (floor {}), edges {}/{}, {n} segments",
                    s.ari,
                    floor.map_or("none yet".into(), |f| format!("{f:.3}")),
                    s.edges_found,
                    s.edges_total
                );
                if let Some(f) = floor {
                    assert!(s.ari >= f, "{name}: ARI {:.3} fell below {f:.3}", s.ari);
                }
                judged += 1;
            }
            Err(e) => {
                let static_trial = name.to_ascii_lowercase().contains("static");
                let no_motion = matches!(e.root(), fbm::error::Error::Core(Error::NoMotion { .. }));
                assert!(static_trial && no_motion, "{name}: {e:#}");
                println!("{name}: refused as expected: {e}");
            }
        }
    }
    assert!(judged > 0, "no labelled motion trial was scored");
}

/// The further recordings of other labs (label maps in `docs/truth`) hold their floors, and
/// every one of them has a floor.
#[test]
fn further_recordings_of_other_labs_hold_their_floors() {
    use fbm::study::truth::kept_label_maps;
    let repo = fbm_e2e::repo();
    let Some(data) = shared_data() else {
        return;
    };
    let truths = repo.join("docs/truth");
    let files = fbm::study::truth::label_maps_under(&truths);
    assert_eq!(
        files.len(),
        FURTHER_FLOORS.len(),
        "a label map without a floor"
    );
    let maps = kept_label_maps(&truths, &data);
    let absent: Vec<String> = files
        .iter()
        .filter(|t| maps.iter().all(|(_, m)| m != *t))
        .map(|t| {
            let rel = t.strip_prefix(&truths).unwrap().to_string_lossy();
            let rel = rel.strip_suffix(".truth.json").unwrap_or(&rel).to_string();
            data.join(rel).display().to_string()
        })
        .collect();
    if !absent.is_empty() {
        missing(&format!(
            "{} of {} further recordings not found ({}); the others are scored",
            absent.len(),
            files.len(),
            absent.join(", ")
        ));
    }
    for (rec_path, truth_path) in maps {
        let name = rec_path.file_name().unwrap().to_string_lossy().to_string();
        let floor = FURTHER_FLOORS
            .iter()
            .find(|(f, _)| *f == name)
            .unwrap_or_else(|| panic!("{name} has no floor"))
            .1
            - MARGIN;
        let rec = read_recording(&rec_path).unwrap_or_else(|e| panic!("{e:#}"));
        let truth = read_truth(&truth_path).unwrap();
        let (s, n) = Prepared::new(rec, Mode::Exact)
            .unwrap()
            .score(&Settings::default(), &truth)
            .unwrap_or_else(|e| panic!("{name}: {e:#}"));
        println!(
            "{name}: ARI {:.3} (floor {floor:.3}), edges {}/{}, {n} segments",
            s.ari, s.edges_found, s.edges_total
        );
        assert!(
            s.ari >= floor,
            "{name}: ARI {:.3} fell below {floor:.3}",
            s.ari
        );
    }
}

/// Labels, frame count and missing-sample mask of every real C3D recording of the data folder
/// against an independent byte-level decode (tests/tests/c3d_real.py); skipped with a notice
/// without the data or Python (failed under CI, which has both). The C3D.ORG conformance suite (`c3d.org-samples/`, analog-only
/// and exotic files among them) is not this test's: it is checked file by file elsewhere.
#[test]
fn real_c3d_files_match_an_independent_decode() {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/c3d_real.py");
    let Some(data) = shared_data() else {
        return;
    };
    let python = std::process::Command::new("python3")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !python {
        missing("python3 unavailable; the independent C3D decode needs it");
        return;
    }
    let files: Vec<_> = fbm::study::batch::recordings(&data)
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "c3d"))
        .filter(|p| !p.starts_with(data.join("c3d.org-samples")))
        .collect();
    assert!(!files.is_empty());
    for path in files {
        let out = std::process::Command::new("python3")
            .arg(&script)
            .arg(&path)
            .output()
            .expect("python3 runs");
        assert!(
            out.status.success(),
            "{}: {}",
            script.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let rec = read_recording(&path).unwrap();
        let name = path.display();
        assert_eq!(
            rec.frames() as u64,
            v["frames"].as_u64().unwrap(),
            "{name}: frames"
        );
        let all: Vec<&str> = v["labels"]
            .as_array()
            .unwrap()
            .iter()
            .map(|l| l.as_str().unwrap())
            .collect();
        assert_eq!(
            rec.markers() + rec.dropped.len(),
            all.len(),
            "{name}: kept + dropped = header points"
        );
        let missing = v["missing"].as_array().unwrap();
        for (k, label) in rec.labels.iter().enumerate() {
            let col = all
                .iter()
                .position(|l| l == label)
                .unwrap_or_else(|| panic!("{name}: {label} not in the file"));
            for (f, row) in missing.iter().enumerate() {
                let independent = row[col].as_i64() == Some(1);
                assert_eq!(
                    rec.frame(f)[k].is_none(),
                    independent,
                    "{name}: {label} frame {f}"
                );
            }
        }
        println!(
            "{name}: {} markers, {} frames, mask identical to the independent decode",
            rec.markers(),
            rec.frames()
        );
    }
}

/// The default beats the paper and every peer on the mean ARI of the labelled motion trials
/// (docs/EVALUATION.md has the whole table).
#[test]
fn the_default_beats_the_paper_and_the_peers_on_the_mean() {
    use fbm::infer::method::Method;
    use fbm::study::suite::run;
    let Some(data) = shared_data() else {
        return;
    };
    let trials: Vec<_> = labelled_recordings(&data)
        .into_iter()
        .filter(|(p, _)| !p.to_string_lossy().to_ascii_lowercase().contains("static"))
        .map(|(p, t)| (read_recording(&p).unwrap(), read_truth(&t).unwrap()))
        .collect();
    let mean =
        |m: Method| trials.iter().map(|(r, t)| run(m, r, t).ari).sum::<f64>() / trials.len() as f64;
    let fbm = mean(Method::Fbm);
    for other in Method::ALL.into_iter().filter(|&m| m != Method::Fbm) {
        let o = mean(other);
        println!("{}: mean ARI {o:.3} (fbm {fbm:.3})", other.name());
        assert!(fbm > o, "{} {o:.3} >= fbm {fbm:.3}", other.name());
    }
}

/// Streaming segments equal exact ones on every labelled motion trial, the further recordings
/// of `docs/truth` among them (the default method).
#[test]
fn streaming_segments_equal_exact_ones_on_real_trials() {
    let Some(data) = shared_data() else {
        return;
    };
    let further = fbm::study::truth::kept_label_maps(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/truth"),
        &data,
    );
    for (path, _) in labelled_recordings(&data).into_iter().chain(further) {
        if path
            .to_string_lossy()
            .to_ascii_lowercase()
            .contains("static")
        {
            continue;
        }
        let rec = read_recording(&path).unwrap();
        let s = Settings::default();
        let exact = Prepared::new(rec.clone(), Mode::Exact)
            .unwrap()
            .model(&s)
            .unwrap();
        let streaming = Prepared::new(rec, Mode::Streaming)
            .unwrap()
            .model(&s)
            .unwrap();
        assert_eq!(
            exact.segment_of[..exact.markers],
            streaming.segment_of[..streaming.markers],
            "{}",
            path.display()
        );
        println!(
            "{}: {} segments in both modes",
            path.display(),
            exact.segments.len()
        );
    }
}

/// `--up auto` on every shared recording (measured by hand from head-above-feet, see
/// docs/design-changes.md): the file's POINT:Y_SCREEN where it has one and the floor does
/// not clearly turn the body over the whole recording, the convention where
/// the floor rule has no clear floor, and the floor where the format's convention is wrong
/// (the sprint TRC is Z-up, its Y is lateral; its starting blocks, the steadiest extreme of
/// all, are a motionless object, not a floor).
#[test]
fn auto_up_is_right_on_every_shared_recording() {
    let Some(data) = shared_data() else {
        return;
    };
    let cases = [
        (
            "Biomechanical-ToolKit-BTKData/PiG_Motion-FlatFoot-Full.c3d",
            "+z",
            "Y_SCREEN",
        ),
        (
            "Biomechanical-ToolKit-BTKData/SprintMotion.trc",
            "+z",
            "the floor",
        ),
        (
            "Biomechanical-ToolKit-BTKData/ballet_reduced.trc",
            "+y",
            "convention",
        ),
        ("cadop-pyCGM/Movement_trial.c3d", "+z", "Y_SCREEN"),
        (
            "kineticstoolkit/kinematics_racing_propulsion.c3d",
            "+z",
            "convention",
        ),
        (
            "kineticstoolkit/kinematics_tennis_serve.c3d",
            "+z",
            "convention",
        ),
        ("pyomeca-pyomeca/markers_analogs.c3d", "+z", "Y_SCREEN"),
        // Declares +Z for a dancer standing along +X on a floor steady to 5 mm (the lowest
        // marker changes 20 times): the floor overrides it.
        (
            "c3d.org-samples/sample_13/Dance.c3d",
            "+x",
            "POINT:Y_SCREEN (+z) was overridden",
        ),
        // Declares +Y (POINT:Y_SCREEN) for a subject standing along +Z.
        (
            "c3d.org-samples/sample_37/ART-Human_real.c3d",
            "+z",
            "Y_SCREEN (+y) was set aside",
        ),
    ];
    for (file, up, why) in cases {
        let rec = read_recording(&data.join(file)).unwrap();
        let p = Settings::default().params(&rec).unwrap();
        let out = fbm::infer::pipeline::infer(&rec, &p, Mode::Exact).unwrap();
        let doc = fbm::infer::document::segments_json(&out.model, &rec, file, &p, Mode::Exact);
        assert_eq!(doc.axis.up, up, "{file}: {}", doc.axis.up_source);
        // "Y_SCREEN" alone means taken as given (not a note that set it aside).
        let ok = if why == "Y_SCREEN" {
            doc.axis.up_source == "the file's POINT:Y_SCREEN"
        } else {
            doc.axis.up_source.contains(why)
        };
        assert!(ok, "{file}: {}", doc.axis.up_source);
    }
}
