//! Random triangulations of the sphere: the convex hull of random directions, built by a
//! stereographic projection from one input point, spade's planar Delaunay triangulation of
//! the projected points, and that point joined to the projected convex hull. The projection
//! is floating point (a construction), so the result is re-checked exactly with
//! [`check_sphere`] on the stored directions; a failure retries with another seed-derived
//! stream (another pole and, for random points, another sample).

use std::collections::{HashMap, HashSet};
use std::f64::consts::PI;

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rug::Integer;
use spade::{DelaunayTriangulation, Triangulation};

use super::plane::Site;
use super::{
    check_sphere, pick, rng, snap_index, spatially_ordered, GenError, GenOptions, Relation, MAX_ATTEMPTS,
};
use crate::kernel::sphere::orient;
use crate::kernel::vec::{cross, dot, normalize, sub};
use crate::kernel::{Point3, Sign};
use crate::mesh::Mesh;

/// The six axis directions, `±x`, `±y`, `±z` in that order: the octahedron's corners.
pub const OCTAHEDRON_DIRECTIONS: [Point3; 6] = [
    [1.0, 0.0, 0.0],
    [-1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, -1.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.0, 0.0, -1.0],
];

/// The octahedron's faces over [`OCTAHEDRON_DIRECTIONS`], counterclockwise seen from
/// outside.
pub const OCTAHEDRON_FACES: [[u32; 3]; 8] = [
    [0, 2, 4],
    [2, 1, 4],
    [1, 3, 4],
    [3, 0, 4],
    [2, 0, 5],
    [1, 2, 5],
    [3, 1, 5],
    [0, 3, 5],
];

/// The octahedron on the axis directions: the smallest sphere embedding with exact
/// coordinates (every orientation test on it is decided by the filter, and its edges lie
/// on the coordinate great circles), for tests and examples.
pub fn octahedron() -> Mesh {
    Mesh::from_triangles(OCTAHEDRON_DIRECTIONS.to_vec(), &OCTAHEDRON_FACES)
        .expect("the octahedron is a valid closed mesh")
}

/// The Delaunay triangulation of `n` uniformly random directions (the convex hull of the
/// points), faces counterclockwise seen from outside. Coordinates are the generated unit
/// vectors as rounded by floating point (not renormalised). Deterministic in `seed`.
///
/// # Errors
/// [`GenError::TooFewPoints`] for `n < 4`; [`GenError::GaveUp`] if every stream fails
/// (for tiny `n` all points may fall in one hemisphere, which no triangulation covers).
pub fn random_sphere(n: usize, seed: u64) -> Result<Mesh, GenError> {
    sphere(n, seed, &GenOptions::default())
}

/// A triangulation of the sphere with `n` new random directions and the degenerate options
/// of [`GenOptions`]:
/// - `snap: Some(k)`: each component of the new unit vectors is rounded to a multiple of
///   `1/k` (the stored directions are those grid vectors, not unit length; directions that
///   then coincide are merged), giving many points on common great circles;
/// - [`Relation::ShareVertices`]: a random `fraction` of the other mesh's directions joins
///   the new ones bit-exactly;
/// - [`Relation::ShareEdges`]: the other mesh itself, with the `n` new points inserted
///   into faces (1-to-3 splits, each new point checked exactly to be inside its face) and a
///   random `1 − fraction` of its edges flipped where the flip is exactly valid; the other
///   edges stay bit-identical.
///
/// # Errors
/// More than [`super::MAX_POINTS`] points, bad options, too few points, an invalid other
/// mesh, or [`GenError::GaveUp`].
pub fn sphere(n: usize, seed: u64, opts: &GenOptions<'_>) -> Result<Mesh, GenError> {
    super::check_point_count(n)?;
    opts.validate()?;
    if let Relation::ShareEdges { other, fraction } = opts.relation {
        return share_edges(other, fraction, n, seed, opts.snap);
    }
    let mut last = String::new();
    for attempt in 0..MAX_ATTEMPTS {
        let mut r = rng(seed, attempt);
        let mut points = Directions::default();
        if let Relation::ShareVertices { other, fraction } = opts.relation {
            for i in pick(&mut r, other.positions.len(), fraction) {
                points.push(other.positions.values()[i], None);
            }
        }
        for _ in 0..n {
            let u = random_direction(&mut r);
            match opts.snap {
                None => points.push(u, None),
                Some(k) => {
                    let m = u.map(|x| snap_index(x, k));
                    points.push(m.map(|c| c as f64 / f64::from(k)), Some(m));
                }
            }
        }
        if points.list.len() < 4 {
            return Err(GenError::TooFewPoints {
                domain: "the sphere",
                n: points.list.len(),
                min: 4,
            });
        }
        match triangulate(&points.list, &mut r) {
            Ok(mesh) => return Ok(mesh),
            Err(e) => last = e.to_string(),
        }
    }
    Err(GenError::GaveUp {
        attempts: MAX_ATTEMPTS,
        last,
    })
}

