//! What a lab engineer reads when something is off: the cause named, the place named, no
//! silent damage (issue 11's list, each with the message it must now give).

mod common;
use common::{fbm, fixture, shared_data, tmp};
use std::path::Path;

fn stderr_of(args: &[&str]) -> String {
    let r = fbm(args);
    assert!(!r.status.success(), "{args:?} succeeded");
    let e = String::from_utf8_lossy(&r.stderr).to_string();
    assert!(!e.contains("panicked"), "{e}");
    e
}

#[test]
fn a_selection_that_leaves_nothing_says_so() {
    let f = fixture("human.trc");
    let e = stderr_of(&["infer", f.to_str().unwrap(), "--markers", "NOPE*"]);
    assert!(e.contains("no marker is left by --markers NOPE*"), "{e}");
    assert!(e.contains("LASI"), "the labels are shown: {e}");
    let e = stderr_of(&["infer", f.to_str().unwrap(), "--frames", "1..5"]);
    assert!(
        e.contains("5 frames are too few: inference needs at least 16"),
        "{e}"
    );
}

const TRC_HEAD: &str = "PathFileType\t4\t(X/Y/Z)\tt.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n100\t100\t100\t3\tmm\t100\t1\t100\nFrame#\tTime\tA\t\t\tB\t\t\tC\t\t\n\t\tX1\tY1\tZ1\tX2\tY2\tZ2\tX3\tY3\tZ3\n\n";

/// A 3-marker TRC of `frames` rows declaring 100, with `12.3abc` at frame 2's B.x.
fn damaged_trc(frames: usize) -> std::path::PathBuf {
    let mut s = String::from(TRC_HEAD);
    for f in 1..=frames {
        let t = f as f32 * 0.01;
        let bx = if f == 2 {
            "12.3abc".to_string()
        } else {
            format!("{}", 100.0 + t)
        };
        s += &format!(
            "{f}\t{t}\t{}\t0\t0\t{bx}\t0\t0\t0\t{}\t0\n",
            10.0 * t,
            50.0 + t
        );
    }
    let p = tmp(&format!("damaged{frames}.trc"));
    std::fs::write(&p, s).unwrap();
    p
}

