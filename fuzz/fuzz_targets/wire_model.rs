#![no_main]
//! `cargo +nightly fuzz run wire_model`: see `fbm::robust::wire_model`.
libfuzzer_sys::fuzz_target!(|data: &[u8]| fbm_fuzz::wire_model(data));
