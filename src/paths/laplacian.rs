//! Laplacian paths (thesis 4.3): differential coordinates δ = L V interpolated per vertex,
//! absolute positions by least squares.
//!
//! With transitions τᵢ(t) ([`Transitions`]), `δᵢ(t) = (1 − τᵢ) δ⁰ᵢ + τᵢ δ¹ᵢ` and anchor
//! targets `aⱼ(t) = (1 − τⱼ) V0ⱼ + τⱼ V1ⱼ`; V(t) minimises
//! `‖L V − δ(t)‖² + λ² Σⱼ ‖Vⱼ − aⱼ(t)‖²`, whose matrix `LᵀL + λ² P` does not depend on t
//! and is factored once. A frame is one gather `Lᵀ δ(t)` and one back-substitution.
//!
//! Differential coordinates are not rotation invariant: a part that turns far between V0
//! and V1 shrinks on the way (as under the linear path), which [`super::Arap`] avoids.
//! The sweep is what this path adds: the change travels across the shape, and since
//! neighbours' progress differs by at most `(1 − w) Δs / w`, the least-squares solve
//! blends the moving and the waiting parts without tearing.

use rayon::prelude::*;

use super::solver::SpdFactor;
use super::sweep::{Sweep, Transitions};
use super::{check_output, endpoints, EndpointCorrection, PathError, RawSolve, VertexPath};
use crate::kernel::{vec, Point3};
use crate::mesh::operators::{laplacian, Weights};
use crate::mesh::ShapeSet;

/// How to build a [`Laplacian`] path.
#[derive(Clone, Debug)]
pub struct LaplacianOptions {
    /// The Laplacian's weights (cotangent weights are computed on V0).
    pub weights: Weights,
    /// Where the transition starts and ends.
    pub sweep: Sweep,
    /// Blend width w ∈ (0, 1] of each vertex's transition (with a sweep).
    pub width: f64,
    /// Number of anchor vertices (farthest-point samples of V0, at least one per
    /// component).
    pub anchors: usize,
}

impl Default for LaplacianOptions {
    fn default() -> Self {
        LaplacianOptions {
            weights: Weights::Uniform,
            sweep: Sweep::Uniform,
            width: 0.5,
            anchors: 8,
        }
    }
}

/// The Laplacian path between geometries 0 and 1 of a shape set.
pub struct Laplacian {
    v0: Vec<Point3>,
    v1: Vec<Point3>,
    delta0: Vec<Point3>,
    delta1: Vec<Point3>,
    /// Lᵀ by rows: row j holds the (i, l_ij) of column j of L.
    transpose_offsets: Vec<usize>,
    transpose: Vec<(u32, f64)>,
    anchors: Vec<u32>,
    anchor_weight: f64,
    transitions: Transitions,
    factor: SpdFactor,
    correction: EndpointCorrection,
}

impl Laplacian {
    /// Builds and factors the path's system.
    ///
    /// # Errors
    /// [`PathError::TooFewShapes`], [`PathError::Operator`] (cotangent weights on a
    /// degenerate face of V0), [`PathError::Transitions`], [`PathError::Solver`].
    pub fn new(shapes: &ShapeSet, opts: &LaplacianOptions) -> Result<Laplacian, PathError> {
        let (v0, v1) = endpoints(shapes)?;
        let topology = shapes.topology();
        let n = topology.vertex_count();
        let transitions = Transitions::new(&opts.sweep, v0, opts.width)?;
        let l = laplacian(topology, v0, opts.weights)?;
        let delta0 = l.apply(v0);
        let delta1 = l.apply(v1);

        // Rows of L, then Lᵀ by rows (the triplets come in row order).
        let mut row_offsets = vec![0usize; n + 1];
        let mut col_counts = vec![0usize; n + 1];
        for &(r, c, _) in l.triplets() {
            row_offsets[r as usize + 1] += 1;
            col_counts[c as usize + 1] += 1;
        }
        for i in 0..n {
            row_offsets[i + 1] += row_offsets[i];
            col_counts[i + 1] += col_counts[i];
        }
        let mut fill = col_counts.clone();
        let mut transpose = vec![(0u32, 0.0); l.triplets().len()];
        for &(r, c, w) in l.triplets() {
            transpose[fill[c as usize]] = (r, w);
            fill[c as usize] += 1;
        }

        // LᵀL: row i of L contributes l_ij l_ik at (j, k).
        let entries = l.triplets();
        let mut triplets = Vec::new();
        let mut diagonal = vec![0.0f64; n];
        for i in 0..n {
            let row = &entries[row_offsets[i]..row_offsets[i + 1]];
            for &(_, j, a) in row {
                for &(_, k, b) in row {
                    triplets.push((j, k, a * b));
                    if j == k {
                        diagonal[j as usize] += a * b;
                    }
                }
            }
        }
        let anchor_weight = diagonal.iter().sum::<f64>() / n.max(1) as f64;
        let anchors = farthest_points(topology, v0, opts.anchors);
        for &a in &anchors {
            triplets.push((a, a, anchor_weight));
        }
        let factor = SpdFactor::new(n, &triplets)?;
        let mut path = Laplacian {
            v0: v0.to_vec(),
            v1: v1.to_vec(),
            delta0,
            delta1,
            transpose_offsets: col_counts,
            transpose,
            anchors,
            anchor_weight,
            transitions,
            factor,
            correction: EndpointCorrection::default(),
        };
        path.correction = EndpointCorrection::new(&path, v0, v1)?;
        Ok(path)
    }