/// A uniformly random unit vector (uniform z and longitude: Archimedes' hat-box theorem).
pub(crate) fn random_direction(r: &mut ChaCha8Rng) -> Point3 {
    let z: f64 = 2.0 * r.random::<f64>() - 1.0;
    let phi: f64 = 2.0 * PI * r.random::<f64>();
    let s = (1.0 - z * z).max(0.0).sqrt();
    [s * phi.cos(), s * phi.sin(), z]
}

/// A list of directions without two that point the same way: exactly parallel vectors
/// (same exact primitive integer direction) are merged, and so are snapped grid vectors
/// that are parallel as integer vectors, since `m / k` rounds and could otherwise leave
/// two directions an ulp apart.
#[derive(Default)]
struct Directions {
    list: Vec<Point3>,
    exact: HashSet<[Integer; 3]>,
    grid: HashSet<[i64; 3]>,
}

impl Directions {
    fn push(&mut self, p: Point3, grid: Option<[i64; 3]>) {
        if p == [0.0; 3] || p.iter().any(|c| !c.is_finite()) {
            return;
        }
        if let Some(m) = grid {
            if !self.grid.insert(primitive_i64(m)) {
                return;
            }
        }
        if self.exact.insert(exact_key(p)) {
            self.list.push(p);
        }
    }
}

