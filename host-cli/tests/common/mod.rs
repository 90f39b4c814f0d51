//! Helpers shared by the binary's integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs the `fbm` binary.
pub fn fbm(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fbm"))
        .args(args)
        .output()
        .expect("fbm runs")
}

/// A file of `fixtures/`.
pub fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fixtures")
        .join(name)
}

/// The fixtures' quadruped as CSV, written once per test process into its temporary folder by
/// `fbm synth` with the arguments `fixtures/regenerate.sh` gives the quadruped (read from the
/// script, so they cannot drift): the repository keeps the quadruped as TRC and C3D only, and
/// the tests that compare the readers generate the third format.
pub fn quadruped_csv() -> PathBuf {
    static CSV: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    CSV.get_or_init(|| {
        let script = repo().join("fixtures/regenerate.sh");
        let text = std::fs::read_to_string(&script).unwrap();
        let line = text
            .lines()
            .find(|l| l.starts_with("fbm synth") && l.contains("-o fixtures/quadruped.trc"))
            .unwrap_or_else(|| panic!("{} generates no quadruped.trc", script.display()));
        let path = tmp("quadruped.csv");
        let mut args: Vec<&str> = line
            .split_whitespace()
            .skip(1)
            .take_while(|&a| a != "-o")
            .collect();
        args.extend(["-o", path.to_str().unwrap()]);
        let r = fbm(&args);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        path
    })
    .clone()
}

/// A path in this test process's own temporary folder.
pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fbm-test-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// Whether the tests run under CI (`CI` set, as CI services set it to `true`; empty, `0` or
/// `false` do not count): there a test that would skip must fail instead, since a skip would
/// hide a failure.
pub fn under_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| !matches!(v.as_str(), "" | "0" | "false"))
}

/// Whether a tool the test needs is there; without it the test is skipped with a notice,
/// except under CI, where `.ci/run` installs it and a skip would hide a failure.
pub fn tool_or_skip(found: bool, notice: &str) -> bool {
    if found {
        return true;
    }
    assert!(!under_ci(), "under CI this test must run: {notice}");
    eprintln!("NOTICE: {notice}; test skipped");
    false
}

/// A file or folder of the shared recordings beside the repository (`../shared/data/<rel>`;
/// nothing of them is copied into it), or `None` with a notice when it is absent, and the test
/// is skipped; under CI the test fails instead, naming the missing path.
pub fn shared_data(rel: &str) -> Option<PathBuf> {
    // The folder beside the repository's, named without `..` for the messages.
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    let path = manifest
        .parent()
        .unwrap()
        .with_file_name("shared")
        .join("data")
        .join(rel);
    if path.exists() {
        return Some(path);
    }
    assert!(
        !under_ci(),
        "under CI the shared recordings must be there: {} not found",
        path.display()
    );
    eprintln!("NOTICE: {} not found; test skipped", path.display());
    None
}

/// Whether `program args…` runs and exits 0.
pub fn runs(program: &str, args: &[&str]) -> bool {
    Command::new(program)
        .args(args)
        .output()
        .is_ok_and(|o| o.status.success())
}

/// The repository's root folder.
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}
