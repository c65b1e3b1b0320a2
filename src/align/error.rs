//! Errors of feature alignment. Every variant names the line of the features file (1-based)
//! or the mesh (A or B) it is about.

use super::layout::LayoutFailure;
use crate::embed::EmbeddingDefect;
use crate::mesh::FaceId;
use crate::mesh::Input;

/// Why two sphere embeddings could not be aligned.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum AlignError {
    /// A line that is not `ia ib` (two non-negative integers), a comment or blank.
    #[error("features line {line}: expected two vertex indices `ia ib`, found {text:?}")]
    Syntax {
        /// 1-based line number.
        line: usize,
        /// The offending line (trimmed).
        text: String,
    },
    /// A vertex index past the vertex count of its mesh.
    #[error("features line {line}: vertex {index} does not exist in mesh {mesh} ({count} vertices)")]
    IndexOutOfRange {
        /// 1-based line number.
        line: usize,
        /// Which input.
        mesh: Input,
        /// The index as written.
        index: u64,
        /// The mesh's vertex count.
        count: usize,
    },
    /// A vertex that appears in two feature pairs.
    #[error("features line {line}: vertex {vertex} of mesh {mesh} is already used on line {first_line}")]
    DuplicateVertex {
        /// 1-based line of the second use.
        line: usize,
        /// 1-based line of the first use.
        first_line: usize,
        /// Which input.
        mesh: Input,
        /// The vertex index.
        vertex: u32,
    },
    /// The input is not a valid sphere embedding (or does not fit the topology).
    #[error("mesh {mesh} is not a sphere embedding: {defect}")]
    NotAnEmbedding {
        /// Which input.
        mesh: Input,
        /// What the exact check found.
        #[source]
        defect: EmbeddingDefect,
    },
    /// The relaxation between warp steps failed.
    #[error("relaxing mesh B during the warp: {0}")]
    Relax(#[source] crate::param::sphere::SphereError),
    /// A feature target names a vertex the mesh does not have.
    #[error("feature vertex {vertex} does not exist in mesh B ({count} vertices)")]
    FeatureOutOfRange {
        /// The vertex.
        vertex: crate::mesh::VertexId,
        /// B's vertex count.
        count: usize,
    },
    /// Three features turn one way on A's sphere and the other way on B's: the feature
    /// triangulation of A cannot be carried to B by the warp (see the module doc of
    /// [`super::warp`] for what this check does and does not prove).
    #[error(
        "features on lines {lines:?} are in a different order: counterclockwise on A's sphere \
         (A vertices {a:?}) but {b_sign} on B's (B vertices {b:?}){}",
        mirror_hint(b_sign)
    )]
    OrderMismatch {
        /// The three features' lines.
        lines: [usize; 3],
        /// Their A vertices.
        a: [u32; 3],
        /// Their B vertices.
        b: [u32; 3],
        /// "clockwise" or "collinear".
        b_sign: &'static str,
    },
    /// A triangle of B whose three corners are all features would be flipped (or
    /// degenerate) at A's feature positions: no embedding of B can match them.
    #[error(
        "triangle {face} of B has only features as corners (lines {lines:?}) and is not \
         counterclockwise at A's positions: no embedding can match them"
    )]
    FeatureTriangleFlipped {
        /// The face of B.
        face: FaceId,
        /// The features' lines.
        lines: [usize; 3],
    },
    /// Two features joined by an edge of B have antipodal targets: the edge would have no
    /// unique great arc.
    #[error("features on lines {lines:?} are joined by an edge of B but their A positions are antipodal")]
    AntipodalEdge {
        /// The features' lines.
        lines: [usize; 2],
    },
    /// The warp stopped at its iteration bound (it runs when the patch layout was not
    /// tried or did not apply).
    #[error(
        "warp did not converge after {iterations} iterations: {placed} of {total} features placed, \
         largest remaining angle {max_angle:.3e} rad (feature on line {worst_line}){}",
        layout_note(layout)
    )]
    WarpDidNotConverge {
        /// Iterations run.
        iterations: usize,
        /// Features exactly at their targets.
        placed: usize,
        /// Number of features.
        total: usize,
        /// Largest angle between a feature and its target.
        max_angle: f64,
        /// The line of that feature.
        worst_line: usize,
        /// Why the patch layout was not used, if it was tried.
        layout: Option<LayoutFailure>,
    },
}

/// A clockwise triple is what a mirrored embedding gives, e.g. of a mesh facing inward.
fn mirror_hint(b_sign: &str) -> &'static str {
    match b_sign {
        "clockwise" => {
            "; if one of the meshes faces inward (negative signed volume), turn it outward with \
             `shapespace orient` and embed it again"
        }
        _ => "",
    }
}

fn layout_note(layout: &Option<LayoutFailure>) -> String {
    match layout {
        Some(f) => format!("; the patch layout did not apply: {f}"),
        None => String::new(),
    }
}
