//! Compatible triangulations of two simple polygons through a common convex image
//! (thesis §2.3.1).
//!
//! Each polygon is triangulated by diagonals; both triangulations are drawn on the same
//! convex polygon inscribed in the unit circle, corresponding boundary vertices at the
//! same angle (any set of non-crossing diagonals stays a valid triangulation on a convex
//! polygon with the same cyclic order); the two drawings are overlaid exactly
//! ([`overlay_plane`]); every vertex of the common refinement is carried back into each
//! polygon through its provenance (affinely per triangle, so every common triangle maps
//! into one triangle of each polygon). The results are valid by construction, and
//! checked exactly anyway ([`check_disk`]). The Steiner (interior) vertices are the
//! crossings of the two diagonal sets: at most (n − 3)², which is the order of the
//! worst case for any method (Aronov, Seidel and Souvaine 1993).

use super::triangulate::triangulate;
use super::{DissectError, Polygon};
use crate::embed::{check_disk, simple_polygon};
use crate::kernel::plane::orient2d;
use crate::kernel::{Point2, Point3, Sign};
use crate::mesh::Input;
use crate::mesh::{Mesh, Topology, VertexData};
use crate::overlay::{overlay_plane, Location};
use rayon::prelude::*;
use std::time::Instant;

/// Which boundary vertices correspond.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Correspondence {
    /// Vertex `i` of A ↔ vertex `i + k` of B (counting counterclockwise from each
    /// file's first vertex); the polygons must have equal vertex counts.
    Offset(usize),
    /// Corresponding pairs `(i, j)` of input vertex indices, in the same cyclic order on
    /// both polygons; the chains between consecutive pairs are subdivided to equal counts.
    Pairs(Vec<(usize, usize)>),
}

/// Counts and costs of one dissection (the `stats.json` of `dissect` and `morph2d`).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct DissectStats {
    /// Vertices of polygon A as given.
    pub input_a: usize,
    /// Vertices of polygon B as given.
    pub input_b: usize,
    /// Boundary vertices after subdivision (both polygons).
    pub boundary: usize,
    /// Steiner (interior) vertices of the compatible triangulation as constructed.
    pub steiner: usize,
    /// The worst case of the construction, (n − 3)² for n boundary vertices.
    pub steiner_bound: usize,
    /// Triangles.
    pub triangles: usize,
    /// Seconds: triangulating both polygons.
    pub seconds_triangulate: f64,
    /// Seconds: the exact overlay of the disk images and the common mesh.
    pub seconds_overlay: f64,
    /// Seconds: carrying back and the exact validity check.
    pub seconds_check: f64,
}

/// Two compatible triangulations: one topology, one geometry per polygon. Vertices
/// `0..boundary` are the boundary, counterclockwise, vertex `i` of both polygons'
/// (subdivided) boundaries; the rest are Steiner vertices. The constructor checks both
/// geometries exactly.
#[derive(Clone, Debug)]
pub struct Dissection {
    /// The common triangulation (a disk).
    pub topology: Topology,
    /// Positions in polygon A.
    pub a: VertexData<Point2>,
    /// Positions in polygon B.
    pub b: VertexData<Point2>,
    /// Number of boundary vertices (they come first).
    pub boundary: usize,
    /// Counts and costs.
    pub stats: DissectStats,
}

impl Dissection {
    /// Checks exactly that `a` and `b` are both valid triangulations of their boundary
    /// polygons on `topology` (a disk, every triangle counterclockwise, the boundary
    /// simple and made of vertices `0..boundary` in order).
    ///
    /// # Errors
    /// [`DissectError::Invalid`] naming the geometry and the defect.
    pub fn new(
        topology: Topology,
        a: VertexData<Point2>,
        b: VertexData<Point2>,
        boundary: usize,
        stats: DissectStats,
    ) -> Result<Dissection, DissectError> {
        for (g, name) in [(&a, Input::A), (&b, Input::B)] {
            check_disk(&topology, g).map_err(|e| DissectError::Invalid {
                polygon: name,
                reason: e.to_string(),
            })?;
        }
        let ring = crate::param::disk::boundary_loop(&topology).unwrap_or_default();
        let k = ring.len();
        // The boundary half-edges run clockwise; read counterclockwise it must be 0, 1, ….
        let ordered = k == boundary
            && ring.first().map(|v| v.index()) == Some(0)
            && (0..k).all(|i| ring[(k - i) % k].index() == i);
        if !ordered {
            return Err(DissectError::Invalid {
                polygon: Input::A,
                reason: "boundary is not vertices 0..n in order".into(),
            });
        }
        Ok(Dissection {
            topology,
            a,
            b,
            boundary,
            stats,
        })
    }

