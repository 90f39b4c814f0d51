//! The baseline: Gløersen & Federolf 2016 ("Predicting missing marker trajectories in human
//! motion data using marker intercorrelations", PLoS ONE 11(3): e0152616), strategy R2,
//! written here from the paper's description and its published procedure (the constants
//! are theirs). The trajectories, less the mean trajectory of the markers that have no gap,
//! are normalised and weighted by each marker's distance to the missing one; the principal
//! components of the frames without gaps and of the same frames with the missing marker's
//! coordinates zeroed give a map from the second to the first, which reconstructs the
//! missing coordinates. One missing marker at a time; markers with gaps far from it, or
//! whose gaps overlap its, are left out of its reconstruction.

use super::gaps;
use crate::recording::Recording;
use nalgebra::DMatrix;

/// σ of the distance weights exp(−d²/2σ²), mm.
pub const WEIGHT_SCALE: f64 = 200.0;
/// Weight of the missing marker's own coordinates.
pub const MISSING_WEIGHT: f64 = 0.02;
/// Markers with gaps farther than this × the mean distance to the missing one are left out.
pub const DISTAL: f64 = 0.5;
/// Principal components kept: until their singular values sum to this share.
pub const MIN_CUMULATIVE: f64 = 0.99;
/// Frames, evenly spaced, over which the mean distances between markers are taken.
const DISTANCE_FRAMES: usize = 500;

/// `rec` with the gaps of every marker filled by strategy R2, where the recording has frames
/// to learn from (a sample it cannot predict stays missing).
pub fn fill(rec: &Recording) -> Recording {
    let (n, m) = (rec.frames(), rec.markers());
    let mut out = rec.clone();
    let gapped: Vec<usize> = {
        let mut g: Vec<usize> = gaps(rec).iter().map(|g| g.marker).collect();
        g.dedup();
        g
    };
    let complete: Vec<usize> = (0..m).filter(|j| !gapped.contains(j)).collect();
    if gapped.is_empty() || complete.is_empty() || n < 3 {
        return out;
    }
    let mut d = DMatrix::from_fn(n, 3 * m, |f, c| {
        rec.frame(f)[c / 3].map_or(f64::NAN, |p| f64::from(p[c % 3]))
    });
    // The mean trajectory of the markers without gaps: a frame moving with the subject.
    let mean: Vec<[f64; 3]> = (0..n)
        .map(|f| {
            let k = complete.len() as f64;
            [0, 1, 2].map(|a| complete.iter().map(|&j| d[(f, 3 * j + a)]).sum::<f64>() / k)
        })
        .collect();
    for f in 0..n {
        for c in 0..3 * m {
            d[(f, c)] -= mean[f][c % 3];
        }
    }
    let distances = mean_distances(&d, &gapped);
    for (gi, &i) in gapped.iter().enumerate() {
        let Some(filled) = one_marker(&d, &gapped, &distances[gi], i) else {
            continue;
        };
        for (f, p) in filled {
            let p = [0, 1, 2].map(|a| (p[a] + mean[f][a]) as f32);
            if p.iter().all(|v| v.is_finite()) {
                out.samples[f * m + i] = Some(p);
            }
        }
    }
    out
}

/// Per marker with gaps, its mean distance to every marker (mm) over up to
/// [`DISTANCE_FRAMES`] evenly spaced frames where both are present.
fn mean_distances(d: &DMatrix<f64>, gapped: &[usize]) -> Vec<Vec<f64>> {
    let (n, m) = (d.nrows(), d.ncols() / 3);
    let step = (n / DISTANCE_FRAMES).max(1);
    gapped
        .iter()
        .map(|&i| {
            (0..m)
                .map(|j| {
                    let (mut s, mut k) = (0.0, 0.0);
                    for f in (0..n).step_by(step) {
                        let e: f64 = (0..3)
                            .map(|a| (d[(f, 3 * i + a)] - d[(f, 3 * j + a)]).powi(2))
                            .sum::<f64>()
                            .sqrt();
                        if e.is_finite() {
                            s += e;
                            k += 1.0;
                        }
                    }
                    if k > 0.0 {
                        s / k
                    } else {
                        f64::NAN
                    }
                })
                .collect()
        })
        .collect()
}

