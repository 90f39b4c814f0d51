#![no_main]
//! `cargo +nightly fuzz run trc`: see `fbm::robust::trc`.
libfuzzer_sys::fuzz_target!(|data: &[u8]| fbm_fuzz::trc(data));
