//! Segments by local-scale spectral clustering of R^E and a gap split inside each cluster
//! (`../shared/SEGMENTATION.md`): the paper's threshold clustering takes a marker into a
//! segment when its range to one seed is below one global threshold, and soft tissue puts
//! 17–31 % of real markers' nearest partner on another segment; a scale per marker and a
//! partition of the whole affinity graph do not depend on one threshold.
//!
//! 1. Local scale s_x = the `scale_neighbour`-th smallest range of marker x (self-tuning
//!    spectral clustering, Zelnik-Manor & Perona 2004); affinity A_xy = exp(−R²/(s_x·s_y)).
//! 2. Segments k = the largest gap of the normalised Laplacian's ascending eigenvalues
//!    (λ_{k+1} − λ_k over k in [2, n−1], the first on ties).
//! 3. Ng–Jordan–Weiss: the k leading eigenvectors of D^−½ A D^−½, rows normalised, k-means
//!    from a deterministic farthest-first start at the top marker (TDCB order).
//! 4. Gap split: inside each cluster, the top merge of an average-linkage dendrogram on R^E;
//!    where it is above `split_ratio` × the median of the members' nearest within-cluster
//!    ranges, the cluster is cut there, and both parts are examined again.
//!
//! Everything runs on the used markers in TDCB order, in caller-owned storage of
//! [`workspace_len`] floats: no randomness, one summation order, the same bits everywhere.

use crate::cluster::NONE;
use crate::eigen::jacobi;
use crate::ranges::RangeMatrix;

/// Floats of working storage for `n` used markers.
pub const fn workspace_len(n: usize) -> usize {
    2 * n * n
}

/// The smallest local scale, mm (computed points can be rigid to float precision).
const MIN_SCALE: f32 = 1e-3;

/// The [`merge_ratio`] from which a segment was said to "hold two" (`../shared/SEGMENTATION.md`:
/// 14 of 20 true merges flagged, 7 false alarms on the clusters it was chosen on). On every
/// labelled recording the rule was right on 11 of the 53 segments it named (precision 0.21,
/// recall 0.61) and no threshold reached 0.2, so no warning is issued any more; the rule is
/// kept to measure it (`docs/EVALUATION.md`).
pub const MAY_HOLD_TWO: f32 = 2.15;

/// Lloyd iterations of k-means at most.
const KMEANS_ITERATIONS: usize = 100;

/// Segmentation constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spectral {
    /// Which nearest range sets a marker's local scale (1 = nearest).
    pub scale_neighbour: u8,
    /// Gap split ratio (0 = no split).
    pub split_ratio: f32,
    /// The split's scale is at least this many times the median nearest range over all
    /// markers (0 = the cluster's own scale only).
    pub split_floor: f32,
}

/// Segments of the markers `order` (used markers, TDCB order): each marker's segment into
/// `cluster_of` (indexed by marker; others keep [`NONE`]), each segment's first marker in TDCB
/// order into `seeds`. Segments are numbered in TDCB order of their first marker, so segment 0
/// holds the top of the body. Returns the number of segments (0 if `work` is too short or an
/// entry of `order` is past `cluster_of`).
pub fn segments<const M: usize>(
    order: &[u16],
    r: &RangeMatrix,
    s: &Spectral,
    work: &mut [f32],
    cluster_of: &mut [u16],
    seeds: &mut [u16],
) -> usize {
    let n = order.len().min(M);
    let fits = order.iter().all(|&i| (i as usize) < cluster_of.len());
    if work.len() < workspace_len(n) || n == 0 || !fits {
        return 0;
    }
    let (a, v) = work[..workspace_len(n)].split_at_mut(n * n);
    let mut label = [0u16; M];
    fill_ranges(order, r, n, a);
    // Below 3 markers one segment (every label 0); the gap split may still cut it.
    let k = if n < 3 {
        1
    } else {
        normalised_affinity::<M>(n, s.scale_neighbour, a, v);
        jacobi(a, v, n);
        let mut rank = [0u16; M];
        let k = eigengap::<M>(a, n, &mut rank);
        embed::<M>(v, n, k, &rank, a);
        kmeans::<M>(a, n, k, v, &mut label[..n]);
        k
    };
    // The affinity and the embedding overwrote the ranges in `a`: the split needs them again.
    fill_ranges(order, r, n, a);
    let k = split::<M>(a, n, k, s, &mut label[..n], v);
    number(order, &label[..n], k, cluster_of, seeds)
}