    /// The construction's check, exact and complete but cheaper than [`Self::new`]: the
    /// boundary points are those of two [`Polygon`]s, already known to be simple, so it
    /// remains to check the topology (a disk whose boundary is `0..n` in order, at exactly
    /// the polygons' points) and every triangle's orientation in both geometries (the
    /// degree argument of [`check_disk`] then makes both embeddings).
    fn of_polygons(
        topology: Topology,
        a: VertexData<Point2>,
        b: VertexData<Point2>,
        pa: &Polygon,
        pb: &Polygon,
        stats: DissectStats,
    ) -> Result<Dissection, DissectError> {
        let n = pa.len();
        let ring = crate::param::disk::boundary_loop(&topology).unwrap_or_default();
        let k = ring.len();
        let ordered = topology.is_disk()
            && k == n
            && ring.first().map(|v| v.index()) == Some(0)
            && (0..k).all(|i| ring[(k - i) % k].index() == i);
        if !ordered
            || a.values()[..n.min(a.len())] != *pa.points()
            || b.values()[..n.min(b.len())] != *pb.points()
        {
            return Err(invalid(
                Input::A,
                "boundary is not the polygons' vertices 0..n in order",
            ));
        }
        let tris = topology.triangles();
        for (g, name) in [(&a, Input::A), (&b, Input::B)] {
            let g = g.values();
            let bad = tris
                .par_iter()
                .filter(|t| orient2d(g[t[0] as usize], g[t[1] as usize], g[t[2] as usize]) != Sign::Positive)
                .count();
            if bad > 0 {
                return Err(invalid(name, format!("{bad} triangle(s) not counterclockwise")));
            }
        }
        Ok(Dissection {
            topology,
            a,
            b,
            boundary: n,
            stats,
        })
    }

    /// Number of Steiner (interior) vertices.
    pub fn steiner(&self) -> usize {
        self.topology.vertex_count() - self.boundary
    }

    /// The triangles as vertex index triples (counterclockwise).
    pub fn triangles(&self) -> Vec<[u32; 3]> {
        self.topology.triangles()
    }
}

/// The two boundaries with equal counts, vertex `i` of one ↔ vertex `i` of the other.
///
/// # Errors
/// [`DissectError::CountMismatch`] for an offset between polygons of different counts,
/// [`DissectError::BadPair`] for a pair out of range, repeated, or out of cyclic order,
/// and [`Polygon::new`]'s errors should a subdivided boundary not be simple.
pub fn corresponding_boundaries(
    a: &Polygon,
    b: &Polygon,
    corr: &Correspondence,
) -> Result<(Polygon, Polygon), DissectError> {
    let (na, nb) = (a.len(), b.len());
    match corr {
        Correspondence::Offset(k) => {
            if na != nb {
                return Err(DissectError::CountMismatch { a: na, b: nb });
            }
            Ok((a.clone(), b.rotated(k % nb)))
        }
        Correspondence::Pairs(pairs) => {
            let pairs = normalised_pairs(a, b, pairs)?;
            let (mut pa, mut pb) = (Vec::new(), Vec::new());
            let m = pairs.len();
            for k in 0..m {
                let (i0, j0) = pairs[k];
                let (i1, j1) = pairs[(k + 1) % m];
                let chain = |p: &Polygon, s: usize, e: usize| -> Vec<Point2> {
                    let n = p.len();
                    let len = if m == 1 { n } else { (e + n - s) % n };
                    (0..=len).map(|d| p.points()[(s + d) % n]).collect()
                };
                let (ca, cb) = (chain(a, i0, i1), chain(b, j0, j1));
                let edges = (ca.len() - 1).max(cb.len() - 1);
                pa.extend(subdivide(&ca, edges));
                pb.extend(subdivide(&cb, edges));
            }
            Ok((Polygon::new(pa, Input::A)?, Polygon::new(pb, Input::B)?))
        }
    }
}