    /// The anchor vertices.
    pub fn anchors(&self) -> &[u32] {
        &self.anchors
    }

    /// How far the raw solve missed V0 or V1 before the endpoint correction (solver
    /// rounding; a large value means an ill-conditioned system).
    pub fn endpoint_miss(&self) -> f64 {
        self.correction.largest()
    }
}

/// `k` vertices spread over `v0` by farthest-point sampling, starting from the first
/// vertex of every component (so each component is anchored).
fn farthest_points(topology: &crate::mesh::Topology, v0: &[Point3], k: usize) -> Vec<u32> {
    let comps = topology.components();
    let mut chosen: Vec<u32> = Vec::new();
    let mut seen = vec![false; comps.count];
    for (v, &l) in comps.vertex.values().iter().enumerate() {
        if !seen[l as usize] {
            seen[l as usize] = true;
            chosen.push(v as u32);
        }
    }
    let mut dist: Vec<f64> = v0
        .iter()
        .map(|p| {
            chosen
                .iter()
                .map(|&c| vec::norm(vec::sub(*p, v0[c as usize])))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    while chosen.len() < k.min(v0.len()) {
        let (far, d) = dist
            .iter()
            .enumerate()
            .fold((0, -1.0), |best, (i, &d)| if d > best.1 { (i, d) } else { best });
        if d <= 0.0 {
            break;
        }
        chosen.push(far as u32);
        let pf = v0[far];
        dist.par_iter_mut()
            .zip(v0.par_iter())
            .for_each(|(d, p)| *d = d.min(vec::norm(vec::sub(*p, pf))));
    }
    chosen
}

impl RawSolve for Laplacian {
    fn raw(&self, t: f64, out: &mut [Point3]) -> Result<(), PathError> {
        let tr = &self.transitions;
        // δ(t) once per vertex (not once per entry of L that reads it).
        let delta: Vec<Point3> = (0..out.len())
            .into_par_iter()
            .with_min_len(4096)
            .map(|i| vec::lerp(self.delta0[i], self.delta1[i], tr.progress(i, t)))
            .collect();
        // b = Lᵀ δ(t) + λ² P a(t), gathered by rows of Lᵀ.
        let mut b: Vec<Point3> = (0..out.len())
            .into_par_iter()
            .with_min_len(2048)
            .map(|j| {
                let col = &self.transpose[self.transpose_offsets[j]..self.transpose_offsets[j + 1]];
                col.iter().fold([0.0; 3], |acc, &(i, w)| {
                    vec::add(acc, vec::scale(delta[i as usize], w))
                })
            })
            .collect();
        for &a in &self.anchors {
            let a = a as usize;
            let target = vec::lerp(self.v0[a], self.v1[a], tr.progress(a, t));
            b[a] = vec::add(b[a], vec::scale(target, self.anchor_weight));
        }
        self.factor.solve(&mut b)?;
        out.copy_from_slice(&b);
        Ok(())
    }
}

impl VertexPath for Laplacian {
    fn vertex_count(&self) -> usize {
        self.v0.len()
    }

    fn eval_into(&self, t: f64, out: &mut [Point3]) -> Result<(), PathError> {
        check_output(out, self.v0.len())?;
        self.raw(t, out)?;
        self.correction.apply(t, out);
        Ok(())
    }
}
