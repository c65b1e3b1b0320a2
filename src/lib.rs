//! # shapespace
//!
//! Shape spaces from morphing: exact, robust geometry for triangle meshes.
//!
//! The module tree mirrors the pipeline (see `ARCHITECTURE.md`):
//! [`mesh`] (K, V) → [`param`] (embed on disk or sphere) → [`align`](mod@align) (features)
//! → [`overlay`] (exact map overlay, common mesh) → [`paths`] → [`morph`](mod@morph), [`anim`].
//! Everything combinatorial rests on the exact predicates of [`kernel`]; whether a drawing
//! is an embedding is decided once, by [`embed`], and carried as a [`SphereEmbedding`] or
//! [`DiskEmbedding`].
//!
//! The names most users need are re-exported here. The exact overlay of two embedded
//! triangulations, with the provenance of every vertex:
//!
//! ```
//! use shapespace::{overlay_plane, Mesh};
//! // Two triangulations of the unit square, split along different diagonals.
//! let p = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
//! let a = Mesh::from_triangles(p.clone(), &[[0, 1, 2], [0, 2, 3]])?;
//! let b = Mesh::from_triangles(p, &[[0, 1, 3], [1, 2, 3]])?;
//! let o = overlay_plane(&a, &b)?;
//! // Four shared corners and one crossing of the diagonals.
//! let crossings = o.provenance.values().iter().filter(|p| p.is_crossing()).count();
//! assert_eq!((o.stats.vertices, crossings), (5, 1));
//! // The common mesh: four triangles that carry both inputs' geometry.
//! assert_eq!(o.common_mesh()?.topology.face_count(), 4);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The library alone builds with `default-features = false` (no argument parsing or
//! progress bars); the default `cli` feature adds the `shapespace` command.
// Unsafe code is denied crate-wide; the audited exceptions are a `vzeroupper` after faer's
// dense kernels (`sparse::numeric::clear_upper_vector_state`) and the huge-page
// allocator (`alloc`), which forwards to the system allocator.
#![deny(unsafe_code)]
#![warn(missing_docs)]
#![deny(rustdoc::broken_intra_doc_links)]
#![warn(clippy::unwrap_used)]

pub mod align;
pub mod alloc;
pub mod anim;
pub mod bvh;
#[cfg(feature = "cli")]
pub mod cli;
pub mod dissect;
pub mod embed;
pub mod gen;
pub mod glyph;
pub mod kernel;
pub mod mesh;
pub mod morph;
pub mod overlay;
pub mod param;
pub mod paths;
pub mod remesh;
pub mod render;
pub mod space;
pub mod sparse;

pub use align::{align, AlignError, AlignOptions, FeaturePair};
pub use embed::{check_disk, check_sphere, DiskEmbedding, EmbeddingDefect, SphereEmbedding};
pub use kernel::{Point2, Point3, Sign};
pub use mesh::io::{load, save, LoadError, WriteError};
pub use mesh::{Mesh, MeshError, ShapeSet, ShapeSetError, Topology, VertexData, VertexId};
pub use morph::{morph, Correspondence, Morph, MorphError, MorphOptions};
pub use overlay::{
    overlay_plane, overlay_sphere, overlay_sphere_embeddings, CommonMesh, Location, Overlay, OverlayError,
    Provenance,
};
pub use param::sphere::{embed_sphere, SphereMethod, SphereParam};
pub use param::{parameterize_disk, DiskParam, ParamError};
