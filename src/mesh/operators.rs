//! Discrete differential operators on a triangle mesh: Laplacians with uniform, cotangent
//! and mean value weights, mass matrices (barycentric and mixed Voronoi areas) and the
//! per-face gradients of the piecewise-linear hat functions.
//!
//! The Laplacian is `L = D − W`: `(L x)ᵢ = Σⱼ wᵢⱼ (xᵢ − xⱼ)`, positive semidefinite for
//! positive symmetric weights, with the constants in its kernel. It comes as `(row, col,
//! value)` triplets in row order (each row: its off-diagonal entries in the vertex's
//! counterclockwise order, then the diagonal), the form `sparse` matrices are built from.
//!
//! Every weight is a construction from positions (floating point); a face whose weights
//! are not finite (zero area, repeated corner positions) is an error naming the face, so
//! no NaN reaches a solver.

use super::data::{FaceData, VertexData};
use super::handles::{FaceId, HalfedgeId, VertexId};
use super::topology::Topology;
use crate::kernel::vec::{cross, dot, norm, scale, sub};
use crate::kernel::{Point2, Point3};

/// Edge weights of a Laplacian (and of the disk parameterization's linear system).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, serde::Serialize)]
pub enum Weights {
    /// `wᵢⱼ = 1` for every edge (Tutte's graph Laplacian; no geometry).
    #[default]
    Uniform,
    /// `wᵢⱼ = (cot α + cot β) / 2`, α, β the angles opposite edge `ij` (one on the
    /// boundary). Symmetric; negative for edges opposite two obtuse angles.
    Cotangent,
    /// Floater's mean value weights `wᵢⱼ = (tan(δ/2) + tan(γ/2)) / |pⱼ − pᵢ|`, δ, γ the
    /// angles at `i` beside edge `ij`. Positive, not symmetric.
    MeanValue,
}

/// The name of [`Weights::name`].
impl std::fmt::Display for Weights {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Weights {
    /// Lower-case name, as the commands print it (`tutte` for uniform weights).
    pub fn name(self) -> &'static str {
        match self {
            Weights::Uniform => "tutte",
            Weights::MeanValue => "mean-value",
            Weights::Cotangent => "cotan",
        }
    }
}

/// How the area of the mesh is shared among its vertices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mass {
    /// A third of each incident face's area.
    Barycentric,
    /// Meyer et al.'s mixed Voronoi area: the Voronoi cell inside non-obtuse faces, half
    /// of an obtuse face's area at its obtuse corner and a quarter at the others.
    MixedVoronoi,
}

/// Why an operator cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OperatorError {
    /// Positions and topology disagree on the vertex count.
    #[error("{positions} positions for {vertices} vertices")]
    VertexCountMismatch {
        /// Number of positions.
        positions: usize,
        /// Number of vertices of the topology.
        vertices: usize,
    },
    /// A face that is not a triangle.
    #[error("face {face} has {corners} corners; operators need a triangle mesh")]
    NotTriangle {
        /// The face.
        face: FaceId,
        /// Its number of corners.
        corners: usize,
    },
    /// A face whose weights or area are not finite and positive (zero area, or coordinates
    /// so large that its area overflows).
    #[error("face {face} is degenerate (zero or non-finite area)")]
    DegenerateFace {
        /// The face.
        face: FaceId,
    },
}

/// Vertex coordinates in the plane or in space; planar points are taken at z = 0.
pub trait Coordinates: Copy + Send + Sync {
    /// The point in space.
    fn xyz(self) -> Point3;
}

impl Coordinates for Point3 {
    #[inline]
    fn xyz(self) -> Point3 {
        self
    }
}

impl Coordinates for Point2 {
    #[inline]
    fn xyz(self) -> Point3 {
        [self[0], self[1], 0.0]
    }
}

