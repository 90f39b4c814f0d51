//! Rigid frames of segments: the rotation and translation that carry a segment's markers from
//! the reference (steady) pose to a frame, by Kabsch's method (SVD of the cross-covariance,
//! no reflection), and the angles between rotations.

use nalgebra::{Matrix3, Vector3, SVD};

/// Fewest markers a rigid frame is fitted to.
pub const MIN_MARKERS: usize = 3;

/// Least RMS spread (mm) of a frame's markers across their main line: below it the markers
/// are collinear and the rotation about that line is unknown. 5 mm is well above marker
/// noise (≤ 1 mm) and well below the spread of any real marker cluster (≥ 30 mm).
pub const MIN_SPREAD: f64 = 5.0;

/// SVD sweeps at most (3 × 3 converges in a handful).
const SVD_ITERATIONS: usize = 64;

/// A rigid motion x ↦ R x + t from the reference pose to a frame (mm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Rotation.
    pub r: Matrix3<f64>,
    /// Translation (mm).
    pub t: Vector3<f64>,
}

impl Pose {
    /// The identity (the reference pose itself).
    pub const IDENTITY: Pose = Pose {
        r: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        t: Vector3::new(0.0, 0.0, 0.0),
    };

    /// A reference-pose point carried into the frame.
    pub fn apply(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.r * x + self.t
    }

    /// A frame point carried back into the reference pose.
    pub fn invert(&self, y: &Vector3<f64>) -> Vector3<f64> {
        self.r.transpose() * (y - self.t)
    }
}

/// A point as f64.
pub fn vector(p: [f32; 3]) -> Vector3<f64> {
    Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64)
}

/// The mean of the positions of the markers `set` in `points` that are there (the origin when
/// none is).
pub fn centroid(set: impl IntoIterator<Item = u16>, points: &[Option<[f32; 3]>]) -> Vector3<f64> {
    let (mut c, mut n) = (Vector3::zeros(), 0.0);
    for p in set
        .into_iter()
        .filter_map(|i| points.get(i as usize).copied().flatten())
    {
        c += vector(p);
        n += 1.0;
    }
    c / f64::max(n, 1.0)
}

/// The pose carrying the reference positions `reference[i]` to `frame[i]` over the markers
/// `set` present in both, or `None` below [`MIN_MARKERS`] or when they are collinear.
pub fn kabsch(
    set: &[u16],
    reference: &[Option<[f32; 3]>],
    frame: &[Option<[f32; 3]>],
) -> Option<Pose> {
    let pairs = || {
        set.iter().filter_map(|&i| {
            let a = reference.get(i as usize).copied().flatten()?;
            let b = frame.get(i as usize).copied().flatten()?;
            (a.iter().chain(b.iter()).all(|v| v.is_finite())).then(|| (vector(a), vector(b)))
        })
    };
    let (mut ca, mut cb, mut n) = (Vector3::zeros(), Vector3::zeros(), 0usize);
    for (a, b) in pairs() {
        ca += a;
        cb += b;
        n += 1;
    }
    if n < MIN_MARKERS {
        return None;
    }
    ca /= n as f64;
    cb /= n as f64;
    let mut h = Matrix3::zeros();
    let mut spread = Matrix3::zeros();
    for (a, b) in pairs() {
        let (da, db) = (a - ca, b - cb);
        h += da * db.transpose();
        spread += da * da.transpose();
    }
    if !non_collinear(&spread, n) {
        return None;
    }
    let r = best_rotation(&h)?;
    Some(Pose { r, t: cb - r * ca })
}

/// The rotation `R` (no reflection) that best carries vectors `aᵢ` to `bᵢ` given their
/// weighted correlation `h` = Σ wᵢ aᵢ bᵢᵀ: maximises trace(R h), by SVD (Kabsch).
pub fn best_rotation(h: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let svd = SVD::try_new(*h, true, true, f64::EPSILON, SVD_ITERATIONS)?;
    let (u, v_t) = (svd.u?, svd.v_t?);
    let v = v_t.transpose();
    let d = (v * u.transpose()).determinant().signum();
    let fix = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d));
    Some(v * fix * u.transpose())
}

/// Whether points with scatter matrix `spread` (n points) spread at least [`MIN_SPREAD`]
/// across their main line: the scatter's middle eigenvalue, from its invariants.
fn non_collinear(spread: &Matrix3<f64>, n: usize) -> bool {
    middle_eigenvalue(spread) / n as f64 >= MIN_SPREAD * MIN_SPREAD
}

