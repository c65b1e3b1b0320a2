//! `axis` (thesis §2.2.2): cylindrical projection of a shape that is star-shaped around an
//! axis — every ray leaving the axis perpendicularly crosses the surface once (limbs,
//! bodies, capsules).
//!
//! Each vertex `p` gets its height `h = (p − c)·e` along the axis (through the vertex
//! centroid `c`, direction `e`) and its angle `θ` around it; the sphere direction has
//! longitude `θ` and `z = 2(h − h_min)/(h_max − h_min) − 1` (Archimedes' equal-area map
//! from the cylinder to the sphere). The two *caps*, where the surface crosses the axis,
//! go to the poles: a vertex on the axis at the top or bottom lands exactly on its pole,
//! the other vertices stay strictly off the poles, so the triangles around a crossing close
//! up around the pole in the order of their angles.
//!
//! **The exact test.** A face is seen correctly from the axis when, for each of its
//! points `x`, the foot `f(x)` of `x` on the axis lies strictly on the face's inner side:
//! then the rays from the axis cross the face from inside to outside, and the projection
//! keeps the face's orientation. The signed distance of `f(x)` to the face's plane is
//! linear in the height, and a face's heights range between those of two of its corners,
//! so two `orient3d` tests per face decide it — exact, on the feet of those corners as
//! stored (the feet themselves are floating-point constructions). The *caps* are exempt:
//! the faces that the axis line meets (decided exactly with `orient3d` against two stored
//! points of the axis) and every face sharing a vertex with one of them — near the tips the
//! axis leaves the solid, and whether a rounded axis passes just inside or just outside a
//! tip vertex must not decide anything; the poles close these fans. A mesh with a failing face is
//! refused with [`SphereError::NotStarShapedAroundAxis`] naming the first one. The
//! directions are checked exactly at the end ([`check_sphere`](crate::embed::check_sphere));
//! a mesh that passes the face test but whose great-arc triangles fold (coarse triangles
//! near a cap) is reported as [`SphereError::NotAnEmbedding`].
//!
//! A mesh whose faces point inward gets the mirror image (x negated), as for `star`.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use rayon::prelude::*;

use super::star::power_of_two_scale;
use super::{require_sphere, verify, SphereError, SphereMap};
use crate::kernel::space::orient3d;
use crate::kernel::{vec, Point3, Sign};
use crate::mesh::{FaceId, Mesh, VertexData};

/// The vertex centroid and the unit principal axis (the covariance's eigenvector of the
/// largest eigenvalue) of `points`; `None` for no points or non-finite coordinates.
///
/// Coordinates are scaled by a power of two (exact) before the sums, so any input scale
/// works.
pub fn principal_axis(points: &[Point3]) -> Option<(Point3, Point3)> {
    if points.is_empty() || !points.iter().flatten().all(|x| x.is_finite()) {
        return None;
    }
    let (down, up) = power_of_two_scale(points);
    let scaled = |p: Point3| vec::scale(vec::scale(p, down[0]), down[1]);
    let n = points.len() as f64;
    let mut sum = [0.0; 3];
    for &p in points {
        sum = vec::add(sum, scaled(p));
    }
    let mean = vec::scale(sum, 1.0 / n);
    let mut cov = Matrix3::zeros();
    for &p in points {
        let d = Vector3::from(vec::sub(scaled(p), mean));
        cov += d * d.transpose();
    }
    let eig = SymmetricEigen::new(cov);
    let largest = (0..3).max_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]))?;
    let e = eig.eigenvectors.column(largest);
    let axis = vec::normalize([e[0], e[1], e[2]]);
    let center = vec::scale(vec::scale(mean, up[0]), up[1]);
    axis.iter().all(|x| x.is_finite()).then_some((center, axis))
}

/// A right-handed orthonormal frame `(e₁, e₂, e)` around the unit axis `e`.
fn frame(e: Point3) -> (Point3, Point3) {
    // The coordinate axis least aligned with e gives a well-conditioned cross product.
    let k = (0..3)
        .min_by(|&i, &j| e[i].abs().total_cmp(&e[j].abs()))
        .unwrap_or(0);
    let mut other = [0.0; 3];
    other[k] = 1.0;
    let e1 = vec::normalize(vec::cross(e, other));
    (e1, vec::cross(e, e1))
}

