//! As-rigid-as-possible paths on surfaces (thesis 4.4), on the edges of every triangle.
//!
//! Per triangle T the map from its V0 shape to its V1 shape is the 3×3 matrix
//! `J = [q₂−q₁, q₃−q₁, q₄−q₁] [p₂−p₁, p₃−p₁, p₄−p₁]⁻¹`, with the fourth point
//! `p₄ = p₁ + n/√|n|` (n the unnormalised normal) so that J also carries the normal. Polar
//! J = R S; R as a rotation vector ω, made consistent across neighbouring triangles
//! (breadth-first over the dual graph from the least rotated triangle, each ω moved by
//! whole turns to lie nearest its parent's), so a twist beyond 180° is followed, not undone
//! the short way. At time t, `J(t) = exp(t ω) ((1 − t) I + t S)`.
//!
//! Positions minimise the edge energy `Σ_T Σ_{ij ∈ T} |Vᵢ − Vⱼ − J_T(t) (pᵢ − pⱼ)|²` over
//! the edges of every triangle (a triangle without area in V0 has no map: its edges move
//! linearly instead): the normal equations are `K V = b(t)` with K
//! the graph Laplacian counting each edge once per triangle (constant, well conditioned
//! whatever the triangles' shapes, one vertex pinned per component) and
//! `b(t)ᵥ = Σ_{T ∋ v} J_T(t) (2pᵥ − pₐ − p_b)` (a, b the other corners). K is factored once;
//! a frame is the per-face maps, one gather and one back-substitution of three columns.
//! Each component's centroid moves on the straight line between its centroids in V0 and
//! V1. Weighting edges rather than gradients keeps the overlay's slivers, whose cotangent
//! weights are huge and of either sign, from making the system indefinite in floating
//! point. At t = 0 the energy vanishes at V0 and at t = 1 at V1 (J maps every rest edge
//! of its triangle onto the target edge), and a rigid motion has J = R₀ everywhere.

use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

use super::solver::SpdFactor;
use super::{check_output, endpoints, rotation, EndpointCorrection, PathError, VertexPath};
use crate::kernel::linalg::polar3;
use crate::kernel::{vec, Point3};
use crate::mesh::operators::hat_gradients_where_defined;
use crate::mesh::{ShapeSet, Topology};

/// Per-face data of the path.
#[derive(Clone, Copy, Debug)]
struct FaceMap {
    corners: [u32; 3],
    /// `2pₖ − pₐ − p_b` for the three corners.
    edge_sums: [Vector3<f64>; 3],
    /// For a face without area in V0 (no map): `2qₖ − qₐ − q_b` in V1, and its edges move
    /// linearly.
    linear: Option<[Vector3<f64>; 3]>,
    omega: Vector3<f64>,
    stretch: Matrix3<f64>,
}

/// The as-rigid-as-possible path between geometries 0 and 1 of a shape set.
pub struct Arap {
    faces: Vec<FaceMap>,
    /// For every vertex, its (face, corner) incidences, as offsets into `incidence`.
    incidence_offsets: Vec<u32>,
    incidence: Vec<(u32, u8)>,
    factor: SpdFactor,
    /// Unknown index of each vertex, `u32::MAX` for the pinned ones.
    unknown: Vec<u32>,
    components: Components,
    correction: EndpointCorrection,
}

/// Vertex components and their centroids in V0 and V1.
struct Components {
    label: Vec<u32>,
    count: usize,
    c0: Vec<Point3>,
    c1: Vec<Point3>,
}

impl Components {
    fn new(topology: &Topology, v0: &[Point3], v1: &[Point3]) -> Components {
        let comps = topology.components();
        let label = comps.vertex.into_vec();
        let count = comps.count;
        let centroids = |v: &[Point3]| {
            let mut sum = vec![[0.0; 3]; count];
            let mut n = vec![0usize; count];
            for (p, &l) in v.iter().zip(&label) {
                sum[l as usize] = vec::add(sum[l as usize], *p);
                n[l as usize] += 1;
            }
            sum.iter()
                .zip(&n)
                .map(|(s, &k)| vec::scale(*s, 1.0 / k.max(1) as f64))
                .collect()
        };
        Components {
            c0: centroids(v0),
            c1: centroids(v1),
            label,
            count,
        }
    }