/// Marker `i`'s missing frames, reconstructed (in the mean-trajectory frame of `d`).
fn one_marker(
    d: &DMatrix<f64>,
    gapped: &[usize],
    dist: &[f64],
    i: usize,
) -> Option<Vec<(usize, [f64; 3])>> {
    let n = d.nrows();
    let finite: Vec<f64> = dist.iter().copied().filter(|v| v.is_finite()).collect();
    let thresh = DISTAL * finite.iter().sum::<f64>() / finite.len().max(1) as f64;
    let missing_i: Vec<usize> = (0..n).filter(|&f| d[(f, 3 * i)].is_nan()).collect();
    let mut w = d.clone();
    let zero = |w: &mut DMatrix<f64>, j: usize| {
        for c in 3 * j..3 * j + 3 {
            w.column_mut(c).fill(0.0);
        }
    };
    for &j in gapped.iter().filter(|&&j| j != i) {
        // A distance never measured (NaN) counts as far.
        let far = dist[j].is_nan() || dist[j] > thresh;
        let overlaps = missing_i.iter().any(|&f| d[(f, 3 * j)].is_nan());
        if far || overlaps {
            zero(&mut w, j);
        }
    }
    let complete: Vec<usize> = (0..n)
        .filter(|&f| w.row(f).iter().all(|v| !v.is_nan()))
        .collect();
    let rows: Vec<usize> = complete.iter().chain(&missing_i).copied().collect();
    let got = reconstruct(&w.select_rows(&rows), dist, gapped, i, complete.len())?;
    Some(
        missing_i
            .iter()
            .enumerate()
            .map(|(k, &f)| {
                let r = complete.len() + k;
                (f, [0, 1, 2].map(|a| got[(r, 3 * i + a)]))
            })
            .collect(),
    )
}

/// Reconstructs the columns of marker `i` in the rows of `sub` after its first `known` rows
/// (the frames without gaps): the paper's equation 1 on weighted, normalised coordinates.
fn reconstruct(
    sub: &DMatrix<f64>,
    dist: &[f64],
    gapped: &[usize],
    i: usize,
    known: usize,
) -> Option<DMatrix<f64>> {
    let cols = sub.ncols();
    if known < 2 {
        return None;
    }
    let weight: Vec<f64> = (0..cols / 3)
        .map(|j| {
            if gapped.contains(&j) && j == i {
                MISSING_WEIGHT
            } else {
                let e = if dist[j].is_finite() {
                    dist[j]
                } else {
                    f64::INFINITY
                };
                (-e * e / (2.0 * WEIGHT_SCALE * WEIGHT_SCALE)).exp()
            }
        })
        .collect();
    let gap_cols = |c: usize| c / 3 == i;
    let no_gaps = sub.rows(0, known).into_owned();
    let mut zeros = no_gaps.clone();
    let mut m_zeros = sub.clone();
    for c in (0..cols).filter(|&c| gap_cols(c)) {
        zeros.column_mut(c).fill(0.0);
        m_zeros.column_mut(c).fill(0.0);
    }
    let (mean_n, std_n) = moments(&no_gaps);
    let (mean_z, _) = moments(&zeros);
    let scale = |c: usize| weight[c / 3] / std_n[c];
    let normalise = |x: &mut DMatrix<f64>, mean: &[f64]| {
        for (c, mu) in mean.iter().enumerate() {
            let s = scale(c);
            x.column_mut(c).apply(|v| *v = (*v - mu) * s);
        }
    };
    let mut n_norm = no_gaps;
    normalise(&mut n_norm, &mean_n);
    normalise(&mut zeros, &mean_z);
    normalise(&mut m_zeros, &mean_z);
    let (v_n, sv_n) = principal(&n_norm)?;
    let (v_z, sv_z) = principal(&zeros)?;
    let k = kept(&sv_n).max(kept(&sv_z));
    let (v_n, v_z) = (v_n.columns(0, k), v_z.columns(0, k));
    let t = v_n.transpose() * v_z;
    let mut r = &m_zeros * v_z * t * v_n.transpose();
    for (c, mu) in mean_n.iter().enumerate() {
        let s = scale(c);
        r.column_mut(c).apply(|v| *v = mu + *v / s);
    }
    Some(r)
}

