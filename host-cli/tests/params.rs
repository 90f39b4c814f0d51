//! Parameters as a user meets them: a model reproduces itself from its own JSON, bad values
//! fail before any file is read, and the parameters reach every command (batch included).

mod common;
use common::{fbm, fixture, tmp};

fn ok(r: &std::process::Output) -> String {
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    String::from_utf8_lossy(&r.stdout).into_owned()
}

fn failed(r: &std::process::Output) -> String {
    assert!(
        !r.status.success(),
        "succeeded: {}",
        String::from_utf8_lossy(&r.stdout)
    );
    let e = String::from_utf8_lossy(&r.stderr).into_owned();
    assert!(!e.contains("panicked"), "{e}");
    e
}

#[test]
fn every_model_reproduces_itself_from_its_own_json() {
    let file = fixture("arm.trc");
    let cases: [(&str, &[&str]); 7] = [
        ("kirk", &["--method", "kirk"]),
        (
            "threshold",
            &["--segmentation", "threshold", "--tree", "voting"],
        ),
        ("default", &[]),
        ("paper", &["--paper"]),
        ("fixed", &["--t-r", "30", "--t-c", "2.5"]),
        ("streaming", &["--streaming", "--stride", "4"]),
        (
            "root",
            &["--root-marker", "BAS1", "--up", "-y", "--s-r", "1.5"],
        ),
    ];
    for (name, flags) in cases {
        let (first, again) = (
            tmp(&format!("{name}.json")),
            tmp(&format!("{name}.again.json")),
        );
        let mut args = vec![
            "infer",
            file.to_str().unwrap(),
            "-o",
            first.to_str().unwrap(),
        ];
        args.extend_from_slice(flags);
        ok(&fbm(&args));
        ok(&fbm(&[
            "infer",
            file.to_str().unwrap(),
            "--params-from",
            first.to_str().unwrap(),
            "-o",
            again.to_str().unwrap(),
        ]));
        let (a, b) = (
            std::fs::read(&first).unwrap(),
            std::fs::read(&again).unwrap(),
        );
        assert!(a == b, "{name}: the model did not reproduce itself");
        let m: serde_json::Value = serde_json::from_slice(&a).unwrap();
        let p = &m["params"];
        match name {
            "fixed" => assert_eq!(
                (p["t_r"].as_f64(), p["t_c"].as_f64()),
                (Some(30.0), Some(2.5))
            ),
            "streaming" => assert_eq!(
                (p["mode"].as_str(), p["stride"].as_u64()),
                (Some("streaming"), Some(4))
            ),
            "paper" => assert_eq!(
                (p["gmm_domain"].as_str(), p["segmentation"].as_str()),
                (Some("linear"), Some("threshold"))
            ),
            "kirk" => assert_eq!(
                (p["statistic"].as_str(), p["scale_neighbour"].as_u64()),
                (Some("sd"), Some(3))
            ),
            "threshold" => assert_eq!(p["tree"], "voting"),
            "root" => assert_eq!(
                (p["root_marker"].as_str(), p["up"].as_str()),
                (Some("BAS1"), Some("-y"))
            ),
            _ => assert!(p["t_r"].is_null() && p["min_common"] == 16),
        }
    }
}

#[test]
fn the_distance_sd_is_refused_in_streaming_with_the_reason() {
    let file = fixture("arm.trc");
    let e = failed(&fbm(&[
        "infer",
        file.to_str().unwrap(),
        "--method",
        "kirk",
        "--streaming",
    ]));
    assert!(e.contains("exact mode only"), "{e}");
    let e = failed(&fbm(&[
        "replay",
        file.to_str().unwrap(),
        "--statistic",
        "sd",
    ]));
    assert!(e.contains("exact mode only"), "{e}");
    let e = failed(&fbm(&[
        "infer",
        file.to_str().unwrap(),
        "--method",
        "kirk",
        "--paper",
    ]));
    assert!(e.contains("cannot be used with"), "{e}");
}

