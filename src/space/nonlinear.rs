//! The non-linear shape space (thesis 5.5.4): shapes made by blending, per triangle, the
//! rotations and stretches that carry base 0 to every other base, as the
//! as-rigid-as-possible path ([`crate::paths::Arap`]) does for two shapes.
//!
//! # Definition
//! For each triangle T and base i ≥ 1, `J_{T,i}` is the 3×3 map of T from base 0 to base i
//! ([`crate::paths::triangle_map`], the fourth point along the normal), with polar
//! decomposition `J = R S`; R is kept as a rotation vector `ω_{T,i}`, made consistent over
//! the dual graph (breadth-first, each moved by whole turns to lie nearest its parent's,
//! as in the ARAP path) so that twists past 180° are followed. For weights w with Σw = 1:
//!
//! ```text
//! J_T(w) = exp(Σᵢ≥₁ wᵢ ω_{T,i}) · (w₀ I + Σᵢ≥₁ wᵢ S_{T,i})
//! ```
//!
//! and positions minimise the edge energy `Σ_T Σ_{ij ∈ T} |Vᵢ − Vⱼ − J_T(w)(pᵢ − pⱼ)|²`
//! (p = base 0; the graph Laplacian of K, factored once, one vertex pinned per
//! component), each component's centroid placed at `Σ wᵢ cᵢ`. Faces without area in base
//! 0 have no map: their edge vectors blend linearly. For two bases this is the ARAP path
//! at t = w₁. At a unit weight `eₖ` every `J_T` is `J_{T,k}`, which maps the rest edges
//! onto base k's exactly, so the minimiser is base k; what the solve misses there
//! (rounding) is measured once per base and blended back with the weights, so
//! `synthesize(eₖ)` is base k to the last bits.
//!
//! # Analysis
//! [`NonLinear::analyze`] starts from the linear affine fit and runs Gauss–Newton on the
//! n − 1 free weights (w₀ = 1 − Σ the rest), the Jacobian by forward differences (n − 1
//! extra syntheses per step), each step halved until the residual decreases.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use rayon::prelude::*;

use super::analysis::{residual, Analysis, Fit};
use super::{check_affine, check_geometry, Space, SpaceError};
use crate::kernel::linalg::polar3;
use crate::kernel::{vec, Point3};
use crate::mesh::operators::{hat_gradients_where_defined, OperatorError};
use crate::mesh::{FaceId, VertexData};
use crate::paths::{rotation, triangle_map};
use crate::sparse::{CsrMatrix, Factor};

/// One base's per-face rotation and stretch relative to base 0.
#[derive(Clone, Copy, Debug)]
struct FaceMap {
    omega: Vector3<f64>,
    stretch: Matrix3<f64>,
}

/// A non-linear shape space over a [`Space`]'s bases (see the module doc).
pub struct NonLinear {
    bases: usize,
    corners: Vec<[u32; 3]>,
    /// `2pₖ − pₐ − p_b` per face and corner, in base 0.
    edge_sums: Vec<[Vector3<f64>; 3]>,
    /// Per base i ≥ 1 (index i − 1), per face: its map from base 0.
    maps: Vec<Vec<FaceMap>>,
    /// Faces without area in base 0: per base (all n), their edge sums, blended linearly.
    flat_faces: Vec<(u32, Vec<[Vector3<f64>; 3]>)>,
    /// Index into `flat_faces` of each face, `u32::MAX` for faces with a map.
    flat_index: Vec<u32>,
    incidence_offsets: Vec<u32>,
    incidence: Vec<(u32, u8)>,
    factor: Factor,
    unknowns: usize,
    /// Unknown index of each vertex, `u32::MAX` for pinned ones.
    unknown: Vec<u32>,
    /// Component label per vertex, and per base the components' centroids.
    label: Vec<u32>,
    centroids: Vec<Vec<Point3>>,
    /// Per base: what the raw solve misses of it at its unit weight.
    corrections: Vec<Vec<Point3>>,
}