fn gcd(mut a: i64, mut b: i64) -> i64 {
    (a, b) = (a.abs(), b.abs());
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

fn primitive_i64(m: [i64; 3]) -> [i64; 3] {
    let g = gcd(gcd(m[0], m[1]), m[2]).max(1);
    m.map(|c| c / g)
}

/// `x = mantissa · 2^exponent` exactly.
fn decompose(x: f64) -> (i64, i32) {
    let bits = x.to_bits();
    let sign = if bits >> 63 == 1 { -1 } else { 1 };
    let exp = ((bits >> 52) & 0x7ff) as i32;
    let frac = (bits & ((1u64 << 52) - 1)) as i64;
    if exp == 0 {
        (sign * frac, -1074)
    } else {
        (sign * (frac | (1i64 << 52)), exp - 1075)
    }
}

/// The primitive integer vector pointing exactly along `p`: two non-zero vectors are
/// positively parallel if and only if their keys are equal.
fn exact_key(p: Point3) -> [Integer; 3] {
    let parts = p.map(decompose);
    let emin = parts
        .iter()
        .filter(|(m, _)| *m != 0)
        .map(|&(_, e)| e)
        .min()
        .unwrap_or(0);
    let mut n = parts.map(|(m, e)| {
        if m == 0 {
            Integer::new()
        } else {
            Integer::from(m) << ((e - emin) as u32)
        }
    });
    let g = Integer::from(n[0].gcd_ref(&n[1])).gcd(&n[2]);
    if g > 1 {
        for c in n.iter_mut() {
            c.div_exact_mut(&g);
        }
    }
    n
}

/// One attempt: project from a random input point, triangulate, join the pole to the hull,
/// and check exactly.
fn triangulate(points: &[Point3], r: &mut ChaCha8Rng) -> Result<Mesh, GenError> {
    let pole = r.random_range(0..points.len());
    let n = normalize(points[pole]);
    // An orthonormal frame (e1, e2, n); axis: the coordinate axis least aligned with n.
    let axis = {
        let a = n.map(f64::abs);
        if a[0] <= a[1] && a[0] <= a[2] {
            [1.0, 0.0, 0.0]
        } else if a[1] <= a[2] {
            [0.0, 1.0, 0.0]
        } else {
            [0.0, 0.0, 1.0]
        }
    };
    let e1 = normalize(cross(n, axis));
    let e2 = cross(n, e1);
    let mut sites = Vec::with_capacity(points.len() - 1);
    for (i, &p) in points.iter().enumerate() {
        if i == pole {
            continue;
        }
        let u = normalize(p);
        let d = sub(u, n);
        // 1 − u·n for unit vectors, without the cancellation near the pole.
        let denom = 0.5 * dot(d, d);
        if denom <= 0.0 {
            return Err(GenError::Triangulation(
                "a direction projects onto the pole".into(),
            ));
        }
        sites.push(Site {
            pos: spade::Point2::new(dot(u, e1) / denom, dot(u, e2) / denom),
            index: i as u32,
        });
    }
    let expected = sites.len();
    let dt = DelaunayTriangulation::<Site>::bulk_load(sites)
        .map_err(|e| GenError::Triangulation(format!("{e:?}")))?;
    if dt.num_vertices() != expected {
        return Err(GenError::Triangulation(
            "two directions project onto one point".into(),
        ));
    }
    let mut triangles: Vec<[u32; 3]> = dt
        .inner_faces()
        .map(|f| f.vertices().map(|v| v.data().index))
        .collect();
    // Hull edges come clockwise (interior on their right), so the pole sees each on its left.
    for e in dt.convex_hull() {
        let [u, v] = e.vertices().map(|v| v.data().index);
        triangles.push([u, v, pole as u32]);
    }
    // The projection reverses orientation or not depending on the frame: fix it globally
    // (exactly, from one face), then let the exact check judge every face.
    if let Some(&[a, b, c]) = triangles.first() {
        let s = orient(points[a as usize], points[b as usize], points[c as usize]);
        if s == Sign::Negative {
            for t in triangles.iter_mut() {
                t.swap(1, 2);
            }
        }
    }
    let mesh = Mesh::from_triangles(points.to_vec(), &triangles)?;
    check_sphere(&mesh)?;
    Ok(spatially_ordered(&mesh))
}

/// The other mesh with `n` points inserted by exact 1-to-3 splits and a share `1 − fraction`
/// of its edges flipped where exactly valid.
fn share_edges(
    other: &Mesh,
    fraction: f64,
    n: usize,
    seed: u64,
    snap: Option<u32>,
) -> Result<Mesh, GenError> {
    check_sphere(other)?;
    let mut r = rng(seed, 0);
    let mut pos: Vec<Point3> = other.positions.values().to_vec();
    let mut tris: Vec<[u32; 3]> = other.topology.triangles();
    for _ in 0..n {
        for _try in 0..4 {
            let f = r.random_range(0..tris.len());
            let [a, b, c] = tris[f];
            let [pa, pb, pc] = [a, b, c].map(|v| pos[v as usize]);
            let w: [f64; 3] = [
                r.random::<f64>() + 0.05,
                r.random::<f64>() + 0.05,
                r.random::<f64>() + 0.05,
            ];
            let mut p = [0.0; 3];
            for (i, c) in p.iter_mut().enumerate() {
                *c = w[0] * pa[i] + w[1] * pb[i] + w[2] * pc[i];
            }
            if let Some(k) = snap {
                p = p.map(|x| snap_index(x, k) as f64 / f64::from(k));
            }
            // Strictly inside the face (exact): then it is no existing direction either.
            let inside = [orient(pa, pb, p), orient(pb, pc, p), orient(pc, pa, p)];
            if inside.iter().all(|s| *s == Sign::Positive) {
                let v = pos.len() as u32;
                pos.push(p);
                tris[f] = [a, b, v];
                tris.push([b, c, v]);
                tris.push([c, a, v]);
                break;
            }
        }
    }
    let mut edge_face: HashMap<(u32, u32), usize> = HashMap::with_capacity(3 * tris.len());
    for (f, t) in tris.iter().enumerate() {
        for i in 0..3 {
            edge_face.insert((t[i], t[(i + 1) % 3]), f);
        }
    }
    let t = &other.topology;
    for e in pick(&mut r, t.edge_count(), 1.0 - fraction) {
        let h = crate::mesh::EdgeId(e as u32).halfedge();
        let (a, b) = (t.origin(h).0, t.target(h).0);
        let (Some(&f1), Some(&f2)) = (edge_face.get(&(a, b)), edge_face.get(&(b, a))) else {
            continue;
        };
        let c = third(tris[f1], a, b);
        let d = third(tris[f2], b, a);
        if edge_face.contains_key(&(c, d)) || edge_face.contains_key(&(d, c)) {
            continue;
        }
        let [pa, pb, pc, pd] = [a, b, c, d].map(|v| pos[v as usize]);
        if orient(pa, pd, pc) != Sign::Positive || orient(pd, pb, pc) != Sign::Positive {
            continue;
        }
        for (x, y) in [(a, b), (b, c), (c, a), (b, a), (a, d), (d, b)] {
            edge_face.remove(&(x, y));
        }
        tris[f1] = [a, d, c];
        tris[f2] = [d, b, c];
        for (f, tri) in [(f1, tris[f1]), (f2, tris[f2])] {
            for i in 0..3 {
                edge_face.insert((tri[i], tri[(i + 1) % 3]), f);
            }
        }
    }
    let mesh = Mesh::from_triangles(pos, &tris)?;
    check_sphere(&mesh)?;
    Ok(mesh)
}

/// The corner of triangle `t` that follows the directed edge `a → b` of it.
fn third(t: [u32; 3], a: u32, b: u32) -> u32 {
    for i in 0..3 {
        if t[i] == a && t[(i + 1) % 3] == b {
            return t[(i + 2) % 3];
        }
    }
    // The edge map guarantees the edge is in the triangle; fall back to a corner that is
    // neither endpoint (never reached).
    t.into_iter().find(|&v| v != a && v != b).unwrap_or(a)
}
