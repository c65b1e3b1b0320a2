//! Disk parameterization of meshes with one boundary loop (thesis §2.1).
//!
//! The boundary loop is fixed on the unit circle and every interior vertex is placed at a
//! weighted average of its neighbours — one sparse linear system, solved for u and v with
//! one factorization ([`super::solve`]). Three weights:
//!
//! - [`Weights::Uniform`] (Tutte's barycentric embedding) and [`Weights::MeanValue`]
//!   (Floater) are positive, so with a convex boundary the result is an embedding by
//!   theorem (Tutte 1963, Floater 2003);
//! - [`Weights::Cotangent`] (discrete harmonic) is negative across edges whose opposite
//!   angles sum to more than π, and then the result can fold. Every result is therefore
//!   checked exactly ([`crate::kernel::plane::orient2d`] on the output coordinates) and
//!   the [`FlipPolicy`] decides what a fold means.
//!
//! # Zero-area triangles under mean value weights
//! A vertex lying exactly on an edge (split but not moved, or slid along it) makes a
//! triangle of zero area: its angle there is π, where `tan(θ/2)` is infinite, and its
//! other corners have angle 0. The limit of Floater's weights puts the vertex on the
//! segment, so the flat triangle would stay flat — not an embedding. So the row of every
//! free vertex with a zero-area triangle among its faces (decided exactly: the corners are
//! collinear in all three axis projections by [`orient2d`]), or with a weight that is not
//! finite and positive, takes uniform weights instead, for that row only. The weights of
//! every row are still positive, so the result is an embedding by Floater's theorem, and
//! [`flipped_faces_plane`] checks it exactly all the same.
//!
//! # Boundary convention (shared with CGAL's `Circular_border_*_parameterizer_3`)
//! The walk starts at the boundary vertex of smallest index and follows the boundary
//! half-edges (which run clockwise around the faces); vertex `k` of the walk sits at angle
//! `−θ_k` with `θ_k = ℓ_k · (2π / ℓ)`, `ℓ_k` the cumulative length of the walked edges (3-D
//! length for [`Spacing::Chord`], edge count for [`Spacing::Uniform`]), `ℓ` the total. The
//! operations and their order are CGAL's, so the border agrees with it bit for bit once
//! CGAL's centre-(½, ½)-radius-½ circle is accounted for; faces stay counterclockwise.

use super::error::ParamError;
use super::solve::{solve_assembled, Factorization, RowSystem, Structure};
use super::TopologySummary;
use crate::embed::flipped_faces_plane;
use crate::kernel::vec::sub;
use crate::kernel::{plane::orient2d, Point2, Point3, Sign};
use crate::mesh::{operators, FaceId, HalfedgeId, Mesh, Topology, VertexData, VertexId};
use crate::sparse::symbolic::{amd, restrict_ordering, Graph, Symbolic};
use rayon::prelude::*;

/// Interior weights of the linear system: the Laplacian's (one definition for both).
pub use crate::mesh::operators::Weights;

/// How the boundary vertices are spread over the circle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Spacing {
    /// Equal angles (CGAL's `Circular_border_uniform_parameterizer_3`).
    Uniform,
    /// Angles proportional to the 3-D edge lengths (CGAL's
    /// `Circular_border_arc_length_parameterizer_3`).
    #[default]
    Chord,
}

/// What to do when the result has triangles that are not positively oriented.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum FlipPolicy {
    /// Return [`ParamError::Flipped`].
    #[default]
    Error,
    /// Recompute with [`Weights::MeanValue`] (an embedding by theorem); the result records
    /// the fallback.
    FallBackToMeanValue,
    /// Return the folded result; [`DiskParam::flipped`] lists the faces.
    Keep,
}

/// Options of [`parameterize_disk`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct DiskOptions {
    /// Interior weights.
    pub weights: Weights,
    /// Boundary spacing.
    pub spacing: Spacing,
    /// Policy for folded results.
    pub on_flip: FlipPolicy,
}