#[test]
fn damaged_trc_cells_and_short_files_are_counted_and_placed() {
    let p = damaged_trc(55);
    let r = fbm(&["info", p.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&r.stdout);
    assert!(r.status.success());
    assert!(
        out.contains("1 coordinate is not a number and was read as missing; the first is `12.3abc` at line 8, column 6"),
        "{out}"
    );
    assert!(
        out.contains("declares 100 frames (NumFrames) but 55 rows follow"),
        "{out}"
    );
    let e = stderr_of(&["info", p.to_str().unwrap(), "--strict"]);
    assert!(e.contains("12.3abc") && e.contains("--strict"), "{e}");
}

#[test]
fn damaged_csv_cells_are_counted_and_placed() {
    let p = tmp("damaged.csv");
    let mut s = String::from("frame,time,A_x,A_y,A_z\n");
    for f in 1..=20 {
        let x = if f == 4 {
            "x".to_string()
        } else {
            f.to_string()
        };
        s += &format!("{f},{},{x},0,0\n", f as f32 / 100.0);
    }
    std::fs::write(&p, s).unwrap();
    let r = fbm(&["info", p.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&r.stdout);
    assert!(
        out.contains("the first is `x` at data row 4, column 3"),
        "{out}"
    );
    let e = stderr_of(&["info", p.to_str().unwrap(), "--strict"]);
    assert!(e.contains("`x`"), "{e}");
}

#[test]
fn the_model_carries_the_reader_warnings() {
    let p = damaged_trc(400);
    let json = tmp("damaged.model.json");
    let r = fbm(&["infer", p.to_str().unwrap(), "-o", json.to_str().unwrap()]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let m: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let warnings: Vec<&str> = m["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("`12.3abc` at line 8, column 6")),
        "{warnings:?}"
    );
}

#[test]
fn eval_refuses_a_truth_of_another_recording() {
    let e = stderr_of(&[
        "eval",
        fixture("arm.trc").to_str().unwrap(),
        "--truth",
        fixture("human.truth.json").to_str().unwrap(),
    ]);
    assert!(e.contains("none of the truth's labels"), "{e}");
}

#[test]
fn batch_fails_loudly_and_keeps_failed_cells_empty() {
    let dir = tmp("batch-in");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(fixture("arm.trc"), dir.join("arm.trc")).unwrap();
    std::fs::copy(damaged_trc(5), dir.join("short.trc")).unwrap();
    let (csv, models) = (tmp("batch.csv"), tmp("batch-models"));
    let r = fbm(&[
        "batch",
        dir.to_str().unwrap(),
        "-o",
        csv.to_str().unwrap(),
        "--models",
        models.to_str().unwrap(),
    ]);
    assert!(!r.status.success(), "a failed file must fail the run");
    assert!(String::from_utf8_lossy(&r.stderr).contains("1 of 2 recordings failed"));
    let text = std::fs::read_to_string(&csv).unwrap();
    let short = text.lines().find(|l| l.starts_with("short.trc")).unwrap();
    assert!(short.starts_with("short.trc,,,,,,,,,,,"), "{short}");
    assert!(short.contains("too few"), "{short}");
    assert!(models.join("arm.trc.model.json").exists());
}

/// The C3D.ORG sample suite (skipped with a notice when absent, failed under CI), as a user sees it: frame
/// counts where the first frame is not 1, analog-only files named as such (every file is
/// checked in `c3d_suite.rs`).
#[test]
fn c3d_org_samples_that_were_misread() {
    let Some(s) = shared_data("c3d.org-samples") else {
        return;
    };
    let info = |f: &str| {
        let r = fbm(&["info", s.join(f).to_str().unwrap()]);
        (
            r.status.success(),
            String::from_utf8_lossy(&r.stdout).to_string() + &String::from_utf8_lossy(&r.stderr),
        )
    };
    // Header first/last frames 2..499 and 2..514 (read with Python from bytes 6–9).
    for (f, want) in [
        (
            "sample_13/Dance1.c3d",
            "498 frames (numbered 2–499 by the file;",
        ),
        (
            "sample_13/golfswing1.c3d",
            "513 frames (numbered 2–514 by the file;",
        ),
        ("sample_13/Dance.c3d", "499 frames at"),
    ] {
        let (ok, text) = info(f);
        assert!(ok && text.contains(want), "{f}: {text}");
    }
    let (ok, text) = info("sample_00/Cometa_Systems/EMG_Data_Cometa.c3d");
    assert!(!ok && text.contains("holds no marker data"), "{text}");
}

#[test]
fn documents_can_go_to_stdout_for_a_pipeline() {
    let f = fixture("arm.trc");
    // -o -: stdout holds only the model, the tree goes to stderr.
    let r = fbm(&["infer", f.to_str().unwrap(), "-o", "-"]);
    assert!(r.status.success());
    let m: serde_json::Value = serde_json::from_slice(&r.stdout).expect("stdout is the JSON");
    assert_eq!(m["format"], "fbm-model/1");
    assert!(String::from_utf8_lossy(&r.stderr).contains("4 segments"));
    assert!(!Path::new("-").exists(), "no file called `-`");
    // eval --format json: the scores alone.
    let r = fbm(&[
        "eval",
        f.to_str().unwrap(),
        "--truth",
        fixture("arm.truth.json").to_str().unwrap(),
        "--format",
        "json",
    ]);
    let s: serde_json::Value = serde_json::from_slice(&r.stdout).expect("stdout is the JSON");
    assert_eq!(
        (s["ari"].as_f64(), s["edges_found"].as_u64()),
        (Some(1.0), Some(3))
    );
}

#[test]
fn format_json_puts_only_the_document_on_stdout() {
    let f = fixture("arm.trc");
    let file = tmp("arm.model.json");
    let r = fbm(&[
        "infer",
        f.to_str().unwrap(),
        "--format",
        "json",
        "-o",
        file.to_str().unwrap(),
    ]);
    assert!(r.status.success());
    assert_eq!(
        r.stdout,
        std::fs::read(&file).unwrap(),
        "stdout is the model -o wrote"
    );
    assert!(
        String::from_utf8_lossy(&r.stderr).contains("4 segments"),
        "the tree on stderr"
    );
    let golden = fixture("arm.trc.exact.json");
    let r = fbm(&[
        "check",
        f.to_str().unwrap(),
        "--expected",
        golden.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!(r.status.success());
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).expect("stdout is JSON");
    assert_eq!(
        (
            v["matches"].as_bool(),
            v["differences"].as_array().map(Vec::len)
        ),
        (Some(true), Some(0))
    );
    let other = fixture("human.trc.exact.json");
    let r = fbm(&[
        "check",
        f.to_str().unwrap(),
        "--expected",
        other.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!(!r.status.success(), "a difference still fails the run");
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).expect("stdout is JSON");
    assert_eq!(v["matches"].as_bool(), Some(false));
    let dir = tmp("batch-json");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(&f, dir.join("arm.trc")).unwrap();
    let csv = tmp("batch-json.csv");
    let r = fbm(&[
        "batch",
        dir.to_str().unwrap(),
        "-o",
        csv.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!(r.status.success());
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).expect("stdout is JSON");
    assert_eq!(
        (v[0]["file"].as_str(), v[0]["segments"].as_u64()),
        (Some("arm.trc"), Some(4))
    );
}

#[test]
fn check_compares_within_a_tolerance_and_names_no_developer_script() {
    let f = fixture("arm.trc");
    let golden = fixture("arm.trc.exact.json");
    let mut m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&golden).unwrap()).unwrap();
    let t = m["thresholds"]["range_e"].as_f64().unwrap();
    m["thresholds"]["range_e"] = serde_json::json!(t * 1.0001);
    let edited = tmp("arm.tolerance.json");
    std::fs::write(&edited, serde_json::to_vec_pretty(&m).unwrap()).unwrap();
    let args = [
        "check",
        f.to_str().unwrap(),
        "--expected",
        edited.to_str().unwrap(),
    ];
    let e = stderr_of(&args);
    assert!(
        e.contains(".thresholds.range_e") && !e.contains("regenerate.sh"),
        "{e}"
    );
    let mut loose = args.to_vec();
    loose.extend(["--tolerance", "1e-3"]);
    assert!(fbm(&loose).status.success());
}

#[test]
fn flags_mean_the_same_everywhere() {
    // budget counts with --count (--markers elsewhere takes label patterns), within reason.
    assert!(fbm(&["budget", "--count", "53"]).status.success());
    for bad in ["0", "2", "100000"] {
        assert!(!fbm(&["budget", "--count", bad]).status.success(), "{bad}");
    }
    // replay and stream always stream: --streaming there is a mistake, said so.
    let f = fixture("arm.trc");
    let e = stderr_of(&["replay", f.to_str().unwrap(), "--streaming"]);
    assert!(e.contains("--streaming is what replay always does"), "{e}");
    // synth writes each format's convention unless told: C3D is Z-up.
    let c3d = tmp("synth-up.c3d");
    let r = fbm(&[
        "synth",
        "--rig",
        "arm",
        "--frames",
        "50",
        "-o",
        c3d.to_str().unwrap(),
    ]);
    assert!(r.status.success());
    let info = fbm(&["info", c3d.to_str().unwrap(), "--format", "json"]);
    let i: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
    assert_eq!(i["convention_up"], "+z");
    // demo takes -o like every other command.
    let help = fbm(&["demo", "--help"]);
    assert!(String::from_utf8_lossy(&help.stdout).contains("-o, --output"));
}

#[test]
fn excluded_channels_are_summarised_by_reason() {
    let Some(f) = shared_data("cadop-pyCGM/Movement_trial.c3d") else {
        return;
    };
    let text = String::from_utf8_lossy(&fbm(&["info", f.to_str().unwrap()]).stdout).to_string();
    assert!(
        text.contains("excluded: 42 channels, an unlabelled channel: *"),
        "{text}"
    );
    assert!(
        text.lines().filter(|l| l.contains("excluded:")).count() <= 4,
        "{text}"
    );
    let all = String::from_utf8_lossy(&fbm(&["info", f.to_str().unwrap(), "--verbose"]).stdout)
        .to_string();
    assert!(all.lines().filter(|l| l.contains("excluded:")).count() >= 150);
}

#[test]
fn batch_takes_the_selection_flags_for_every_file() {
    let dir = tmp("batch-select");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(fixture("arm.trc"), dir.join("arm.trc")).unwrap();
    let csv = tmp("batch-select.csv");
    let r = fbm(&[
        "batch",
        dir.to_str().unwrap(),
        "-o",
        csv.to_str().unwrap(),
        "--frames",
        "1..300",
        "--exclude",
        "HD*",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    // 13 markers less the 3 hand ones, 300 frames.
    assert!(
        text.lines().nth(1).unwrap().starts_with("arm.trc,10,300,"),
        "{text}"
    );
}

#[test]
fn a_failed_run_leaves_existing_outputs_as_they_were() {
    let f = fixture("human.trc");
    // Inference fails: the model file from before is untouched, and no temporary is left.
    let out = tmp("kept.model.json");
    std::fs::write(&out, "previous").unwrap();
    let e = stderr_of(&[
        "infer",
        f.to_str().unwrap(),
        "--frames",
        "1..5",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(e.contains("too few"));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "previous");
    // Writing fails (the output's folder is a file): an error naming it, nothing written.
    let blocker = tmp("not-a-folder");
    std::fs::write(&blocker, "x").unwrap();
    let target = blocker.join("model.json");
    let e = stderr_of(&["infer", f.to_str().unwrap(), "-o", target.to_str().unwrap()]);
    assert!(e.contains("not-a-folder"), "{e}");
    assert_eq!(std::fs::read_to_string(&blocker).unwrap(), "x");
    let dir = out.parent().unwrap();
    let leftovers = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .count();
    assert_eq!(
        leftovers,
        0,
        "a temporary file was left in {}",
        dir.display()
    );
}

// Issue 26: what a new user tripped over.

#[test]
fn a_folder_or_an_empty_file_is_named_as_such() {
    let dir = tmp("a-folder");
    std::fs::create_dir_all(&dir).unwrap();
    let d = format!("{}/", dir.display());
    let e = stderr_of(&["info", &d]);
    assert!(
        e.contains("is a folder, not a recording") && e.contains("fbm batch"),
        "{e}"
    );
    for ext in ["c3d", "trc", "csv"] {
        let p = tmp(&format!("empty.{ext}"));
        std::fs::write(&p, b"").unwrap();
        for cmd in ["info", "infer", "replay"] {
            let e = stderr_of(&[cmd, p.to_str().unwrap()]);
            assert!(
                e.contains(&format!("empty.{ext}: empty file")),
                "{cmd}: {e}"
            );
            assert!(!e.contains("byte 2"), "{e}");
        }
    }
}

#[test]
fn pooled_figures_do_not_replace_a_recordings_own_and_pooled_models_can_be_checked() {
    let (a, b) = (fixture("arm.trc"), tmp("arm-copy.trc"));
    std::fs::copy(&a, &b).unwrap();
    let (a, b) = (a.to_str().unwrap(), b.to_str().unwrap());
    let dir = tmp("pooled-plots");
    let d = dir.to_str().unwrap();
    assert!(fbm(&["plot", a, "-o", d, "-q"]).status.success());
    let own = std::fs::read(dir.join("arm.trc.matrices.svg")).unwrap();
    let r = fbm(&["plot", a, b, "-o", d, "-q"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(dir.join("arm.trc+arm-copy.trc.matrices.svg").exists());
    assert!(dir.join("arm.trc+arm-copy.trc.classes.svg").exists());
    assert_eq!(
        std::fs::read(dir.join("arm.trc.matrices.svg")).unwrap(),
        own
    );
    let help = String::from_utf8_lossy(&fbm(&["plot", "--help"]).stdout).to_string();
    assert!(help.contains("joined by `+`"), "{help}");
    // check takes the files infer pooled, pooled the same way.
    let model = tmp("arm-pooled.model.json");
    let m = model.to_str().unwrap();
    assert!(fbm(&["infer", a, b, "-o", m, "-q"]).status.success());
    let r = fbm(&["check", a, b, "--expected", m]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(String::from_utf8_lossy(&r.stdout).contains("matches"));
    let e = stderr_of(&["check", a, "--expected", m]);
    assert!(
        e.contains("differs"),
        "one file is not the pooled model: {e}"
    );
}

/// arm.trc with its frames numbered from 1001 (as a trimmed export is).
fn renumbered_arm() -> std::path::PathBuf {
    let text = std::fs::read_to_string(fixture("arm.trc")).unwrap();
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        match line.split_once('\t') {
            Some((n, rest)) if i >= 5 && n.parse::<u32>().is_ok() => {
                out += &format!("{}\t{rest}\n", n.parse::<u32>().unwrap() + 1000);
            }
            _ => out += &format!("{line}\n"),
        }
    }
    let p = tmp("arm-from-1001.trc");
    std::fs::write(&p, out).unwrap();
    p
}

#[test]
fn frames_take_the_count_or_the_files_own_numbers_and_say_which() {
    let p = renumbered_arm();
    let f = p.to_str().unwrap();
    let info = |extra: &[&str]| {
        let mut a = vec!["info", f];
        a.extend_from_slice(extra);
        let r = fbm(&a);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        String::from_utf8_lossy(&r.stdout)
            .lines()
            .next()
            .unwrap()
            .to_string()
    };
    let all = info(&[]);
    assert!(all.contains("600 frames (numbered 1001–1600 by the file; --frames A..B counts from 1, --frames @A..B takes these numbers)"), "{all}");
    // The same 100 frames, counted or numbered.
    let counted = info(&["--frames", "101..200"]);
    assert!(
        counted.contains("100 frames (numbered 1101–1200"),
        "{counted}"
    );
    assert_eq!(info(&["--frames", "@1101..1200"]), counted);
    // A range out of the file names both numberings.
    let e = stderr_of(&["info", f, "--frames", "1101..1200"]);
    assert!(
        e.contains(
            "has 600 frames (counted from 1; the file numbers them 1001–1600: give --frames @A..B"
        ),
        "{e}"
    );
    let e = stderr_of(&["info", f, "--frames", "@101..200"]);
    assert!(
        e.contains("numbers its frames 1001–1600") && e.contains("without @"),
        "{e}"
    );
    let help = String::from_utf8_lossy(&fbm(&["infer", "--help"]).stdout).to_string();
    assert!(
        help.contains("@A..B takes the file's own frame numbers"),
        "{help}"
    );
}

#[test]
fn flags_a_command_lists_work_and_dash_is_stdout_everywhere() {
    // replay and stream always stream: --streaming is not offered (and said so if given).
    for cmd in ["replay", "stream"] {
        let help = String::from_utf8_lossy(&fbm(&[cmd, "--help"]).stdout).to_string();
        assert!(!help.contains("--streaming "), "{cmd}: {help}");
    }
    let f = fixture("arm.trc");
    let f = f.to_str().unwrap();
    let out = |args: &[&str]| {
        let r = fbm(args);
        assert!(
            r.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        (r.stdout, String::from_utf8_lossy(&r.stderr).to_string())
    };
    // skeleton --format json: the joint list on stdout, the table on stderr.
    let (o, e) = out(&["skeleton", f, "--format", "json", "-q"]);
    let v: serde_json::Value = serde_json::from_slice(&o).expect("stdout is the JSON");
    assert_eq!(v["format"], "fbm-skeleton/1");
    assert!(e.contains("3 joints"), "{e}");
    // --bvh -, --trc -: the file on stdout, nothing named `-`.
    let (o, e) = out(&["skeleton", f, "--bvh", "-", "-q"]);
    assert!(o.starts_with(b"HIERARCHY") && e.contains("3 joints"), "{e}");
    let (o, _) = out(&["skeleton", f, "--trc", "-", "-q"]);
    assert!(o.starts_with(b"PathFileType"));
    // smooth -o -: the smoothed recording as TRC on stdout, the table on stderr.
    let (o, e) = out(&["smooth", f, "-o", "-", "-q"]);
    assert!(
        o.starts_with(b"PathFileType") && e.contains("low-pass"),
        "{e}"
    );
    let back = tmp("smoothed-from-stdout.trc");
    std::fs::write(&back, &o).unwrap();
    let (i, _) = out(&["info", back.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&i).contains("600 frames"));
    assert!(!Path::new("-").exists(), "no file called `-`");
    let e = stderr_of(&["skeleton", f, "--bvh", "-", "-o", "-"]);
    assert!(e.contains("only one of"), "{e}");
    // batch -o -: the summary CSV on stdout.
    let dir = tmp("batch-stdout");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(fixture("arm.trc"), dir.join("arm.trc")).unwrap();
    let (o, e) = out(&["batch", dir.to_str().unwrap(), "-o", "-"]);
    assert!(String::from_utf8_lossy(&o)
        .lines()
        .nth(1)
        .unwrap()
        .starts_with("arm.trc,13,600,"));
    assert!(e.contains("summary on stdout"), "{e}");
}

#[test]
fn stream_names_both_devices_and_checks_the_firmware_image_first() {
    let f = fixture("arm.trc");
    let f = f.to_str().unwrap();
    let e = stderr_of(&["stream", f]);
    assert!(e.contains("--qemu") && e.contains("--port"), "{e}");
    // Not an image, or not a whole one: refused by name before QEMU starts.
    let text = tmp("hostname");
    std::fs::write(&text, "builder\n").unwrap();
    let e = stderr_of(&["stream", f, "--qemu", "--firmware", text.to_str().unwrap()]);
    assert!(e.contains("hostname: not an ELF firmware image"), "{e}");
    assert!(!e.contains("Connection reset"), "{e}");
    let elf = std::fs::read("/proc/self/exe").unwrap();
    let cut = tmp("cut.elf");
    std::fs::write(&cut, &elf[..4096.min(elf.len())]).unwrap();
    let e = stderr_of(&["stream", f, "--qemu", "--firmware", cut.to_str().unwrap()]);
    assert!(e.contains("cut.elf: an ELF for another machine"), "{e}");
}

#[test]
fn a_pattern_that_matches_no_marker_is_named() {
    let f = fixture("human.trc");
    let f = f.to_str().unwrap();
    let model = tmp("human-nope.model.json");
    let r = fbm(&[
        "infer",
        f,
        "--markers",
        "R*,NOPE,L*",
        "--exclude",
        "XX?",
        "-o",
        model.to_str().unwrap(),
        "-q",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let tree = String::from_utf8_lossy(&r.stdout);
    assert!(
        tree.contains("human.trc: --markers `NOPE`: matches no marker of this recording"),
        "{tree}"
    );
    assert!(
        tree.contains("--exclude `XX?`: matches no marker"),
        "{tree}"
    );
    assert!(!tree.contains("`R*`") && !tree.contains("`L*`"), "{tree}");
    let m: serde_json::Value = serde_json::from_slice(&std::fs::read(&model).unwrap()).unwrap();
    let warnings = m["warnings"].to_string();
    assert!(warnings.contains("`NOPE`"), "{warnings}");
    // The streamed C3D reader says the same.
    let c = fixture("quadruped.c3d");
    let r = fbm(&["replay", c.to_str().unwrap(), "--markers", "NOPE,*", "-q"]);
    assert!(String::from_utf8_lossy(&r.stdout).contains("--markers `NOPE`: matches no marker"));
    // When no pattern matches anything, nothing is left: refused, as before.
    let e = stderr_of(&["infer", f, "--markers", "NOPE"]);
    assert!(e.contains("no marker is left by --markers NOPE"), "{e}");
}

/// human.trc with `extra` more markers that are never present (empty cells throughout).
fn human_with_absent_markers(extra: usize) -> std::path::PathBuf {
    let text = std::fs::read_to_string(fixture("human.trc")).unwrap();
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        let mut l = line.to_string();
        match i {
            2 => {
                let mut c: Vec<String> = l.split('\t').map(String::from).collect();
                c[3] = (c[3].parse::<usize>().unwrap() + extra).to_string();
                l = c.join("\t");
            }
            3 => (0..extra).for_each(|k| l += &format!("\tNEVER{k}\t\t")),
            4 => (0..extra).for_each(|k| {
                let n = 55 + k;
                l += &format!("\tX{n}\tY{n}\tZ{n}");
            }),
            _ if i >= 6 && !l.is_empty() => l += &"\t".repeat(3 * extra),
            _ => {}
        }
        out += &l;
        out.push('\n');
    }
    let p = tmp("human-absent.trc");
    std::fs::write(&p, out).unwrap();
    p
}

#[test]
fn markers_never_present_are_not_counted_as_filled_in_the_steady_frame() {
    let p = human_with_absent_markers(5);
    let info = fbm(&["info", p.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&info.stdout).contains("NEVER4"));
    let r = fbm(&["infer", p.to_str().unwrap(), "-q"]);
    let tree = String::from_utf8_lossy(&r.stdout);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    // As in the golden model of human.trc: the 5 absent markers are not among them.
    let golden = std::fs::read_to_string(fixture("human.trc.exact.json")).unwrap();
    assert!(golden.contains("2 markers missing in the steady frame were filled"));
    assert!(
        tree.contains("2 markers missing in the steady frame were filled"),
        "{tree}"
    );
    let r = fbm(&["replay", p.to_str().unwrap(), "-q"]);
    let tree = String::from_utf8_lossy(&r.stdout);
    assert!(
        tree.contains("2 markers missing in the steady frame were filled"),
        "{tree}"
    );
}

#[test]
fn a_recording_of_joint_centres_is_recognised_and_said_so() {
    // Joint centres, one point per joint, as a pose estimator writes them: the joint
    // trajectories fbm skeleton writes of a generated human.
    let rec = tmp("keypoint-source.trc");
    let joints = tmp("keypoints.trc");
    let r = fbm(&[
        "synth",
        "--rig",
        "human",
        "--frames",
        "2000",
        "--seed",
        "9",
        "-o",
        rec.to_str().unwrap(),
    ]);
    assert!(r.status.success());
    let r = fbm(&[
        "skeleton",
        rec.to_str().unwrap(),
        "--trc",
        joints.to_str().unwrap(),
        "-q",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let model = tmp("keypoints.model.json");
    let r = fbm(&[
        "infer",
        joints.to_str().unwrap(),
        "-o",
        model.to_str().unwrap(),
        "-q",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let tree = String::from_utf8_lossy(&r.stdout);
    assert!(
        tree.contains("these points look like joint centres"),
        "{tree}"
    );
    assert!(
        tree.contains("not body parts") && tree.contains("three or more on each body part"),
        "{tree}"
    );
    let m: serde_json::Value = serde_json::from_slice(&std::fs::read(&model).unwrap()).unwrap();
    assert!(m["warnings"]
        .to_string()
        .contains("look like joint centres"));
    // The markers they came from, and every fixture, are markers.
    let r = fbm(&["infer", rec.to_str().unwrap(), "-q"]);
    assert!(!String::from_utf8_lossy(&r.stdout).contains("joint centres ("));
    for f in ["human.trc", "arm.trc", "quadruped.c3d"] {
        let golden = std::fs::read_to_string(fixture(&format!("{f}.exact.json"))).unwrap();
        assert!(!golden.contains("look like joint centres"), "{f}");
    }
}
