//! `fbm view`: the page is self-contained (no `http://`, `https://` or `//` anywhere), holds
//! what the model says (every segment, a hull for each of three or more markers, missing
//! samples packed as missing), and plays in headless Chromium (tests/browser/view_test.mjs:
//! no console errors, no request leaves the file, frames advance, two frames' screenshots
//! differ, the legend lists every segment). The browser part skips with a notice when node,
//! Chromium or the test's npm packages are missing; under CI it must run.

mod common;

use common::{fbm, fixture, repo, runs, tmp, tool_or_skip};
use std::process::Command;

/// The data JSON inside a page.
fn page_data(html: &str) -> serde_json::Value {
    let start = html.find("id=\"fbm-data\">").expect("data element") + "id=\"fbm-data\">".len();
    let end = start + html[start..].find("</script>").expect("end of data");
    serde_json::from_str(&html[start..end]).expect("data is JSON")
}

/// Decodes base64url without padding.
fn unb64(s: &str) -> Vec<u8> {
    use base64::Engine as _;
    base64::engine::general_purpose::URL_SAFE_NO_PAD
        .decode(s)
        .expect("base64url")
}

fn view(file: &str, extra: &[&str]) -> (std::path::PathBuf, String) {
    let out = tmp(&format!("{file}.view.html"));
    let f = fixture(file);
    let mut args = vec![
        "view",
        f.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-q",
    ];
    args.extend_from_slice(extra);
    let o = fbm(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(&out).unwrap();
    (out, html)
}

#[test]
fn page_is_self_contained_and_holds_the_model() {
    for file in ["human.trc", "quadruped.c3d", "arm.trc"] {
        let (_, html) = view(file, &[]);
        for bad in ["http://", "https://", "//"] {
            assert!(!html.contains(bad), "{file}: the page contains {bad}");
        }
        let d = page_data(&html);
        let model: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(fixture(&format!("{file}.exact.json"))).unwrap(),
        )
        .unwrap();
        let segments = d["segments"].as_array().unwrap();
        assert_eq!(segments.len(), model["segments"].as_array().unwrap().len());
        for (s, want) in segments.iter().zip(model["segments"].as_array().unwrap()) {
            let n = s["markers"].as_array().unwrap().len();
            assert_eq!(n, want["markers"].as_array().unwrap().len());
            assert_eq!(s["parent"], want["parent"]);
            let hull = s["hull"].as_array().unwrap();
            // Three or more markers: a hull, or the ends of the line they lie on.
            let shape = !hull.is_empty() || s["line"].is_array();
            assert_eq!(shape, n >= 3, "{file}: segment {} of {n} markers", s["id"]);
            assert!(n < 3 || hull.is_empty() || s["line"].is_null());
            // Triangles use the segment's own markers only.
            for t in hull.iter().flat_map(|t| t.as_array().unwrap()) {
                assert!(s["markers"].as_array().unwrap().contains(t));
            }
        }
        // Positions: frames × markers × 3 int16; the recording's missing samples are missing.
        let (f, m) = (
            d["frames"].as_u64().unwrap() as usize,
            d["markers"].as_u64().unwrap() as usize,
        );
        let bytes = unb64(d["positions"].as_str().unwrap());
        assert_eq!(bytes.len(), f * m * 6);
        let rec = fbm::formats::read_recording(&fixture(file)).unwrap();
        let (origin, step) = (&d["origin"], d["step"].as_f64().unwrap());
        for (i, s) in rec.samples.iter().enumerate() {
            let q = |k: usize| i16::from_le_bytes([bytes[6 * i + 2 * k], bytes[6 * i + 2 * k + 1]]);
            match s {
                None => assert_eq!(q(0), i16::MIN, "{file}: sample {i}"),
                Some(p) => {
                    for k in 0..3 {
                        let back = origin[k].as_f64().unwrap() + step * q(k) as f64;
                        assert!(
                            (back - p[k] as f64).abs() <= 0.5 * step + 1e-3,
                            "{file}: sample {i}"
                        );
                    }
                }
            }
        }
        assert!(d["joints"].is_string(), "{file}: joint trajectories");
    }
}

#[test]
fn every_nth_frame_when_asked() {
    let (_, html) = view("human.trc", &["--every", "4"]);
    let d = page_data(&html);
    assert_eq!(d["frames"], 200);
    assert_eq!(d["decimated"], 4);
    let o = fbm(&[
        "view",
        fixture("human.trc").to_str().unwrap(),
        "-o",
        "x.html",
        "--every",
        "0",
    ]);
    assert!(!o.status.success());
}

