//! Vertex paths (thesis chapter 4): how the vertices of one topology move from geometry
//! V0 to geometry V1 of a [`ShapeSet`] as t runs from 0 to 1.
//!
//! Every path is built once (maps decomposed, matrices factored) and then evaluated per
//! frame without factoring again: a frame of [`Arap`] or [`Laplacian`] is one right-hand
//! side of three columns and one back-substitution.
//!
//! | path | moves | rigid motion | thesis |
//! |---|---|---|---|
//! | [`Linear`] | each vertex on a straight line | shrinks through the middle | 4 |
//! | [`Affine`] | the best affine map of V0 onto V1, rotation by angle, then the residual | exact rotation | 4.1 |
//! | [`Laplacian`] | differential coordinates, per-vertex transition times | not invariant | 4.3 |
//! | [`Arap`] | per-triangle rotations by angle, stretch linearly, positions by least squares | exact rotation | 4.4 |
//!
//! Every path meets V0 at t = 0 and V1 at t = 1 to rounding.

mod affine;
mod arap;
mod laplacian;
mod linear;
pub(crate) mod rotation;
mod solver;
mod sweep;

pub use affine::Affine;
pub(crate) use arap::{edge_graph_laplacian, triangle_frame};
pub use arap::{triangle_map, Arap};
pub use laplacian::{Laplacian, LaplacianOptions};
pub use linear::Linear;
pub use sweep::{Sweep, Transitions};

use crate::kernel::Point3;
use crate::mesh::operators::OperatorError;
use crate::mesh::{ShapeSet, VertexData};

/// Why a path cannot be built or evaluated.
#[derive(Debug, thiserror::Error)]
pub enum PathError {
    /// A path needs a source and a target geometry.
    #[error("a path needs two geometries, the shape set has {0}")]
    TooFewShapes(usize),
    /// The rest geometry has a degenerate face (the per-face maps are undefined there).
    #[error("geometry V0: {0}")]
    Operator(#[from] OperatorError),
    /// A per-face map could not be decomposed into a rotation and a stretch.
    #[error("face {face}: the map from V0 to V1 has no polar decomposition: {source}")]
    Polar {
        /// The face.
        face: u32,
        /// The cause.
        #[source]
        source: crate::kernel::KernelError,
    },
    /// The fitted affine map could not be decomposed into a rotation and a stretch.
    #[error("the affine map from V0 to V1 has no polar decomposition: {0}")]
    MapPolar(#[source] crate::kernel::KernelError),
    /// The sparse factorization or a solve failed.
    #[error("the path's system: {0}")]
    Solver(#[from] crate::sparse::SparseError),
    /// A frame of the solve was not finite.
    #[error("the solve is not finite at vertex {0}")]
    NotFinite(usize),
    /// A per-vertex transition table does not fit the mesh.
    #[error("transition times: {0}")]
    Transitions(String),
    /// The output slice does not have one entry per vertex.
    #[error("{got} output points for {expected} vertices")]
    OutputLength {
        /// Given length.
        got: usize,
        /// Vertex count.
        expected: usize,
    },
}

/// Which path to take.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PathKind {
    /// [`Linear`].
    Linear,
    /// [`Affine`].
    Affine,
    /// [`Laplacian`].
    Laplacian,
    /// [`Arap`].
    Arap,
}

impl PathKind {
    /// Every kind, in the order of the table in the module doc.
    pub const ALL: [PathKind; 4] = [
        PathKind::Linear,
        PathKind::Affine,
        PathKind::Laplacian,
        PathKind::Arap,
    ];

    /// The command line's spelling.
    pub fn name(self) -> &'static str {
        match self {
            PathKind::Linear => "linear",
            PathKind::Affine => "affine",
            PathKind::Laplacian => "laplacian",
            PathKind::Arap => "arap",
        }
    }
}

/// A path V(t) between two geometries of one topology.
pub trait VertexPath: Send + Sync {
    /// Number of vertices.
    fn vertex_count(&self) -> usize;

    /// Writes V(t) into `out`, one point per vertex. t outside [0, 1] extrapolates.
    ///
    /// # Errors
    /// [`PathError::OutputLength`] when `out` does not have one entry per vertex.
    fn eval_into(&self, t: f64, out: &mut [Point3]) -> Result<(), PathError>;

