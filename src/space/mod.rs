//! Shape spaces (thesis chapter 5): n base geometries V₀ … Vₙ₋₁ on one topology K, and
//! the shapes `V(w) = Σ wᵢ Vᵢ` they span.
//!
//! Once the bases share one connectivity, synthesis is a weighted sum of position arrays
//! ([`Space::synthesize`]) and analysis — the weights of a given geometry on K — is a
//! linear least-squares problem whose matrix (the 3V × n matrix of the bases) is factored
//! once ([`Space::analysis`], [`Analysis::weights`]). The morphing space of the thesis is
//! *affine* (weights summing to one: a morph between shapes stays among them, §5.4), so
//! the affine variants are the default and the general (vector space) ones are named as
//! such. [`NonLinear`] is the non-linear space of §5.5.4: per-triangle rotations and
//! stretches blended, positions by least squares, analysis by Gauss–Newton.
//!
//! | step | linear | non-linear |
//! |---|---|---|
//! | synthesis | [`Space::synthesize_affine`], [`Space::synthesize`] (memory-bound, rayon) | [`NonLinear::synthesize`] (one sparse solve) |
//! | analysis | [`Analysis::weights`], [`Analysis::general_weights`] (thin QR, factored once) | [`NonLinear::analyze`] (Gauss–Newton from the linear fit) |
//!
//! A space is stored as an `.ssp` file ([`mod@file`]): binary, versioned, checksummed, f64
//! positions kept bit-exactly.

pub(crate) mod analysis;
pub mod file;
pub(crate) mod nonlinear;

use std::path::{Path, PathBuf};
use std::sync::Arc;

pub use analysis::{Analysis, Fit, Residual};
pub use file::FileError;
pub use nonlinear::NonLinear;

use crate::kernel::Point3;
use crate::mesh::io::{LoadError, ReadOptions, ReadReport};
use crate::mesh::sequence::{first_difference, show_face};
use crate::mesh::{
    read_same_connectivity_with, Mesh, SequenceError, ShapeSet, ShapeSetError, Topology, VertexData, VertexId,
};

/// How far `Σ wᵢ` may be from 1 for the affine variants ([`Space::synthesize_affine`],
/// [`NonLinear::synthesize`]), relative to `max(1, Σ |wᵢ|)`: a few hundred roundings of
/// decimal input such as `0.2,0.5,0.3`, far below any intended departure from 1.
pub const AFFINE_TOLERANCE: f64 = 1e-9;

/// How a space's common topology was made: recorded in the `.ssp` file so that a later
/// reader knows what the bases' correspondence rests on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Origin {
    /// The bases came with one connectivity (e.g. poses of one face rig).
    SameConnectivity,
    /// A base domain refined recursively `level` times and fitted to every base (thesis 3.7).
    Refinement {
        /// Number of refinement steps.
        level: u32,
    },
    /// Repeated map overlay of the bases' embeddings (thesis 3.7).
    Overlay,
}

impl Origin {
    /// A short name for reports (`same-connectivity`, `refinement`, `overlay`).
    pub fn name(self) -> &'static str {
        match self {
            Origin::SameConnectivity => "same-connectivity",
            Origin::Refinement { .. } => "refinement",
            Origin::Overlay => "overlay",
        }
    }
}