/// R^E of the used markers as an n × n matrix; unknown ranges are 10 × the largest known.
fn fill_ranges(order: &[u16], r: &RangeMatrix, n: usize, a: &mut [f32]) {
    let mut largest = 0.0f32;
    for x in 0..n {
        for y in 0..n {
            let e = if x == y {
                0.0
            } else {
                r.get(order[x] as usize, order[y] as usize).e
            };
            a[x * n + y] = e;
            if e.is_finite() {
                largest = largest.max(e);
            }
        }
    }
    let unknown = (10.0 * largest.max(1.0)).min(f32::MAX);
    for e in a[..n * n].iter_mut() {
        if !e.is_finite() {
            *e = unknown;
        }
    }
}

/// Replaces the ranges in `a` by D^−½ A D^−½ of the local-scale affinity; `tmp` holds n floats.
fn normalised_affinity<const M: usize>(n: usize, neighbour: u8, a: &mut [f32], tmp: &mut [f32]) {
    let mut scale = [0.0f32; M];
    for x in 0..n {
        let row = &mut tmp[..n];
        row.copy_from_slice(&a[x * n..x * n + n]);
        row.sort_unstable_by(f32::total_cmp);
        // row[0] is the zero to itself.
        let kth = (neighbour.max(1) as usize).min(n - 1);
        scale[x] = row[kth].max(MIN_SCALE);
    }
    let mut degree = [0.0f32; M];
    for x in 0..n {
        let mut d = 0.0f32;
        for y in 0..n {
            let w = if x == y {
                0.0
            } else {
                // Capped so that e² never overflows to inf/inf = NaN (no measured range is
                // anywhere near 10¹⁸ mm; below the cap the value is untouched).
                let e = a[x * n + y].min(1e18);
                libm::expf(-(e * e) / (scale[x] * scale[y]))
            };
            a[x * n + y] = w;
            d += w;
        }
        degree[x] = if d > 0.0 { 1.0 / libm::sqrtf(d) } else { 0.0 };
    }
    for x in 0..n {
        for y in 0..n {
            a[x * n + y] *= degree[x] * degree[y];
        }
    }
}

/// Orders the eigenvalues μ of D^−½AD^−½ (on `a`'s diagonal) descending (λ = 1 − μ ascending)
/// into `rank`, and returns k of the largest gap λ_{k+1} − λ_k, k in [2, n−1].
fn eigengap<const M: usize>(a: &[f32], n: usize, rank: &mut [u16; M]) -> usize {
    let mut lambda = [0.0f32; M];
    for (i, r) in rank.iter_mut().enumerate().take(n) {
        *r = i as u16;
    }
    // Insertion sort, stable: n ≤ M is small and this runs once.
    for i in 1..n {
        let mut j = i;
        while j > 0 && a[rank[j - 1] as usize * (n + 1)] < a[rank[j] as usize * (n + 1)] {
            rank.swap(j - 1, j);
            j -= 1;
        }
    }
    for i in 0..n {
        lambda[i] = 1.0 - a[rank[i] as usize * (n + 1)];
    }
    let (mut best, mut k) = (f32::NEG_INFINITY, 2);
    for kk in 2..n {
        let gap = lambda[kk] - lambda[kk - 1];
        if gap > best {
            best = gap;
            k = kk;
        }
    }
    k
}

/// Rows of the k leading eigenvectors (columns `rank[..k]` of `v`), normalised, into `y`
/// (n × k, row-major).
fn embed<const M: usize>(v: &[f32], n: usize, k: usize, rank: &[u16; M], y: &mut [f32]) {
    for x in 0..n {
        let mut norm = 0.0f32;
        for c in 0..k {
            let e = v[x * n + rank[c] as usize];
            y[x * k + c] = e;
            norm += e * e;
        }
        let norm = libm::sqrtf(norm);
        if norm > 0.0 {
            for c in 0..k {
                y[x * k + c] /= norm;
            }
        }
    }
}

fn distance2(a: &[f32], b: &[f32]) -> f32 {
    a.iter().zip(b).map(|(p, q)| (p - q) * (p - q)).sum()
}