/// A Laplacian as sparse triplets `(row, col, value)`, in row order.
#[derive(Clone, Debug, PartialEq)]
pub struct Laplacian {
    n: usize,
    triplets: Vec<(u32, u32, f64)>,
}

impl Laplacian {
    /// Number of rows (= columns = vertices).
    pub fn n(&self) -> usize {
        self.n
    }

    /// The entries: each row's off-diagonal entries `−wᵢⱼ`, then its diagonal `Σⱼ wᵢⱼ`.
    pub fn triplets(&self) -> &[(u32, u32, f64)] {
        &self.triplets
    }

    /// `L x` for points `x` (one per vertex).
    ///
    /// # Panics
    /// If `x` has fewer than [`n`](Laplacian::n) entries.
    pub fn apply(&self, x: &[Point3]) -> Vec<Point3> {
        let mut y = vec![[0.0; 3]; self.n];
        for &(r, c, w) in &self.triplets {
            let (yr, xc) = (&mut y[r as usize], x[c as usize]);
            for k in 0..3 {
                yr[k] += w * xc[k];
            }
        }
        y
    }
}

fn check_counts<P>(topology: &Topology, positions: &[P]) -> Result<(), OperatorError> {
    if positions.len() != topology.vertex_count() {
        return Err(OperatorError::VertexCountMismatch {
            positions: positions.len(),
            vertices: topology.vertex_count(),
        });
    }
    for f in topology.faces() {
        let corners = topology.face_halfedges(f).take(4).count();
        if corners != 3 {
            return Err(OperatorError::NotTriangle { face: f, corners });
        }
    }
    Ok(())
}

/// The weights `wᵢⱼ` of the half-edges leaving vertex `i`, in its counterclockwise order,
/// into `out` (cleared first; `scratch` is reused). `out` is always filled, so that a
/// caller can apply a policy of its own; the return value is the first face around `i`
/// whose terms are not finite (for mean value weights: or not positive), if any.
///
/// Mean value: each corner's `tan(θ/2) = |a × b| / (|a||b| + a · b)` (stable for all
/// θ < π) serves the two edges beside it and each edge's length all its uses (two square
/// roots per edge instead of seven), then `wᵢⱼ = (tan(δ/2) + tan(γ/2)) / |pⱼ − pᵢ|`.
/// Cotangent: `wᵢⱼ = (cot α + cot β) / 2`, one term on the boundary. Around a boundary
/// vertex the outgoing boundary half-edge comes last and has no face, hence no corner.
pub(crate) fn vertex_weights<P: Coordinates>(
    topology: &Topology,
    positions: &[P],
    weights: Weights,
    i: VertexId,
    out: &mut Vec<(HalfedgeId, f64)>,
    scratch: &mut Vec<(HalfedgeId, Point3, f64)>,
) -> Option<FaceId> {
    out.clear();
    let p = |v: VertexId| positions[v.index()].xyz();
    let mut bad = None;
    match weights {
        Weights::Uniform => out.extend(topology.outgoing(i).map(|h| (h, 1.0))),
        Weights::Cotangent => {
            let pi = p(i);
            // cot of the angle opposite edge i j in the face of `side` (h or its twin).
            let mut cot = |side: HalfedgeId, pj: Point3| {
                let f = topology.face(side);
                if f.is_none() {
                    return 0.0;
                }
                let apex = p(topology.target(topology.next(side)));
                let (a, b) = (sub(pi, apex), sub(pj, apex));
                let c = dot(a, b) / norm(cross(a, b));
                if !c.is_finite() {
                    bad = bad.or(Some(f));
                }
                c
            };
            for h in topology.outgoing(i) {
                let pj = p(topology.target(h));
                let w = 0.5 * (cot(h, pj) + cot(h.twin(), pj));
                out.push((h, w));
            }
        }
        Weights::MeanValue => {
            let pi = p(i);
            scratch.clear();
            scratch.extend(topology.outgoing(i).map(|h| {
                let e = sub(p(topology.target(h)), pi);
                (h, e, norm(e))
            }));
            let d = scratch.len();
            if d == 0 {
                return None;
            }
            // Counterclockwise, the face of half-edge k is (i, j_k, j_{k+1}): its angle at i
            // is δ of edge k and γ of edge k + 1.
            let mut corner = |k: usize| {
                let ((h, a, na), (_, b, nb)) = (scratch[k], scratch[(k + 1) % d]);
                let f = topology.face(h);
                if f.is_none() {
                    return 0.0;
                }
                let t = norm(cross(a, b)) / (na * nb + dot(a, b));
                if !(t.is_finite() && t > 0.0) {
                    bad = bad.or(Some(f));
                }
                t
            };
            let mut before = corner(d - 1);
            for (k, &(h, _, length)) in scratch.iter().enumerate() {
                let here = corner(k);
                out.push((h, (here + before) / length));
                before = here;
            }
        }
    }
    bad
}

