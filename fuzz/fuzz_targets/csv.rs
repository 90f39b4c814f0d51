#![no_main]
//! `cargo +nightly fuzz run csv`: see `fbm::robust::csv`.
libfuzzer_sys::fuzz_target!(|data: &[u8]| fbm_fuzz::csv(data));
