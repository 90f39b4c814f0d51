//! Puts memory.x where the linker finds it, passes cortex-m-rt's (and defmt's) linker
//! scripts, and prints the static pair storage this image holds, from the core's own sizes
//! (the figure `fbm budget --markers 64` must show, checked by the end-to-end test).

use std::path::PathBuf;

/// Markers the image is built for unless `FBM_MARKERS` says otherwise.
const DEFAULT_MARKERS: usize = 64;

fn main() {
    println!("cargo:rerun-if-env-changed=FBM_MARKERS");
    let markers = std::env::var("FBM_MARKERS")
        .ok()
        .map(|v| {
            v.parse::<usize>()
                .expect("FBM_MARKERS is a number of markers")
        })
        .unwrap_or(DEFAULT_MARKERS);
    assert!(
        (3..=fbm_nostd::wire::MAX_MARKERS).contains(&markers),
        "FBM_MARKERS must be in 3..={} (a frame on the wire carries at most that many)",
        fbm_nostd::wire::MAX_MARKERS
    );
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    std::fs::copy("memory.x", out.join("memory.x")).expect("memory.x is readable");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rustc-link-arg=-Tlink.x");
    if std::env::var_os("CARGO_FEATURE_DEFMT").is_some() {
        println!("cargo:rustc-link-arg=-Tdefmt.x");
    }
    let out_file = out.join("markers.rs");
    std::fs::write(
        &out_file,
        format!(
            "/// Most markers per frame (from build.rs).\npub const MARKERS: usize = {markers};\n"
        ),
    )
    .expect("OUT_DIR is writable");
    println!(
        "cargo:warning=static storage for {markers} markers ({} pairs): {} B",
        fbm_nostd::pairs(markers),
        fbm_nostd::engine::Storage::bytes(markers)
    );
}
