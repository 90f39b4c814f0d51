//! Least-squares joint centres from streamed sums (fixed-size normal equations).
//!
//! Sphere fit (DESIGN §8): child markers seen in the parent's frame move on spheres about
//! one centre c; linearised, 2 x·c + b_k = |x|² per sample of marker k. Eliminating each
//! marker's b_k leaves 2 Σ_k Cov_k c = Σ_k Cov_k(x, |x|²), a 3 × 3 system of per-marker sums.
//! SCoRE (Ehrig et al. 2006): the centre is fixed in both segments' frames,
//! R_p c_p + t_p = R_c c_c + t_c, a 6 × 6 system. Coordinates are taken about an origin `o`
//! near the joint (numerical range), and the systems are solved by a pseudo-inverse: where the
//! joint turned about one axis only (a hinge) the centre is the point of that axis nearest `o`.

use super::rigid::Pose;
use nalgebra::{Matrix3, Matrix6, SymmetricEigen, Vector3, Vector6};

/// Eigenvalues below this share of the largest are treated as zero: a direction in which the
/// data spread less than a tenth (√0.01) of the main one. A hinge's axis direction holds only
/// noise and soft tissue, orders of magnitude less; a ball joint moved 10° one way and 40°
/// the other keeps a share of about 0.07.
pub const HINGE_SHARE: f64 = 0.01;

/// Jacobi sweeps at most.
const EIGEN_ITERATIONS: usize = 256;

/// Streamed sums of one child marker's positions x (about the origin) in the parent frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SphereSums {
    /// Samples.
    pub n: u32,
    /// Σ x.
    pub s1: [f64; 3],
    /// Σ x xᵀ (row-major).
    pub s2: [f64; 9],
    /// Σ |x|².
    pub sq: f64,
    /// Σ x |x|².
    pub sxq: [f64; 3],
}

impl SphereSums {
    /// Adds one sample.
    pub fn push(&mut self, x: &Vector3<f64>) {
        let q = x.norm_squared();
        self.n = self.n.saturating_add(1);
        for a in 0..3 {
            self.s1[a] += x[a];
            self.sxq[a] += x[a] * q;
            for b in 0..3 {
                self.s2[a * 3 + b] += x[a] * x[b];
            }
        }
        self.sq += q;
    }

    /// This marker's share of the normal equations: (2 Cov(x), Cov(x, |x|²)), unnormalised.
    pub(crate) fn normal(&self) -> (Matrix3<f64>, Vector3<f64>) {
        if self.n < 2 {
            return (Matrix3::zeros(), Vector3::zeros());
        }
        let n = self.n as f64;
        let m = Vector3::from(self.s1) / n;
        let s2 = Matrix3::from_row_slice(&self.s2);
        let cov = s2 - m * m.transpose() * n;
        let cross = Vector3::from(self.sxq) - m * self.sq;
        (cov * 2.0, cross)
    }

    /// Mean position (about the origin).
    pub fn mean(&self) -> Vector3<f64> {
        Vector3::from(self.s1) / (self.n.max(1) as f64)
    }

    /// Mean squared distance to `c` (the fitted radius²).
    pub fn radius2(&self, c: &Vector3<f64>) -> f64 {
        let n = self.n.max(1) as f64;
        self.sq / n - 2.0 * self.mean().dot(c) + c.norm_squared()
    }
}

/// A solved centre and how well the data determined it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solution<V> {
    /// The centre (about the origin).
    pub x: V,
    /// Directions treated as undetermined (1 for a hinge).
    pub free: u8,
}

/// The sphere-fit centre over the markers' sums, or `None` when fewer than two directions are
/// determined (no motion to speak of).
pub fn sphere<'a>(
    sums: impl IntoIterator<Item = &'a SphereSums>,
) -> Option<Solution<Vector3<f64>>> {
    let (mut a, mut b) = (Matrix3::zeros(), Vector3::zeros());
    for s in sums {
        let (sa, sb) = s.normal();
        a += sa;
        b += sb;
    }
    let eig = SymmetricEigen::try_new(a, f64::EPSILON, EIGEN_ITERATIONS)?;
    let values = eig.eigenvalues.as_slice();
    let largest = values.iter().fold(0.0f64, |m, &v| m.max(v));
    let column = |k: usize| eig.eigenvectors.column(k).into_owned();
    let (x, free) = pseudo_solve(values, column, &b, largest);
    (free <= 1).then_some(Solution { x, free })
}