/// Pairs mapped to counterclockwise indices, sorted along A from the pair with the
/// smallest index, and checked to run in the same cyclic order along B.
fn normalised_pairs(
    a: &Polygon,
    b: &Polygon,
    pairs: &[(usize, usize)],
) -> Result<Vec<(usize, usize)>, DissectError> {
    let bad = |index, reason| DissectError::BadPair { index, reason };
    if pairs.is_empty() {
        return Err(bad(0, "no pairs given"));
    }
    let mut out = Vec::with_capacity(pairs.len());
    for (index, &(i, j)) in pairs.iter().enumerate() {
        if i >= a.len() || j >= b.len() {
            return Err(bad(index, "vertex index out of range"));
        }
        out.push((a.index_of_input(i), b.index_of_input(j), index));
    }
    out.sort_unstable();
    for w in out.windows(2) {
        if w[0].0 == w[1].0 {
            return Err(bad(w[1].2, "vertex of A used twice"));
        }
    }
    // Along A's order, B's indices must increase cyclically once around.
    let nb = b.len();
    let j0 = out[0].1;
    let mut last = 0;
    for (k, &(_, j, index)) in out.iter().enumerate() {
        let d = (j + nb - j0) % nb;
        if k > 0 && d <= last {
            return Err(bad(
                index,
                "pairs are not in the same cyclic order on both polygons",
            ));
        }
        last = d;
    }
    Ok(out.into_iter().map(|(i, j, _)| (i, j)).collect())
}

/// The points of a chain (first to last inclusive) with its edges split so that it has
/// `edges` edges, the extra vertices spread over its edges in proportion to length
/// (largest remainders); returns all but the last point.
fn subdivide(chain: &[Point2], edges: usize) -> Vec<Point2> {
    let have = chain.len() - 1;
    let len = |k: usize| {
        let (p, q) = (chain[k], chain[k + 1]);
        (q[0] - p[0]).hypot(q[1] - p[1])
    };
    let total: f64 = (0..have).map(len).sum();
    let extra = edges - have;
    let mut pieces = vec![1usize; have];
    if extra > 0 {
        let share: Vec<f64> = (0..have)
            .map(|k| {
                if total > 0.0 {
                    extra as f64 * len(k) / total
                } else {
                    0.0
                }
            })
            .collect();
        let mut given = 0;
        for k in 0..have {
            let w = share[k].floor() as usize;
            pieces[k] += w;
            given += w;
        }
        let mut order: Vec<usize> = (0..have).collect();
        order.sort_by(|&x, &y| (share[y] - share[y].floor()).total_cmp(&(share[x] - share[x].floor())));
        for &k in order.iter().cycle().take(extra - given) {
            pieces[k] += 1;
        }
    }
    let mut out = Vec::with_capacity(edges);
    for k in 0..have {
        let (p, q) = (chain[k], chain[k + 1]);
        out.push(p);
        for s in 1..pieces[k] {
            let t = s as f64 / pieces[k] as f64;
            out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
        }
    }
    out
}

/// The convex polygon of `n` vertices inscribed in the unit circle, vertex `i` at angle
/// 2πi/n, checked exactly to be strictly convex.
///
/// # Errors
/// [`DissectError::CircleNotConvex`] if rounding made three consecutive corners not strictly
/// convex (not seen below 10⁸ vertices).
pub fn circle_polygon(n: usize) -> Result<Vec<Point2>, DissectError> {
    let pts: Vec<Point2> = (0..n)
        .map(|i| {
            let (s, c) = (std::f64::consts::TAU * i as f64 / n as f64).sin_cos();
            [c, s]
        })
        .collect();
    let convex = (0..n).all(|i| orient2d(pts[(i + n - 1) % n], pts[i], pts[(i + 1) % n]) == Sign::Positive);
    if !convex || simple_polygon(&pts).is_err() {
        return Err(DissectError::CircleNotConvex { n });
    }
    Ok(pts)
}

