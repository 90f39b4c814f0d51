//! Puts memory.x where the linker finds it, passes cortex-m-rt's (and defmt's) linker
//! scripts, and prints the static pair storage this image holds, from the core's own sizes
//! (the figure `fbm budget --markers 64` must show, checked by the end-to-end test).

use std::path::PathBuf;

/// Markers the image is built for (keep equal to `MARKERS` in src/main.rs).
const MARKERS: usize = 64;

fn main() {
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    std::fs::copy("memory.x", out.join("memory.x")).expect("memory.x is readable");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rustc-link-arg=-Tlink.x");
    if std::env::var_os("CARGO_FEATURE_DEFMT").is_some() {
        println!("cargo:rustc-link-arg=-Tdefmt.x");
    }
    let pairs = fbm_nostd::pairs(MARKERS);
    let per_pair = fbm_nostd::engine::Storage::BYTES_PER_PAIR;
    println!(
        "cargo:warning=static pair storage for {MARKERS} markers: {pairs} pairs x {per_pair} B = {} B",
        pairs * per_pair
    );
}
