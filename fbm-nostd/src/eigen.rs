//! Eigenvalues and eigenvectors of a small symmetric matrix by the cyclic Jacobi method, in
//! caller-owned storage (two n × n row-major slices), with a fixed sweep order and cap.
//!
//! Hand-written: nalgebra's `SymmetricEigen` needs a statically sized matrix (the core's
//! capacity, 512 on the host, would be a megabyte on the stack) or an allocator. Jacobi is
//! accurate to the last bits for the eigenvalues of a symmetric matrix and needs nothing
//! beyond rotations; n ≤ 64 on a device, a few hundred on a host, is well within its reach.

/// Sweeps over all off-diagonal pairs at most (convergence is quadratic: 6–10 are typical).
pub const MAX_SWEEPS: usize = 50;

/// Diagonalises the symmetric `n × n` matrix `a` (row-major, `a[i * n + j]`) in place: on
/// return its diagonal holds the eigenvalues and column `k` of `v` the eigenvector of
/// `a[k * n + k]`. Returns the sweeps run (0 for a matrix already diagonal). Slices shorter
/// than `n²` make it return 0 and leave `a` and `v` as they were.
pub fn jacobi(a: &mut [f32], v: &mut [f32], n: usize) -> usize {
    let Some(nn) = n.checked_mul(n) else {
        return 0;
    };
    if a.len() < nn || v.len() < nn {
        return 0;
    }
    for (i, x) in v[..nn].iter_mut().enumerate() {
        *x = if i % (n + 1) == 0 { 1.0 } else { 0.0 };
    }
    let total: f32 = a[..nn].iter().map(|x| x * x).sum();
    let tiny = 1e-12 * total + f32::MIN_POSITIVE;
    for sweep in 0..MAX_SWEEPS {
        let mut off = 0.0f32;
        for p in 0..n {
            for q in p + 1..n {
                off += a[p * n + q] * a[p * n + q];
            }
        }
        if off <= tiny {
            return sweep;
        }
        for p in 0..n {
            for q in p + 1..n {
                rotate(a, v, n, p, q);
            }
        }
    }
    MAX_SWEEPS
}

/// One Jacobi rotation zeroing `a[p][q]` (Golub & Van Loan, Algorithm 8.4.1).
fn rotate(a: &mut [f32], v: &mut [f32], n: usize, p: usize, q: usize) {
    let apq = a[p * n + q];
    if apq == 0.0 {
        return;
    }
    let theta = (a[q * n + q] - a[p * n + p]) / (2.0 * apq);
    let t = libm::copysignf(1.0, theta) / (libm::fabsf(theta) + libm::sqrtf(theta * theta + 1.0));
    let c = 1.0 / libm::sqrtf(t * t + 1.0);
    let s = t * c;
    for k in 0..n {
        let (akp, akq) = (a[k * n + p], a[k * n + q]);
        a[k * n + p] = c * akp - s * akq;
        a[k * n + q] = s * akp + c * akq;
    }
    for k in 0..n {
        let (apk, aqk) = (a[p * n + k], a[q * n + k]);
        a[p * n + k] = c * apk - s * aqk;
        a[q * n + k] = s * apk + c * aqk;
    }
    for k in 0..n {
        let (vkp, vkq) = (v[k * n + p], v[k * n + q]);
        v[k * n + p] = c * vkp - s * vkq;
        v[k * n + q] = s * vkp + c * vkq;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    extern crate std;
    use std::vec::Vec;

    /// A v = λ v for every pair, and V orthonormal, on a matrix with known eigenvalues.
    #[test]
    fn diagonalises_a_symmetric_matrix() {
        // Q diag(1, 2, 5, -3) Qᵀ with Q a product of two plane rotations.
        let n = 4;
        let lambda = [1.0f32, 2.0, 5.0, -3.0];
        let (c1, s1, c2, s2) = (0.6f32, 0.8f32, 0.28f32, 0.96f32);
        let mut q = [[0.0f32; 4]; 4];
        for (i, row) in q.iter_mut().enumerate() {
            row[i] = 1.0;
        }
        q[0][0] = c1;
        q[0][1] = -s1;
        q[1][0] = s1;
        q[1][1] = c1;
        let mut q2 = q;
        for row in q2.iter_mut() {
            let (x, y) = (row[2], row[3]);
            row[2] = c2 * x - s2 * y;
            row[3] = s2 * x + c2 * y;
        }
        let q2 = {
            let mut m = q2;
            for row in m.iter_mut() {
                let (x, y) = (row[1], row[2]);
                row[1] = c2 * x - s2 * y;
                row[2] = s2 * x + c2 * y;
            }
            m
        };
        let mut a: Vec<f32> = Vec::new();
        for i in 0..n {
            for j in 0..n {
                a.push((0..n).map(|k| q2[i][k] * lambda[k] * q2[j][k]).sum());
            }
        }
        let orig = a.clone();
        let mut v = std::vec![0.0f32; n * n];
        let sweeps = jacobi(&mut a, &mut v, n);
        assert!(sweeps > 0 && sweeps < MAX_SWEEPS, "{sweeps}");
        let mut got: Vec<f32> = (0..n).map(|k| a[k * n + k]).collect();
        for k in 0..n {
            for i in 0..n {
                let av: f32 = (0..n).map(|j| orig[i * n + j] * v[j * n + k]).sum();
                assert!((av - got[k] * v[i * n + k]).abs() < 1e-4, "A v = λ v");
            }
            for l in 0..n {
                let dot: f32 = (0..n).map(|i| v[i * n + k] * v[i * n + l]).sum();
                let want = if k == l { 1.0 } else { 0.0 };
                assert!((dot - want).abs() < 1e-5, "orthonormal");
            }
        }
        got.sort_by(f32::total_cmp);
        for (g, w) in got.iter().zip([-3.0, 1.0, 2.0, 5.0]) {
            assert!((g - w).abs() < 1e-4, "{got:?}");
        }
    }

    #[test]
    fn short_storage_does_nothing() {
        let mut a = [1.0f32; 3];
        assert_eq!(jacobi(&mut a, &mut [0.0; 4], 2), 0);
        assert_eq!(a, [1.0; 3]);
    }
}
