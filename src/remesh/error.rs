//! Why a refinement, a point location or a remesh failed.

use crate::align::{AlignError, AutomaticFailure};
use crate::kernel::KernelError;
use crate::mesh::{FaceId, MeshError, ShapeSetError, TopologySummary};
use crate::param::sphere::SphereError;

/// Why [`super::refined_shapes`] or one of its steps failed. Variants about one base name
/// it by position and name.
#[derive(Debug, thiserror::Error)]
pub enum RemeshError {
    /// No base meshes were given.
    #[error("no base meshes given")]
    NoBases,
    /// Names and bases differ in number.
    #[error("{names} names for {bases} base meshes")]
    NameCount {
        /// Number of names.
        names: usize,
        /// Number of bases.
        bases: usize,
    },
    /// Feature lists and bases 1..n differ in number.
    #[error("{lists} feature lists for {bases} base meshes (one list per base after the first)")]
    FeatureListCount {
        /// Number of feature lists.
        lists: usize,
        /// Number of bases.
        bases: usize,
    },
    /// A refinement level beyond [`super::MAX_LEVEL`].
    #[error("refinement level {level} is above the largest supported, {max}")]
    LevelTooHigh {
        /// The level asked for.
        level: usize,
        /// The largest level.
        max: usize,
    },
    /// A base that is not one closed genus-0 mesh.
    #[error("base {index} ({name}): it has {found}; every base must be one closed genus-0 triangle mesh")]
    WrongTopology {
        /// Position of the base.
        index: usize,
        /// Its name.
        name: String,
        /// Its counts.
        found: TopologySummary,
    },
    /// A base with a face that is not a triangle.
    #[error("base {index} ({name}): face {face} is not a triangle; every base must be one closed genus-0 triangle mesh")]
    NotTriangles {
        /// Position of the base.
        index: usize,
        /// Its name.
        name: String,
        /// The first such face.
        face: FaceId,
    },
    /// Deciding which way a base faces failed (a component of zero volume).
    #[error("base {index} ({name}): {source}")]
    Facing {
        /// Position of the base.
        index: usize,
        /// Its name.
        name: String,
        /// The cause.
        #[source]
        source: MeshError,
    },
    /// Embedding a base on the sphere failed.
    #[error("embedding base {index} ({name}) on the sphere: {source}")]
    Embed {
        /// Position of the base.
        index: usize,
        /// Its name.
        name: String,
        /// The cause (boxed: it is large).
        #[source]
        source: Box<SphereError>,
    },
    /// Aligning a base to base 0 at the given features failed.
    #[error("aligning base {index} ({name}) to base 0: {source}")]
    Align {
        /// Position of the base.
        index: usize,
        /// Its name.
        name: String,
        /// The cause (boxed: it is large).
        #[source]
        source: Box<AlignError>,
    },
    /// No automatic correspondence of a base with base 0 could be aligned.
    #[error("aligning base {index} ({name}) to base 0: {source}")]
    Automatic {
        /// Position of the base.
        index: usize,
        /// Its name.
        name: String,
        /// The cause (boxed: it is large).
        #[source]
        source: Box<AutomaticFailure>,
    },
    /// A sampling input that does not fit: counts, non-triangle faces.
    #[error("{0}")]
    BadInput(String),
    /// A direction that is not one (zero or non-finite).
    #[error("vertex {vertex}: {source}")]
    BadDirection {
        /// The vertex (of the embedding, or of the refinement for a query).
        vertex: u32,
        /// The cause.
        #[source]
        source: KernelError,
    },
    /// The directions given as an embedding are not one.
    #[error("the directions are not a sphere embedding: {0}")]
    NotAnEmbedding(#[source] crate::embed::EmbeddingDefect),
    /// No face of the embedding contains a query direction (possible only when the
    /// directions are not an embedding).
    #[error("no face contains the direction {direction:?}: the directions do not cover the sphere")]
    Uncovered {
        /// The query.
        direction: [f64; 3],
    },
    /// The sampled geometries do not form a shape set.
    #[error("the sampled geometries: {0}")]
    Shapes(#[from] ShapeSetError),
}