/// Why a space cannot be built, synthesized from or analysed.
#[derive(Debug, thiserror::Error)]
pub enum SpaceError {
    /// A base file could not be read or is not a valid mesh.
    #[error("base {index}: {source}")]
    Load {
        /// Position of the file in the list.
        index: usize,
        /// The cause (names the path).
        #[source]
        source: LoadError,
    },
    /// No bases were given.
    #[error("a space needs at least one base")]
    NoBases,
    /// A base has another vertex count than the first.
    #[error("{}: {vertices} vertices, the first base has {expected}", path.display())]
    VertexCount {
        /// The file (or the base's name).
        path: PathBuf,
        /// Its vertex count.
        vertices: usize,
        /// The first base's.
        expected: usize,
    },
    /// A base's faces differ from the first base's.
    #[error("{}: face {face} is {found}, the first base has {expected}: the bases do not share one connectivity", path.display())]
    Connectivity {
        /// The first file whose faces differ (or the base's name).
        path: PathBuf,
        /// The first differing face (0-based).
        face: usize,
        /// That face in this base (`missing` past its end).
        found: String,
        /// That face in the first base.
        expected: String,
    },
    /// The geometries do not form a shape set.
    #[error(transparent)]
    Shapes(#[from] ShapeSetError),
    /// A weight vector has the wrong length.
    #[error("{got} weights for {expected} bases")]
    WeightCount {
        /// Weights given.
        got: usize,
        /// Number of bases.
        expected: usize,
    },
    /// A weight is NaN or infinite.
    #[error("weight {index} is {value}, not a finite number")]
    NonFiniteWeight {
        /// Its position.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The affine variant got weights that do not sum to one.
    #[error("the weights sum to {sum}, not 1 (affine synthesis; use the general variant for any weights)")]
    NotAffine {
        /// Their sum.
        sum: f64,
    },
    /// An output buffer or a geometry has the wrong number of points.
    #[error("{got} points for {expected} vertices")]
    PointCount {
        /// Points given.
        got: usize,
        /// Vertex count of K.
        expected: usize,
    },
    /// A geometry to analyse has a non-finite coordinate.
    #[error("vertex {vertex}: coordinate {axis} is not finite")]
    NonFiniteCoordinate {
        /// The vertex.
        vertex: usize,
        /// 0, 1 or 2.
        axis: usize,
    },
    /// The bases are linearly dependent, so weights are not unique (typed error rather
    /// than a minimum-norm answer: a space with a redundant base is almost always a
    /// mistake, such as one file given twice).
    #[error(
        "base {base} ({name}) is a {kind} combination of the bases before it: weights would not be unique"
    )]
    Dependent {
        /// The first base (in order) that depends on earlier ones.
        base: usize,
        /// Its name.
        name: String,
        /// `affine` or `linear`.
        kind: &'static str,
    },
    /// A feature vertex is not a vertex of K.
    #[error("feature vertex {vertex} is not below the vertex count {vertices}")]
    FeatureRange {
        /// The vertex index.
        vertex: u32,
        /// Vertex count of K.
        vertices: usize,
    },
    /// The non-linear space needs a triangle mesh.
    #[error("the non-linear space needs triangles; face {face} has {corners} corners")]
    NotTriangles {
        /// The face.
        face: usize,
        /// Its corner count.
        corners: usize,
    },
    /// A per-face map of the non-linear space could not be decomposed.
    #[error("face {face} of base {base}: the map from base 0 has no polar decomposition: {source}")]
    Polar {
        /// The base.
        base: usize,
        /// The face.
        face: usize,
        /// The cause.
        #[source]
        source: crate::kernel::KernelError,
    },
    /// Base 0 has a face the non-linear space cannot map from.
    #[error("base 0: {0}")]
    Operator(#[from] crate::mesh::operators::OperatorError),
    /// The non-linear space's sparse system failed.
    #[error("the non-linear space's system: {0}")]
    Solver(#[from] crate::sparse::SparseError),
    /// A dense factorization failed.
    #[error("the dense factorization failed: {0}")]
    Dense(String),
    /// A non-linear synthesis was not finite.
    #[error("the non-linear synthesis is not finite at vertex {0}")]
    NotFinite(usize),
}

/// A shape space: one topology with n base geometries, how it was made, and the feature
/// vertices (if any) that the correspondence was pinned at.
#[derive(Clone, Debug, PartialEq)]
pub struct Space {
    shapes: ShapeSet,
    origin: Origin,
    features: Vec<VertexId>,
}

impl Space {
    /// A space of the bases of `shapes`, made as `origin` says.
    pub fn new(shapes: ShapeSet, origin: Origin) -> Space {
        Space {
            shapes,
            origin,
            features: Vec::new(),
        }
    }

    /// The same space with feature vertices recorded (kept in the `.ssp` file).
    ///
    /// # Errors
    /// [`SpaceError::FeatureRange`] for a vertex not in K.
    pub fn with_features(mut self, features: Vec<VertexId>) -> Result<Space, SpaceError> {
        let vertices = self.shapes.vertex_count();
        if let Some(v) = features.iter().find(|v| v.index() >= vertices) {
            return Err(SpaceError::FeatureRange {
                vertex: v.0,
                vertices,
            });
        }
        self.features = features;
        Ok(self)
    }

    /// A space from mesh files that already share one connectivity (same vertex count,
    /// same face list in the same order), named by their file stems. Files are read in
    /// parallel.
    ///
    /// # Errors
    /// [`SpaceError::NoBases`]; [`SpaceError::Load`] for an unreadable or invalid file;
    /// [`SpaceError::VertexCount`] or [`SpaceError::Connectivity`] naming the first file
    /// that differs from the first one.
    pub fn from_same_connectivity<P: AsRef<Path> + Sync>(paths: &[P]) -> Result<Space, SpaceError> {
        Self::from_same_connectivity_with(paths, &ReadOptions::default()).map(|(space, _)| space)
    }

    /// [`Space::from_same_connectivity`] with explicit [`ReadOptions`], also returning each
    /// file's [`ReadReport`].
    ///
    /// # Errors
    /// As [`Space::from_same_connectivity`].
    pub fn from_same_connectivity_with<P: AsRef<Path> + Sync>(
        paths: &[P],
        options: &ReadOptions,
    ) -> Result<(Space, Vec<ReadReport>), SpaceError> {
        let (shapes, reports) = read_same_connectivity_with(paths, options).map_err(|e| match e {
            SequenceError::Empty => SpaceError::NoBases,
            SequenceError::Load { index, source } => SpaceError::Load { index, source },
            SequenceError::VertexCount {
                path,
                vertices,
                expected,
                ..
            } => SpaceError::VertexCount {
                path,
                vertices,
                expected,
            },
            SequenceError::Connectivity {
                path,
                face,
                found,
                expected,
                ..
            } => SpaceError::Connectivity {
                path,
                face,
                found: show_face(found),
                expected: show_face(expected),
            },
            SequenceError::Shapes(e) => SpaceError::Shapes(e),
        })?;
        Ok((Space::new(shapes, Origin::SameConnectivity), reports))
    }

    /// A space from meshes that already share one topology (compared exactly), named
    /// `names`.
    ///
    /// # Errors
    /// [`SpaceError::NoBases`]; [`SpaceError::VertexCount`] or
    /// [`SpaceError::Connectivity`] naming the first mesh whose topology differs;
    /// [`SpaceError::Shapes`] for a name count mismatch.
    pub fn from_meshes(names: Vec<String>, meshes: Vec<Mesh>) -> Result<Space, SpaceError> {
        let Some(first) = meshes.first() else {
            return Err(SpaceError::NoBases);
        };
        for (i, m) in meshes.iter().enumerate().skip(1) {
            if m.topology != first.topology {
                let name = names.get(i).cloned().unwrap_or_else(|| i.to_string());
                let (vertices, expected) = (m.topology.vertex_count(), first.topology.vertex_count());
                if vertices != expected {
                    return Err(SpaceError::VertexCount {
                        path: PathBuf::from(name),
                        vertices,
                        expected,
                    });
                }
                if let Some((face, found, expected)) =
                    first_difference(&first.topology.triangles(), &m.topology.triangles())
                {
                    return Err(SpaceError::Connectivity {
                        path: PathBuf::from(name),
                        face,
                        found: show_face(found),
                        expected: show_face(expected),
                    });
                }
                // Same triangles but another topology cannot happen (the topology is built
                // from the triangles); report the first face anyway.
                return Err(SpaceError::Connectivity {
                    path: PathBuf::from(name),
                    face: 0,
                    found: "different".into(),
                    expected: "another".into(),
                });
            }
        }
        let mut meshes = meshes.into_iter();
        let first = meshes.next().ok_or(SpaceError::NoBases)?;
        let topology = Arc::new(first.topology);
        let geometries = std::iter::once(first.positions)
            .chain(meshes.map(|m| m.positions))
            .collect();
        let shapes = ShapeSet::new(topology, names, geometries)?;
        Ok(Space::new(shapes, Origin::SameConnectivity))
    }

    /// The bases (topology, names, geometries).
    pub fn shapes(&self) -> &ShapeSet {
        &self.shapes
    }

    /// Number of bases n.
    pub fn base_count(&self) -> usize {
        self.shapes.len()
    }

    /// Number of vertices of K.
    pub fn vertex_count(&self) -> usize {
        self.shapes.vertex_count()
    }

    /// The common topology K.
    pub fn topology(&self) -> &Topology {
        self.shapes.topology()
    }

    /// How the common topology was made.
    pub fn origin(&self) -> Origin {
        self.origin
    }

    /// The feature vertices (empty if none were recorded).
    pub fn features(&self) -> &[VertexId] {
        &self.features
    }

    /// `V(w) = Σ wᵢ Vᵢ` for any finite weights (the general, vector-space variant: weights
    /// that do not sum to one scale the shape about the origin).
    ///
    /// # Errors
    /// [`SpaceError::WeightCount`], [`SpaceError::NonFiniteWeight`].
    ///
    /// # Complexity
    /// O(n V), memory-bound: reads n·V·24 bytes once, in parallel.
    pub fn synthesize(&self, w: &[f64]) -> Result<VertexData<Point3>, SpaceError> {
        let mut out = vec![[0.0; 3]; self.vertex_count()];
        self.synthesize_into(w, &mut out)?;
        Ok(VertexData::from_vec(out))
    }

    /// [`Space::synthesize`] into a buffer of one point per vertex, to reuse it.
    ///
    /// # Errors
    /// As [`Space::synthesize`], and [`SpaceError::PointCount`] for a buffer of another
    /// length.
    pub fn synthesize_into(&self, w: &[f64], out: &mut [Point3]) -> Result<(), SpaceError> {
        self.check_weights(w)?;
        if out.len() != self.vertex_count() {
            return Err(SpaceError::PointCount {
                got: out.len(),
                expected: self.vertex_count(),
            });
        }
        Ok(self.shapes.blend_into(w, out)?)
    }

    /// `V(w)` for weights that sum to one (the affine morphing space of §5.4), *required*
    /// rather than normalised: a sum far from one is a caller's mistake that dividing by
    /// it would hide. The test is `|Σw − 1| ≤ AFFINE_TOLERANCE · max(1, Σ|w|)`.
    ///
    /// # Errors
    /// As [`Space::synthesize`], and [`SpaceError::NotAffine`].
    pub fn synthesize_affine(&self, w: &[f64]) -> Result<VertexData<Point3>, SpaceError> {
        check_affine(w)?;
        self.synthesize(w)
    }

    /// [`Space::synthesize_affine`] into a buffer.
    ///
    /// # Errors
    /// As [`Space::synthesize_into`], and [`SpaceError::NotAffine`].
    pub fn synthesize_affine_into(&self, w: &[f64], out: &mut [Point3]) -> Result<(), SpaceError> {
        check_affine(w)?;
        self.synthesize_into(w, out)
    }

    /// The analysis of this space, factored once: then [`Analysis::weights`] per shape.
    ///
    /// # Errors
    /// [`SpaceError::Dependent`] naming the first base that is an affine (or linear)
    /// combination of the ones before it; [`SpaceError::Dense`] if the factorization
    /// fails.
    ///
    /// # Complexity
    /// Two thin QR factorizations of 3V × n matrices: O(V n²).
    pub fn analysis(&self) -> Result<Analysis, SpaceError> {
        Analysis::new(self)
    }

    /// Checks count and finiteness of `w`.
    fn check_weights(&self, w: &[f64]) -> Result<(), SpaceError> {
        if w.len() != self.base_count() {
            return Err(SpaceError::WeightCount {
                got: w.len(),
                expected: self.base_count(),
            });
        }
        if let Some((index, &value)) = w.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(SpaceError::NonFiniteWeight { index, value });
        }
        Ok(())
    }
}

/// The length of the diagonal of the axis-aligned bounding box of `points` (0 when
/// empty): the scale that residuals are reported against.
pub fn bounding_diagonal(points: &[Point3]) -> f64 {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if points.is_empty() {
        return 0.0;
    }
    crate::kernel::vec::norm(crate::kernel::vec::sub(hi, lo))
}

/// `|Σw − 1| ≤ AFFINE_TOLERANCE · max(1, Σ|w|)`, or [`SpaceError::NotAffine`] (also for
/// non-finite sums, which the weight check reports more precisely later).
pub(crate) fn check_affine(w: &[f64]) -> Result<(), SpaceError> {
    let sum: f64 = w.iter().sum();
    let size: f64 = w.iter().map(|x| x.abs()).sum::<f64>().max(1.0);
    if !sum.is_finite() {
        return Ok(()); // The count and finiteness checks name the weight.
    }
    if (sum - 1.0).abs() <= AFFINE_TOLERANCE * size {
        Ok(())
    } else {
        Err(SpaceError::NotAffine { sum })
    }
}

/// Compares a base's vertex count and face list with the first base's.
/// Checks that `g` has one finite point per vertex.
pub(crate) fn check_geometry(g: &[Point3], vertices: usize) -> Result<(), SpaceError> {
    if g.len() != vertices {
        return Err(SpaceError::PointCount {
            got: g.len(),
            expected: vertices,
        });
    }
    if let Some((vertex, p)) = g
        .iter()
        .enumerate()
        .find(|(_, p)| p.iter().any(|c| !c.is_finite()))
    {
        let axis = p.iter().position(|c| !c.is_finite()).unwrap_or(0);
        return Err(SpaceError::NonFiniteCoordinate { vertex, axis });
    }
    Ok(())
}
