//! The fuzz targets' properties on stable (`fbm::robust`; `fuzz/` runs them under libFuzzer):
//! arbitrary bytes and damaged copies of the fixtures (and of the quadruped as CSV, generated)
//! through the C3D, TRC and CSV readers,
//! the device's wire session, the host's model reassembly and the core's engine return
//! without a panic. Regressions found by fuzzing are kept at the end.

use fbm::robust;
use proptest::prelude::*;
use std::path::Path;

mod common;

fn fixture(name: &str) -> Vec<u8> {
    std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../fixtures")
            .join(name),
    )
    .unwrap()
}

/// The bytes of the quadruped as CSV (`common::quadruped_csv`), read once.
fn quadruped_csv() -> &'static [u8] {
    static CSV: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    CSV.get_or_init(|| std::fs::read(common::quadruped_csv()).unwrap())
}

/// `base` with bytes overwritten at the given places (positions taken modulo its length),
/// and cut to `keep` bytes (modulo its length + 1).
fn damaged(base: &[u8], hits: &[(usize, u8)], keep: usize) -> Vec<u8> {
    let mut b = base.to_vec();
    for &(at, v) in hits {
        let i = at % b.len();
        b[i] = v;
    }
    b.truncate(keep % (b.len() + 1));
    b
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn arbitrary_bytes_never_panic(data in prop::collection::vec(any::<u8>(), 0..4096)) {
        robust::c3d(&data);
        robust::trc(&data);
        robust::csv(&data);
        robust::wire_device(&data);
        robust::wire_model(&data);
        robust::engine(&data);
    }

    #[test]
    fn damaged_c3d_never_panics(hits in prop::collection::vec((any::<usize>(), any::<u8>()), 1..16), keep in any::<usize>()) {
        // The header and parameter section are the first 1 536 bytes: aim half the hits there.
        let base = fixture("quadruped.c3d");
        let hits: Vec<_> = hits.iter().enumerate().map(|(k, &(a, v))| (if k % 2 == 0 { a % 1536 } else { a }, v)).collect();
        robust::c3d(&damaged(&base, &hits, keep));
    }

    #[test]
    fn damaged_text_never_panics(hits in prop::collection::vec((any::<usize>(), any::<u8>()), 1..16), keep in any::<usize>()) {
        robust::trc(&damaged(&fixture("arm.trc"), &hits, keep));
        robust::csv(&damaged(quadruped_csv(), &hits, keep));
    }

    #[test]
    fn structured_packets_never_panic(data in prop::collection::vec(any::<u8>(), 0..2048)) {
        // An odd first byte: the bytes are packets, framed with a valid CRC.
        let mut d = vec![1u8];
        d.extend(&data);
        robust::wire_device(&d);
        robust::wire_model(&d);
    }
}

#[test]
fn the_fixtures_themselves_read() {
    // The drivers reach the readers' full path: the undamaged fixtures parse.
    let c3d = fixture("quadruped.c3d");
    assert!(fbm::formats::c3d::parse(&c3d, "q.c3d").is_ok());
    robust::c3d(&c3d);
}

/// Inputs that crashed a fuzz target once (`fuzz/artifacts/`), named `<target>-<what>.bin`,
/// each run through its target's driver.
#[test]
fn fuzz_findings_stay_fixed() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let data = std::fs::read(&path).unwrap();
        match name.split('-').next().unwrap() {
            "c3d" => robust::c3d(&data),
            "trc" => robust::trc(&data),
            "csv" => robust::csv(&data),
            "wire_device" => robust::wire_device(&data),
            "wire_model" => robust::wire_model(&data),
            "engine" => robust::engine(&data),
            other => panic!("{name}: no target `{other}`"),
        }
        n += 1;
    }
    assert!(n >= 1);
}
