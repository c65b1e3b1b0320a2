//! Errors of mesh construction and validation.

use super::handles::{FaceId, VertexId};

/// Why a face list and positions do not form a valid oriented 2-manifold mesh.
/// Each variant names the offending element.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// The mesh has no faces.
    #[error("the mesh has no faces")]
    Empty,
    /// More elements than `u32` handles can address.
    #[error("too many elements: {count} {what} (at most {} are supported)", u32::MAX - 1)]
    TooLarge {
        /// Which element kind overflowed.
        what: Element,
        /// How many there were.
        count: usize,
    },
    /// A face refers to a vertex index that does not exist.
    #[error("face {face} refers to vertex {index}, but there are only {vertex_count} vertices")]
    IndexOutOfRange {
        /// The face (0-based, in input order).
        face: FaceId,
        /// The offending index.
        index: u64,
        /// Number of vertices.
        vertex_count: usize,
    },
    /// The polygon offsets of [`Topology::from_polygons`](super::Topology::from_polygons)
    /// do not start at 0, decrease, or do not end at the corner count.
    #[error("malformed face offsets at face {face}: offset {offset} (there are {corner_count} corners)")]
    MalformedOffsets {
        /// The face whose corner range is malformed.
        face: FaceId,
        /// The offending offset.
        offset: usize,
        /// Number of corners.
        corner_count: usize,
    },
    /// A vertex handle passed to a query or surgery is past the vertex count.
    #[error("vertex {vertex} does not exist: there are {vertex_count} vertices")]
    VertexOutOfRange {
        /// The handle.
        vertex: VertexId,
        /// Number of vertices.
        vertex_count: usize,
    },
    /// A face handle passed to a query or surgery is past the face count.
    #[error("face {face} does not exist: there are {face_count} faces")]
    FaceOutOfRange {
        /// The handle.
        face: FaceId,
        /// Number of faces.
        face_count: usize,
    },
    /// A face with fewer than three corners.
    #[error("face {face} has {corners} corners; a face needs at least 3")]
    TooFewCorners {
        /// The face.
        face: FaceId,
        /// Its corner count.
        corners: usize,
    },
    /// A face uses one vertex twice.
    #[error("face {face} is degenerate: vertex {vertex} appears twice")]
    DegenerateFace {
        /// The face.
        face: FaceId,
        /// The repeated vertex.
        vertex: VertexId,
    },
    /// An edge shared by more than two faces.
    #[error("edge {from}–{to} is non-manifold: it belongs to {faces} faces")]
    NonManifoldEdge {
        /// One endpoint.
        from: VertexId,
        /// The other endpoint.
        to: VertexId,
        /// How many faces use it.
        faces: usize,
    },
    /// Two faces use the same directed edge: their orientations disagree.
    #[error(
        "faces {first} and {second} are oriented inconsistently: both use the directed edge {from}→{to}"
    )]
    InconsistentOrientation {
        /// Tail of the directed edge.
        from: VertexId,
        /// Head of the directed edge.
        to: VertexId,
        /// The first face using it.
        first: FaceId,
        /// The second face using it.
        second: FaceId,
    },
    /// The faces around a vertex form more than one fan (a bow-tie).
    #[error("vertex {vertex} is non-manifold: its faces form {fans} separate fans")]
    NonManifoldVertex {
        /// The vertex.
        vertex: VertexId,
        /// Number of fans (at least 2).
        fans: usize,
    },
    /// A vertex that no face uses.
    #[error("vertex {vertex} is isolated: no face uses it")]
    IsolatedVertex {
        /// The vertex.
        vertex: VertexId,
    },
    /// A coordinate is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate {value} on axis {axis}")]
    NonFiniteCoordinate {
        /// The vertex.
        vertex: VertexId,
        /// 0 = x, 1 = y, 2 = z.
        axis: usize,
        /// The value.
        value: f64,
    },
    /// Positions and topology disagree on the vertex count.
    #[error("{positions} positions given for a topology of {vertices} vertices")]
    VertexCountMismatch {
        /// Number of positions.
        positions: usize,
        /// Number of topology vertices.
        vertices: usize,
    },
    /// A closed component whose signed volume is exactly zero (e.g. a flat surface
    /// covered twice): it faces neither outward nor inward.
    #[error(
        "component {component} (the one with face {face}) has signed volume exactly 0, so its \
         orientation (outward or inward) is undefined"
    )]
    ZeroVolume {
        /// The component's label (as [`Topology::components`](super::Topology::components)).
        component: usize,
        /// Its smallest face.
        face: FaceId,
    },
}

/// A kind of mesh element, as size errors name it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Element {
    /// Vertices.
    Vertices,
    /// Faces.
    Faces,
    /// Half-edges (two per edge).
    Halfedges,
}

impl std::fmt::Display for Element {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Element::Vertices => "vertices",
            Element::Faces => "faces",
            Element::Halfedges => "half-edges",
        })
    }
}
