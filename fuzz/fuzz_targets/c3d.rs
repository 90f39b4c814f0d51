#![no_main]
//! `cargo +nightly fuzz run c3d`: see `fbm::robust::c3d`.
libfuzzer_sys::fuzz_target!(|data: &[u8]| fbm_fuzz::c3d(data));
