//! Small PNG previews of meshes for people to look at: one shaded frame
//! ([`mesh_png`]), or a morph's frames side by side from one camera ([`strip_png`]).
//!
//! A z-buffered software rasterizer: orthographic [`Camera`] from a fixed direction
//! ([`camera::VIEW_FROM`], front-right-above), flat shading by two directional lights,
//! back faces in their own colour (an inward-facing mesh shows orange), optional
//! darkening of silhouettes and depth jumps, supersampled anti-aliasing. It only reads
//! meshes; every image is written atomically. [`signmap`] draws the sign of a naive and
//! of the exact orientation predicate near a degeneracy, side by side.
//!
//! # Example
//! ```
//! use shapespace::mesh::{Topology, VertexData};
//! use shapespace::render::{strip_png, RenderOptions};
//! let faces = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]];
//! let topology = Topology::from_triangles(4, &faces).unwrap();
//! let a = VertexData::from_vec(vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
//! let b = a.map(|p| [p[0] * 2.0, p[1], p[2]]);
//! let dir = tempfile::tempdir().unwrap();
//! let options = RenderOptions { width: 64, height: 64, ..RenderOptions::default() };
//! strip_png(dir.path().join("preview.png"), &topology, &[a, b], &options).unwrap();
//! ```

pub mod camera;
mod error;
mod font;
mod image;
mod raster;
pub mod signmap;

#[cfg(feature = "png")]
use std::path::Path;

pub use camera::{bounds, Camera};
pub use error::RenderError;
pub use font::{draw_label, label_width};
pub use image::Image;
pub use raster::{render, RenderOptions};

use crate::kernel::Point3;
use crate::mesh::{Topology, VertexData};

/// The camera for `frames` (the union of their boxes) at the size of `options`.
///
/// # Errors
/// As [`bounds`].
pub fn fit_camera(frames: &[VertexData<Point3>], options: &RenderOptions) -> Result<Camera, RenderError> {
    let (lo, hi) = bounds(frames.iter().map(|f| f.values()))?;
    Ok(Camera::fit(lo, hi, options.width, options.height, options.margin))
}

/// Draws the frames from one camera (fitted to all of them) and puts them side by side:
/// the image is `frames.len() · options.width` wide. With `options.labels`, frame i is
/// labelled `t=` i/(n − 1) with two decimals.
///
/// # Errors
/// [`RenderError::NoFrames`], or as [`render`].
pub fn strip(
    topology: &Topology,
    frames: &[VertexData<Point3>],
    options: &RenderOptions,
) -> Result<Image, RenderError> {
    if frames.is_empty() {
        return Err(RenderError::NoFrames);
    }
    options.check()?;
    for f in frames {
        raster::check_geometry(topology, f)?;
    }
    let camera = fit_camera(frames, options)?;
    let n = frames.len();
    let mut images = Vec::with_capacity(n);
    for (i, f) in frames.iter().enumerate() {
        let mut image = render(topology, f, &camera, options)?;
        if options.labels {
            let t = if n > 1 { i as f64 / (n - 1) as f64 } else { 0.0 };
            let size = (options.height / 120).max(1);
            let y = options.height.saturating_sub(7 * size);
            font::draw_text(&mut image, &format!("t={t:.2}"), 2 * size, y, size, [60, 60, 60]);
        }
        images.push(image);
    }
    Ok(Image::hstack(&images, 0, options.background))
}

/// Writes one shaded frame of `topology` at `positions` as a PNG, the camera fitted to
/// this mesh alone.
///
/// # Errors
/// As [`render`] and [`Image::write_png`]; on any error the target is unchanged.
#[cfg(feature = "png")]
pub fn mesh_png(
    path: impl AsRef<Path>,
    topology: &Topology,
    positions: &VertexData<Point3>,
    options: &RenderOptions,
) -> Result<(), RenderError> {
    options.check()?;
    raster::check_geometry(topology, positions)?;
    let camera = fit_camera(std::slice::from_ref(positions), options)?;
    render(topology, positions, &camera, options)?.write_png(path)
}

/// Writes [`strip`] as a PNG (the morph's `preview.png`).
///
/// # Errors
/// As [`strip`] and [`Image::write_png`]; on any error the target is unchanged.
#[cfg(feature = "png")]
pub fn strip_png(
    path: impl AsRef<Path>,
    topology: &Topology,
    frames: &[VertexData<Point3>],
    options: &RenderOptions,
) -> Result<(), RenderError> {
    strip(topology, frames, options)?.write_png(path)
}