#[test]
fn params_from_refuses_flags_and_foreign_files() {
    let file = fixture("arm.trc");
    let model = fixture("arm.trc.exact.json");
    let e = failed(&fbm(&[
        "infer",
        file.to_str().unwrap(),
        "--params-from",
        model.to_str().unwrap(),
        "--s-r",
        "2",
    ]));
    assert!(e.contains("cannot be used with"), "{e}");
    let e = failed(&fbm(&[
        "infer",
        file.to_str().unwrap(),
        "--params-from",
        file.to_str().unwrap(),
    ]));
    assert!(
        e.contains("arm.trc") && e.contains("not an fbm model file"),
        "{e}"
    );
}

#[test]
fn enumerated_flags_fail_before_the_file_is_read() {
    // The recording does not exist: a parse error must come first, naming the flag.
    for (flag, value) in [
        ("--up", "w"),
        ("--gmm-domain", "cubic"),
        ("--frames", "9..3"),
        ("--picture", "x.png"),
    ] {
        let e = failed(&fbm(&["infer", "/nonexistent.trc", flag, value]));
        assert!(
            e.contains(flag) && !e.contains("no such file"),
            "{flag}: {e}"
        );
    }
}

#[test]
fn batch_takes_a_root_marker_by_its_label_in_each_recording() {
    let dir = tmp("batch-root");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(fixture("arm.trc"), dir.join("arm.trc")).unwrap();
    std::fs::copy(fixture("human.trc"), dir.join("human.trc")).unwrap();
    let out = tmp("batch-root.csv");
    // human.trc fails (no BAS1), so the run fails after writing every row.
    let r = fbm(&[
        "batch",
        dir.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--root-marker",
        "BAS1",
    ]);
    assert!(!r.status.success());
    let csv = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 3, "{csv}");
    // arm.trc has BAS1 and is inferred; human.trc has no such marker and says so.
    assert!(
        rows[1].starts_with("arm.trc,") && rows[1].ends_with(','),
        "{csv}"
    );
    assert!(
        rows[2].starts_with("human.trc,") && rows[2].contains("`BAS1` is not a marker"),
        "{csv}"
    );
}

#[test]
fn synth_refuses_values_that_make_no_recording() {
    let out = tmp("bad-synth.trc");
    for (flag, value, says) in [
        ("--noise", "inf", "--noise inf"),
        ("--noise", "-1", "--noise -1"),
        ("--rate", "0", "--rate 0"),
        ("--gaps", "2", "--gaps 2"),
        ("--soft", "NaN", "--soft NaN"),
        ("--up", "w", "--up"),
    ] {
        let e = failed(&fbm(&[
            "synth",
            "--frames",
            "10",
            flag,
            value,
            "-o",
            out.to_str().unwrap(),
        ]));
        assert!(e.contains(says), "{flag} {value}: {e}");
        assert!(!out.exists());
    }
}

#[test]
fn synth_writes_every_up_axis_and_infer_finds_the_head_on_top() {
    for up in ["x", "-x", "y", "-y", "z", "-z"] {
        let rec = tmp(&format!("up{up}.trc"));
        ok(&fbm(&[
            "synth",
            "--frames",
            "1500",
            "--seed",
            "4",
            "--up",
            up,
            "-o",
            rec.to_str().unwrap(),
        ]));
        let model = tmp(&format!("up{up}.json"));
        ok(&fbm(&[
            "infer",
            rec.to_str().unwrap(),
            "--up",
            up,
            "-o",
            model.to_str().unwrap(),
        ]));
        let m: serde_json::Value = serde_json::from_slice(&std::fs::read(&model).unwrap()).unwrap();
        let top = m["axis"]["top"].as_str().unwrap().to_string();
        assert!(
            ["LFHD", "RFHD", "LBHD", "RBHD"].contains(&top.as_str()),
            "--up {up}: top {top}"
        );
        let up_axis = m["axis"]["up"].as_str().unwrap();
        assert_eq!(up_axis.trim_start_matches('+'), up, "--up {up}");
    }
}
