//! A small incremental convex hull in space with exact `orient3d`.
//!
//! Used to triangulate a few feature points on the sphere (the hull of points on a sphere
//! is their spherical Delaunay triangulation) for the feature-order check, and by the tests
//! to generate random closed genus-0 meshes. O(n · F) time, which is fine for the sizes
//! involved (features: tens; test meshes: a few thousand points).

use std::collections::HashMap;

use crate::kernel::plane::orient2d;
use crate::kernel::space::orient3d;
use crate::kernel::{Point3, Sign};

/// The convex hull of `points` as outward-oriented (counterclockwise seen from outside)
/// triangles indexing `points`. Points inside the hull or on its surface but not needed as
/// corners are left out. `None` when all points are coplanar (no solid hull).
///
/// # Complexity
/// O(n · F) exact orientation tests.
pub fn convex_hull(points: &[Point3]) -> Option<Vec<[u32; 3]>> {
    let n = points.len();
    if n < 4 || n >= u32::MAX as usize {
        return None;
    }
    // Initial tetrahedron, chosen exactly: a second distinct point, a third not collinear,
    // a fourth not coplanar.
    let p0 = 0usize;
    let p1 = (1..n).find(|&i| points[i] != points[p0])?;
    let collinear = |a: Point3, b: Point3, c: Point3| {
        orient2d([a[0], a[1]], [b[0], b[1]], [c[0], c[1]]).is_zero()
            && orient2d([a[1], a[2]], [b[1], b[2]], [c[1], c[2]]).is_zero()
            && orient2d([a[0], a[2]], [b[0], b[2]], [c[0], c[2]]).is_zero()
    };
    let p2 = (1..n).find(|&i| !collinear(points[p0], points[p1], points[i]))?;
    let p3 = (1..n).find(|&i| !orient3d(points[p0], points[p1], points[p2], points[i]).is_zero())?;
    let mut faces: Vec<[u32; 3]> = Vec::new();
    let mut alive: Vec<bool> = Vec::new();
    let (a, b, c, d) = (p0 as u32, p1 as u32, p2 as u32, p3 as u32);
    // orient3d(a, b, c, d) Positive: d is on the normal side of (a, b, c), so (a, b, c)
    // faces inward; flip.
    let base = if orient3d(points[p0], points[p1], points[p2], points[p3]) == Sign::Positive {
        [[a, c, b], [a, b, d], [b, c, d], [c, a, d]]
    } else {
        [[a, b, c], [a, d, b], [b, d, c], [c, d, a]]
    };
    for f in base {
        faces.push(f);
        alive.push(true);
    }
    // Directed edge (u, v) → the live face that contains it.
    let mut edge_face: HashMap<(u32, u32), usize> = HashMap::new();
    for (i, f) in faces.iter().enumerate() {
        for k in 0..3 {
            edge_face.insert((f[k], f[(k + 1) % 3]), i);
        }
    }
    let visible = |f: &[u32; 3], p: Point3| {
        orient3d(
            points[f[0] as usize],
            points[f[1] as usize],
            points[f[2] as usize],
            p,
        ) == Sign::Positive
    };
    let mut seen_faces: Vec<usize> = Vec::new();
    for (i, &p) in points.iter().enumerate() {
        if i == p0 || i == p1 || i == p2 || i == p3 {
            continue;
        }
        seen_faces.clear();
        seen_faces.extend((0..faces.len()).filter(|&f| alive[f] && visible(&faces[f], p)));
        if seen_faces.is_empty() {
            continue; // inside or on the hull
        }
        let mut is_seen = HashMap::with_capacity(seen_faces.len());
        for &f in &seen_faces {
            is_seen.insert(f, ());
        }
        // Horizon: edges of visible faces whose twin lies in an invisible face.
        let mut horizon: Vec<(u32, u32)> = Vec::new();
        for &f in &seen_faces {
            let t = faces[f];
            for k in 0..3 {
                let (u, v) = (t[k], t[(k + 1) % 3]);
                match edge_face.get(&(v, u)) {
                    Some(g) if is_seen.contains_key(g) => {}
                    _ => horizon.push((u, v)),
                }
            }
        }
        for &f in &seen_faces {
            alive[f] = false;
            let t = faces[f];
            for k in 0..3 {
                edge_face.remove(&(t[k], t[(k + 1) % 3]));
            }
        }
        for (u, v) in horizon {
            let idx = faces.len();
            let t = [u, v, i as u32];
            faces.push(t);
            alive.push(true);
            for k in 0..3 {
                edge_face.insert((t[k], t[(k + 1) % 3]), idx);
            }
        }
    }
    Some(
        faces
            .into_iter()
            .zip(alive)
            .filter(|(_, a)| *a)
            .map(|(f, _)| f)
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cube_hull_has_twelve_outward_triangles() {
        let mut pts = Vec::new();
        for i in 0..8 {
            pts.push([(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64]);
        }
        pts.push([0.5, 0.5, 0.5]); // interior, left out
        let hull = convex_hull(&pts).expect("solid");
        // Coplanar corners make the face count depend on insertion order; Euler holds.
        let used: std::collections::BTreeSet<u32> = hull.iter().flatten().copied().collect();
        assert_eq!(used.len(), 8);
        assert_eq!(hull.len(), 12);
        for t in &hull {
            let [a, b, c] = t.map(|v| pts[v as usize]);
            assert_eq!(orient3d(a, b, c, [0.5, 0.5, 0.5]), Sign::Negative);
        }
        assert!(convex_hull(&pts[..4].iter().map(|p| [p[0], p[1], 0.0]).collect::<Vec<_>>()).is_none());
    }
}
