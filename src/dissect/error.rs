//! The errors of the dissection module: each variant names the offending element.

use crate::mesh::io::LoadError;
use crate::mesh::Input;
use crate::overlay::OverlayError;
use std::path::PathBuf;

/// Why a polygon, a correspondence, a dissection or a path could not be made.
#[derive(Debug, thiserror::Error)]
pub enum DissectError {
    /// A polygon file could not be read.
    #[error("{}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A line of a polygon file is not two finite numbers.
    #[error("line {line}: expected two finite numbers `x y`")]
    BadLine {
        /// 1-based line number.
        line: usize,
    },
    /// A mesh file could not be loaded.
    #[error(transparent)]
    Load(#[from] LoadError),
    /// A mesh given as a polygon is not flat or not a disk.
    #[error("{}: {reason}", path.display())]
    NotFlatDisk {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: &'static str,
    },
    /// Fewer than three vertices.
    #[error("a polygon needs at least 3 vertices, got {count}")]
    TooFew {
        /// Number of vertices.
        count: usize,
    },
    /// The polygon is not simple (also: repeated vertices, spikes).
    #[error("polygon {polygon} is not simple: edges {} and {} meet", .edges.0, .edges.1)]
    NotSimple {
        /// Which input.
        polygon: Input,
        /// Two edges (edge k runs from vertex k to vertex k + 1) that meet improperly.
        edges: (usize, usize),
    },
    /// A coordinate outside the range the triangulator accepts.
    #[error("polygon {polygon}: a coordinate is out of range ({source})")]
    Range {
        /// Which input.
        polygon: Input,
        /// The cause.
        #[source]
        source: spade::InsertionError,
    },
    /// The two polygons (after subdivision) have different vertex counts.
    #[error("the polygons have {a} and {b} vertices; give corresponding pairs (--pairs) to subdivide")]
    CountMismatch {
        /// Vertices of A.
        a: usize,
        /// Vertices of B.
        b: usize,
    },
    /// A pair of corresponding vertices is invalid.
    #[error("pair {index}: {reason}")]
    BadPair {
        /// 0-based index of the pair.
        index: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// A user chord is invalid or the chords are inconsistent.
    #[error("chord {index} ({from}–{to}): {reason}")]
    BadChord {
        /// 0-based index of the chord.
        index: usize,
        /// First vertex.
        from: usize,
        /// Second vertex.
        to: usize,
        /// What is wrong.
        reason: String,
    },
    /// The exact overlay of the two disk images failed.
    #[error("overlay of the disk images: {0}")]
    Overlay(#[from] OverlayError),
    /// The regular n-gon on the unit circle (the common domain) is not strictly convex
    /// once rounded.
    #[error("the {n}-gon on the unit circle is not strictly convex in floating point")]
    CircleNotConvex {
        /// Its corner count.
        n: usize,
    },
    /// A constructed triangulation failed its exact validity check (should not happen;
    /// reported rather than returned invalid).
    #[error("polygon {polygon}: {reason}")]
    Invalid {
        /// Which input.
        polygon: Input,
        /// The defect.
        reason: String,
    },
    /// A per-triangle map could not be decomposed (degenerate rest triangle).
    #[error("triangle {triangle}: {reason}")]
    Degenerate {
        /// The triangle.
        triangle: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// The sparse factorization failed.
    #[error("sparse factorization: {0}")]
    Solver(String),
}