/// The Laplacian `L = D − W` of a triangle mesh with `weights` computed from `positions`
/// (ignored for [`Weights::Uniform`]).
///
/// # Errors
/// [`OperatorError`]: a count mismatch, a non-triangle face, or a degenerate face.
pub fn laplacian<P: Coordinates>(
    topology: &Topology,
    positions: &[P],
    weights: Weights,
) -> Result<Laplacian, OperatorError> {
    check_counts(topology, positions)?;
    let mut triplets = Vec::with_capacity(topology.halfedge_count() + topology.vertex_count());
    let (mut row, mut scratch) = (Vec::with_capacity(16), Vec::with_capacity(16));
    for v in topology.vertices() {
        if let Some(face) = vertex_weights(topology, positions, weights, v, &mut row, &mut scratch) {
            return Err(OperatorError::DegenerateFace { face });
        }
        let mut diagonal = 0.0;
        for &(h, wh) in &row {
            if !wh.is_finite() {
                return Err(OperatorError::DegenerateFace {
                    face: topology.face(h),
                });
            }
            diagonal += wh;
            triplets.push((v.0, topology.target(h).0, -wh));
        }
        triplets.push((v.0, v.0, diagonal));
    }
    Ok(Laplacian {
        n: topology.vertex_count(),
        triplets,
    })
}

/// The area of triangle `abc`.
#[inline]
pub fn triangle_area(a: Point3, b: Point3, c: Point3) -> f64 {
    0.5 * norm(cross(sub(b, a), sub(c, a)))
}

/// The area of every face.
///
/// # Errors
/// As [`laplacian`]; a face of zero or non-finite area is [`OperatorError::DegenerateFace`].
pub fn face_areas<P: Coordinates>(
    topology: &Topology,
    positions: &[P],
) -> Result<FaceData<f64>, OperatorError> {
    check_counts(topology, positions)?;
    topology
        .faces()
        .map(|f| {
            let [a, b, c] = topology.triangle(f).map(|v| positions[v.index()].xyz());
            let area = triangle_area(a, b, c);
            if area > 0.0 && area.is_finite() {
                Ok(area)
            } else {
                Err(OperatorError::DegenerateFace { face: f })
            }
        })
        .collect()
}

/// The diagonal mass matrix: the area each vertex stands for.
///
/// # Errors
/// As [`face_areas`].
pub fn mass<P: Coordinates>(
    topology: &Topology,
    positions: &[P],
    kind: Mass,
) -> Result<VertexData<f64>, OperatorError> {
    let areas = face_areas(topology, positions)?;
    let mut m = VertexData::filled(topology.vertex_count(), 0.0);
    for f in topology.faces() {
        let vs = topology.triangle(f);
        let area = areas[f];
        let ps = vs.map(|v| positions[v.index()].xyz());
        let share: [f64; 3] = match kind {
            Mass::Barycentric => [area / 3.0; 3],
            Mass::MixedVoronoi => mixed_voronoi(ps, area),
        };
        for k in 0..3 {
            m[vs[k]] += share[k];
        }
    }
    Ok(m)
}

