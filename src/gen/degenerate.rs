//! Degenerate companions of a given mesh: its 1-to-4 midpoint refinement, and rigid
//! rotations (a mesh against its own rotation crosses itself everywhere).
//!
//! **Why refinement is exact only on a grid.** A midpoint must lie *exactly* on its edge, or
//! the "refinement" would be a different, nearly coincident mesh. In the plane the midpoint
//! `(a + b) / 2` is exact when `a + b` is (halving is exact above the subnormal range); on
//! the sphere any positive multiple of `a + b` is on the minor arc, and `a + b` itself is
//! exact when each component sum is. Both hold for coordinates that are multiples of
//! `2⁻ᵏ` with few significant bits — e.g. after snapping to a power-of-two grid — and
//! generally fail for random doubles, whose sum needs one bit more than a double holds.
//! No representable point on the open segment need exist at all for random endpoints, so
//! the refinement is offered as exact-or-error: each component sum is tested exactly
//! (Knuth's TwoSum error term is zero), and each midpoint is re-checked with the exact
//! orientation predicate (`orient == Zero`). A mesh that fails gets
//! [`GenError::InexactMidpoint`], never an almost-refinement.

use std::collections::HashMap;

use rand::Rng;

use super::{check_plane, check_sphere, rng, GenError};
use crate::kernel::plane::orient2d;
use crate::kernel::sphere::orient;
use crate::kernel::{Point3, Sign};
use crate::mesh::{Mesh, VertexId};

/// True when `a + b` is computed without rounding (TwoSum error term zero).
fn exact_sum(a: f64, b: f64) -> bool {
    let s = a + b;
    let bb = s - a;
    let err = (a - (s - bb)) + (b - bb);
    err == 0.0 && s.is_finite()
}

/// The plane midpoint of `a`, `b`, if it is exactly representable.
fn plane_midpoint(a: Point3, b: Point3) -> Option<Point3> {
    if !(exact_sum(a[0], b[0]) && exact_sum(a[1], b[1])) {
        return None;
    }
    let m = [(a[0] + b[0]) * 0.5, (a[1] + b[1]) * 0.5, 0.0];
    // Halving is exact unless it lands in the subnormal range: check by doubling back.
    if m[0] * 2.0 != a[0] + b[0] || m[1] * 2.0 != a[1] + b[1] {
        return None;
    }
    (orient2d([a[0], a[1]], [b[0], b[1]], [m[0], m[1]]) == Sign::Zero).then_some(m)
}