    /// Translates each component of `x` so its centroid is at `(1 − t) c₀ + t c₁`.
    fn place(&self, t: f64, x: &mut [Point3]) {
        let mut sum = vec![[0.0; 3]; self.count];
        let mut n = vec![0usize; self.count];
        for (p, &l) in x.iter().zip(&self.label) {
            sum[l as usize] = vec::add(sum[l as usize], *p);
            n[l as usize] += 1;
        }
        let shift: Vec<Point3> = (0..self.count)
            .map(|c| {
                let target = vec::lerp(self.c0[c], self.c1[c], t);
                vec::sub(target, vec::scale(sum[c], 1.0 / n[c].max(1) as f64))
            })
            .collect();
        x.par_iter_mut()
            .with_min_len(4096)
            .zip(self.label.par_iter())
            .for_each(|(p, &l)| *p = vec::add(*p, shift[l as usize]));
    }
}

/// The 3×3 map of one triangle from rest corners `p` to target corners `q`, with the
/// fourth point `p₁ + n/√|n|` (see the module doc); `None` for a degenerate rest triangle.
pub fn triangle_map(p: [Point3; 3], q: [Point3; 3]) -> Option<Matrix3<f64>> {
    let rest = triangle_frame(p).try_inverse()?;
    Some(triangle_frame(q) * rest)
}

/// The columns `c₂ − c₁`, `c₃ − c₁` and `n/√|n|` of a triangle's frame: [`triangle_map`]
/// is `frame(q) · frame(p)⁻¹`, so a caller that maps one rest triangle onto many targets
/// can invert `frame(p)` once and get the same bits.
pub(crate) fn triangle_frame(c: [Point3; 3]) -> Matrix3<f64> {
    let (e1, e2) = (
        Vector3::from(vec::sub(c[1], c[0])),
        Vector3::from(vec::sub(c[2], c[0])),
    );
    let n = e1.cross(&e2);
    let len = n.norm();
    let e3 = if len > 0.0 { n / len.sqrt() } else { n };
    Matrix3::from_columns(&[e1, e2, e3])
}

impl Arap {
    /// Decomposes every triangle's map and factors the system.
    ///
    /// # Errors
    /// [`PathError::TooFewShapes`]; [`PathError::Operator`] for a non-triangle face;
    /// [`PathError::Polar`] naming a face whose map cannot be decomposed;
    /// [`PathError::Solver`] if the factorization fails.
    pub fn new(shapes: &ShapeSet) -> Result<Arap, PathError> {
        let (v0, v1) = endpoints(shapes)?;
        let topology = shapes.topology();
        // Faces of V0 with no area (slivers of the overlay below rounding) carry no weight.
        let (_, areas) = hat_gradients_where_defined(topology, v0)?;
        let mut faces: Vec<FaceMap> = topology
            .faces()
            .collect::<Vec<_>>()
            .par_iter()
            .map(|&f| {
                let corners = topology.triangle(f).map(|v| v.0);
                let p = corners.map(|v| v0[v as usize]);
                let q = corners.map(|v| v1[v as usize]);
                let polar = if areas[f] > 0.0 {
                    let j = triangle_map(p, q).ok_or(PathError::Operator(
                        crate::mesh::operators::OperatorError::DegenerateFace { face: f },
                    ))?;
                    Some(polar3(&j).map_err(|source| PathError::Polar { face: f.0, source })?)
                } else {
                    None
                };
                let sums = |c: [Point3; 3]| {
                    [0, 1, 2].map(|k| {
                        let (ck, ca, cb) = (c[k], c[(k + 1) % 3], c[(k + 2) % 3]);
                        Vector3::from(vec::sub(vec::sub(vec::scale(ck, 2.0), ca), cb))
                    })
                };
                Ok(FaceMap {
                    corners,
                    edge_sums: sums(p),
                    linear: polar.is_none().then(|| sums(q)),
                    omega: polar.map_or(Vector3::zeros(), |p| rotation::log(&p.rotation)),
                    stretch: polar.map_or(Matrix3::identity(), |p| p.stretch),
                })
            })
            .collect::<Result<_, PathError>>()?;
        rotation::make_turns_consistent(topology, &mut faces, |f| &mut f.omega);

        // Incidences of each vertex, for a deterministic parallel gather.
        let n = topology.vertex_count();
        let mut counts = vec![0u32; n + 1];
        for f in &faces {
            for &c in &f.corners {
                counts[c as usize + 1] += 1;
            }
        }
        for i in 0..n {
            counts[i + 1] += counts[i];
        }
        let mut fill = counts.clone();
        let mut incidence = vec![(0u32, 0u8); faces.len() * 3];
        for (fi, f) in faces.iter().enumerate() {
            for (k, &c) in f.corners.iter().enumerate() {
                incidence[fill[c as usize] as usize] = (fi as u32, k as u8);
                fill[c as usize] += 1;
            }
        }

        // K: each triangle's edges once (faces without area too, their edges moving
        // linearly, so that every vertex stays connected), one vertex pinned per component.
        let components = Components::new(topology, v0, v1);
        let (unknown, unknowns, triplets) = edge_graph_laplacian(
            faces.iter().map(|f| f.corners),
            &components.label,
            components.count,
        );
        let factor = SpdFactor::new(unknowns, &triplets)?;
        let mut arap = Arap {
            faces,
            incidence_offsets: counts,
            incidence,
            factor,
            unknown,
            components,
            correction: EndpointCorrection::default(),
        };
        arap.correction = EndpointCorrection::new(&arap, v0, v1)?;
        Ok(arap)
    }