/// Column means and population standard deviations (a zero deviation taken as 1).
fn moments(x: &DMatrix<f64>) -> (Vec<f64>, Vec<f64>) {
    let n = x.nrows().max(1) as f64;
    let mean: Vec<f64> = x.column_iter().map(|c| c.sum() / n).collect();
    let std = x
        .column_iter()
        .zip(&mean)
        .map(|(c, mu)| {
            let s = (c.iter().map(|v| (v - mu).powi(2)).sum::<f64>() / n).sqrt();
            if s > 0.0 {
                s
            } else {
                1.0
            }
        })
        .collect();
    (mean, std)
}

/// Iterations the SVD may take before the fill gives up on it.
const SVD_ITERATIONS: usize = 2000;

/// The principal directions of `x` (rows = observations, already centred) as columns,
/// ordered by decreasing singular value of x / √(rows − 1), with those values.
fn principal(x: &DMatrix<f64>) -> Option<(DMatrix<f64>, Vec<f64>)> {
    let y = x / ((x.nrows() as f64 - 1.0).max(1.0)).sqrt();
    // Bounded: nalgebra's unbounded SVD never returns on some inputs (a non-finite value, or
    // a matrix it cannot converge on), which hung a fill.
    if !y.iter().all(|v| v.is_finite()) {
        return None;
    }
    let svd = y.try_svd(false, true, f64::EPSILON, SVD_ITERATIONS)?;
    let v_t = svd.v_t?;
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
    let v = DMatrix::from_fn(x.ncols(), order.len(), |r, c| v_t[(order[c], r)]);
    let sv = order.iter().map(|&k| svd.singular_values[k]).collect();
    Some((v, sv))
}

/// How many of the singular values `sv` (decreasing) reach [`MIN_CUMULATIVE`] of their sum.
fn kept(sv: &[f64]) -> usize {
    let total: f64 = sv.iter().sum();
    let mut run = 0.0;
    for (k, s) in sv.iter().enumerate() {
        run += s;
        if run >= MIN_CUMULATIVE * total {
            return k + 1;
        }
    }
    sv.len().max(1)
}

#[cfg(test)]
mod tests {
    use super::super::tests::recording;
    use super::*;

    /// Markers that move as fixed linear combinations of two signals (a rank-2 motion): the
    /// principal components hold the missing marker's coordinates exactly.
    #[test]
    fn a_low_rank_motion_is_reconstructed() {
        let at = |f: usize, i: usize| {
            let (a, b) = (
                (f as f64 * 0.05).sin() * 100.0,
                (f as f64 * 0.031).cos() * 80.0,
            );
            let k = i as f64;
            [
                (a * (1.0 + 0.1 * k) + 10.0 * k) as f32,
                (b * (0.5 + 0.2 * k) - a * 0.1 * k) as f32,
                (a * 0.3 - b * 0.2 * k + 50.0 * k) as f32,
            ]
        };
        let rec = recording(400, 6, |f, i| {
            let gone = i == 2 && (150..200).contains(&f);
            (!gone).then(|| at(f, i))
        });
        let out = fill(&rec);
        for f in 150..200 {
            let (got, want) = (out.frame(f)[2].unwrap(), at(f, 2));
            let d = crate::prepare::despike::dist(got, want);
            assert!(d < 0.5, "frame {f}: {d} mm");
        }
        assert_eq!(out.frame(10), rec.frame(10));
    }
}
