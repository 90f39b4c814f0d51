#![no_main]
//! `cargo +nightly fuzz run engine`: see `fbm::robust::engine`.
libfuzzer_sys::fuzz_target!(|data: &[u8]| fbm_fuzz::engine(data));