/// A disk parameterization.
#[derive(Clone, Debug, PartialEq)]
pub struct DiskParam {
    /// One point of the closed unit disk per vertex.
    pub uv: VertexData<Point2>,
    /// Faces of `uv` that are not positively oriented (exact), in face order; empty for an
    /// embedding (with the boundary on the circle, positive faces imply an embedding).
    pub flipped: Vec<FaceId>,
    /// The weights that produced `uv` (differs from the requested ones after a fallback).
    pub weights_used: Weights,
    /// Number of folded faces of the requested weights when a fallback happened.
    pub fallback_from_flips: Option<usize>,
    /// The factorization used.
    pub factorization: Factorization,
    /// The boundary loop in walk order (starting at its smallest vertex).
    pub boundary: Vec<VertexId>,
}

/// Parameterizes a triangle mesh with one boundary loop over the unit disk.
///
/// # Errors
/// [`ParamError::WrongTopology`] unless the mesh is a disk (naming χ and the boundary
/// count), [`ParamError::NotTriangleMesh`], [`ParamError::DegenerateBoundary`],
/// [`ParamError::NonFinite`] for weights broken by degenerate triangles,
/// [`ParamError::Solver`], and [`ParamError::Flipped`] under [`FlipPolicy::Error`].
///
/// # Complexity
/// O(V + F) to assemble, one sparse factorization (near O(V^1.5) for meshes of the plane
/// with nested-dissection-like orderings), O(F) exact orientation tests.
///
/// # Example
/// ```
/// use shapespace::mesh::Mesh;
/// use shapespace::param::{parameterize_disk, DiskOptions};
/// // A square fan around vertex 0.
/// let p = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]];
/// let mesh = Mesh::from_triangles(p, &[[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]]).unwrap();
/// let param = parameterize_disk(&mesh, &DiskOptions::default()).unwrap();
/// assert!(param.flipped.is_empty());
/// assert_eq!(param.uv.values()[1], [1.0, 0.0]); // smallest boundary vertex at angle 0
/// ```
pub fn parameterize_disk(mesh: &Mesh, opts: &DiskOptions) -> Result<DiskParam, ParamError> {
    parameterize_disk_ordered(mesh, opts, VertexOrdering::Amd)
}

/// Where the fill-reducing ordering of the linear system comes from.
#[derive(Clone, Copy)]
pub enum VertexOrdering<'a> {
    /// AMD on the free vertices' graph, computed beside the assembly of the rows.
    Amd,
    /// An ordering of all vertices (`ordering[k]` is the vertex eliminated `k`-th, e.g.
    /// from [`vertex_ordering`]); the fixed vertices are skipped. One that is not a
    /// permutation of the vertices is ignored (AMD is computed instead).
    Given(&'a [u32]),
    /// As [`VertexOrdering::Given`], but asked for only once the topology is checked (once
    /// per solve, on a worker thread beside the assembly of the rows): a caller can compute
    /// it on another thread meanwhile (the closure may block until it is ready).
    Deferred(&'a (dyn Fn() -> Vec<u32> + Sync)),
}

impl std::fmt::Debug for VertexOrdering<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            VertexOrdering::Amd => f.write_str("Amd"),
            VertexOrdering::Given(p) => write!(f, "Given({} vertices)", p.len()),
            VertexOrdering::Deferred(_) => f.write_str("Deferred"),
        }
    }
}

/// [`parameterize_disk`] with the fill-reducing ordering from `ordering`; the result is
/// the same up to rounding.
///
/// # Errors
/// As [`parameterize_disk`].
pub fn parameterize_disk_ordered(
    mesh: &Mesh,
    opts: &DiskOptions,
    ordering: VertexOrdering<'_>,
) -> Result<DiskParam, ParamError> {
    let topo = &mesh.topology;
    require_triangles(topo)?;
    TopologySummary::of(topo).require_disk()?;
    let boundary = boundary_loop(topo).ok_or(ParamError::DegenerateBoundary)?;
    let circle = circle_positions(&boundary, &mesh.positions, opts.spacing)?;
    let mut fixed = VertexData::filled(topo.vertex_count(), None);
    for (&v, &p) in boundary.iter().zip(&circle) {
        fixed[v] = Some(p);
    }
    let (uv, factorization) =
        solve_fixed_ordered(topo, Some(&mesh.positions), opts.weights, &fixed, ordering)?;
    let flipped = flipped_faces_plane(topo, &uv);
    let result = DiskParam {
        uv,
        flipped,
        weights_used: opts.weights,
        fallback_from_flips: None,
        factorization,
        boundary,
    };
    if result.flipped.is_empty() {
        return Ok(result);
    }
    match opts.on_flip {
        FlipPolicy::Keep => Ok(result),
        FlipPolicy::Error => Err(flip_error(opts.weights, &result.flipped)),
        FlipPolicy::FallBackToMeanValue => {
            let (uv, factorization) =
                solve_fixed_ordered(topo, Some(&mesh.positions), Weights::MeanValue, &fixed, ordering)?;
            let flipped = flipped_faces_plane(topo, &uv);
            if !flipped.is_empty() {
                return Err(flip_error(Weights::MeanValue, &flipped));
            }
            Ok(DiskParam {
                uv,
                flipped,
                weights_used: Weights::MeanValue,
                fallback_from_flips: Some(result.flipped.len()),
                factorization,
                boundary: result.boundary,
            })
        }
    }
}