/// Streamed SCoRE normal equations: Σ AᵀA and Σ Aᵀb with A = [R_p | −R_c], b = t_c − t_p
/// (about the origin), and the frames they hold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScoreSums {
    /// Frames.
    pub n: u32,
    /// Σ AᵀA (row-major 6 × 6).
    pub ata: [f64; 36],
    /// Σ Aᵀb.
    pub atb: [f64; 6],
}

impl Default for ScoreSums {
    fn default() -> Self {
        ScoreSums {
            n: 0,
            ata: [0.0; 36],
            atb: [0.0; 6],
        }
    }
}

impl ScoreSums {
    /// Adds one frame with parent pose `p`, child pose `c`, about the origin `o`.
    pub fn push(&mut self, p: &Pose, c: &Pose, o: &Vector3<f64>) {
        // With x = o + x', the frame's equation is [R_p | −R_c] x' = (R_c o + t_c) − (R_p o + t_p).
        let b = c.apply(o) - p.apply(o);
        let mut a = [[0.0f64; 6]; 3];
        for (i, row) in a.iter_mut().enumerate() {
            for j in 0..3 {
                row[j] = p.r[(i, j)];
                row[j + 3] = -c.r[(i, j)];
            }
        }
        for u in 0..6 {
            for v in 0..6 {
                self.ata[u * 6 + v] += (0..3).map(|i| a[i][u] * a[i][v]).sum::<f64>();
            }
            self.atb[u] += (0..3).map(|i| a[i][u] * b[i]).sum::<f64>();
        }
        self.n = self.n.saturating_add(1);
    }

    /// The centre in the parent's and the child's frame (about the origin), or `None` when
    /// more than one direction is undetermined.
    pub fn solve(&self) -> Option<Solution<Vector6<f64>>> {
        let a = Matrix6::from_row_slice(&self.ata);
        let b = Vector6::from_row_slice(&self.atb);
        let eig = SymmetricEigen::try_new(a, f64::EPSILON, EIGEN_ITERATIONS)?;
        let column = |k: usize| eig.eigenvectors.column(k).into_owned();
        let (x, free) = pseudo_solve(eig.eigenvalues.as_slice(), column, &b, self.turning()?);
        // The three directions that move both centres apart are always determined.
        (free <= 1).then_some(Solution { x, free })
    }

    /// The largest eigenvalue of the system restricted to one centre moving with both frames
    /// (x = (v, v)): ½ Σ (R_p − R_c)ᵀ(R_p − R_c) = ½ (2n I − B − Bᵀ), B = Σ R_pᵀR_c. Its
    /// eigenvalues measure how far the joint turned about each axis; the large eigenvalues of
    /// the whole system (about 2n) do not, so the hinge test is taken against this one.
    fn turning(&self) -> Option<f64> {
        let n = self.n as f64;
        let b = Matrix3::from_fn(|i, j| -self.ata[i * 6 + j + 3]);
        let m = (Matrix3::identity() * (2.0 * n) - b - b.transpose()) * 0.5;
        let eig = SymmetricEigen::try_new(m, f64::EPSILON, EIGEN_ITERATIONS)?;
        Some(eig.eigenvalues.iter().fold(0.0f64, |m, &v| m.max(v)))
    }
}

/// x = Σ_k v_k (v_kᵀ b) / λ_k over the eigenpairs with λ_k above [`HINGE_SHARE`] × `scale`
/// (the minimum-norm least-squares solution); returns the count of dropped ones.
fn pseudo_solve<V>(values: &[f64], vector: impl Fn(usize) -> V, b: &V, scale: f64) -> (V, u8)
where
    V: Clone + core::ops::Mul<f64, Output = V> + core::ops::Add<V, Output = V> + Dot,
{
    let mut x = b.clone() * 0.0;
    let mut free = 0u8;
    for (k, &l) in values.iter().enumerate() {
        if scale.is_nan() || scale <= 0.0 || l <= HINGE_SHARE * scale {
            free = free.saturating_add(1);
            continue;
        }
        let v = vector(k);
        let w = v.dot_with(b) / l;
        x = x + v * w;
    }
    (x, free)
}

