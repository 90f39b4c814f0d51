//! The hull a segment's markers span at the steady pose, as triangles of marker indices: the
//! viewer draws those triangles at every frame's positions, so the hull follows the segment
//! (its markers move rigidly, so the steady pose's triangulation stays a hull's).
//!
//! Three or more markers in general position: the 3-D convex hull (`chull`). Markers on one
//! plane (always for three; often for markers on a flat strap) have no volume, so they get
//! the 2-D hull in their best-fit plane, as a fan.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// Triangles (indices into `points`) of the hull of `points`; empty below three points.
pub fn triangles(points: &[[f32; 3]]) -> Vec<[usize; 3]> {
    if points.len() < 3 {
        return Vec::new();
    }
    let (centre, s) = scatter(points);
    let e = s.symmetric_eigen();
    if flatness(&e.eigenvalues) > 0.05 && points.len() >= 4 {
        if let Some(t) = solid(points) {
            return t;
        }
    }
    planar(points, centre, &e)
}

/// Thickness across the best-fit plane relative to the spread (0 = flat), from the
/// eigenvalues of the points' scatter.
fn flatness(eig: &Vector3<f64>) -> f64 {
    let largest = eig.max().max(1e-12);
    (eig.min().max(0.0) / largest).sqrt()
}

/// Centroid and scatter matrix of `points`.
fn scatter(points: &[[f32; 3]]) -> (Vector3<f64>, Matrix3<f64>) {
    let v = |p: &[f32; 3]| Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64);
    let c = points.iter().map(v).sum::<Vector3<f64>>() / points.len() as f64;
    let s = points
        .iter()
        .map(|p| (v(p) - c) * (v(p) - c).transpose())
        .sum::<Matrix3<f64>>();
    (c, s)
}

/// The 3-D convex hull, mapped back to indices of `points`.
fn solid(points: &[[f32; 3]]) -> Option<Vec<[usize; 3]>> {
    let pts: Vec<Vec<f64>> = points
        .iter()
        .map(|p| p.iter().map(|&x| x as f64).collect())
        .collect();
    let hull = chull::ConvexHullWrapper::try_new(&pts, None).ok()?;
    let (vertices, indices) = hull.vertices_indices();
    let original: Vec<usize> = vertices
        .iter()
        .map(|v| pts.iter().position(|p| p == v))
        .collect::<Option<_>>()?;
    // chull walks its faces in a hash map's order, which changes from run to run: each
    // triangle starts at its smallest index (its winding kept) and the list is sorted, so the
    // same points give the same page.
    let mut t: Vec<[usize; 3]> = indices
        .chunks_exact(3)
        .map(|c| canonical([original[c[0]], original[c[1]], original[c[2]]]))
        .collect();
    t.sort_unstable();
    (!t.is_empty()).then_some(t)
}

/// `t` rotated to start at its smallest index, keeping its winding.
fn canonical(t: [usize; 3]) -> [usize; 3] {
    let k = (0..3).min_by_key(|&k| t[k]).unwrap_or(0);
    [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
}

/// The 2-D convex hull of `points` in their best-fit plane, as a fan of triangles.
fn planar(
    points: &[[f32; 3]],
    c: Vector3<f64>,
    e: &SymmetricEigen<f64, nalgebra::U3>,
) -> Vec<[usize; 3]> {
    // The two largest axes span the plane.
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| e.eigenvalues[b].total_cmp(&e.eigenvalues[a]));
    let (u, w) = (
        e.eigenvectors.column(order[0]),
        e.eigenvectors.column(order[1]),
    );
    let flat: Vec<(f64, f64)> = points
        .iter()
        .map(|p| {
            let d = Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64) - c;
            (d.dot(&u), d.dot(&w))
        })
        .collect();
    let ring = outline(&flat);
    (1..ring.len().saturating_sub(1))
        .map(|k| [ring[0], ring[k], ring[k + 1]])
        .collect()
}

/// Indices of the 2-D convex hull of `p` in order around it (Andrew's monotone chain); the
/// two ends when all of `p` lie on one line.
pub fn outline(p: &[(f64, f64)]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..p.len()).collect();
    idx.sort_by(|&a, &b| p[a].0.total_cmp(&p[b].0).then(p[a].1.total_cmp(&p[b].1)));
    let cross = |o: usize, a: usize, b: usize| {
        (p[a].0 - p[o].0) * (p[b].1 - p[o].1) - (p[a].1 - p[o].1) * (p[b].0 - p[o].0)
    };
    let mut hull: Vec<usize> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let seq: Vec<usize> = match pass {
            0 => idx.clone(),
            _ => idx.iter().rev().copied().collect(),
        };
        for i in seq {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], i) <= 0.0
            {
                hull.pop();
            }
            hull.push(i);
        }
        hull.pop();
    }
    match (hull.len() < 3, idx.first(), idx.last()) {
        (true, Some(&a), Some(&b)) if a != b => vec![a, b],
        _ => hull,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_points_give_the_same_triangles_every_time() {
        let pts: Vec<[f32; 3]> = (0..12)
            .map(|i| {
                let a = i as f32 * 0.9;
                [
                    40.0 * a.cos(),
                    30.0 * a.sin(),
                    5.0 * (i as f32) * (i % 3) as f32,
                ]
            })
            .collect();
        let first = triangles(&pts);
        for _ in 0..20 {
            assert_eq!(triangles(&pts), first);
        }
        assert_eq!(canonical([7, 2, 5]), [2, 5, 7]);
        assert_eq!(canonical([5, 7, 2]), [2, 5, 7]);
    }

    #[test]
    fn a_cube_has_twelve_triangles_over_its_corners() {
        let mut pts = Vec::new();
        for i in 0..8 {
            pts.push([
                (i & 1) as f32 * 10.0,
                ((i >> 1) & 1) as f32 * 10.0,
                (i >> 2) as f32 * 10.0,
            ]);
        }
        pts.push([5.0, 5.0, 5.0]); // inside: on no triangle
        let t = triangles(&pts);
        assert_eq!(t.len(), 12, "{t:?}");
        assert!(t.iter().flatten().all(|&i| i < 8));
    }

    #[test]
    fn flat_markers_get_a_fan_over_their_outline() {
        // A square and its centre on the plane z = x: two triangles over the four corners.
        let pts = [
            [0.0, 0.0, 0.0],
            [10.0, 0.0, 10.0],
            [10.0, 10.0, 10.0],
            [0.0, 10.0, 0.0],
            [5.0, 5.0, 5.0],
        ];
        let t = triangles(&pts);
        assert_eq!(t.len(), 2, "{t:?}");
        assert!(t.iter().flatten().all(|&i| i < 4));
        assert_eq!(triangles(&pts[..3]).len(), 1);
        assert!(triangles(&pts[..2]).is_empty());
    }
}
