//! The `fbm` binary as a user runs it: model file contract, budget, synth/eval, errors.

use std::path::{Path, PathBuf};

mod common;
use common::{fbm, fixture, quadruped_csv, tmp};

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
        // The root has no joint; every other segment of a generated rig has a centre.
        assert_eq!(s["joint"].is_null(), s["parent"].is_null(), "{s}");
        if !s["parent"].is_null() {
            for k in ["method", "centre", "residual", "motion", "frames", "hinge"] {
                assert!(s["joint"].get(k).is_some(), "joint without {k}: {s}");
            }
        }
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

/// Writes `text` to a fresh temporary file.
fn write_tmp(name: &str, text: &str) -> PathBuf {
    let p = tmp(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A plain-layout CSV of `m` markers over `n` frames; `pos(f, k)` gives each sample.
fn csv(m: usize, n: usize, rate: &str, pos: impl Fn(usize, usize) -> Option<[f32; 3]>) -> String {
    let mut s = format!("# rate: {rate}\nframe,time");
    for k in 0..m {
        s += &format!(",M{k}_x,M{k}_y,M{k}_z");
    }
    s.push('\n');
    for f in 0..n {
        s += &format!("{},{}", f + 1, f as f32 / 100.0);
        for k in 0..m {
            match pos(f, k) {
                Some(p) => s += &format!(",{},{},{}", p[0], p[1], p[2]),
                None => s += ",,,",
            }
        }
        s.push('\n');
    }
    s
}

/// Runs `fbm infer FILE -o OUT EXTRA…` and checks it failed with a message naming the file and
/// containing `expect`, leaving no output file.
fn assert_refused(file: &Path, extra: &[&str], expect: &str) {
    let out = tmp(&format!(
        "{}.model.json",
        file.file_name().unwrap().to_string_lossy()
    ));
    let mut args = vec!["infer", file.to_str().unwrap(), "-o", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let r = fbm(&args);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success(), "{} was accepted", file.display());
    assert!(
        err.contains(&*file.to_string_lossy()) && err.contains(expect),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out.exists(), "an output file was written");
}

#[test]
fn bad_inputs_are_refused_with_a_reason() {
    assert_refused(&write_tmp("walk.xyz", "hello"), &[], "unknown format");
    assert_refused(&write_tmp("empty.trc", ""), &[], "empty file");
    assert_refused(&write_tmp("text.trc", "hello\n"), &[], "not a TRC file");
    let header_only = "PathFileType\t4\t(X/Y/Z)\tx\nDataRate\tUnits\n100\tmm\nFrame#\tTime\tA\t\t\n\t\tX1\tY1\tZ1\n";
    assert_refused(&write_tmp("header.trc", header_only), &[], "no data rows");
    let moving = |f: usize, k: usize| {
        Some([
            100.0 * k as f32 + (f as f32 * 0.1).sin() * 50.0 * (k % 3) as f32,
            k as f32 * 30.0,
            1000.0,
        ])
    };
    assert_refused(
        &write_tmp("two.csv", &csv(2, 200, "100", moving)),
        &[],
        "only 2 usable markers",
    );
    assert_refused(
        &write_tmp(
            "still.csv",
            &csv(6, 300, "100", |_, k| Some([k as f32 * 100.0, 0.0, 900.0])),
        ),
        &[],
        "structure inference needs motion",
    );
    assert_refused(
        &write_tmp("rate.csv", &csv(6, 50, "0", moving)),
        &[],
        "not positive",
    );
    // Markers take turns: no two are ever present together.
    let turns =
        |f: usize, k: usize| (f % 8 == k).then_some([k as f32 * 100.0 + f as f32, 0.0, 900.0]);
    assert_refused(
        &write_tmp("turns.csv", &csv(8, 400, "100", turns)),
        &["--min-visibility", "0"],
        "visible together",
    );
    let short = fixture("arm.trc");
    assert_refused(&short, &["--frames", "700..900"], "has 600 frames");
}

#[test]
fn info_reports_visibility_and_selection_in_json() {
    let r = fbm(&[
        "info",
        fixture("quadruped.trc").to_str().unwrap(),
        "--format",
        "json",
        "--exclude",
        "TAI*",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let i: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(i["frames"], 800);
    assert_eq!(i["rate"], 100.0);
    assert_eq!(i["units"], "mm");
    assert_eq!(i["markers"].as_array().unwrap().len(), 48);
    let ex = i["excluded"].as_array().unwrap();
    assert_eq!(ex.len(), 3);
    assert!(ex.iter().all(|e| e["reason"] == "excluded by --exclude"));
    // 10 % gaps were generated: every visibility is 0.9.
    assert!(i["markers"]
        .as_array()
        .unwrap()
        .iter()
        .all(|m| (m["visibility"].as_f64().unwrap() - 0.9).abs() < 1e-6));
}

#[test]
fn piped_runs_print_no_progress_and_completions_exist() {
    let r = fbm(&["infer", fixture("arm.trc").to_str().unwrap()]);
    assert!(r.status.success());
    assert!(
        r.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    for shell in ["bash", "zsh", "fish"] {
        let r = fbm(&["completions", shell]);
        assert!(
            r.status.success() && String::from_utf8_lossy(&r.stdout).contains("infer"),
            "{shell}"
        );
    }
}

#[test]
fn truncated_and_corrupt_c3d_are_refused() {
    let bytes = std::fs::read(fixture("quadruped.c3d")).unwrap();
    // Half a file: the frames that are there are read, with a warning; --strict refuses.
    let cut = tmp("cut.c3d");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let r = fbm(&["info", cut.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&r.stdout);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(
        text.contains("the file is truncated; the ") && text.contains("frames there were read"),
        "{text}"
    );
    assert_refused(&cut, &["--strict"], "truncated");
    let mut bad = bytes.clone();
    bad[1] = 0;
    let bad_path = tmp("bad.c3d");
    std::fs::write(&bad_path, &bad).unwrap();
    assert_refused(&bad_path, &[], "not a C3D file");
    let stub = tmp("stub.c3d");
    std::fs::write(&stub, &bytes[..600]).unwrap();
    assert_refused(&stub, &[], "truncated");
}

#[test]
fn golden_models_match_and_a_change_is_explained() {
    for r in ["human.trc", "quadruped.trc", "arm.trc", "quadruped.c3d"] {
        let rec = fixture(r);
        let (exact, streaming) = (
            fixture(&format!("{r}.exact.json")),
            fixture(&format!("{r}.streaming.json")),
        );
        for (extra, golden) in [
            (vec![], &exact),
            (vec!["--replay"], &streaming),
            (vec!["--streaming"], &streaming),
        ] {
            let mut args = vec![
                "check",
                rec.to_str().unwrap(),
                "--expected",
                golden.to_str().unwrap(),
            ];
            args.extend(extra.iter().copied());
            let out = fbm(&args);
            assert!(
                out.status.success(),
                "{r} {extra:?}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
    }
    // The same quadruped through three readers: the same segments (their confidence figures
    // follow the readers' last digits) and joint centres within 0.01 mm. The CSV is generated
    // (common::quadruped_csv), its models inferred here.
    let csv = quadruped_csv();
    let (csv_exact, csv_streaming) = (
        tmp("quadruped.csv.exact.json"),
        tmp("quadruped.csv.streaming.json"),
    );
    for (extra, model) in [(vec![], &csv_exact), (vec!["--streaming"], &csv_streaming)] {
        let mut args = vec![
            "infer",
            csv.to_str().unwrap(),
            "-o",
            model.to_str().unwrap(),
        ];
        args.extend(extra.iter().copied());
        let out = fbm(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let read = |f: &Path| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(f).unwrap()).unwrap()
    };
    let segments = |f: &Path| -> serde_json::Value {
        let mut v = read(f);
        for s in v["segments"].as_array_mut().unwrap() {
            let s = s.as_object_mut().unwrap();
            s.remove("confidence");
            s.remove("merge_ratio");
            s.remove("joint");
        }
        v["segments"].clone()
    };
    let centres = |f: &Path| -> Vec<f64> {
        let v = read(f);
        let segs = v["segments"].as_array().unwrap();
        segs.iter()
            .filter(|s| !s["joint"].is_null())
            .flat_map(|s| s["joint"]["centre"].as_array().unwrap().clone())
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let trc = fixture("quadruped.trc.exact.json");
    for other in [fixture("quadruped.c3d.exact.json"), csv_exact] {
        let (a, b) = (centres(&trc), centres(&other));
        assert_eq!(a.len(), b.len());
        assert!(
            a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 0.01),
            "{}",
            other.display()
        );
        assert_eq!(segments(&trc), segments(&other), "{}", other.display());
    }
    let trc = fixture("quadruped.trc.streaming.json");
    assert_eq!(segments(&trc), segments(&csv_streaming), "streaming");
    let mut golden: serde_json::Value =
        serde_json::from_slice(&std::fs::read(fixture("arm.trc.exact.json")).unwrap()).unwrap();
    golden["thresholds"]["range_e"] = serde_json::json!(99.5);
    let edited = tmp("arm.edited.json");
    std::fs::write(&edited, serde_json::to_vec(&golden).unwrap()).unwrap();
    let out = fbm(&[
        "check",
        fixture("arm.trc").to_str().unwrap(),
        "--expected",
        edited.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(".thresholds.range_e: expected 99.5"), "{err}");
}

#[test]
fn batch_summarises_every_recording_of_a_folder() {
    let dir = tmp("batch");
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    std::fs::copy(fixture("arm.trc"), dir.join("arm.trc")).unwrap();
    std::fs::copy(fixture("arm.truth.json"), dir.join("arm.trc.truth.json")).unwrap();
    std::fs::write(dir.join("sub/broken.trc"), "not a trc").unwrap();
    std::fs::write(dir.join("notes.md"), "ignored").unwrap();
    let out = dir.join("summary.csv");
    let r = fbm(&["batch", dir.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    // One file failed: the run fails, and says how many, after writing every row.
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("1 of 2 recordings failed"));
    let text = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3, "{text}");
    assert!(lines[0].starts_with("file,markers,frames,rate,segments"));
    assert!(
        lines[1].starts_with("arm.trc,13,600,100.0,4,3,") && lines[1].contains(",1.0,3/3,"),
        "{}",
        lines[1]
    );
    assert!(
        lines[2].starts_with("sub/broken.trc,,,,,,,,,,,") && lines[2].contains("not a TRC file"),
        "{}",
        lines[2]
    );
}

/// Elements of `doc` named `tag` with `class`.
fn with_class<'a>(
    doc: &'a roxmltree::Document,
    tag: &str,
    class: &str,
) -> Vec<roxmltree::Node<'a, 'a>> {
    doc.descendants()
        .filter(|n| n.has_tag_name(tag) && n.attribute("class") == Some(class))
        .collect()
}

#[test]
fn skeleton_picture_shows_every_segment_marker_joint_and_the_root() {
    for file in ["human.trc", "quadruped.c3d"] {
        let (svg, json) = (tmp(&format!("{file}.svg")), tmp(&format!("{file}.json")));
        let f = fixture(file);
        let r = fbm(&[
            "infer",
            f.to_str().unwrap(),
            "--picture",
            svg.to_str().unwrap(),
            "-o",
            json.to_str().unwrap(),
        ]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let m: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
        let text = std::fs::read_to_string(&svg).unwrap();
        let doc = roxmltree::Document::parse(&text).expect("the picture is well-formed XML");
        let segs = m["segments"].as_array().unwrap();
        let markers = m["markers"].as_array().unwrap();
        let views = with_class(&doc, "g", "view");
        let names: Vec<&str> = views
            .iter()
            .filter_map(|v| v.attribute("data-view"))
            .collect();
        // A standing human's widest spread is left–right; a quadruped's is its length.
        let want = if file.starts_with("human") {
            ["frontal", "sagittal"]
        } else {
            ["sagittal", "frontal"]
        };
        assert_eq!(names, want, "{file}");
        for v in &views {
            let count = |tag: &str, class: &str| {
                v.descendants()
                    .filter(|n| n.has_tag_name(tag) && n.attribute("class") == Some(class))
                    .count()
            };
            assert_eq!(
                count("circle", "marker"),
                markers.len(),
                "{file}: one dot per marker"
            );
            let hulls: Vec<usize> = v
                .descendants()
                .filter(|n| n.attribute("class") == Some("hull"))
                .map(|n| n.attribute("data-segment").unwrap().parse().unwrap())
                .collect();
            let want: Vec<usize> = (0..segs.len())
                .filter(|&g| segs[g]["markers"].as_array().unwrap().len() >= 3)
                .collect();
            assert_eq!(
                hulls, want,
                "{file}: one hull per segment of three or more markers"
            );
            let linked = segs.iter().filter(|g| !g["parent"].is_null()).count();
            let joints = segs.iter().filter(|g| !g["joint"].is_null()).count();
            assert!(joints > 0);
            assert_eq!(
                count("polyline", "bone"),
                linked,
                "{file}: one bone per parent link"
            );
            assert_eq!(
                count("path", "joint"),
                joints,
                "{file}: one diamond per joint centre"
            );
            assert_eq!(count("circle", "root"), 1);
            assert_eq!(count("g", "scale"), 1);
            // Labels never overlap one another (the estimate the placement uses).
            let boxes: Vec<(f64, f64, f64)> = v
                .descendants()
                .filter(|n| n.attribute("class") == Some("label"))
                .map(|n| {
                    let x: f64 = n.attribute("x").unwrap().parse().unwrap();
                    let y: f64 = n.attribute("y").unwrap().parse().unwrap();
                    (x, y, x + 5.2 * n.text().unwrap().chars().count() as f64)
                })
                .collect();
            assert!(
                boxes.len() * 10 >= markers.len() * 7,
                "{file}: most markers are labelled ({} of {})",
                boxes.len(),
                markers.len()
            );
            for (i, a) in boxes.iter().enumerate() {
                for b in &boxes[..i] {
                    let apart = a.2 <= b.0 + 0.01 || b.2 <= a.0 + 0.01 || (a.1 - b.1).abs() >= 9.99;
                    assert!(apart, "{file}: labels at {a:?} and {b:?} overlap");
                }
            }
        }
        let rows = with_class(&doc, "g", "legend-row");
        assert_eq!(
            rows.len(),
            segs.len(),
            "{file}: the legend lists every segment"
        );
        for (g, row) in rows.iter().enumerate() {
            assert!(
                row.descendants()
                    .any(|n| n.is_text() && n.text() == Some(&format!("S{g}"))),
                "{file}: legend row {g}"
            );
        }
    }
}

#[test]
fn report_holds_the_picture_and_the_papers_figures() {
    let (html, json) = (tmp("r.html"), tmp("r.json"));
    let file = fixture("human.trc");
    let r = fbm(&[
        "infer",
        file.to_str().unwrap(),
        "--picture",
        html.to_str().unwrap(),
        "-o",
        json.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let m: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let h = std::fs::read_to_string(&html).unwrap();
    assert_eq!(h.matches("<svg").count(), 3);
    for part in h.split("<svg").skip(1) {
        let svg = format!("<svg{}</svg>", &part[..part.find("</svg>").unwrap()]);
        roxmltree::Document::parse(&svg).expect("each picture is well-formed XML");
    }
    for measure in ["range_e", "range_c"] {
        let t = m["thresholds"][measure].as_f64().unwrap();
        let shown = if t < 10.0 {
            format!("{t:.2}")
        } else if t < 100.0 {
            format!("{t:.1}")
        } else {
            format!("{t:.0}")
        };
        assert!(
            h.contains(&format!("threshold = {shown} mm")),
            "{measure} threshold {t} not drawn"
        );
    }
    // An unknown picture format is refused and nothing is written.
    let bad = tmp("h.png");
    let r = fbm(&[
        "infer",
        file.to_str().unwrap(),
        "--picture",
        bad.to_str().unwrap(),
    ]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("unknown picture format"));
    assert!(!bad.exists());
}

#[test]
fn plot_writes_the_papers_figures() {
    let dir = tmp("figures");
    let file = fixture("quadruped.trc");
    let r = fbm(&[
        "plot",
        file.to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
        "-q",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let model: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(fixture("quadruped.trc.exact.json")).unwrap(),
    )
    .unwrap();
    let segs = model["segments"].as_array().unwrap();
    let used: usize = segs
        .iter()
        .map(|s| s["markers"].as_array().unwrap().len())
        .sum();
    let text = std::fs::read_to_string(dir.join("quadruped.trc.matrices.svg")).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("matrices: well-formed XML");
    // Two n × n heat maps of cells, and every segment's id under each.
    let rects = doc.descendants().filter(|n| n.has_tag_name("rect")).count();
    assert!(rects >= 2 * used * used, "{rects} cells for {used} markers");
    for g in 0..segs.len() {
        let id = format!("S{g}");
        assert_eq!(
            doc.descendants()
                .filter(|n| n.is_text() && n.text().map(str::trim) == Some(id.as_str()))
                .count(),
            2,
            "{id}"
        );
    }
    let text = std::fs::read_to_string(dir.join("quadruped.trc.classes.svg")).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("classes: well-formed XML");
    let labels: Vec<String> = doc
        .descendants()
        .filter(|n| n.is_text())
        .filter_map(|n| n.text())
        .map(|t| t.trim().to_string())
        .collect();
    for name in ["g1", "g2", "g3", "g4"] {
        assert_eq!(
            labels
                .iter()
                .filter(|l| l.starts_with(&format!("{name} (weight")))
                .count(),
            2,
            "{name}"
        );
    }
    for name in ["sum", "μ1 = ", "o(g1,g2) = ", "threshold = "] {
        assert_eq!(
            labels.iter().filter(|l| l.starts_with(name)).count(),
            2,
            "{name}"
        );
    }
}

#[test]
fn single_marker_segments_are_one_warning_with_a_hint() {
    // Threshold clustering with T_R below every range: each marker its own segment.
    let file = fixture("arm.trc");
    let r = fbm(&[
        "infer",
        file.to_str().unwrap(),
        "--segmentation",
        "threshold",
        "--t-r",
        "0.001",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = String::from_utf8_lossy(&r.stdout);
    let lines: Vec<&str> = text
        .lines()
        .filter(|l| l.contains("single marker"))
        .collect();
    assert_eq!(lines.len(), 1, "{text}");
    assert!(
        lines[0].contains("13 segments have a single marker"),
        "{text}"
    );
    assert!(
        lines[0].contains("thresholds are probably too strict")
            && lines[0].contains("--s-r above 1"),
        "{text}"
    );
    assert!(!text.contains("not kept"), "{text}");
}