/// k-means of the n rows of `y` (n × k): farthest-first start from row 0, then Lloyd's
/// iterations until no row moves; `centres` holds k × k floats. Labels into `label`.
fn kmeans<const M: usize>(y: &[f32], n: usize, k: usize, centres: &mut [f32], label: &mut [u16]) {
    let row = |x: usize| &y[x * k..x * k + k];
    centres[..k].copy_from_slice(row(0));
    let mut nearest = [f32::INFINITY; M];
    for c in 1..k {
        let prev = &centres[(c - 1) * k..c * k];
        let mut far = (0usize, -1.0f32);
        for (x, d) in nearest.iter_mut().enumerate().take(n) {
            *d = d.min(distance2(row(x), prev));
            if *d > far.1 {
                far = (x, *d);
            }
        }
        let (dst, src) = (c * k, far.0);
        for i in 0..k {
            centres[dst + i] = y[src * k + i];
        }
    }
    label.fill(NONE);
    for _ in 0..KMEANS_ITERATIONS {
        let mut moved = false;
        for (x, l) in label.iter_mut().enumerate().take(n) {
            let mut best = (0u16, f32::INFINITY);
            for c in 0..k {
                let d = distance2(row(x), &centres[c * k..c * k + k]);
                if d < best.1 {
                    best = (c as u16, d);
                }
            }
            moved |= *l != best.0;
            *l = best.0;
        }
        if !moved {
            break;
        }
        for c in 0..k {
            let mut count = 0.0f32;
            let mut sum = [0.0f32; M];
            for (x, &l) in label.iter().enumerate().take(n) {
                if l as usize == c {
                    count += 1.0;
                    for i in 0..k {
                        sum[i] += y[x * k + i];
                    }
                }
            }
            if count > 0.0 {
                for i in 0..k {
                    centres[c * k + i] = sum[i] / count;
                }
            }
        }
    }
}

/// Gap split of every cluster (labels 0..k in `label`) on the ranges `r` (n × n); `d` holds
/// n × n floats. Returns the number of clusters after splitting.
fn split<const M: usize>(
    r: &[f32],
    n: usize,
    k: usize,
    s: &Spectral,
    label: &mut [u16],
    d: &mut [f32],
) -> usize {
    let ratio = s.split_ratio;
    let mut count = k;
    let mut c = 0;
    // The recording's noise floor: its markers' median nearest range.
    let everyone: [u16; M] = core::array::from_fn(|i| i as u16);
    let floor = s.split_floor * nearest_median::<M>(r, n, &everyone[..n.min(M)]);
    // Each pass over cluster c either leaves it whole (c advances) or cuts a new cluster
    // off it (count grows by one, at most n clusters in all).
    while c < count && count < n && ratio > 0.0 {
        let mut members = [0u16; M];
        let mut m = 0;
        for (x, &l) in label.iter().enumerate() {
            if l as usize == c {
                members[m] = x as u16;
                m += 1;
            }
        }
        let mut group = [0u16; M];
        match top_merge::<M>(r, n, &members[..m], d, &mut group) {
            Some((height, cut))
                if height > ratio * nearest_median::<M>(r, n, &members[..m]).max(floor) =>
            {
                for (i, &x) in members[..m].iter().enumerate() {
                    if group[i] == cut {
                        label[x as usize] = count as u16;
                    }
                }
                count += 1;
            }
            _ => c += 1,
        }
    }
    count
}

/// Median over `members` (at most `M`) of each one's smallest `range` to another member.
fn nearest_median_by<const M: usize>(members: &[u16], range: impl Fn(u16, u16) -> f32) -> f32 {
    let m = members.len().min(M);
    let mut near = [0.0f32; M];
    for (i, &x) in members.iter().take(m).enumerate() {
        near[i] = members
            .iter()
            .filter(|&&y| y != x)
            .map(|&y| range(x, y))
            .fold(f32::INFINITY, f32::min);
    }
    median(&mut near[..m])
}

/// [`nearest_median_by`] on the local n × n ranges `r`.
fn nearest_median<const M: usize>(r: &[f32], n: usize, members: &[u16]) -> f32 {
    nearest_median_by::<M>(members, |x, y| r[x as usize * n + y as usize])
}