/// Compatible triangulations of two simple polygons with corresponding boundaries
/// (the module doc has the construction).
///
/// # Errors
/// [`corresponding_boundaries`]'s and [`triangulate`]'s errors, [`DissectError::Overlay`]
/// and [`DissectError::Invalid`] (neither expected).
///
/// # Complexity
/// O(n log n + k) for n boundary vertices and k Steiner vertices, plus the exact check.
pub fn compatible_triangulation(
    a: &Polygon,
    b: &Polygon,
    corr: &Correspondence,
) -> Result<Dissection, DissectError> {
    let (pa, pb) = corresponding_boundaries(a, b, corr)?;
    let t0 = Instant::now();
    let (ta, tb) = rayon::join(|| triangulate(&pa, Input::A), || triangulate(&pb, Input::B));
    let (ta, tb) = (ta?, tb?);
    let t1 = Instant::now();
    let d = dissect_triangulated(&pa, &ta, &pb, &tb, &[])?;
    let mut stats = d.stats;
    stats.input_a = a.len();
    stats.input_b = b.len();
    stats.seconds_triangulate = (t1 - t0).as_secs_f64();
    Ok(Dissection { stats, ..d })
}

/// The common refinement of two triangulations `ta`, `tb` of polygons with equally many
/// corresponding boundary vertices (and, `interior`, corresponding interior vertices
/// `n + k` placed at the given disk points in both images), carried back to each.
pub(crate) fn dissect_triangulated(
    pa: &Polygon,
    ta: &[[u32; 3]],
    pb: &Polygon,
    tb: &[[u32; 3]],
    interior: &[Point2],
) -> Result<Dissection, DissectError> {
    let n = pa.len();
    let t1 = Instant::now();
    let circle = circle_polygon(n)?;
    let disk: Vec<Point3> = circle.iter().chain(interior).map(|p| [p[0], p[1], 0.0]).collect();
    let ma = Mesh::from_triangles(disk.clone(), ta).map_err(|e| invalid(Input::A, e))?;
    let mb = Mesh::from_triangles(disk, tb).map_err(|e| invalid(Input::B, e))?;
    let ov = overlay_plane(&ma, &mb)?;
    let common = ov.common_mesh()?;
    let t2 = Instant::now();
    // Boundary vertices (and matched interior ones) are image vertices of A; they keep
    // their index, crossings follow.
    let lift = |p: &Polygon, extra: &[Point2]| -> VertexData<Point3> {
        VertexData::from_vec(
            p.points()
                .iter()
                .chain(extra)
                .map(|q| [q[0], q[1], 0.0])
                .collect(),
        )
    };
    let nv = common.topology.vertex_count();
    let fixed = n + interior.len();
    let mut index = vec![u32::MAX; nv];
    let mut next = fixed as u32;
    for (v, prov) in common.provenance.iter() {
        index[v.index()] = match prov.a {
            Location::Vertex(w) if w.index() < fixed => w.index() as u32,
            _ => {
                next += 1;
                next - 1
            }
        };
    }
    if next as usize != nv {
        return Err(invalid(
            Input::A,
            "an image vertex appears twice in the common mesh",
        ));
    }
    let (ga, gb) = (lift(pa, &[]), lift(pb, &[]));
    let mut xa = vec![[0.0; 2]; nv];
    let mut xb = vec![[0.0; 2]; nv];
    for (v, prov) in common.provenance.iter() {
        let (Some(qa), Some(qb)) = (prov.a.eval(&ma.topology, &ga), prov.b.eval(&mb.topology, &gb)) else {
            return Err(invalid(Input::A, "a common vertex lies outside an image"));
        };
        xa[index[v.index()] as usize] = [qa[0], qa[1]];
        xb[index[v.index()] as usize] = [qb[0], qb[1]];
    }
    let triangles: Vec<[u32; 3]> = common
        .topology
        .triangles()
        .iter()
        .map(|t| t.map(|v| index[v as usize]))
        .collect();
    let topology = Topology::from_triangles(nv, &triangles).map_err(|e| invalid(Input::A, e))?;
    let stats = DissectStats {
        input_a: pa.len(),
        input_b: pb.len(),
        boundary: n,
        steiner: nv - n,
        steiner_bound: n.saturating_sub(3).pow(2),
        triangles: triangles.len(),
        seconds_triangulate: 0.0,
        seconds_overlay: (t2 - t1).as_secs_f64(),
        seconds_check: 0.0,
    };
    let mut d = Dissection::of_polygons(
        topology,
        VertexData::from_vec(xa),
        VertexData::from_vec(xb),
        pa,
        pb,
        stats,
    )?;
    d.stats.seconds_check = t2.elapsed().as_secs_f64();
    Ok(d)
}

fn invalid(polygon: Input, e: impl std::fmt::Display) -> DissectError {
    DissectError::Invalid {
        polygon,
        reason: e.to_string(),
    }
}