/// The sphere midpoint direction `a + b` of the minor arc, if exact.
fn sphere_midpoint(a: Point3, b: Point3) -> Option<Point3> {
    if !(0..3).all(|i| exact_sum(a[i], b[i])) {
        return None;
    }
    let m = [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
    (m != [0.0; 3] && orient(a, b, m) == Sign::Zero).then_some(m)
}

fn refine(mesh: &Mesh, midpoint: fn(Point3, Point3) -> Option<Point3>) -> Result<Mesh, GenError> {
    let t = &mesh.topology;
    let mut pos: Vec<Point3> = mesh.positions.values().to_vec();
    let mut mid: HashMap<(u32, u32), u32> = HashMap::with_capacity(t.edge_count());
    for e in t.edges() {
        let h = e.halfedge();
        let (a, b) = (t.origin(h), t.target(h));
        let m = midpoint(mesh.position(a), mesh.position(b)).ok_or(GenError::InexactMidpoint { a, b })?;
        let v = pos.len() as u32;
        pos.push(m);
        mid.insert((a.0.min(b.0), a.0.max(b.0)), v);
    }
    let get = |a: VertexId, b: VertexId| mid.get(&(a.0.min(b.0), a.0.max(b.0))).copied();
    let mut tris = Vec::with_capacity(4 * t.face_count());
    for f in t.faces() {
        let [a, b, c] = t.triangle(f);
        let (Some(ab), Some(bc), Some(ca)) = (get(a, b), get(b, c), get(c, a)) else {
            return Err(GenError::Topology("a face edge without a midpoint".into()));
        };
        let (a, b, c) = (a.0, b.0, c.0);
        tris.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
    }
    Ok(Mesh::from_triangles(pos, &tris)?)
}

/// The 1-to-4 midpoint subdivision of a plane triangle mesh: every edge split at its exact
/// midpoint, every triangle into four. The original vertices keep their indices; midpoints
/// follow in edge order.
///
/// # Errors
/// [`GenError::InexactMidpoint`] if some midpoint is not exactly representable (see the
/// module doc: refine snapped meshes), or the validity errors of [`check_plane`].
pub fn refine_plane(mesh: &Mesh) -> Result<Mesh, GenError> {
    check_plane(mesh)?;
    let out = refine(mesh, plane_midpoint)?;
    check_plane(&out)?;
    Ok(out)
}

/// The 1-to-4 midpoint subdivision of a sphere triangulation: every minor arc `a b` split at
/// the exact direction `a + b`. As [`refine_plane`] otherwise.
///
/// # Errors
/// As [`refine_plane`], with [`check_sphere`].
pub fn refine_sphere(mesh: &Mesh) -> Result<Mesh, GenError> {
    check_sphere(mesh)?;
    let out = refine(mesh, sphere_midpoint)?;
    check_sphere(&out)?;
    Ok(out)
}

/// `mesh` rotated by a random rotation (deterministic in `seed`; floating point, so the
/// result is checked exactly and an error returned in the rare case that rounding breaks
/// it).
///
/// # Errors
/// [`check_sphere`]'s errors, for the input or the rotated mesh.
pub fn rotate_sphere(mesh: &Mesh, seed: u64) -> Result<Mesh, GenError> {
    check_sphere(mesh)?;
    let mut r = rng(seed, 1 << 32);
    // A uniformly random unit quaternion (Shoemake).
    let (u1, u2, u3): (f64, f64, f64) = (r.random(), r.random(), r.random());
    let tau = std::f64::consts::TAU;
    let q = [
        (1.0 - u1).sqrt() * (tau * u2).sin(),
        (1.0 - u1).sqrt() * (tau * u2).cos(),
        u1.sqrt() * (tau * u3).sin(),
        u1.sqrt() * (tau * u3).cos(),
    ];
    let rot = quaternion_matrix(q);
    let pos: Vec<Point3> = mesh.positions.values().iter().map(|&p| apply(&rot, p)).collect();
    let out = Mesh::new(mesh.topology.clone(), crate::mesh::VertexData::from_vec(pos))?;
    check_sphere(&out)?;
    Ok(out)
}

/// `mesh` rotated about (0.5, 0.5) by a random angle (deterministic in `seed`), checked
/// exactly like [`rotate_sphere`].
///
/// # Errors
/// [`check_plane`]'s errors, for the input or the rotated mesh.
pub fn rotate_plane(mesh: &Mesh, seed: u64) -> Result<Mesh, GenError> {
    check_plane(mesh)?;
    let mut r = rng(seed, 1 << 32);
    let angle = std::f64::consts::TAU * r.random::<f64>();
    let (s, c) = angle.sin_cos();
    let pos: Vec<Point3> = mesh
        .positions
        .values()
        .iter()
        .map(|p| {
            let (x, y) = (p[0] - 0.5, p[1] - 0.5);
            [0.5 + c * x - s * y, 0.5 + s * x + c * y, 0.0]
        })
        .collect();
    let out = Mesh::new(mesh.topology.clone(), crate::mesh::VertexData::from_vec(pos))?;
    check_plane(&out)?;
    Ok(out)
}

fn quaternion_matrix([x, y, z, w]: [f64; 4]) -> [[f64; 3]; 3] {
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - z * w),
            2.0 * (x * z + y * w),
        ],
        [
            2.0 * (x * y + z * w),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - x * w),
        ],
        [
            2.0 * (x * z - y * w),
            2.0 * (y * z + x * w),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

fn apply(m: &[[f64; 3]; 3], p: Point3) -> Point3 {
    [0, 1, 2].map(|i| m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2])
}
