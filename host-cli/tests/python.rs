//! The Python package (fbm-py): `pip install ./fbm-py` into a fresh virtual environment
//! (built with the machine's maturin, no download), then its pytest suite, which compares
//! every result with this `fbm` binary's. Skipped with a notice when python3 with maturin,
//! pytest and numpy is unavailable; under CI it must run (`.ci/run` installs them).

mod common;

use common::{repo, runs, tool_or_skip};
use std::process::Command;

#[test]
fn python_package_installs_and_its_tests_pass() {
    let tools = runs("python3", &["-c", "import maturin, pytest, numpy, venv"]);
    if !tool_or_skip(
        tools,
        "python3 with maturin, pytest and numpy not available (pip install maturin pytest numpy)",
    ) {
        return;
    }
    let dir = std::env::temp_dir().join(format!("fbm-py-{}", std::process::id()));
    let venv = dir.join("venv");
    let ok = Command::new("python3")
        .args(["-m", "venv", "--system-site-packages"])
        .arg(&venv)
        .status()
        .expect("python3 runs");
    assert!(ok.success(), "python3 -m venv failed");
    let python = venv.join("bin/python");
    // Its own target folder: the cargo running this test may still hold the workspace's.
    let install = Command::new(&python)
        .args(["-m", "pip", "install", "--quiet", "--no-build-isolation"])
        .arg(repo().join("fbm-py"))
        .env("CARGO_TARGET_DIR", repo().join("target/fbm-py"))
        .status()
        .expect("pip runs");
    assert!(install.success(), "pip install ./fbm-py failed");
    let tests = Command::new(&python)
        .args(["-m", "pytest", "-q", "-p", "no:cacheprovider"])
        .arg(repo().join("fbm-py/tests"))
        .env("FBM_BIN", env!("CARGO_BIN_EXE_fbm"))
        .current_dir(&dir)
        .status()
        .expect("pytest runs");
    let _ = std::fs::remove_dir_all(&dir);
    assert!(tests.success(), "the Python package's tests failed (above)");
}
