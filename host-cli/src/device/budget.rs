//! Memory the core needs for a given number of markers, measured from the core's own types.

use fbm_nostd::engine::Storage;
use fbm_nostd::ranges::{PairRanges, PairState};
use fbm_nostd::steady::Tracker;
use fbm_nostd::Model;
use serde::Serialize;
use std::mem::size_of;

/// The storage budget of the streaming core.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Budget {
    /// Markers.
    pub markers: usize,
    /// Pairs.
    pub pairs: usize,
    /// Streaming state per pair (both measures).
    pub bytes_per_pair: usize,
    /// Pair table (`pairs × bytes_per_pair`).
    pub pair_table_bytes: usize,
    /// Final ranges (`pairs × 8`), used by `finish`.
    pub ranges_bytes: usize,
    /// Scratch of `finish` beyond these tables: none, the spent pair table serves (it holds
    /// more than the mixture fits' sort buffer and the spectral segmentation's matrices).
    pub scratch_bytes: usize,
    /// Per-marker state (tracker and model).
    pub per_marker_bytes: usize,
    /// Fixed part of tracker and model.
    pub fixed_bytes: usize,
    /// Everything: pair table, finish buffers, per-marker and fixed state.
    pub total_bytes: usize,
}

fn fixed_and_per_marker() -> (usize, usize) {
    let a = size_of::<Tracker<32>>() + size_of::<Model<32>>();
    let b = size_of::<Tracker<64>>() + size_of::<Model<64>>();
    let per = (b - a) / 32;
    (a - 32 * per, per)
}

/// The budget for `markers` markers.
pub fn budget(markers: usize) -> Budget {
    let pairs = fbm_nostd::pairs(markers);
    let (fixed, per) = fixed_and_per_marker();
    let bpp = size_of::<PairState>();
    let ranges = pairs * size_of::<PairRanges>();
    let scratch = 0;
    debug_assert_eq!(pairs * bpp + ranges + scratch, Storage::bytes(markers));
    debug_assert!(fbm_nostd::scratch_len(markers) * size_of::<f32>() <= pairs * bpp);
    Budget {
        markers,
        pairs,
        bytes_per_pair: bpp,
        pair_table_bytes: pairs * bpp,
        ranges_bytes: ranges,
        scratch_bytes: scratch,
        per_marker_bytes: per,
        fixed_bytes: fixed,
        total_bytes: Storage::bytes(markers) + markers * per + fixed,
    }
}
