//! The pipeline driver (thesis §1.2): two genus-0 meshes → sphere embeddings → feature
//! alignment → exact overlay → one common mesh with two geometries.
//!
//! Steps do not call each other; this module composes them. The result is the pair
//! (K, {V0, V1}) a morph needs: one [`Topology`] and the geometries of both inputs on it.
//! Vertex paths between V0 and V1 (linear here; affine, Laplacian and as-rigid-as-possible
//! paths are later work) evaluate on that one topology.

use crate::align::{self, AlignError, AlignOptions, AlignReport, FeaturePair};
use crate::kernel::{vec, Point3};
use crate::mesh::{Mesh, Topology, VertexData};
use crate::overlay::{overlay_sphere, CommonMesh, OverlayError, OverlayStats};
use crate::param::sphere::{embed_sphere, SphereEmbedding, SphereError, SphereMethod, SphereOptions};

/// Why a morph could not be built.
#[derive(Debug, thiserror::Error)]
pub enum MorphError {
    /// Embedding mesh A or B on the sphere failed.
    #[error("embedding mesh {mesh} on the sphere: {source}")]
    Embed {
        /// 'A' or 'B'.
        mesh: char,
        /// The cause.
        source: SphereError,
    },
    /// Aligning the features failed.
    #[error("aligning features: {0}")]
    Align(#[from] AlignError),
    /// The overlay failed.
    #[error("overlaying the embeddings: {0}")]
    Overlay(#[from] OverlayError),
}

/// How to build a sphere morph.
#[derive(Clone, Debug)]
pub struct MorphOptions {
    /// Embedding method for both meshes.
    pub method: SphereMethod,
    /// Embedding options.
    pub sphere: SphereOptions,
    /// Feature alignment options (used when features are given).
    pub align: AlignOptions,
}

impl Default for MorphOptions {
    fn default() -> Self {
        MorphOptions {
            method: SphereMethod::Stereo,
            sphere: SphereOptions::default(),
            align: AlignOptions::default(),
        }
    }
}

/// A morph between two meshes: one topology, two geometries.
#[derive(Clone, Debug)]
pub struct SphereMorph {
    /// A's sphere embedding.
    pub embedding_a: SphereEmbedding,
    /// B's sphere embedding, after alignment.
    pub directions_b: VertexData<Point3>,
    /// The alignment, if features were given.
    pub alignment: Option<AlignReport>,
    /// The common mesh K with provenance in both inputs.
    pub common: CommonMesh,
    /// Geometry of A on K (V0).
    pub v0: VertexData<Point3>,
    /// Geometry of B on K (V1).
    pub v1: VertexData<Point3>,
    /// Overlay counts and time.
    pub overlay: OverlayStats,
}

impl SphereMorph {
    /// The common topology K.
    pub fn topology(&self) -> &Topology {
        &self.common.topology
    }

    /// The linear vertex path V(t) = (1 − t) V0 + t V1.
    pub fn linear(&self, t: f64) -> VertexData<Point3> {
        self.v0
            .values()
            .iter()
            .zip(self.v1.values())
            .map(|(&p, &q)| vec::lerp(p, q, t))
            .collect()
    }
}

/// Builds the common mesh of two closed genus-0 meshes through the sphere.
///
/// `features` pairs vertices of A with vertices of B that must correspond; B's embedding
/// is rotated and warped until each pair coincides exactly, so the overlay merges them.
///
/// # Errors
/// [`MorphError`] naming the step that failed.
pub fn sphere_morph(
    a: &Mesh,
    b: &Mesh,
    features: &[FeaturePair],
    opts: &MorphOptions,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> Result<SphereMorph, MorphError> {
    let ea = embed_sphere(a, opts.method, &opts.sphere, &mut |i, n| {
        progress("embedding A", i, n)
    })
    .map_err(|source| MorphError::Embed { mesh: 'A', source })?;
    let eb = embed_sphere(b, opts.method, &opts.sphere, &mut |i, n| {
        progress("embedding B", i, n)
    })
    .map_err(|source| MorphError::Embed { mesh: 'B', source })?;
    let (directions_b, alignment) = if features.is_empty() {
        (eb.directions, None)
    } else {
        let (d, report) = align::align(
            &a.topology,
            &ea.directions,
            &b.topology,
            &eb.directions,
            features,
            &opts.align,
            &mut |i, n| progress("aligning", i, n),
        )?;
        (d, Some(report))
    };
    let ma = Mesh {
        topology: a.topology.clone(),
        positions: ea.directions.clone(),
    };
    let mb = Mesh {
        topology: b.topology.clone(),
        positions: directions_b.clone(),
    };
    let o = overlay_sphere(&ma, &mb)?;
    let common = o.common_mesh()?;
    let v0 = common.geometry_a(&a.topology, &a.positions);
    let v1 = common.geometry_b(&b.topology, &b.positions);
    Ok(SphereMorph {
        embedding_a: ea,
        directions_b,
        alignment,
        common,
        v0,
        v1,
        overlay: o.stats,
    })
}
