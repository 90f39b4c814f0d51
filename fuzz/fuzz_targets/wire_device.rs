#![no_main]
//! `cargo +nightly fuzz run wire_device`: see `fbm::robust::wire_device`.
libfuzzer_sys::fuzz_target!(|data: &[u8]| fbm_fuzz::wire_device(data));
