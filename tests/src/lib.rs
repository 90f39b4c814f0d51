//! What the end-to-end tests share. The tests are the files in `tests/`, each a test binary of
//! its own; cargo needs a library target for a package of tests alone, and this is it.

use std::path::{Path, PathBuf};

/// The repository's root folder.
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Whether the tests run under CI (`CI` set, as CI services set it to `true`; empty, `0` or
/// `false` do not count): there a test that would skip must fail instead, since a skip would
/// hide a failure.
pub fn under_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| !matches!(v.as_str(), "" | "0" | "false"))
}

/// What a test needs is missing (`what` says which): a notice, and the caller skips the test;
/// under CI the test fails with that message instead.
pub fn missing(what: &str) {
    assert!(!under_ci(), "under CI this test must run: {what}");
    eprintln!("NOTICE: {what}; test skipped");
}

/// The shared recordings beside the repository (`../shared/data`; nothing of them is copied
/// into it), or `None` after [`missing`] when the folder is absent.
pub fn shared_data() -> Option<PathBuf> {
    // The folder beside the repository's, named without `..` for the messages.
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    let data = manifest
        .parent()
        .unwrap()
        .with_file_name("shared")
        .join("data");
    if data.is_dir() {
        return Some(data);
    }
    missing(&format!("{} not found", data.display()));
    None
}