fn flip_error(weights: Weights, flipped: &[FaceId]) -> ParamError {
    ParamError::Flipped {
        weights,
        count: flipped.len(),
        first: flipped.iter().copied().take(8).collect(),
    }
}

/// Tutte's embedding of a topology with fixed positions: every vertex with `fixed[v] =
/// Some(p)` stays at `p`, every other vertex goes to the average of its neighbours. All
/// boundary vertices must be fixed. With the boundary on a convex polygon (strictly convex
/// at every vertex that has an interior neighbour) the result is an embedding by Tutte's
/// theorem; the sphere's `stereo` method uses it on a mesh with one vertex star removed.
///
/// # Errors
/// [`ParamError::CountMismatch`], [`ParamError::FreeBoundaryVertex`],
/// [`ParamError::NonFinite`] for a non-finite fixed position, [`ParamError::Solver`] if a
/// component has no fixed vertex.
pub fn tutte_disk(
    topology: &Topology,
    fixed: &VertexData<Option<Point2>>,
) -> Result<VertexData<Point2>, ParamError> {
    solve_fixed(topology, None, Weights::Uniform, fixed).map(|(uv, _)| uv)
}

/// The general fixed-vertex solve behind [`parameterize_disk`] and [`tutte_disk`]: free
/// vertices at the `weights`-average of their neighbours. `positions` (3-D) are needed for
/// [`Weights::MeanValue`] and [`Weights::Cotangent`]. Symmetric systems (uniform,
/// cotangent) are solved by sparse Cholesky, mean value (an M-matrix) by sparse LU without
/// pivoting, and whatever these cannot vouch for by sparse LU with partial pivoting (see
/// [`super::solve`]).
///
/// # Errors
/// As [`tutte_disk`]; [`ParamError::CountMismatch`] also when `positions` is missing or of
/// the wrong length for geometric weights, [`ParamError::NotTriangleMesh`] for them.
pub fn solve_fixed(
    topology: &Topology,
    positions: Option<&VertexData<Point3>>,
    weights: Weights,
    fixed: &VertexData<Option<Point2>>,
) -> Result<(VertexData<Point2>, Factorization), ParamError> {
    solve_fixed_ordered(topology, positions, weights, fixed, VertexOrdering::Amd)
}