/// Meyer et al.'s mixed area of each corner of a triangle of area `area`.
fn mixed_voronoi(p: [Point3; 3], area: f64) -> [f64; 3] {
    let edge = |i: usize, j: usize| sub(p[j], p[i]);
    // Cosine sign of the angle at each corner: dot of the two edges leaving it.
    let corner_dot = |k: usize| dot(edge(k, (k + 1) % 3), edge(k, (k + 2) % 3));
    if let Some(obtuse) = (0..3).find(|&k| corner_dot(k) < 0.0) {
        let mut share = [area / 4.0; 3];
        share[obtuse] = area / 2.0;
        return share;
    }
    // Voronoi cell: for corner k, (|e_kj|² cot ∠l + |e_kl|² cot ∠j) / 8 over its two edges,
    // with cot ∠ = dot / |cross| = dot / (2 area).
    let cot = |k: usize| corner_dot(k) / (2.0 * area);
    let len2 = |i: usize, j: usize| dot(edge(i, j), edge(i, j));
    let mut share = [0.0; 3];
    for (k, s) in share.iter_mut().enumerate() {
        let (j, l) = ((k + 1) % 3, (k + 2) % 3);
        *s = (len2(k, j) * cot(l) + len2(k, l) * cot(j)) / 8.0;
    }
    share
}

/// The gradients of the three hat functions of every triangle (in the order of
/// [`Topology::triangle`]), vectors in the triangle's plane: a function with values `fₖ`
/// at the corners has gradient `Σₖ fₖ ∇φₖ` on the face. `∇φₖ` is the inward normal of
/// the edge opposite corner `k`, of length 1 / (that corner's height).
///
/// # Errors
/// As [`face_areas`].
pub fn hat_gradients<P: Coordinates>(
    topology: &Topology,
    positions: &[P],
) -> Result<FaceData<[Point3; 3]>, OperatorError> {
    check_counts(topology, positions)?;
    topology
        .faces()
        .map(|f| {
            let p = topology.triangle(f).map(|v| positions[v.index()].xyz());
            let n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
            let n2 = dot(n, n);
            if !(n2 > 0.0 && n2.is_finite()) {
                return Err(OperatorError::DegenerateFace { face: f });
            }
            // ∇φₖ = n × e_k / |n|², e_k the edge opposite k, oriented counterclockwise.
            Ok([0, 1, 2].map(|k| {
                let e = sub(p[(k + 2) % 3], p[(k + 1) % 3]);
                scale(cross(n, e), 1.0 / n2)
            }))
        })
        .collect()
}