    /// V(t) as a new geometry.
    fn eval(&self, t: f64) -> VertexData<Point3> {
        let mut out = vec![[0.0; 3]; self.vertex_count()];
        self.eval_into(t, &mut out)
            .expect("the buffer has one entry per vertex");
        VertexData::from_vec(out)
    }
}

/// Options of [`build`]: what the Laplacian path needs (the others take none).
#[derive(Clone, Debug, Default)]
pub struct PathOptions {
    /// The Laplacian path's weights and transitions.
    pub laplacian: LaplacianOptions,
}

/// Builds the path of `kind` from geometry 0 to geometry 1 of `shapes`.
///
/// # Errors
/// [`PathError`] from the chosen path's constructor.
pub fn build(
    kind: PathKind,
    shapes: &ShapeSet,
    opts: &PathOptions,
) -> Result<Box<dyn VertexPath>, PathError> {
    Ok(match kind {
        PathKind::Linear => Box::new(Linear::new(shapes)?),
        PathKind::Affine => Box::new(Affine::new(shapes)?),
        PathKind::Laplacian => Box::new(Laplacian::new(shapes, &opts.laplacian)?),
        PathKind::Arap => Box::new(Arap::new(shapes)?),
    })
}

/// Geometries 0 and 1 of `shapes`.
fn endpoints(shapes: &ShapeSet) -> Result<(&[Point3], &[Point3]), PathError> {
    match shapes.geometries() {
        [v0, v1, ..] => Ok((v0.values(), v1.values())),
        g => Err(PathError::TooFewShapes(g.len())),
    }
}

fn check_output(out: &[Point3], expected: usize) -> Result<(), PathError> {
    if out.len() == expected {
        Ok(())
    } else {
        Err(PathError::OutputLength {
            got: out.len(),
            expected,
        })
    }
}

/// The mean of the points.
fn centroid(points: &[Point3]) -> Point3 {
    let n = points.len().max(1) as f64;
    let s = points
        .iter()
        .fold([0.0; 3], |acc, p| crate::kernel::vec::add(acc, *p));
    crate::kernel::vec::scale(s, 1.0 / n)
}

/// A path whose frames come from a linear solve, before [`EndpointCorrection`].
trait RawSolve {
    /// The solution at t, one point per vertex.
    fn raw(&self, t: f64, out: &mut [Point3]) -> Result<(), PathError>;
}

/// What the solved path misses of V0 at t = 0 and of V1 at t = 1 (solver rounding),
/// blended back in linearly so that the endpoints are met to the last bits and the path
/// stays continuous.
#[derive(Clone, Debug, Default)]
struct EndpointCorrection {
    e0: Vec<Point3>,
    e1: Vec<Point3>,
}

impl EndpointCorrection {
    fn new(path: &impl RawSolve, v0: &[Point3], v1: &[Point3]) -> Result<EndpointCorrection, PathError> {
        let mut x = vec![[0.0; 3]; v0.len()];
        let mut miss = |t: f64, target: &[Point3]| -> Result<Vec<Point3>, PathError> {
            path.raw(t, &mut x)?;
            Ok(target
                .iter()
                .zip(&x)
                .map(|(&v, &s)| crate::kernel::vec::sub(v, s))
                .collect())
        };
        let e0 = miss(0.0, v0)?;
        let e1 = miss(1.0, v1)?;
        if let Some(i) = e0
            .iter()
            .chain(&e1)
            .position(|e| e.iter().any(|c| !c.is_finite()))
        {
            return Err(PathError::NotFinite(i % v0.len().max(1)));
        }
        Ok(EndpointCorrection { e0, e1 })
    }

    fn apply(&self, t: f64, out: &mut [Point3]) {
        use rayon::prelude::*;
        out.par_iter_mut()
            .with_min_len(4096)
            .zip(self.e0.par_iter().zip(self.e1.par_iter()))
            .for_each(|(o, (a, b))| {
                for k in 0..3 {
                    o[k] += (1.0 - t) * a[k] + t * b[k];
                }
            });
    }

    /// The largest correction, relative to nothing: how far the raw solve missed.
    fn largest(&self) -> f64 {
        self.e0
            .iter()
            .chain(&self.e1)
            .map(|e| crate::kernel::vec::norm(*e))
            .fold(0.0, f64::max)
    }
}