/// Cylindrical projection around the axis `direction` through the vertex centroid (the
/// principal axis for `None`): see the module doc.
///
/// # Errors
/// [`SphereError::Param`] for a wrong topology; [`SphereError::BadAxis`] for a zero or
/// non-finite axis; [`SphereError::NotStarShapedAroundAxis`] naming the first face that the
/// axis does not see from inside; [`SphereError::NotAnEmbedding`] if the projected
/// triangles fold anyway.
///
/// # Complexity
/// O(V) for the axis, 5 exact `orient3d` tests per face, and the O(F) final check.
pub fn axis(mesh: &Mesh, direction: Option<Point3>) -> Result<(VertexData<Point3>, SphereMap), SphereError> {
    let topo = &mesh.topology;
    require_sphere(topo)?;
    let pos = mesh.positions.values();
    let (center, principal) =
        principal_axis(pos).ok_or(SphereError::BadAxis("non-finite vertex coordinates"))?;
    let e = match direction {
        Some(d) => {
            let e = vec::normalize(vec::scaled_to_unit_max(d));
            if !(e.iter().all(|x| x.is_finite()) && vec::norm(e) > 0.5) {
                return Err(SphereError::BadAxis("the axis is zero or not finite"));
            }
            e
        }
        None => principal,
    };
    let (e1, e2) = frame(e);
    // Orientation of the surface, as for `star`: the signed volume relative to the centroid
    // (a float that only picks which side to ask for; every face is tested exactly).
    let (down, _) = power_of_two_scale(pos);
    let rel = |p: Point3| vec::scale(vec::scale(vec::sub(p, center), down[0]), down[1]);
    let volume: f64 = topo
        .faces()
        .map(|f| {
            let [a, b, c] = topo.triangle(f).map(|v| rel(pos[v.index()]));
            vec::dot(a, vec::cross(b, c))
        })
        .sum();
    let inward = volume < 0.0;
    let inner = if inward { Sign::Positive } else { Sign::Negative };
    let height: Vec<f64> = pos.iter().map(|&p| vec::dot(vec::sub(p, center), e)).collect();
    let foot: Vec<Point3> = height
        .iter()
        .map(|&h| vec::add(center, vec::scale(e, h)))
        .collect();
    let (l0, l1) = (center, vec::add(center, e));
    let faces: Vec<FaceId> = topo.faces().collect();
    // The faces the axis line meets (closed triangles: the three edge signs do not
    // disagree), and the cap region: every face sharing a vertex with one of them.
    let meets_axis = |f: &FaceId| -> bool {
        let [a, b, c] = topo.triangle(*f).map(|v| pos[v.index()]);
        let s = [
            orient3d(l0, l1, a, b),
            orient3d(l0, l1, b, c),
            orient3d(l0, l1, c, a),
        ];
        !(s.contains(&Sign::Positive) && s.contains(&Sign::Negative))
    };
    let mut cap_vertex = vec![false; pos.len()];
    for f in faces
        .par_iter()
        .filter(|f| meets_axis(f))
        .copied()
        .collect::<Vec<_>>()
    {
        for v in topo.triangle(f) {
            cap_vertex[v.index()] = true;
        }
    }
    let seen_from_axis = |f: &FaceId| -> bool {
        let t = topo.triangle(*f).map(|v| v.index());
        if t.iter().any(|&v| cap_vertex[v]) {
            return true;
        }
        let [a, b, c] = t.map(|v| pos[v]);
        let lo = t.into_iter().min_by(|&i, &j| height[i].total_cmp(&height[j]));
        let hi = t.into_iter().max_by(|&i, &j| height[i].total_cmp(&height[j]));
        [lo, hi]
            .into_iter()
            .flatten()
            .all(|v| orient3d(a, b, c, foot[v]) == inner)
    };
    let violations: Vec<FaceId> = faces.par_iter().filter(|f| !seen_from_axis(f)).copied().collect();
    if let Some(&face) = violations.first() {
        return Err(SphereError::NotStarShapedAroundAxis {
            face,
            count: violations.len(),
            total: faces.len(),
            axis: e,
            center,
        });
    }
    let (h_min, h_max) = height
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &h| {
            (lo.min(h), hi.max(h))
        });
    let span = h_max - h_min;
    if !(span > 0.0 && span.is_finite()) {
        return Err(SphereError::BadAxis("the mesh has no extent along the axis"));
    }
    // Off-axis vertices stay this far (in z) from the poles.
    const OFF_POLE: f64 = 1.0 - 1.0 / 1048576.0;
    let dirs: VertexData<Point3> = pos
        .iter()
        .zip(&height)
        .map(|(&p, &h)| {
            let d = vec::sub(p, center);
            let (x, y) = (vec::dot(d, e1), vec::dot(d, e2));
            let z = (2.0 * (h - h_min) / span - 1.0).clamp(-1.0, 1.0);
            let r = x.hypot(y);
            let dir = if r > 0.0 {
                let z = z * OFF_POLE;
                let s = (1.0 - z * z).sqrt() / r;
                [s * x, s * y, z]
            } else {
                [0.0, 0.0, z]
            };
            if inward {
                [-dir[0], dir[1], dir[2]]
            } else {
                dir
            }
        })
        .collect();
    verify(topo, &dirs, "cylindrical")?;
    Ok((
        dirs,
        SphereMap::Cylindrical {
            center,
            axis: e,
            principal: direction.is_none(),
            mirrored: inward,
        },
    ))
}