/// [`solve_fixed`] with the fill-reducing ordering from `ordering`.
///
/// # Errors
/// As [`solve_fixed`].
pub fn solve_fixed_ordered(
    topology: &Topology,
    positions: Option<&VertexData<Point3>>,
    weights: Weights,
    fixed: &VertexData<Option<Point2>>,
    ordering: VertexOrdering<'_>,
) -> Result<(VertexData<Point2>, Factorization), ParamError> {
    let nv = topology.vertex_count();
    if fixed.len() != nv {
        return Err(ParamError::CountMismatch {
            given: fixed.len(),
            vertices: nv,
        });
    }
    let pos = match (weights, positions) {
        (Weights::Uniform, _) => None,
        (_, Some(p)) if p.len() == nv => {
            require_triangles(topology)?;
            Some(p)
        }
        (_, p) => {
            return Err(ParamError::CountMismatch {
                given: p.map_or(0, |p| p.len()),
                vertices: nv,
            })
        }
    };
    for v in topology.vertices() {
        match fixed[v] {
            Some(p) if !(p[0].is_finite() && p[1].is_finite()) => {
                return Err(ParamError::NonFinite { vertex: v })
            }
            None if topology.is_boundary_vertex(v) => {
                return Err(ParamError::FreeBoundaryVertex { vertex: v })
            }
            _ => {}
        }
    }
    // Dense numbering of the free vertices, in vertex order.
    const FIXED: u32 = u32::MAX;
    let mut index = vec![FIXED; nv];
    let mut free: Vec<VertexId> = Vec::new();
    for v in topology.vertices() {
        if fixed[v].is_none() {
            index[v.index()] = free.len() as u32;
            free.push(v);
        }
    }
    let n = free.len();
    // The weights of the half-edges leaving a free vertex (its row), counterclockwise; a
    // degenerate mean value row becomes uniform (module doc).
    let weights_of = |v: VertexId,
                      out: &mut Vec<(HalfedgeId, f64)>,
                      scratch: &mut Vec<(HalfedgeId, Point3, f64)>| match (pos, weights)
    {
        (Some(p), Weights::MeanValue) => {
            operators::vertex_weights(topology, p.values(), Weights::MeanValue, v, out, scratch);
            if has_degenerate_mean_value_row(topology, p, v, out) {
                for (_, w) in out.iter_mut() {
                    *w = 1.0;
                }
            }
        }
        (Some(p), Weights::Cotangent) => {
            operators::vertex_weights(topology, p.values(), Weights::Cotangent, v, out, scratch);
        }
        _ => {
            out.clear();
            out.extend(topology.outgoing(v).map(|h| (h, 1.0)));
        }
    };
    // Assemble all rows once (diagonal first), in parallel blocks of free vertices; the
    // signs of the weights decide the solver.
    struct Block {
        lens: Vec<usize>,
        col: Vec<u32>,
        val: Vec<f64>,
        rhs: Vec<[f64; 2]>,
        all_positive: bool,
        non_finite: Option<VertexId>,
    }
    const BLOCK: usize = 4096;
    // The symbolic analysis needs only the free vertices' graph and the ordering, so it is
    // made beside the assembly of the rows. The graph's rows list the free neighbours in
    // the order the rows do, which lets the solve check cheaply that it is their pattern.
    let analyse = || -> Option<(Graph, Symbolic)> {
        let mut g = Graph {
            ptr: Vec::with_capacity(n + 1),
            idx: Vec::with_capacity(6 * n),
        };
        g.ptr.push(0);
        for &v in &free {
            g.idx.extend(
                topology
                    .neighbors(v)
                    .map(|w| index[w.index()])
                    .filter(|&j| j != FIXED),
            );
            g.ptr.push(g.idx.len());
        }
        let given = match ordering {
            VertexOrdering::Amd => None,
            VertexOrdering::Given(perm) => Some(restrict_ordering(perm, &index)),
            VertexOrdering::Deferred(get) => Some(restrict_ordering(&get(), &index)),
        };
        let symbolic = given
            .and_then(|perm| Symbolic::new(&g, &perm))
            .or_else(|| Symbolic::new(&g, &amd(&g)))?;
        Some((g, symbolic))
    };
    let assemble = || -> Vec<Block> {
        free.par_chunks(BLOCK)
            .enumerate()
            .map(|(b, vs)| {
                let mut out = Block {
                    lens: Vec::with_capacity(vs.len()),
                    col: Vec::with_capacity(7 * vs.len()),
                    val: Vec::with_capacity(7 * vs.len()),
                    rhs: vec![[0.0; 2]; vs.len()],
                    all_positive: true,
                    non_finite: None,
                };
                let mut weights_buf: Vec<(HalfedgeId, f64)> = Vec::with_capacity(16);
                let mut scratch: Vec<(HalfedgeId, Point3, f64)> = Vec::with_capacity(16);
                for (k, &v) in vs.iter().enumerate() {
                    let i = b * BLOCK + k;
                    weights_of(v, &mut weights_buf, &mut scratch);
                    let mut diag = 0.0;
                    for &(_, w) in &weights_buf {
                        if !w.is_finite() {
                            out.non_finite = Some(v);
                            return out;
                        }
                        out.all_positive &= w > 0.0;
                        diag += w;
                    }
                    let start = out.col.len();
                    out.col.push(i as u32);
                    out.val.push(diag);
                    for &(h, w) in &weights_buf {
                        let t = topology.target(h);
                        match index[t.index()] {
                            FIXED => {
                                // Validated above: a fixed vertex has a position.
                                let p = fixed[t].unwrap_or([0.0, 0.0]);
                                out.rhs[k][0] += w * p[0];
                                out.rhs[k][1] += w * p[1];
                            }
                            j => {
                                out.col.push(j);
                                out.val.push(-w);
                            }
                        }
                    }
                    out.lens.push(out.col.len() - start);
                }
                out
            })
            .collect()
    };
    // The rows, merged in order, and what their weights' signs say about the matrix.
    let rows = || -> Result<(RowSystem, Structure), ParamError> {
        let blocks = assemble();
        let nnz: usize = blocks.iter().map(|b| b.col.len()).sum();
        let mut sys = RowSystem {
            ptr: Vec::with_capacity(n + 1),
            col: Vec::with_capacity(nnz),
            val: Vec::with_capacity(nnz),
            rhs: Vec::with_capacity(n),
        };
        sys.ptr.push(0);
        let mut all_positive = true;
        for block in blocks {
            if let Some(v) = block.non_finite {
                return Err(ParamError::NonFinite { vertex: v });
            }
            all_positive &= block.all_positive;
            for len in block.lens {
                let last = sys.ptr[sys.ptr.len() - 1];
                sys.ptr.push(last + len);
            }
            sys.col.extend_from_slice(&block.col);
            sys.val.extend_from_slice(&block.val);
            sys.rhs.extend_from_slice(&block.rhs);
        }
        let structure = match (weights, all_positive) {
            (Weights::Uniform | Weights::Cotangent, true) => Structure::SymmetricPositive,
            (Weights::Cotangent, false) => Structure::Symmetric,
            (Weights::MeanValue, true) => Structure::MMatrix,
            _ => Structure::General,
        };
        Ok((sys, structure))
    };
    let (x, factorization) = solve_assembled(rows, analyse)?;
    let uv = topology
        .vertices()
        .map(|v| match fixed[v] {
            Some(p) => p,
            None => x[index[v.index()] as usize],
        })
        .collect();
    Ok((uv, factorization))
}

