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

/// A path in this test process's own temporary folder.
pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fbm-test-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// Whether a tool the test needs is there; without it the test is skipped with a notice,
/// except under CI (`CI` set), where `.ci/run` installs it and a skip would hide a failure.
pub fn tool_or_skip(found: bool, notice: &str) -> bool {
    if found {
        return true;
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "under CI this test must run: {notice}"
    );
    eprintln!("NOTICE: {notice}; test skipped");
    false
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
