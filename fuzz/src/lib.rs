//! What the fuzz targets share: each input is driven through one public entry point of `fbm`
//! or its core, and the property is that it returns (a value or a typed error) without a
//! panic, a hang or an unbounded allocation. The same drivers run as proptest properties in
//! `host-cli/tests/robust_inputs.rs` on stable.

pub use fbm::robust::*;