/// A fill-reducing elimination order of all `vertex_count` vertices of a triangle list
/// (AMD on its edge graph), for [`VertexOrdering::Given`] and [`VertexOrdering::Deferred`].
/// It needs only the triangles, so a caller can compute it while the topology is being
/// built.
///
/// # Complexity
/// O(V + F) to build the graph, then AMD (near linear in practice).
pub fn vertex_ordering(vertex_count: usize, triangles: &[[u32; 3]]) -> Vec<u32> {
    amd(&Graph::from_triangles(vertex_count, triangles))
}

/// The boundary loop of a topology with at least one boundary, walked along the boundary
/// half-edges from the boundary vertex of smallest index. `None` without boundary.
pub fn boundary_loop(topology: &Topology) -> Option<Vec<VertexId>> {
    let start = topology.vertices().find(|&v| topology.is_boundary_vertex(v))?;
    let h0 = topology.vertex_halfedge(start);
    Some(topology.loop_from(h0).map(|h| topology.origin(h)).collect())
}

/// Positions on the unit circle of a boundary loop given in walk order (see the module doc
/// for the exact formula and why it is CGAL's).
///
/// # Errors
/// [`ParamError::DegenerateBoundary`] for a zero-length loop,
/// [`ParamError::CountMismatch`] when a loop vertex has no position.
pub fn circle_positions(
    loop_vertices: &[VertexId],
    positions: &VertexData<Point3>,
    spacing: Spacing,
) -> Result<Vec<Point2>, ParamError> {
    let b = loop_vertices.len();
    let mut lengths = Vec::with_capacity(b);
    for k in 0..b {
        let (s, t) = (loop_vertices[k], loop_vertices[(k + 1) % b]);
        let len = match spacing {
            Spacing::Uniform => 1.0,
            Spacing::Chord => match (positions.get(s), positions.get(t)) {
                (Some(&ps), Some(&pt)) => {
                    let d = sub(pt, ps);
                    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
                }
                _ => {
                    return Err(ParamError::CountMismatch {
                        given: positions.len(),
                        vertices: s.index().max(t.index()) + 1,
                    })
                }
            },
        };
        lengths.push(len);
    }
    let total: f64 = lengths.iter().fold(0.0, |acc, &l| acc + l);
    if !(total > 0.0 && total.is_finite()) || b < 3 {
        return Err(ParamError::DegenerateBoundary);
    }
    let step = 2.0 * std::f64::consts::PI / total;
    let mut walked = 0.0;
    let mut out = Vec::with_capacity(b);
    for &l in &lengths {
        let angle = walked * step;
        out.push([(-angle).cos(), (-angle).sin()]);
        walked += l;
    }
    Ok(out)
}

