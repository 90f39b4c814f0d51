//! The `fbm` binary as a user runs it: model file contract, budget, synth/eval, errors.

use std::path::{Path, PathBuf};
use std::process::Command;

fn fbm(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fbm"))
        .args(args)
        .output()
        .expect("fbm runs")
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fixtures")
        .join(name)
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fbm-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

#[test]
fn infer_writes_the_fbm_model_contract() {
    let out = tmp("human.model.json");
    let r = fbm(&[
        "infer",
        fixture("human.trc").to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = String::from_utf8_lossy(&r.stdout);
    assert!(text.contains("15 segments"), "{text}");
    let m: serde_json::Value = serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap();
    assert_eq!(m["format"], "fbm-model/1");
    for key in [
        "source",
        "params",
        "markers",
        "order",
        "steady_frame",
        "thresholds",
        "gmm",
        "segments",
        "excluded",
        "warnings",
    ] {
        assert!(m.get(key).is_some(), "missing {key}");
    }
    let segs = m["segments"].as_array().unwrap();
    let roots = segs.iter().filter(|s| s["parent"].is_null()).count();
    assert_eq!(roots, 1);
    for (i, s) in segs.iter().enumerate() {
        assert_eq!(s["id"], i);
        assert!(s["markers"]
            .as_array()
            .unwrap()
            .iter()
            .all(|l| l.is_string()));
        assert!(s["extended"].is_array());
        assert!(s["joint"].is_null());
    }
    for k in ["range_e", "range_c"] {
        assert!(m["thresholds"][k].as_f64().unwrap() > 0.0);
        assert_eq!(m["gmm"][k]["weights"].as_array().unwrap().len(), 4);
        assert_eq!(m["gmm"][k]["domain"], "log");
    }
}

#[test]
fn streaming_and_paper_flags_are_recorded() {
    let out = tmp("arm.model.json");
    let r = fbm(&[
        "infer",
        fixture("arm.trc").to_str().unwrap(),
        "--streaming",
        "--paper",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let m: serde_json::Value = serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap();
    assert_eq!(m["params"]["mode"], "streaming");
    assert_eq!(m["params"]["gmm_domain"], "linear");
    assert_eq!(m["params"]["crossing"], "weighted");
}

#[test]
fn budget_reports_112_bytes_per_pair_for_53_markers() {
    let r = fbm(&["budget", "--markers", "53"]);
    assert!(r.status.success());
    let b: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert!(b["bytes_per_pair"].as_u64().unwrap() <= 112);
    assert_eq!(
        b["pair_table_bytes"].as_u64().unwrap(),
        1378 * b["bytes_per_pair"].as_u64().unwrap()
    );
    assert!(b["total_bytes"].as_u64().unwrap() > b["pair_table_bytes"].as_u64().unwrap());
}

#[test]
fn synth_then_eval_scores_the_truth() {
    let (rec, truth) = (tmp("q.trc"), tmp("q.truth.json"));
    let r = fbm(&[
        "synth",
        "--rig",
        "quadruped",
        "--frames",
        "3000",
        "--seed",
        "9",
        "--gaps",
        "0.1",
        "-o",
        rec.to_str().unwrap(),
        "--truth",
        truth.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let r = fbm(&[
        "eval",
        rec.to_str().unwrap(),
        "--truth",
        truth.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = String::from_utf8_lossy(&r.stdout);
    assert!(
        text.contains("ARI 1.0000") && text.contains("tree edges 15/15"),
        "{text}"
    );
}

#[test]
fn a_missing_file_fails_clearly_without_output() {
    let out = tmp("never.json");
    let r = fbm(&["infer", "no/such/walk.trc", "-o", out.to_str().unwrap()]);
    assert!(!r.status.success());
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("no/such/walk.trc") && err.contains("no such file"),
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn an_unknown_root_marker_lists_the_labels() {
    let r = fbm(&[
        "infer",
        fixture("arm.trc").to_str().unwrap(),
        "--root-marker",
        "NOPE",
    ]);
    assert!(!r.status.success());
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("NOPE") && err.contains("BAS1"), "{err}");
}