    /// The solution of the frame-t system before the endpoint correction.
    fn solve(&self, t: f64, out: &mut [Point3]) -> Result<(), PathError> {
        // What each face adds to its corners' rows: J_T(t) (2pₖ − pₐ − p_b), or for a face
        // without a map the linear blend of its edge sums. Computed face by face (the
        // faces are read in order), so that the gather below reads 24 bytes an incidence.
        let contributions: Vec<[Vector3<f64>; 3]> = self
            .faces
            .par_iter()
            .with_min_len(1024)
            .map(|f| match &f.linear {
                None => {
                    let map =
                        rotation::exp(&(f.omega * t)) * (Matrix3::identity() * (1.0 - t) + f.stretch * t);
                    f.edge_sums.map(|e| map * e)
                }
                Some(target) => [0, 1, 2].map(|k| f.edge_sums[k] * (1.0 - t) + target[k] * t),
            })
            .collect();
        // b(t)ᵥ = Σ_{T ∋ v} of those, in incidence order. Unknowns are numbered in vertex
        // order (pinned vertices skipped), so the rows come out in the unknowns' order.
        let mut b: Vec<Point3> = (0..out.len())
            .into_par_iter()
            .with_min_len(2048)
            .filter(|&v| self.unknown[v] != u32::MAX)
            .map(|v| {
                let (s, e) = (
                    self.incidence_offsets[v] as usize,
                    self.incidence_offsets[v + 1] as usize,
                );
                self.incidence[s..e]
                    .iter()
                    .fold(Vector3::zeros(), |acc, &(f, k)| {
                        acc + contributions[f as usize][k as usize]
                    })
                    .into()
            })
            .collect();
        drop(contributions);
        self.factor.solve(&mut b)?;
        for (o, &u) in out.iter_mut().zip(&self.unknown) {
            *o = if u == u32::MAX { [0.0; 3] } else { b[u as usize] };
        }
        self.components.place(t, out);
        Ok(())
    }

    /// How far the raw solve missed V0 or V1 before the endpoint correction (solver
    /// rounding; a large value means an ill-conditioned system).
    pub fn endpoint_miss(&self) -> f64 {
        self.correction.largest()
    }

    /// The rotation angle (radians, may exceed π) each face turns through from V0 to V1.
    pub fn face_angles(&self) -> Vec<f64> {
        self.faces.iter().map(|f| f.omega.norm()).collect()
    }
}

impl VertexPath for Arap {
    fn vertex_count(&self) -> usize {
        self.unknown.len()
    }

    fn eval_into(&self, t: f64, out: &mut [Point3]) -> Result<(), PathError> {
        check_output(out, self.unknown.len())?;
        self.solve(t, out)?;
        self.correction.apply(t, out);
        Ok(())
    }
}

impl super::RawSolve for Arap {
    fn raw(&self, t: f64, out: &mut [Point3]) -> Result<(), PathError> {
        self.solve(t, out)
    }
}
/// The graph Laplacian that counts each triangle's edges once, with the first vertex of
/// every component (by `label`, `components` of them) pinned: the unknown index of every
/// vertex (`u32::MAX` when pinned), the number of unknowns, and the matrix as triplets.
pub(crate) fn edge_graph_laplacian(
    triangles: impl ExactSizeIterator<Item = [u32; 3]>,
    label: &[u32],
    components: usize,
) -> (Vec<u32>, usize, Vec<(u32, u32, f64)>) {
    let mut pinned = vec![false; components];
    let mut next = 0u32;
    let unknown: Vec<u32> = label
        .iter()
        .map(|&l| {
            if std::mem::replace(&mut pinned[l as usize], true) {
                next += 1;
                next - 1
            } else {
                u32::MAX
            }
        })
        .collect();
    let mut triplets = Vec::with_capacity(triangles.len() * 12);
    for t in triangles {
        for k in 0..3 {
            let (i, j) = (unknown[t[k] as usize], unknown[t[(k + 1) % 3] as usize]);
            for (r, c, w) in [(i, i, 1.0), (j, j, 1.0), (i, j, -1.0), (j, i, -1.0)] {
                if r != u32::MAX && c != u32::MAX {
                    triplets.push((r, c, w));
                }
            }
        }
    }
    (unknown, next as usize, triplets)
}