/// Dot product of the two vector sizes used here.
pub trait Dot {
    /// self · other.
    fn dot_with(&self, other: &Self) -> f64;
}

impl Dot for Vector3<f64> {
    fn dot_with(&self, other: &Self) -> f64 {
        self.dot(other)
    }
}

impl Dot for Vector6<f64> {
    fn dot_with(&self, other: &Self) -> f64 {
        self.dot(other)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    #[test]
    fn sphere_recovers_a_ball_joint_centre() {
        let c = Vector3::new(12.0, -30.0, 45.0);
        let offsets = [
            Vector3::new(0.0, 0.0, -200.0),
            Vector3::new(40.0, 0.0, -150.0),
        ];
        let mut sums = [SphereSums::default(); 2];
        for t in 0..200 {
            let f = t as f64 * 0.05;
            let r = Rotation3::from_euler_angles(0.6 * libm::sin(f), 0.4 * libm::sin(1.7 * f), 0.0);
            for (s, o) in sums.iter_mut().zip(offsets.iter()) {
                s.push(&(c + r * o));
            }
        }
        let got = sphere(&sums).unwrap();
        assert_eq!(got.free, 0);
        assert!((got.x - c).norm() < 1e-6, "{:?}", got.x);
        assert!((sums[0].radius2(&got.x) - 200.0f64 * 200.0).abs() < 1e-3);
    }

    #[test]
    fn sphere_on_a_hinge_takes_the_axis_point_nearest_the_origin() {
        // Rotation about the x axis through (0, 10, 20): the centre is undetermined along x.
        let c = Vector3::new(0.0, 10.0, 20.0);
        let mut sums = [SphereSums::default(); 2];
        let offsets = [
            Vector3::new(30.0, 0.0, -200.0),
            Vector3::new(-30.0, 20.0, -150.0),
        ];
        for t in 0..100 {
            let r = Rotation3::from_euler_angles(1.2 * libm::sin(t as f64 * 0.1), 0.0, 0.0);
            for (s, o) in sums.iter_mut().zip(offsets.iter()) {
                s.push(&(c + r * o));
            }
        }
        let got = sphere(&sums).unwrap();
        assert_eq!(got.free, 1);
        assert!((got.x - c).norm() < 1e-6, "{:?}", got.x);
    }

    #[test]
    fn no_motion_is_no_centre() {
        let mut s = SphereSums::default();
        for _ in 0..10 {
            s.push(&Vector3::new(1.0, 2.0, 3.0));
        }
        assert!(sphere(&[s]).is_none());
        assert!(ScoreSums::default().solve().is_none());
    }

    #[test]
    fn score_recovers_both_local_centres() {
        // Parent turns and moves; the child hangs from a ball joint at cp (parent frame), which
        // is cc in the child frame.
        let cp = Vector3::new(5.0, -20.0, -300.0);
        let cc = Vector3::new(5.0, -20.0, -300.0);
        let mut sums = ScoreSums::default();
        let o = Vector3::new(0.0, 0.0, -250.0);
        for t in 0..300 {
            let f = t as f64 * 0.03;
            let rp =
                *Rotation3::from_euler_angles(0.2 * libm::sin(f), 0.1, 0.3 * libm::cos(f)).matrix();
            let tp = Vector3::new(100.0 * f, 5.0, 900.0);
            let rel =
                *Rotation3::from_euler_angles(0.7 * libm::sin(2.1 * f), 0.5 * libm::sin(f), 0.2)
                    .matrix();
            let rc = rp * rel;
            let tc = rp * cp + tp - rc * cc;
            sums.push(&Pose { r: rp, t: tp }, &Pose { r: rc, t: tc }, &o);
        }
        let got = sums.solve().unwrap();
        assert_eq!(got.free, 0);
        let p = Vector3::new(got.x[0], got.x[1], got.x[2]) + o;
        let c = Vector3::new(got.x[3], got.x[4], got.x[5]) + o;
        assert!(
            (p - cp).norm() < 1e-6 && (c - cc).norm() < 1e-6,
            "{p:?} {c:?}"
        );
    }
}