fn require_triangles(topology: &Topology) -> Result<(), ParamError> {
    for f in topology.faces() {
        let corners = topology.face_halfedges(f).take(4).count();
        if corners != 3 {
            return Err(ParamError::NotTriangleMesh { face: f, corners });
        }
    }
    Ok(())
}

/// Whether the mean value row `out` of the interior vertex `i` is replaced by uniform
/// weights (module doc): a weight is not finite and positive, or one of the faces around
/// `i` has zero area. The float test comes first; the exact one decides the rest.
fn has_degenerate_mean_value_row(
    topo: &Topology,
    p: &VertexData<Point3>,
    i: VertexId,
    out: &[(HalfedgeId, f64)],
) -> bool {
    if out.iter().any(|&(_, w)| !(w.is_finite() && w > 0.0)) {
        return true;
    }
    // Counterclockwise, consecutive neighbours j_k, j_{k+1} span the face (i, j_k, j_{k+1}).
    let d = out.len();
    (0..d).any(|k| {
        let (a, b) = (p[topo.target(out[k].0)], p[topo.target(out[(k + 1) % d].0)]);
        collinear(p[i], a, b)
    })
}

/// Whether three points of space are collinear, exactly: the three components of
/// `(b − a) × (c − a)` are the orientations of the three axis projections.
fn collinear(a: Point3, b: Point3, c: Point3) -> bool {
    let on = |(x, y): (usize, usize)| orient2d([a[x], a[y]], [b[x], b[y]], [c[x], c[y]]) == Sign::Zero;
    on((0, 1)) && on((1, 2)) && on((2, 0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::vec::{cross, dot, norm};

    /// Cotangent weight of edge `i j` from its closed form: `(cot α + cot β) / 2` with α at
    /// `k` (face of `h`) and β at `l` (face of the twin).
    fn cotangent_weight(topo: &Topology, p: &VertexData<Point3>, h: HalfedgeId) -> f64 {
        let i = topo.origin(h);
        let j = topo.target(h);
        let k = topo.target(topo.next(h));
        let l = topo.target(topo.next(h.twin()));
        let cot = |apex: Point3| {
            let (a, b) = (sub(p[i], apex), sub(p[j], apex));
            dot(a, b) / norm(cross(a, b))
        };
        0.5 * (cot(p[k]) + cot(p[l]))
    }

    /// A hexagon fan: centre 0, ring 1..=6 in the plane.
    fn fan(centre: Point3) -> Mesh {
        let mut p = vec![centre];
        for k in 0..6 {
            let a = k as f64 * std::f64::consts::PI / 3.0;
            p.push([a.cos(), a.sin(), 0.0]);
        }
        let tris: Vec<[u32; 3]> = (0..6u32).map(|k| [0, 1 + k, 1 + (k + 1) % 6]).collect();
        Mesh::from_triangles(p, &tris).expect("valid fan")
    }

    #[test]
    fn tutte_of_a_symmetric_fan_puts_the_centre_at_the_origin() {
        for weights in [Weights::Uniform, Weights::MeanValue, Weights::Cotangent] {
            let opts = DiskOptions {
                weights,
                spacing: Spacing::Uniform,
                on_flip: FlipPolicy::Error,
            };
            let r = parameterize_disk(&fan([0.0, 0.0, 0.3]), &opts).expect("disk");
            let c = r.uv[VertexId(0)];
            assert!(c[0].abs() < 1e-15 && c[1].abs() < 1e-15, "{weights:?}: {c:?}");
            assert_eq!(r.boundary[0], VertexId(1));
            assert_eq!(r.uv[VertexId(1)], [1.0, 0.0]);
            // Walk goes clockwise: the second boundary vertex is below the x axis.
            assert!(r.uv[r.boundary[1]][1] < 0.0);
            assert!(r.flipped.is_empty());
        }
    }

    #[test]
    fn mean_value_reproduces_a_planar_interior_given_its_boundary() {
        // Floater's weights have linear precision: with the true (planar) boundary fixed,
        // an interior vertex anywhere inside the hexagon is reproduced.
        let m = fan([0.2, -0.1, 0.0]);
        let mut fixed = VertexData::filled(7, None);
        for v in 1..7u32 {
            let p = m.positions[VertexId(v)];
            fixed[VertexId(v)] = Some([p[0], p[1]]);
        }
        let (uv, f) =
            solve_fixed(&m.topology, Some(&m.positions), Weights::MeanValue, &fixed).expect("solve");
        assert_eq!(f, Factorization::LuNoPivoting);
        let c = uv[VertexId(0)];
        assert!((c[0] - 0.2).abs() < 1e-14 && (c[1] + 0.1).abs() < 1e-14, "{c:?}");
        let (uv, _) = solve_fixed(&m.topology, None, Weights::Uniform, &fixed).expect("solve");
        assert!(
            uv[VertexId(0)][0].abs() < 1e-15,
            "Tutte averages, it does not reproduce"
        );
    }

    /// Cotangent weights with an obtuse edge: the interior edge `a b` (vertices 0 and 1)
    /// sees both apices (2 and 3) at about 136°, so its weight is negative; the matrix is
    /// still positive definite and Cholesky solves it.
    #[test]
    fn cotangent_with_an_obtuse_edge_is_solved_by_cholesky() {
        let p = vec![
            [-0.5, 0.0, 0.0],  // 0 a (free)
            [0.5, 0.0, 0.0],   // 1 b (free)
            [0.0, 0.2, 0.0],   // 2 c
            [0.0, -0.2, 0.0],  // 3 d
            [1.0, -0.3, 0.0],  // 4 f
            [1.2, 0.0, 0.0],   // 5 g
            [1.0, 0.3, 0.0],   // 6 h
            [-1.0, 0.3, 0.0],  // 7 i
            [-1.2, 0.0, 0.0],  // 8 j
            [-1.0, -0.3, 0.0], // 9 k
        ];
        let tris = [
            [0, 1, 2],
            [0, 3, 1],
            [1, 3, 4],
            [1, 4, 5],
            [1, 5, 6],
            [1, 6, 2],
            [0, 2, 7],
            [0, 7, 8],
            [0, 8, 9],
            [0, 9, 3],
        ];
        let m = Mesh::from_triangles(p, &tris).expect("valid mesh");
        let ab = m
            .topology
            .outgoing(VertexId(0))
            .find(|&h| m.topology.target(h) == VertexId(1))
            .expect("edge a b");
        assert!(cotangent_weight(&m.topology, &m.positions, ab) < 0.0);
        let mut fixed = VertexData::filled(10, None);
        for v in 2..10u32 {
            let q = m.positions[VertexId(v)];
            fixed[VertexId(v)] = Some([q[0], q[1]]);
        }
        let (uv, f) =
            solve_fixed(&m.topology, Some(&m.positions), Weights::Cotangent, &fixed).expect("solve");
        assert_eq!(f, Factorization::Cholesky);
        // Each free vertex is the cotangent-weighted average of its neighbours.
        for v in [VertexId(0), VertexId(1)] {
            let (mut sum, mut total) = ([0.0f64; 2], 0.0);
            for h in m.topology.outgoing(v) {
                let w = cotangent_weight(&m.topology, &m.positions, h);
                let q = uv[m.topology.target(h)];
                sum = [sum[0] + w * q[0], sum[1] + w * q[1]];
                total += w;
            }
            let avg = [sum[0] / total, sum[1] / total];
            assert!((uv[v][0] - avg[0]).abs() < 1e-13 && (uv[v][1] - avg[1]).abs() < 1e-13);
        }
    }

    #[test]
    fn free_boundary_vertex_is_rejected() {
        let m = fan([0.0; 3]);
        let fixed = VertexData::filled(7, None);
        assert_eq!(
            tutte_disk(&m.topology, &fixed),
            Err(ParamError::FreeBoundaryVertex { vertex: VertexId(1) })
        );
    }
}