/// The last merge of average linkage on `members` (at least 3, at most `M`): its height and
/// the group (in `group`, by position in `members`) of one of the two sides it joins.
fn top_merge<const M: usize>(
    r: &[f32],
    n: usize,
    members: &[u16],
    d: &mut [f32],
    group: &mut [u16; M],
) -> Option<(f32, u16)> {
    let m = members.len();
    if !(3..=M).contains(&m) {
        return None;
    }
    // d: group distances (m × m); size and liveness of each group, each member's group.
    for i in 0..m {
        for j in 0..m {
            d[i * m + j] = r[members[i] as usize * n + members[j] as usize];
        }
    }
    let mut size = [0.0f32; M];
    let mut live = [false; M];
    for i in 0..m {
        size[i] = 1.0;
        group[i] = i as u16;
        live[i] = true;
    }
    let mut last = None;
    for step in 0..m - 1 {
        let mut best = (0usize, 0usize, f32::INFINITY);
        for i in 0..m {
            for j in i + 1..m {
                if live[i] && live[j] && d[i * m + j] < best.2 {
                    best = (i, j, d[i * m + j]);
                }
            }
        }
        let (i, j, h) = best;
        if !h.is_finite() {
            return None;
        }
        last = Some((h, j as u16));
        // Lance–Williams for average linkage: j joins i.
        for x in 0..m {
            if live[x] && x != i && x != j {
                let v = (size[i] * d[i * m + x] + size[j] * d[j * m + x]) / (size[i] + size[j]);
                d[i * m + x] = v;
                d[x * m + i] = v;
            }
        }
        size[i] += size[j];
        // The side joined last keeps j's label (the cut); every other merge relabels.
        if step + 2 < m {
            for g in group.iter_mut().take(m) {
                if *g == j as u16 {
                    *g = i as u16;
                }
            }
        }
        live[j] = false;
    }
    last
}

/// The merge ratio of the markers `members` (3 to `M` of them): the top merge height of their
/// average-linkage dendrogram on R^E ÷ the median of their nearest ranges to each other.
/// NaN when it cannot be computed (fewer than 3 or more than `M` markers, too short `work`:
/// 2·m² floats).
pub fn merge_ratio<const M: usize>(r: &RangeMatrix, members: &[u16], work: &mut [f32]) -> f32 {
    let m = members.len();
    if m < 3 || m > M || work.len() < workspace_len(m) {
        return f32::NAN;
    }
    let (local, d) = work[..workspace_len(m)].split_at_mut(m * m);
    fill_ranges(members, r, m, local);
    let mut all = [0u16; M];
    for (i, x) in all.iter_mut().enumerate().take(m) {
        *x = i as u16;
    }
    let near = nearest_median::<M>(local, m, &all[..m]);
    let mut group = [0u16; M];
    match top_merge::<M>(local, m, &all[..m], d, &mut group) {
        Some((h, _)) if near > 0.0 => h / near,
        _ => f32::NAN,
    }
}

/// The median of the nearest within-group R^E of the markers `members` (at least 2).
pub fn nearest_within<const M: usize>(r: &RangeMatrix, members: &[u16]) -> f32 {
    if members.len().min(M) < 2 {
        return f32::NAN;
    }
    nearest_median_by::<M>(members, |x, y| r.get(x as usize, y as usize).e)
}

fn median(v: &mut [f32]) -> f32 {
    let m = v.len();
    v.sort_unstable_by(f32::total_cmp);
    if m % 2 == 1 {
        v[m / 2]
    } else {
        0.5 * (v[m / 2 - 1] + v[m / 2])
    }
}

/// Renumbers clusters in TDCB order of their first marker; writes `cluster_of` and `seeds`.
fn number(
    order: &[u16],
    label: &[u16],
    k: usize,
    cluster_of: &mut [u16],
    seeds: &mut [u16],
) -> usize {
    cluster_of.fill(NONE);
    let mut count = 0;
    for (x, &l) in label.iter().enumerate() {
        if cluster_of[order[x] as usize] != NONE || l as usize >= k {
            continue;
        }
        if count >= seeds.len() {
            break;
        }
        seeds[count] = order[x];
        for (y, &l2) in label.iter().enumerate().skip(x) {
            if l2 == l {
                cluster_of[order[y] as usize] = count as u16;
            }
        }
        count += 1;
    }
    count
}

#[cfg(test)]
mod tests;
