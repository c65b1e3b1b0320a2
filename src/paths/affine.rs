//! The affine path (thesis 4.1): the least-squares affine map of V0 onto V1, decomposed
//! into a rotation and a stretch, interpolated by angle and linearly, with what the map
//! leaves unexplained blended in linearly.
//!
//! With c₀, c₁ the centroids and A the map, `V1ᵢ = A (V0ᵢ − c₀) + c₁ + rᵢ`. Polar
//! A = R S gives `A(t) = exp(t log R) ((1 − t) I + t S)`, and
//! `V(t)ᵢ = A(t) (V0ᵢ − c₀) + (1 − t) c₀ + t c₁ + t rᵢ`. A rigidly moved copy has S = I
//! and r = 0, so every frame is the rest shape rotated.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use rayon::prelude::*;

use super::{centroid, check_output, endpoints, rotation, PathError, VertexPath};
use crate::kernel::linalg::polar3;
use crate::kernel::{vec, Point3};
use crate::mesh::ShapeSet;

/// The affine path between geometries 0 and 1 of a shape set.
#[derive(Clone, Debug)]
pub struct Affine {
    v0: Vec<Point3>,
    v1: Vec<Point3>,
    c0: Vector3<f64>,
    c1: Vector3<f64>,
    omega: Vector3<f64>,
    stretch: Matrix3<f64>,
    residual: Vec<Point3>,
}

impl Affine {
    /// Fits the map and decomposes it.
    ///
    /// A flat or collinear V0 does not determine the map in the missing directions; there
    /// the map is completed to take V0's normal to the normal of the image plane (scaled
    /// by the square root of the area ratio), so the completed map keeps orientation.
    ///
    /// # Errors
    /// [`PathError::TooFewShapes`]; [`PathError::Polar`] if the map cannot be decomposed.
    pub fn new(shapes: &ShapeSet) -> Result<Affine, PathError> {
        let (v0, v1) = endpoints(shapes)?;
        let c0 = Vector3::from(centroid(v0));
        let c1 = Vector3::from(centroid(v1));
        let a = fit(v0, v1, &c0, &c1);
        let polar = polar3(&a).map_err(PathError::MapPolar)?;
        let residual = v0
            .iter()
            .zip(v1)
            .map(|(p, q)| {
                let image = a * (Vector3::from(*p) - c0) + c1;
                vec::sub(*q, image.into())
            })
            .collect();
        Ok(Affine {
            v0: v0.to_vec(),
            v1: v1.to_vec(),
            c0,
            c1,
            omega: rotation::log(&polar.rotation),
            stretch: polar.stretch,
            residual,
        })
    }

    /// The linear part of the fitted map A.
    pub fn map(&self) -> Matrix3<f64> {
        rotation::exp(&self.omega) * self.stretch
    }
}

/// A minimising Σ |A (pᵢ − c₀) − (qᵢ − c₁)|².
fn fit(v0: &[Point3], v1: &[Point3], c0: &Vector3<f64>, c1: &Vector3<f64>) -> Matrix3<f64> {
    let mut pp = Matrix3::zeros();
    let mut qp = Matrix3::zeros();
    for (p, q) in v0.iter().zip(v1) {
        let (p, q) = (Vector3::from(*p) - c0, Vector3::from(*q) - c1);
        pp += p * p.transpose();
        qp += q * p.transpose();
    }
    // A = QP (PP)⁺ on the directions V0 spans; the rest is completed below.
    let eig = SymmetricEigen::new(pp);
    let largest = eig.eigenvalues.amax();
    if largest == 0.0 {
        return Matrix3::identity();
    }
    let mut inv = Matrix3::zeros();
    let mut spanned = Vec::new();
    let mut missing = Vec::new();
    for k in 0..3 {
        let (lambda, e) = (eig.eigenvalues[k], eig.eigenvectors.column(k).into_owned());
        if lambda > largest * 1e-12 {
            inv += e * e.transpose() / lambda;
            spanned.push(e);
        } else {
            missing.push(e);
        }
    }
    let mut a = qp * inv;
    match (spanned.as_slice(), missing.as_slice()) {
        ([u1, u2], [n]) => {
            // Flat V0: send its normal to the image plane's normal, keeping orientation.
            let (i1, i2) = (a * u1, a * u2);
            let orient = if u1.cross(u2).dot(n) > 0.0 { 1.0 } else { -1.0 };
            let m = i1.cross(&i2) * orient;
            let len = m.norm();
            if len > 0.0 {
                a += m * (len.sqrt() / len) * n.transpose();
            }
        }
        ([u], [n1, n2]) => {
            // Collinear V0: scale the two missing directions by the stretch along u, turned
            // with the rotation that takes u to its image.
            let image = a * u;
            let s = image.norm();
            if let Some(r) = crate::kernel::linalg::rotation_between((*u).into(), image.into()) {
                a += r * (n1 * n1.transpose() + n2 * n2.transpose()) * s;
            }
        }
        _ => {}
    }
    a
}

impl VertexPath for Affine {
    fn vertex_count(&self) -> usize {
        self.v0.len()
    }

    fn eval_into(&self, t: f64, out: &mut [Point3]) -> Result<(), PathError> {
        check_output(out, self.v0.len())?;
        if t == 0.0 || t == 1.0 {
            out.copy_from_slice(if t == 0.0 { &self.v0 } else { &self.v1 });
            return Ok(());
        }
        let a_t = rotation::exp(&(self.omega * t)) * (Matrix3::identity() * (1.0 - t) + self.stretch * t);
        let c_t = self.c0 * (1.0 - t) + self.c1 * t;
        out.par_iter_mut()
            .with_min_len(4096)
            .zip(self.v0.par_iter().zip(self.residual.par_iter()))
            .for_each(|(o, (p, r))| {
                let moved = a_t * (Vector3::from(*p) - self.c0) + c_t + Vector3::from(*r) * t;
                *o = moved.into();
            });
        Ok(())
    }
}
