//! Affine normalization of frames (thesis 7.2): each frame is moved to its centroid and
//! its principal axes, scaled to unit variance along them, so that PCA of shapes sees
//! deformation instead of global motion.
//!
//! Principal axes are the eigenvectors of the frame's covariance. Eigenvectors have no
//! sign and, where eigenvalues cross, no stable order, so a rule fixes both: the first
//! frame orders its axes by decreasing variance and turns each so that the third moment
//! along it is non-negative; every later frame takes the order and signs (of the 48) that
//! best match the previous frame's axes (largest Σ axisᵢ·previousᵢ). Axes then move
//! continuously through the sequence instead of flipping.
//!
//! A degenerate frame (all points on a plane, a line or one point) keeps a unit scale on
//! the axes it has no extent along, so the map stays invertible.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use crate::kernel::Point3;
use crate::mesh::{ShapeSet, VertexData};

/// The map from a frame's normalized coordinates back to the original: `x = L·y + c`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Affine {
    /// Linear part L (row-major).
    pub linear: [[f64; 3]; 3],
    /// Translation c (the frame's centroid).
    pub offset: [f64; 3],
}

impl Affine {
    /// The identity map.
    pub const IDENTITY: Affine = Affine {
        linear: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        offset: [0.0; 3],
    };

    /// `L·y + c`.
    pub fn apply(&self, y: Point3) -> Point3 {
        let l = &self.linear;
        std::array::from_fn(|i| l[i][0] * y[0] + l[i][1] * y[1] + l[i][2] * y[2] + self.offset[i])
    }

    /// The 12 numbers of the map (L row-major, then c), as stored in a stream.
    pub fn to_array(&self) -> [f64; 12] {
        let mut a = [0.0; 12];
        for i in 0..3 {
            a[3 * i..3 * i + 3].copy_from_slice(&self.linear[i]);
        }
        a[9..].copy_from_slice(&self.offset);
        a
    }

    /// The map from its 12 numbers (see [`Affine::to_array`]).
    pub fn from_array(a: &[f64; 12]) -> Affine {
        Affine {
            linear: std::array::from_fn(|i| [a[3 * i], a[3 * i + 1], a[3 * i + 2]]),
            offset: [a[9], a[10], a[11]],
        }
    }
}

/// Frames normalized to centroid and principal axes, with the maps back.
#[derive(Clone, Debug)]
pub struct Normalized {
    /// Normalized positions, one geometry per frame.
    pub frames: Vec<VertexData<Point3>>,
    /// Per frame, the map from normalized to original coordinates.
    pub maps: Vec<Affine>,
}

/// Normalizes every frame of `set` (see the module documentation).
pub fn normalize(set: &ShapeSet) -> Normalized {
    let mut previous: Option<Matrix3<f64>> = None;
    let mut frames = Vec::with_capacity(set.len());
    let mut maps = Vec::with_capacity(set.len());
    for g in set.geometries() {
        let (axes, scales, c) = principal_frame(g.values(), previous.as_ref());
        previous = Some(axes);
        // Rows of `axes` are the unit axes; y = S⁻¹·axes·(x − c), x = axesᵀ·S·y + c.
        let back = axes.transpose() * Matrix3::from_diagonal(&scales);
        let to = Matrix3::from_diagonal(&scales.map(|s| 1.0 / s)) * axes;
        frames.push(g.map(|p| {
            let y = to * (Vector3::from(*p) - c);
            [y[0], y[1], y[2]]
        }));
        maps.push(Affine {
            linear: std::array::from_fn(|i| [back[(i, 0)], back[(i, 1)], back[(i, 2)]]),
            offset: [c[0], c[1], c[2]],
        });
    }
    Normalized { frames, maps }
}

/// Centroid, unit principal axes (rows) and the standard deviation along each, with the
/// order and sign rule of the module documentation.
fn principal_frame(
    points: &[Point3],
    previous: Option<&Matrix3<f64>>,
) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
    let n = points.len().max(1) as f64;
    // Centroid in two passes (mean of values divided first, so no sum overflows).
    let c = points
        .iter()
        .fold(Vector3::zeros(), |acc, p| acc + Vector3::from(*p) / n);
    // Scale by a power of two so that the largest offset is in [0.5, 1) before squaring.
    let m = points
        .iter()
        .flat_map(|p| (0..3).map(move |i| (p[i] - c[i]).abs()))
        .fold(0.0f64, f64::max);
    let scale = if m > 0.0 && m.is_finite() {
        2f64.powi(-m.log2().ceil() as i32)
    } else {
        1.0
    };
    let mut cov = Matrix3::zeros();
    for p in points {
        let d = (Vector3::from(*p) - c) * scale;
        cov += d * d.transpose() / n;
    }
    let eig = SymmetricEigen::new(cov);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let mut axes = Matrix3::zeros();
    for (row, &k) in order.iter().enumerate() {
        axes.set_row(row, &eig.eigenvectors.column(k).transpose());
    }
    let var: Vector3<f64> = Vector3::from_fn(|row, _| eig.eigenvalues[order[row]].max(0.0));
    match previous {
        None => {
            for row in 0..3 {
                let a: Vector3<f64> = axes.row(row).transpose();
                let third: f64 = points
                    .iter()
                    .map(|p| ((Vector3::from(*p) - c) * scale).dot(&a).powi(3))
                    .sum();
                if third < 0.0 {
                    axes.set_row(row, &(-a).transpose());
                }
            }
        }
        Some(prev) => {
            let (best, _) = PERMUTATIONS
                .iter()
                .map(|perm| {
                    let score: f64 = (0..3).map(|r| axes.row(perm[r]).dot(&prev.row(r)).abs()).sum();
                    (perm, score)
                })
                .fold((&PERMUTATIONS[0], f64::NEG_INFINITY), |best, x| {
                    if x.1 > best.1 {
                        x
                    } else {
                        best
                    }
                });
            let mut matched = Matrix3::zeros();
            for (r, &from) in best.iter().enumerate() {
                let row = axes.row(from);
                let sign = if row.dot(&prev.row(r)) < 0.0 { -1.0 } else { 1.0 };
                matched.set_row(r, &(row * sign));
            }
            let var = Vector3::from_fn(|r, _| var[best[r]]);
            return (matched, stddev(&var, scale), c);
        }
    }
    (axes, stddev(&var, scale), c)
}

/// Standard deviations from the variances of coordinates scaled by `scale`; axes without
/// extent (relative to the largest) get the largest deviation, or 1 for a point.
fn stddev(var: &Vector3<f64>, scale: f64) -> Vector3<f64> {
    let top = var.max();
    var.map(|v| {
        if top <= 0.0 {
            1.0
        } else if v <= top * 1e-24 {
            top.sqrt() / scale
        } else {
            v.sqrt() / scale
        }
    })
}

const PERMUTATIONS: [[usize; 3]; 6] = [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]];
