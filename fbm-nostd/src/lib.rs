//! Functional Body Mesh (Skurowski & Pawlyta 2016) inference as a `no_std`, allocation-free,
//! streaming core.
//!
//! Data flows one way through the stages:
//! [`ranges`] (per-pair streaming percentiles) → [`gmm`] + [`threshold`] (relationship classes)
//! → [`steady`] + [`tdcb`] (processing order) → [`spectral`] (segments; the paper's
//! [`cluster`] on request) → [`spanning`] (tree; the paper's [`parents`] voting on request)
//! → [`model::Model`], then [`skeleton`] (joint centres, a pass over the frames again).
//! [`engine::Engine`] drives the whole chain frame by frame;
//! [`infer::infer_from_ranges`] runs every stage after `ranges` on ranges computed elsewhere
//! (the host's exact mode).
#![no_std]
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]

// clap's derived code names `std`; the feature is for hosts only.
#[cfg(feature = "clap")]
extern crate std;

pub mod cluster;
pub mod eigen;
pub mod engine;
pub mod error;
pub mod filter;
pub mod gmm;
pub mod infer;
pub mod linkage;
pub mod math;
pub mod model;
pub mod params;
pub mod parents;
pub mod ranges;
pub mod skeleton;
pub mod spanning;
pub mod spectral;
pub mod steady;
pub mod tdcb;
pub mod threshold;
#[cfg(feature = "wire")]
pub mod wire;

pub use engine::Engine;
pub use error::Error;
pub use model::Model;
pub use params::Params;

/// Number of unordered marker pairs for `m` markers: m(m−1)/2.
pub const fn pairs(m: usize) -> usize {
    if m < 2 {
        0
    } else {
        m * (m - 1) / 2
    }
}

/// Floats of the scratch buffer inference needs for `m` markers: the pair values the mixture
/// fits sort, or the spectral segmentation's two m × m matrices, whichever is larger (none
/// below two markers). The engine finds them in its spent pair table.
pub const fn scratch_len(m: usize) -> usize {
    if m < 2 {
        return 0;
    }
    let w = spectral::workspace_len(m);
    if w > pairs(m) {
        w
    } else {
        pairs(m)
    }
}

/// Index of pair (a, b), a < b, in the row-major upper-triangle order used by every pair table.
pub const fn pair_index(m: usize, a: usize, b: usize) -> usize {
    // Rows 0..a hold (m-1) + (m-2) + ... + (m-a) pairs.
    a * (2 * m - a - 1) / 2 + (b - a - 1)
}

/// Index of the pair of two distinct markers in either order.
pub const fn pair_of(m: usize, i: usize, j: usize) -> usize {
    if i < j {
        pair_index(m, i, j)
    } else {
        pair_index(m, j, i)
    }
}

/// The pair (a, b) at position `p` of the pair table for `m` markers (inverse of [`pair_index`]).
pub fn pair_at(m: usize, p: usize) -> (usize, usize) {
    let mut a = 0;
    let mut start = 0;
    while a + 1 < m {
        let row = m - a - 1;
        if p < start + row {
            return (a, a + 1 + (p - start));
        }
        start += row;
        a += 1;
    }
    (m.saturating_sub(2), m.saturating_sub(1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pair_indexing_round_trips() {
        for m in 2..20 {
            let mut p = 0;
            for a in 0..m {
                for b in a + 1..m {
                    assert_eq!(pair_index(m, a, b), p);
                    assert_eq!(pair_at(m, p), (a, b));
                    p += 1;
                }
            }
            assert_eq!(p, pairs(m));
        }
    }
}