#[test]
fn filled_samples_are_marked_against_the_recording_before_the_fill() {
    // A gappy generated recording, filled: the page marks exactly the samples the fill made.
    let gappy = tmp("view-gappy.trc");
    let o = fbm(&[
        "synth",
        "--frames",
        "300",
        "--gaps",
        "0.05",
        "--seed",
        "3",
        "-o",
        gappy.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let filled = tmp("view-filled.trc");
    let o = fbm(&[
        "fill",
        gappy.to_str().unwrap(),
        "-o",
        filled.to_str().unwrap(),
        "--no-repair",
        "-q",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (before, after) = (
        fbm::formats::read_recording(&gappy).unwrap(),
        fbm::formats::read_recording(&filled).unwrap(),
    );
    let made: Vec<bool> = after
        .samples
        .iter()
        .zip(&before.samples)
        .map(|(a, b)| a.is_some() && b.is_none())
        .collect();
    let count = made.iter().filter(|&&x| x).count();
    assert!(count > 100, "{count} filled");
    let out = tmp("view-filled.html");
    let args = [
        "view",
        filled.to_str().unwrap(),
        "--filled-from",
        gappy.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-q",
    ];
    let o = fbm(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let d = page_data(&std::fs::read_to_string(&out).unwrap());
    assert_eq!(d["filled_samples"], count);
    let bits = unb64(d["filled"].as_str().unwrap());
    for (k, &m) in made.iter().enumerate() {
        assert_eq!((bits[k / 8] >> (k % 8)) & 1 == 1, m, "sample {k}");
    }
    // Another recording is refused, naming it.
    let other = fixture("arm.trc");
    let o = fbm(&[
        "view",
        filled.to_str().unwrap(),
        "--filled-from",
        other.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("arm.trc"));
}

#[test]
fn joints_from_a_skeleton_file_and_its_errors() {
    let f = fixture("human.trc");
    let (sk, out) = (tmp("h.skeleton.json"), tmp("h.sphere.view.html"));
    let o = fbm(&[
        "skeleton",
        f.to_str().unwrap(),
        "--method",
        "sphere",
        "-o",
        sk.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = fbm(&[
        "view",
        f.to_str().unwrap(),
        "--skeleton",
        sk.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Sphere-fitted joints differ from the SCoRE ones of the default page.
    let (_, score) = view("human.trc", &[]);
    let sphere = page_data(&std::fs::read_to_string(&out).unwrap());
    assert_ne!(sphere["joints"], page_data(&score)["joints"]);
    // A file that is not a skeleton is named, with what to do.
    let bad = tmp("not-a-skeleton.json");
    std::fs::write(&bad, "{}").unwrap();
    let o = fbm(&[
        "view",
        f.to_str().unwrap(),
        "--skeleton",
        bad.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("not-a-skeleton.json") && err.contains("fbm skeleton -o"),
        "{err}"
    );
}

#[test]
fn page_plays_in_headless_chromium() {
    let browser = repo().join("tests/browser");
    let ready = runs("node", &["--version"])
        && std::path::Path::new(&std::env::var("CHROMIUM").unwrap_or("/usr/bin/chromium".into()))
            .exists()
        && browser.join("node_modules/playwright-core").exists();
    if !tool_or_skip(
        ready,
        "node, Chromium (apt-get install chromium) or the browser test's packages (npm ci --prefix tests/browser) not available",
    ) {
        return;
    }
    for file in ["human.trc", "quadruped.c3d"] {
        let (page, _) = view(file, &[]);
        let shots = tmp(&format!("{file}-shots"));
        std::fs::create_dir_all(&shots).unwrap();
        let o = Command::new("node")
            .arg(browser.join("view_test.mjs"))
            .arg(&page)
            .arg(&shots)
            .output()
            .expect("node runs");
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success(),
            "{file}: the page failed in Chromium:\n{out}\n{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let last = out.lines().last().unwrap_or("");
        let v: serde_json::Value = serde_json::from_str(last).expect("the test's JSON line");
        assert_eq!(v["ok"], true);
        assert!(v["differing_pixels"].as_u64().unwrap() > 0);
        assert_eq!(v["console_errors"], 0);
        assert_eq!(v["legend_rows"], v["segments"]);
    }
}

#[test]
fn outputs_never_overwrite_the_inputs_and_dash_is_stdout() {
    let copy = tmp("copy.trc");
    std::fs::copy(fixture("arm.trc"), &copy).unwrap();
    let before = std::fs::read(&copy).unwrap();
    for cmd in ["view", "render", "infer"] {
        let o = fbm(&[
            cmd,
            copy.to_str().unwrap(),
            "-o",
            copy.to_str().unwrap(),
            "-q",
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{cmd} wrote over its input");
        assert!(err.contains("is the input"), "{cmd}: {err}");
    }
    assert_eq!(std::fs::read(&copy).unwrap(), before);
    // `-o -`: the page on stdout, the summary on stderr, no file named `-`.
    let o = fbm(&["view", copy.to_str().unwrap(), "-o", "-", "-q"]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("<!DOCTYPE html>"));
    assert!(String::from_utf8_lossy(&o.stderr).contains("open it in a browser"));
    assert!(!std::path::Path::new("-").exists());
}

#[test]
fn the_same_recording_gives_the_same_page() {
    let (_, first) = view("quadruped.c3d", &[]);
    let (_, again) = view("quadruped.c3d", &[]);
    assert!(first == again, "two runs of fbm view wrote different pages");
}

/// Issue 26: an excerpt counts its frames from its own start ("Frame 1 of 100"), with the
/// file's own number beside it, never "Frame 101 of 200" for 100 frames.
#[test]
fn an_excerpt_counts_its_own_frames_and_shows_the_files_numbers() {
    let (_, html) = view("arm.trc", &["--frames", "101..200"]);
    let d = page_data(&html);
    assert_eq!(
        (d["frames"].as_u64(), d["first_frame"].as_u64()),
        (Some(100), Some(101))
    );
    let start = html
        .find("function frameLabel")
        .expect("the frame label function");
    let end = start + html[start..].find("\n}\n").expect("its end") + 2;
    let f = &html[start..end];
    if !tool_or_skip(runs("node", &["--version"]), "node not available") {
        return;
    }
    let o = Command::new("node")
        .arg("-e")
        .arg(format!(
            "{f}\nconsole.log(frameLabel(1, 100, 101)); console.log(frameLabel(100, 100, 101)); console.log(frameLabel(5, 800, 1));"
        ))
        .output()
        .expect("node runs");
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        out.lines().collect::<Vec<_>>(),
        [
            "Frame 1 of 100 (file frame 101)",
            "Frame 100 of 100 (file frame 200)",
            "Frame 5 of 800"
        ],
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}