impl NonLinear {
    /// Decomposes every face's map to every base and factors the system.
    ///
    /// # Errors
    /// [`SpaceError::NotTriangles`]; [`SpaceError::Polar`] naming a face and base whose map
    /// has no polar decomposition; [`SpaceError::Solver`]; [`SpaceError::NotFinite`].
    ///
    /// # Complexity
    /// O(n F) decompositions, one sparse factorization, n solves (the corrections).
    pub fn new(space: &Space) -> Result<NonLinear, SpaceError> {
        let topology = space.topology();
        if let Some(f) = topology.faces().find(|&f| topology.face_vertices(f).count() != 3) {
            return Err(SpaceError::NotTriangles {
                face: f.index(),
                corners: topology.face_vertices(f).count(),
            });
        }
        let geoms = space.shapes().geometries();
        let v0 = geoms[0].values();
        let corners: Vec<[u32; 3]> = topology
            .faces()
            .map(|f| topology.triangle(f).map(|v| v.0))
            .collect();
        let (_, areas) = hat_gradients_where_defined(topology, v0)?;
        let has_map: Vec<bool> = topology.faces().map(|f| areas[f] > 0.0).collect();
        let sums = |c: [Point3; 3]| {
            [0, 1, 2].map(|k| {
                let (ck, ca, cb) = (c[k], c[(k + 1) % 3], c[(k + 2) % 3]);
                Vector3::from(vec::sub(vec::sub(vec::scale(ck, 2.0), ca), cb))
            })
        };
        let at = |g: &[Point3], c: [u32; 3]| c.map(|v| g[v as usize]);
        let edge_sums: Vec<_> = corners.iter().map(|&c| sums(at(v0, c))).collect();
        let mut maps = Vec::with_capacity(geoms.len().saturating_sub(1));
        for (i, g) in geoms.iter().enumerate().skip(1) {
            let gi = g.values();
            let mut m: Vec<FaceMap> = corners
                .par_iter()
                .enumerate()
                .map(|(f, &c)| {
                    if !has_map[f] {
                        return Ok(FaceMap {
                            omega: Vector3::zeros(),
                            stretch: Matrix3::identity(),
                        });
                    }
                    let j = triangle_map(at(v0, c), at(gi, c)).ok_or(SpaceError::Operator(
                        OperatorError::DegenerateFace {
                            face: FaceId(f as u32),
                        },
                    ))?;
                    let p = polar3(&j).map_err(|source| SpaceError::Polar {
                        base: i,
                        face: f,
                        source,
                    })?;
                    Ok(FaceMap {
                        omega: rotation::log(&p.rotation),
                        stretch: p.stretch,
                    })
                })
                .collect::<Result<_, SpaceError>>()?;
            rotation::make_turns_consistent(topology, &mut m, |f| &mut f.omega);
            maps.push(m);
        }
        let mut flat_index = vec![u32::MAX; corners.len()];
        let mut flat_faces = Vec::new();
        for (f, &c) in corners.iter().enumerate() {
            if !has_map[f] {
                flat_index[f] = flat_faces.len() as u32;
                flat_faces.push((f as u32, geoms.iter().map(|g| sums(at(g.values(), c))).collect()));
            }
        }

        // Incidences of each vertex, for a deterministic parallel gather.
        let n = topology.vertex_count();
        let mut offsets = vec![0u32; n + 1];
        for c in &corners {
            for &v in c {
                offsets[v as usize + 1] += 1;
            }
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets.clone();
        let mut incidence = vec![(0u32, 0u8); corners.len() * 3];
        for (f, c) in corners.iter().enumerate() {
            for (k, &v) in c.iter().enumerate() {
                incidence[fill[v as usize] as usize] = (f as u32, k as u8);
                fill[v as usize] += 1;
            }
        }

        // The graph Laplacian of K (each triangle's edges once), one vertex pinned per
        // component.
        let comps = topology.components();
        let label = comps.vertex.into_vec();
        let (unknown, unknowns, triplets) =
            crate::paths::edge_graph_laplacian(corners.iter().copied(), &label, comps.count);
        let a = CsrMatrix::from_triplets(unknowns, &triplets)?;
        let factor = Factor::cholesky(&crate::sparse::Analysis::new(&a)?, &a)?;
        let centroids = geoms
            .iter()
            .map(|g| {
                let mut sum = vec![[0.0; 3]; comps.count];
                let mut k = vec![0usize; comps.count];
                for (p, &l) in g.values().iter().zip(&label) {
                    sum[l as usize] = vec::add(sum[l as usize], *p);
                    k[l as usize] += 1;
                }
                sum.iter()
                    .zip(&k)
                    .map(|(s, &k)| vec::scale(*s, 1.0 / k.max(1) as f64))
                    .collect()
            })
            .collect();
        let mut nl = NonLinear {
            bases: geoms.len(),
            corners,
            edge_sums,
            maps,
            flat_faces,
            flat_index,
            incidence_offsets: offsets,
            incidence,
            factor,
            unknowns,
            unknown,
            label,
            centroids,
            corrections: Vec::new(),
        };
        let mut corrections = Vec::with_capacity(geoms.len());
        let mut x = vec![[0.0; 3]; n];
        for (k, g) in geoms.iter().enumerate() {
            let mut e = vec![0.0; geoms.len()];
            e[k] = 1.0;
            nl.raw(&e, &mut x)?;
            let miss: Vec<Point3> = g.values().iter().zip(&x).map(|(&v, &s)| vec::sub(v, s)).collect();
            if let Some(i) = miss.iter().position(|e| e.iter().any(|c| !c.is_finite())) {
                return Err(SpaceError::NotFinite(i));
            }
            corrections.push(miss);
        }
        nl.corrections = corrections;
        Ok(nl)
    }

    /// Number of bases.
    pub fn base_count(&self) -> usize {
        self.bases
    }

    /// The shape of affine weights `w` (Σw = 1, required as in
    /// [`Space::synthesize_affine`]).
    ///
    /// # Errors
    /// [`SpaceError::WeightCount`], [`SpaceError::NonFiniteWeight`],
    /// [`SpaceError::NotAffine`], [`SpaceError::Solver`], [`SpaceError::NotFinite`].
    ///
    /// # Complexity
    /// O(n F) for the maps, one back-substitution of three columns.
    pub fn synthesize(&self, w: &[f64]) -> Result<VertexData<Point3>, SpaceError> {
        let mut out = vec![[0.0; 3]; self.unknown.len()];
        self.synthesize_into(w, &mut out)?;
        Ok(VertexData::from_vec(out))
    }

    /// [`NonLinear::synthesize`] into a buffer of one point per vertex.
    ///
    /// # Errors
    /// As [`NonLinear::synthesize`], and [`SpaceError::PointCount`].
    pub fn synthesize_into(&self, w: &[f64], out: &mut [Point3]) -> Result<(), SpaceError> {
        if w.len() != self.bases {
            return Err(SpaceError::WeightCount {
                got: w.len(),
                expected: self.bases,
            });
        }
        if let Some((index, &value)) = w.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(SpaceError::NonFiniteWeight { index, value });
        }
        check_affine(w)?;
        if out.len() != self.unknown.len() {
            return Err(SpaceError::PointCount {
                got: out.len(),
                expected: self.unknown.len(),
            });
        }
        self.raw(w, out)?;
        let corrections = &self.corrections;
        out.par_iter_mut()
            .enumerate()
            .with_min_len(4096)
            .for_each(|(v, o)| {
                for (e, &wk) in corrections.iter().zip(w) {
                    for c in 0..3 {
                        o[c] += wk * e[v][c];
                    }
                }
            });
        if let Some(i) = out.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
            return Err(SpaceError::NotFinite(i));
        }
        Ok(())
    }

    /// The solve of the blended maps, centroids placed, before the corrections.
    fn raw(&self, w: &[f64], out: &mut [Point3]) -> Result<(), SpaceError> {
        let maps: Vec<Matrix3<f64>> = (0..self.corners.len())
            .into_par_iter()
            .with_min_len(1024)
            .map(|f| {
                let mut omega = Vector3::zeros();
                let mut s = Matrix3::identity() * w[0];
                for (m, &wi) in self.maps.iter().zip(&w[1..]) {
                    omega += m[f].omega * wi;
                    s += m[f].stretch * wi;
                }
                rotation::exp(&omega) * s
            })
            .collect();
        let n = out.len();
        let rows: Vec<(u32, Point3)> = (0..n)
            .into_par_iter()
            .with_min_len(2048)
            .filter(|&v| self.unknown[v] != u32::MAX)
            .map(|v| {
                let (s, e) = (
                    self.incidence_offsets[v] as usize,
                    self.incidence_offsets[v + 1] as usize,
                );
                let sum = self.incidence[s..e]
                    .iter()
                    .fold(Vector3::zeros(), |acc, &(f, k)| {
                        let (f, k) = (f as usize, k as usize);
                        acc + match self.flat_index[f] {
                            u32::MAX => maps[f] * self.edge_sums[f][k],
                            i => {
                                let per_base = &self.flat_faces[i as usize].1;
                                per_base
                                    .iter()
                                    .zip(w)
                                    .fold(Vector3::zeros(), |a, (b, &wi)| a + b[k] * wi)
                            }
                        }
                    });
                (self.unknown[v], sum.into())
            })
            .collect();
        let mut b = vec![[0.0; 3]; self.unknowns];
        for (u, r) in rows {
            b[u as usize] = r;
        }
        self.factor.solve(&mut b)?;
        for (v, o) in out.iter_mut().enumerate() {
            let u = self.unknown[v];
            *o = if u == u32::MAX { [0.0; 3] } else { b[u as usize] };
        }
        // Centroids at Σ wᵢ cᵢ.
        let count = self.centroids[0].len();
        let mut sum = vec![[0.0; 3]; count];
        let mut k = vec![0usize; count];
        for (p, &l) in out.iter().zip(&self.label) {
            sum[l as usize] = vec::add(sum[l as usize], *p);
            k[l as usize] += 1;
        }
        let shift: Vec<Point3> = (0..count)
            .map(|c| {
                let target = self
                    .centroids
                    .iter()
                    .zip(w)
                    .fold([0.0; 3], |a, (cs, &wi)| vec::add(a, vec::scale(cs[c], wi)));
                vec::sub(target, vec::scale(sum[c], 1.0 / k[c].max(1) as f64))
            })
            .collect();
        out.par_iter_mut()
            .with_min_len(4096)
            .zip(self.label.par_iter())
            .for_each(|(p, &l)| *p = vec::add(*p, shift[l as usize]));
        Ok(())
    }

    /// The affine weights whose non-linear synthesis is nearest to `geometry`: Gauss–Newton
    /// from the linear affine fit of `analysis` (of the same space), at most
    /// `max_iterations` steps.
    ///
    /// # Errors
    /// As [`Analysis::weights`] and [`NonLinear::synthesize`].
    pub fn analyze(
        &self,
        analysis: &Analysis,
        geometry: &VertexData<Point3>,
        max_iterations: usize,
    ) -> Result<Fit, SpaceError> {
        check_geometry(geometry.values(), self.unknown.len())?;
        let g = geometry.values().as_flattened();
        let start = analysis.weights(geometry)?;
        let n = self.bases;
        let mut w = start.weights;
        let mut x = vec![[0.0; 3]; self.unknown.len()];
        let residual_of = |w: &[f64], x: &mut Vec<Point3>| -> Result<f64, SpaceError> {
            self.synthesize_into(w, x)?;
            Ok(x.as_flattened()
                .iter()
                .zip(g)
                .map(|(a, b)| (a - b) * (a - b))
                .sum())
        };
        let mut energy = residual_of(&w, &mut x)?;
        let h = 1e-6;
        let mut xh = vec![[0.0; 3]; self.unknown.len()];
        for _ in 0..max_iterations {
            if n < 2 {
                break;
            }
            let r: Vec<f64> = x.as_flattened().iter().zip(g).map(|(a, b)| a - b).collect();
            // Columns of the Jacobian along u_k (w_k += h, w_0 −= h).
            let mut jac = Vec::with_capacity(n - 1);
            for k in 1..n {
                let mut wk = w.clone();
                wk[k] += h;
                wk[0] -= h;
                self.synthesize_into(&wk, &mut xh)?;
                let col: Vec<f64> = xh
                    .as_flattened()
                    .iter()
                    .zip(x.as_flattened())
                    .map(|(a, b)| (a - b) / h)
                    .collect();
                jac.push(col);
            }
            let m = n - 1;
            let jtj = DMatrix::from_fn(m, m, |i, j| dot(&jac[i], &jac[j]));
            let jtr = DVector::from_fn(m, |i, _| -dot(&jac[i], &r));
            let Some(step) = jtj.svd(true, true).solve(&jtr, 1e-14).ok() else {
                break;
            };
            let mut t = 1.0;
            let mut improved = false;
            for _ in 0..12 {
                let mut trial = w.clone();
                for k in 1..n {
                    trial[k] += t * step[k - 1];
                    trial[0] -= t * step[k - 1];
                }
                let e = residual_of(&trial, &mut xh)?;
                if e < energy {
                    w = trial;
                    std::mem::swap(&mut x, &mut xh);
                    improved = energy - e > 1e-12 * energy;
                    energy = e;
                    break;
                }
                t *= 0.5;
            }
            if !improved {
                break;
            }
        }
        self.synthesize_into(&w, &mut x)?;
        let res = residual(&x, g);
        Ok(Fit {
            weights: w,
            residual: res,
            projection: VertexData::from_vec(x),
        })
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
