//! # shapespace
//!
//! Shape spaces from morphing: exact, robust geometry for triangle meshes.
//!
//! The module tree mirrors the pipeline (see `ARCHITECTURE.md`):
//! [`mesh`] (K, V) → [`param`] (embed on disk or sphere) → [`align`] (features)
//! → [`overlay`] (exact map overlay, common mesh) → paths → space / anim / glyph.
//! Everything combinatorial rests on the exact predicates of [`kernel`].
// Unsafe code is denied crate-wide; the audited exceptions are a `vzeroupper` after faer's
// dense kernels (`sparse::numeric::clear_upper_vector_state`) and the huge-page
// allocator (`alloc`), which forwards to the system allocator.
#![deny(unsafe_code)]
#![deny(rustdoc::broken_intra_doc_links)]
#![warn(clippy::unwrap_used)]

pub mod align;
pub mod alloc;
pub mod anim;
pub mod bvh;
pub mod cli;
pub mod dissect;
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