/// The middle eigenvalue of the symmetric `a`, in closed form (the trigonometric solution of
/// its characteristic cubic, Smith 1961): every rigid frame asks it, and an iterative
/// eigendecomposition there was half of a skeleton fit's time.
fn middle_eigenvalue(a: &Matrix3<f64>) -> f64 {
    let off = a[(0, 1)] * a[(0, 1)] + a[(0, 2)] * a[(0, 2)] + a[(1, 2)] * a[(1, 2)];
    let q = a.trace() / 3.0;
    if off == 0.0 {
        let mut d = [a[(0, 0)], a[(1, 1)], a[(2, 2)]];
        d.sort_unstable_by(f64::total_cmp);
        return d[1];
    }
    let sq = |x: f64| x * x;
    let p2 = sq(a[(0, 0)] - q) + sq(a[(1, 1)] - q) + sq(a[(2, 2)] - q) + 2.0 * off;
    let p = libm::sqrt(p2 / 6.0);
    let b = (a - Matrix3::identity() * q) / p;
    let phi = libm::acos((b.determinant() / 2.0).clamp(-1.0, 1.0)) / 3.0;
    let largest = q + 2.0 * p * libm::cos(phi);
    let smallest = q + 2.0 * p * libm::cos(phi + 2.0 * core::f64::consts::PI / 3.0);
    3.0 * q - largest - smallest
}

/// The angle (degrees) of the rotation taking `a` to `b`.
pub fn rotation_angle(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    let c = ((a.transpose() * b).trace() - 1.0) / 2.0;
    libm::acos(c.clamp(-1.0, 1.0)).to_degrees()
}

/// The angle (degrees) between two directions (zero vectors give 0).
pub fn direction_angle(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let (na, nb) = (a.norm(), b.norm());
    if na == 0.0 || nb == 0.0 {
        return 0.0;
    }
    libm::acos((a.dot(b) / (na * nb)).clamp(-1.0, 1.0)).to_degrees()
}

#[cfg(test)]
mod tests {
    use super::*;
    extern crate std;

    fn rot(ax: f64, ay: f64, az: f64) -> Matrix3<f64> {
        *nalgebra::Rotation3::from_euler_angles(ax, ay, az).matrix()
    }

    #[test]
    fn recovers_a_known_motion() {
        let refs = [
            [0.0, 0.0, 0.0],
            [100.0, 0.0, 0.0],
            [0.0, 80.0, 0.0],
            [30.0, 20.0, 60.0],
        ];
        let truth = Pose {
            r: rot(0.3, -0.5, 1.1),
            t: Vector3::new(10.0, -200.0, 900.0),
        };
        let reference: [Option<[f32; 3]>; 4] = refs.map(Some);
        let frame = refs.map(|p| {
            let y = truth.apply(&vector(p));
            Some([y.x as f32, y.y as f32, y.z as f32])
        });
        let got = kabsch(&[0, 1, 2, 3], &reference, &frame).unwrap();
        assert!(rotation_angle(&got.r, &truth.r) < 1e-3);
        assert!((got.t - truth.t).norm() < 1e-3);
        assert!((got.r.determinant() - 1.0).abs() < 1e-9);
    }

    #[test]
    fn the_middle_eigenvalue_matches_an_eigendecomposition() {
        let cases = [
            Matrix3::new(4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 1.0),
            Matrix3::new(2.0, 0.0, 0.0, 0.0, 5.0, 0.0, 0.0, 0.0, 1.0),
            Matrix3::new(1e4, 3.0, -2.0, 3.0, 1e-3, 0.0, -2.0, 0.0, 7.0),
            Matrix3::new(1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0),
        ];
        for a in cases {
            let mut e: std::vec::Vec<f64> =
                a.symmetric_eigen().eigenvalues.iter().copied().collect();
            e.sort_by(f64::total_cmp);
            let got = middle_eigenvalue(&a);
            assert!(
                (got - e[1]).abs() <= 1e-9 * e[2].abs().max(1.0),
                "{got} {}",
                e[1]
            );
        }
    }

    #[test]
    fn refuses_collinear_and_too_few_markers() {
        let line: [Option<[f32; 3]>; 3] = [
            Some([0.0, 0.0, 0.0]),
            Some([50.0, 0.0, 0.0]),
            Some([100.0, 1.0, 0.0]),
        ];
        assert!(kabsch(&[0, 1, 2], &line, &line).is_none());
        let two = [Some([0.0, 0.0, 0.0]), Some([50.0, 0.0, 0.0]), None];
        assert!(kabsch(&[0, 1, 2], &two, &two).is_none());
        // Out-of-range indices are skipped, not a panic.
        assert!(kabsch(&[0, 1, 9], &two, &two).is_none());
    }

    #[test]
    fn angles() {
        let a = rot(0.0, 0.0, 0.0);
        let b = rot(0.0, 0.0, 0.5);
        assert!((rotation_angle(&a, &b) - 0.5f64.to_degrees()).abs() < 1e-9);
        let x = Vector3::new(1.0, 0.0, 0.0);
        let y = Vector3::new(0.0, 2.0, 0.0);
        assert!((direction_angle(&x, &y) - 90.0).abs() < 1e-9);
        assert_eq!(direction_angle(&x, &Vector3::zeros()), 0.0);
    }
}
