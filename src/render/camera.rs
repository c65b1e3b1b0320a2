//! An orthographic camera with one fixed view, fitted to a bounding box.

use super::error::RenderError;
use crate::kernel::Point3;

/// Where the viewer is, seen from the object: front (+z), right (+x) and above (+y), so
/// the three faces of an axis-aligned box that face +x, +y, +z are all visible. Not unit
/// length; [`Camera`] normalises it.
pub const VIEW_FROM: Point3 = [0.6, 0.5, 1.0];

/// The world's up direction (+y), kept vertical in the image.
pub const UP: Point3 = [0.0, 1.0, 0.0];

/// An orthographic camera looking from [`VIEW_FROM`] with [`UP`] vertical.
///
/// A world point `p` maps to the pixel coordinates
/// `x = width/2 + scale · ((p − centre) · right)`, `y = height/2 − scale · ((p − centre) · up)`
/// (x to the right, y down, pixel `(i, j)` covering `[i, i+1) × [j, j+1)`) and the depth
/// `(p − centre) · forward`, larger = farther. One camera fitted to the union of all
/// frames' boxes draws every frame of a morph at the same place and scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// The centre of the fitted box, drawn at the centre of the image.
    pub centre: Point3,
    /// Unit vector along the image's x axis.
    pub right: Point3,
    /// Unit vector along the image's upward axis.
    pub up: Point3,
    /// Unit viewing direction (from the viewer into the scene).
    pub forward: Point3,
    /// Pixels per world unit.
    pub scale: f64,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}

fn dot(a: Point3, b: Point3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: Point3, b: Point3) -> Point3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn unit(a: Point3) -> Point3 {
    let n = dot(a, a).sqrt();
    a.map(|x| x / n)
}

/// The bounding box `(min, max)` of several point sets.
///
/// # Errors
/// [`RenderError::Mesh`] for a non-finite coordinate; [`RenderError::CoordinateRange`]
/// when an axis spans more than `f64::MAX`.
pub fn bounds<'a>(sets: impl IntoIterator<Item = &'a [Point3]>) -> Result<(Point3, Point3), RenderError> {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for set in sets {
        crate::mesh::geometry::check_finite(set)?;
        for p in set {
            for i in 0..3 {
                lo[i] = lo[i].min(p[i]);
                hi[i] = hi[i].max(p[i]);
            }
        }
    }
    if lo[0] > hi[0] {
        return Ok(([0.0; 3], [0.0; 3]));
    }
    for axis in 0..3 {
        if !(hi[axis] - lo[axis]).is_finite() {
            return Err(RenderError::CoordinateRange { axis });
        }
    }
    Ok((lo, hi))
}

impl Camera {
    /// The camera whose image of the box `[lo, hi]` is centred and fills
    /// `1 − 2·margin` of the tighter image side (`margin` in `[0, 0.5)`, e.g. 0.05).
    /// A box of zero size gets scale 1.
    pub fn fit(lo: Point3, hi: Point3, width: u32, height: u32, margin: f64) -> Camera {
        let forward = unit(VIEW_FROM.map(|x| -x));
        let right = unit(cross(forward, UP));
        let up = cross(right, forward);
        // Halves first: hi − lo may be near f64::MAX.
        let centre = [0, 1, 2].map(|i| lo[i] * 0.5 + hi[i] * 0.5);
        let half = [0, 1, 2].map(|i| hi[i] * 0.5 - lo[i] * 0.5);
        // The projected half-extents of the box: sums of |half_i · axis_i|.
        let extent = |axis: Point3| (0..3).map(|i| (half[i] * axis[i]).abs()).sum::<f64>();
        let (ex, ey) = (extent(right), extent(up));
        let usable = 1.0 - 2.0 * margin.clamp(0.0, 0.49);
        let sx = if ex > 0.0 {
            usable * width as f64 / (2.0 * ex)
        } else {
            f64::INFINITY
        };
        let sy = if ey > 0.0 {
            usable * height as f64 / (2.0 * ey)
        } else {
            f64::INFINITY
        };
        let scale = sx.min(sy);
        let scale = if scale.is_finite() && scale > 0.0 {
            scale
        } else {
            1.0
        };
        Camera {
            centre,
            right,
            up,
            forward,
            scale,
            width,
            height,
        }
    }

    /// Pixel coordinates `[x, y]` and depth of `p` (see the type's doc).
    pub fn project(&self, p: Point3) -> [f64; 3] {
        // p − centre is finite for points of the fitted box (checked by `bounds`).
        let d = [0, 1, 2].map(|i| (p[i] - self.centre[i]) * self.scale);
        [
            self.width as f64 / 2.0 + dot(d, self.right),
            self.height as f64 / 2.0 - dot(d, self.up),
            dot(d, self.forward),
        ]
    }
}