/// [`hat_gradients`] and [`face_areas`] together, with zero gradients and zero area for
/// the faces where they are not defined (zero or non-finite area), so that such faces
/// drop out of an energy weighted by area instead of stopping it.
///
/// # Errors
/// [`OperatorError::VertexCountMismatch`] or [`OperatorError::NotTriangle`].
pub fn hat_gradients_where_defined<P: Coordinates>(
    topology: &Topology,
    positions: &[P],
) -> Result<(FaceData<[Point3; 3]>, FaceData<f64>), OperatorError> {
    check_counts(topology, positions)?;
    let (gradients, areas) = topology
        .faces()
        .map(|f| {
            let p = topology.triangle(f).map(|v| positions[v.index()].xyz());
            let n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
            let n2 = dot(n, n);
            let area = 0.5 * n2.sqrt();
            if !(n2 > 0.0 && n2.is_finite() && area > 0.0) {
                return ([[0.0; 3]; 3], 0.0);
            }
            let g = [0, 1, 2].map(|k| {
                let e = sub(p[(k + 2) % 3], p[(k + 1) % 3]);
                scale(cross(n, e), 1.0 / n2)
            });
            (g, area)
        })
        .unzip::<_, _, Vec<_>, Vec<_>>();
    Ok((FaceData::from_vec(gradients), FaceData::from_vec(areas)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit square split along its diagonal (0,0)-(1,1), plus its centre variant.
    fn square() -> (Topology, Vec<Point2>) {
        let t = Topology::from_triangles(4, &[[0, 1, 2], [0, 2, 3]]).expect("valid");
        (t, vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    }

    fn entry(l: &Laplacian, r: u32, c: u32) -> f64 {
        l.triplets()
            .iter()
            .filter(|e| e.0 == r && e.1 == c)
            .map(|e| e.2)
            .sum()
    }

    /// A jittered triangulated grid of `n × n` vertices on a tilted plane in space: an
    /// irregular disk with interior and boundary vertices.
    fn jittered_grid(n: u32) -> (Topology, Vec<Point3>) {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut jitter = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.4
        };
        let mut p = Vec::new();
        for y in 0..n {
            for x in 0..n {
                let (u, v) = (x as f64 + jitter(), y as f64 + jitter());
                p.push([4.0 + u, 9.0 + v, 13.0 + 0.3 * u - 0.2 * v]);
            }
        }
        let mut tris = Vec::new();
        for y in 0..n - 1 {
            for x in 0..n - 1 {
                let a = y * n + x;
                tris.push([a, a + 1, a + n + 1]);
                tris.push([a, a + n + 1, a + n]);
            }
        }
        (Topology::from_triangles(p.len(), &tris).expect("grid"), p)
    }

    /// `tan(θ/2)` of the angle between `a` and `b` on its own.
    fn tan_half_angle(a: Point3, b: Point3) -> f64 {
        norm(cross(a, b)) / (norm(a) * norm(b) + dot(a, b))
    }

    #[test]
    fn shared_corner_angles_give_each_weight_bit_for_bit() {
        // Each weight from its closed form, computed alone: mean value
        // (tan(δ/2) + tan(γ/2)) / |pⱼ − pᵢ| and cotangent (cot α + cot β) / 2, one term
        // where the edge is on the boundary.
        let (topo, p) = jittered_grid(12);
        let at = |v: VertexId| p[v.index()];
        let third = |h: HalfedgeId| at(topo.target(topo.next(h)));
        let mean_value = |h: HalfedgeId| {
            let (pi, pj) = (at(topo.origin(h)), at(topo.target(h)));
            let e = sub(pj, pi);
            let delta = if topo.is_boundary_halfedge(h) {
                0.0
            } else {
                tan_half_angle(e, sub(third(h), pi))
            };
            let t = h.twin();
            let gamma = if topo.is_boundary_halfedge(t) {
                0.0
            } else {
                tan_half_angle(sub(third(t), pi), e)
            };
            (delta + gamma) / norm(e)
        };
        let cotangent = |h: HalfedgeId| {
            let (pi, pj) = (at(topo.origin(h)), at(topo.target(h)));
            let cot = |side: HalfedgeId| {
                if topo.is_boundary_halfedge(side) {
                    return 0.0;
                }
                let (a, b) = (sub(pi, third(side)), sub(pj, third(side)));
                dot(a, b) / norm(cross(a, b))
            };
            0.5 * (cot(h) + cot(h.twin()))
        };
        let (mut out, mut scratch) = (Vec::new(), Vec::new());
        let mut checked = 0;
        for v in topo.vertices() {
            for (weights, alone) in [
                (Weights::MeanValue, &mean_value as &dyn Fn(HalfedgeId) -> f64),
                (Weights::Cotangent, &cotangent),
            ] {
                assert_eq!(
                    vertex_weights(&topo, &p, weights, v, &mut out, &mut scratch),
                    None
                );
                let shared: Vec<(HalfedgeId, u64)> = out.iter().map(|&(h, w)| (h, w.to_bits())).collect();
                let alone: Vec<(HalfedgeId, u64)> =
                    topo.outgoing(v).map(|h| (h, alone(h).to_bits())).collect();
                assert_eq!(shared, alone, "{weights:?} at vertex {v:?}");
                checked += alone.len();
            }
        }
        // Every half-edge leaves one vertex, the boundary ones included; both weightings.
        assert_eq!(checked, 2 * topo.halfedge_count());
    }

    #[test]
    fn cotangent_weights_of_the_square_match_the_closed_form() {
        let (t, p) = square();
        let l = laplacian(&t, &p, Weights::Cotangent).expect("valid");
        // Diagonal 0-2: opposite angles 90° at 1 and 3, cot = 0. Sides: one 45° angle each, cot = 1.
        assert_eq!(entry(&l, 0, 2), 0.0);
        assert_eq!(entry(&l, 0, 1), -0.5);
        assert_eq!(entry(&l, 1, 2), -0.5);
        assert_eq!(entry(&l, 0, 0), 1.0);
        // Rows sum to zero: constants are in the kernel.
        for r in 0..4 {
            let s: f64 = (0..4).map(|c| entry(&l, r, c)).sum();
            assert_eq!(s, 0.0);
        }
    }

    #[test]
    fn cotangent_laplacian_is_symmetric_and_kills_linear_functions_inside() {
        // A hexagonal fan around an interior vertex: L applied to a linear function is zero
        // at the interior vertex (linear precision of cotangent weights).
        let mut pos = vec![[0.1, -0.05, 0.0]];
        let mut tris = Vec::new();
        for k in 0..6 {
            let a = k as f64 * std::f64::consts::PI / 3.0 + 0.1 * k as f64;
            pos.push([a.cos() * (1.0 + 0.1 * k as f64), a.sin(), 0.0]);
            tris.push([0, 1 + k, 1 + (k + 1) % 6]);
        }
        let t = Topology::from_triangles(7, &tris).expect("valid");
        let l = laplacian(&t, &pos, Weights::Cotangent).expect("valid");
        for &(r, c, w) in l.triplets() {
            if r != c {
                assert!((entry(&l, c, r) - w).abs() < 1e-15, "symmetric");
            }
        }
        let f: Vec<Point3> = pos
            .iter()
            .map(|p| [2.0 * p[0] - 3.0 * p[1] + 1.0, p[1], 0.0])
            .collect();
        let lf = l.apply(&f);
        assert!(lf[0][0].abs() < 1e-14 && lf[0][1].abs() < 1e-14, "{:?}", lf[0]);
    }

    #[test]
    fn mean_value_weights_reproduce_the_interior_point() {
        // Mean value coordinates: Σ wᵢⱼ (pⱼ − pᵢ) = 0 at an interior vertex, for any star.
        let mut pos = vec![[0.2, 0.1]];
        let mut tris = Vec::new();
        for k in 0..5u32 {
            let a = k as f64 * 1.2566370614359172 + 0.05 * (k * k) as f64;
            pos.push([a.cos() * (1.0 + 0.2 * k as f64), a.sin() * 0.8]);
            tris.push([0, 1 + k, 1 + (k + 1) % 5]);
        }
        let t = Topology::from_triangles(6, &tris).expect("valid");
        let l = laplacian(&t, &pos, Weights::MeanValue).expect("valid");
        let xyz: Vec<Point3> = pos.iter().map(|p| p.xyz()).collect();
        let lp = l.apply(&xyz);
        assert!(lp[0][0].abs() < 1e-14 && lp[0][1].abs() < 1e-14, "{:?}", lp[0]);
        assert!(
            l.triplets().iter().all(|e| e.0 == e.1 || e.2 < 0.0),
            "positive weights"
        );
    }

    #[test]
    fn uniform_weights_count_neighbours() {
        let (t, p) = square();
        let l = laplacian(&t, &p, Weights::Uniform).expect("valid");
        assert_eq!(entry(&l, 0, 0), 3.0);
        assert_eq!(entry(&l, 1, 1), 2.0);
        assert_eq!(entry(&l, 1, 3), 0.0);
    }

    #[test]
    fn masses_sum_to_the_area() {
        // An obtuse and an acute triangle.
        let t = Topology::from_triangles(4, &[[0, 1, 2], [0, 2, 3]]).expect("valid");
        let p: Vec<Point2> = vec![[0.0, 0.0], [4.0, 0.0], [2.0, 0.5], [1.0, 3.0]];
        let total: f64 = face_areas(&t, &p).expect("valid").values().iter().sum();
        assert_eq!(total, 1.0 + 0.5 * 5.5);
        for kind in [Mass::Barycentric, Mass::MixedVoronoi] {
            let m = mass(&t, &p, kind).expect("valid");
            let s: f64 = m.values().iter().sum();
            assert!((s - total).abs() < 1e-14, "{kind:?}: {s} vs {total}");
        }
        // The obtuse corner (vertex 2 in face 0) gets half that face's area there.
        let m = mass(&t, &[[0.0, 0.0], [4.0, 0.0], [2.0, 0.5]], Mass::MixedVoronoi);
        assert!(m.is_err(), "vertex count mismatch");
        let one = Topology::from_triangles(3, &[[0, 1, 2]]).expect("valid");
        let m = mass(&one, &[[0.0, 0.0], [4.0, 0.0], [2.0, 0.5]], Mass::MixedVoronoi).expect("valid");
        assert_eq!(m.values(), &[0.25, 0.25, 0.5]);
        // An equilateral triangle: the Voronoi cells are a third each.
        let h = 3f64.sqrt() / 2.0;
        let m = mass(&one, &[[0.0, 0.0], [1.0, 0.0], [0.5, h]], Mass::MixedVoronoi).expect("valid");
        for s in m.values() {
            assert!((s - h / 6.0).abs() < 1e-15);
        }
    }

    #[test]
    fn hat_gradients_reproduce_linear_functions() {
        let one = Topology::from_triangles(3, &[[0, 1, 2]]).expect("valid");
        let p: Vec<Point3> = vec![[0.3, -1.0, 2.0], [2.0, 0.5, 1.0], [-0.5, 1.5, 0.0]];
        let g = hat_gradients(&one, &p).expect("valid");
        let g = g[FaceId(0)];
        // f(x) = c · x has gradient the tangential part of c.
        let c = [1.0, -2.0, 0.5];
        let f: Vec<f64> = p.iter().map(|&x| dot(c, x)).collect();
        let grad = (0..3).fold([0.0; 3], |acc, k| crate::kernel::vec::add(acc, scale(g[k], f[k])));
        let n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
        let tangential = sub(c, scale(n, dot(c, n) / dot(n, n)));
        for k in 0..3 {
            assert!(
                (grad[k] - tangential[k]).abs() < 1e-13,
                "{grad:?} vs {tangential:?}"
            );
        }
    }

    #[test]
    fn degenerate_faces_are_named() {
        let one = Topology::from_triangles(3, &[[0, 1, 2]]).expect("valid");
        let flat: Vec<Point2> = vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
        assert_eq!(
            laplacian(&one, &flat, Weights::Cotangent),
            Err(OperatorError::DegenerateFace { face: FaceId(0) })
        );
        assert_eq!(
            laplacian(&one, &flat, Weights::MeanValue),
            Err(OperatorError::DegenerateFace { face: FaceId(0) })
        );
        assert!(laplacian(&one, &flat, Weights::Uniform).is_ok());
        assert_eq!(
            hat_gradients(&one, &flat),
            Err(OperatorError::DegenerateFace { face: FaceId(0) })
        );
        let (g, a) = hat_gradients_where_defined(&one, &flat).expect("counts fit");
        assert_eq!((g[FaceId(0)], a[FaceId(0)]), ([[0.0; 3]; 3], 0.0));
    }
}
