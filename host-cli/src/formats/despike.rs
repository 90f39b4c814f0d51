//! Single-frame spikes: a sample thrown far off for one frame (a marker swap inside the
//! camera system's tracker, a reflection taken for the marker for one frame) and back. One
//! per hundred samples is enough to ruin the pair ranges' upper percentiles
//! (`docs/robustness.md`: ARI 1.0 → 0.29), so they are read as missing by default.
//!
//! A sample is a spike when its previous and next samples are present and it lies further
//! from their midpoint than both [`FLOOR_MM`] and [`RATIO`] times the distance between them.
//! Real motion bends a trajectory by acceleration × dt², far less than it advances across two
//! frames (2 × speed × dt) unless the marker nearly stands still, where the floor keeps
//! camera noise from counting.

use crate::formats::recording::Recording;

/// Deviations below this are never spikes (mm): far above camera noise (≤ 5 mm).
pub const FLOOR_MM: f32 = 25.0;

/// A spike lies further from its neighbours' midpoint than this many times their distance.
pub const RATIO: f32 = 2.0;

fn dist(a: [f32; 3], b: [f32; 3]) -> f32 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Whether `s` between `prev` and `next` is a spike.
pub fn is_spike(prev: [f32; 3], s: [f32; 3], next: [f32; 3]) -> bool {
    let mid = [0, 1, 2].map(|c| 0.5 * (prev[c] + next[c]));
    let dev = dist(s, mid);
    dev > FLOOR_MM && dev > RATIO * dist(prev, next)
}

/// Reads every spike of `rec` as missing (decided on the samples as recorded, so a spike
/// next to another is judged against the original neighbours); returns the count per marker.
pub fn despike(rec: &mut Recording) -> Vec<usize> {
    let (m, frames) = (rec.markers(), rec.frames());
    let mut found = vec![0usize; m];
    let mut spikes = Vec::new();
    for f in 1..frames.saturating_sub(1) {
        for (k, n) in found.iter_mut().enumerate() {
            let at = |g: usize| rec.samples[g * m + k];
            if let (Some(p), Some(s), Some(q)) = (at(f - 1), at(f), at(f + 1)) {
                if is_spike(p, s, q) {
                    spikes.push(f * m + k);
                    *n += 1;
                }
            }
        }
    }
    for i in spikes {
        rec.samples[i] = None;
    }
    found
}

/// [`despike`], with a warning on `rec` naming how many samples of which markers were spikes.
pub fn despike_with_warning(rec: &mut Recording, name: &str) {
    let found = despike(rec);
    let total: usize = found.iter().sum();
    if total == 0 {
        return;
    }
    let mut worst: Vec<(usize, &String)> = found
        .iter()
        .copied()
        .zip(&rec.labels)
        .filter(|(n, _)| *n > 0)
        .collect();
    worst.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(b.1)));
    let shown: Vec<String> = worst
        .iter()
        .take(3)
        .map(|(n, l)| format!("{l} {n}"))
        .collect();
    let more = if worst.len() > 3 { " …" } else { "" };
    rec.warnings.push(format!(
        "{name}: {total} samples of {} markers were single-frame spikes and were read as missing ({}{more}); --keep-spikes keeps them",
        worst.len(),
        shown.join(", ")
    ));
}
