//! The z-buffered rasterizer: flat-shaded triangles on a supersampled grid, then a box
//! filter down to the output size.

use super::camera::Camera;
use super::error::RenderError;
use super::image::Image;
use crate::kernel::Point3;
use crate::mesh::{MeshError, Topology, VertexData};

/// How images are drawn. [`Default`] gives a 320 × 320 frame, 3 × 3 supersampling, a
/// white background, blue-grey front faces, orange back faces, outlines and labels.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Width of one frame in pixels.
    pub width: u32,
    /// Height of one frame in pixels.
    pub height: u32,
    /// Samples per pixel along each axis (1 to 4): 3 means 3 × 3 samples averaged.
    pub supersample: u32,
    /// Colour where no face is seen.
    pub background: [u8; 3],
    /// Base colour of faces seen from their front (counterclockwise) side.
    pub front: [u8; 3],
    /// Base colour of faces seen from behind, so an inward-facing mesh shows as such.
    pub back: [u8; 3],
    /// Darken the silhouette and depth discontinuities.
    pub outline: bool,
    /// Label each frame of a strip with its time `t = i / (n − 1)`.
    pub labels: bool,
    /// Empty border around the fitted box, as a fraction of the tighter image side.
    pub margin: f64,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 320,
            height: 320,
            supersample: 3,
            background: [255, 255, 255],
            front: [150, 175, 215],
            back: [225, 130, 70],
            outline: true,
            labels: true,
            margin: 0.05,
        }
    }
}

impl RenderOptions {
    pub(crate) fn check(&self) -> Result<(), RenderError> {
        let bad = |message: String| Err(RenderError::BadSize { message });
        if self.width == 0 || self.height == 0 || self.width > 8192 || self.height > 8192 {
            return bad(format!(
                "{} × {} pixels (each side 1 to 8192)",
                self.width, self.height
            ));
        }
        if !(1..=4).contains(&self.supersample) {
            return bad(format!("supersample {} (1 to 4)", self.supersample));
        }
        Ok(())
    }
}

/// Light directions in view space (x right, y up, z towards the viewer): a key light
/// from the upper left and a weaker fill from the lower right.
const KEY: Point3 = [-0.4, 0.6, 0.7];
const FILL: Point3 = [0.6, -0.3, 0.5];

fn unit(a: Point3) -> Option<Point3> {
    let m = a[0].abs().max(a[1].abs()).max(a[2].abs());
    if m.is_nan() || m <= 0.0 || !m.is_finite() {
        return None;
    }
    let b = a.map(|x| x / m);
    let n = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
    Some(b.map(|x| x / n))
}

fn dot(a: Point3, b: Point3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Checks that `positions` fits `topology` and is finite.
pub(crate) fn check_geometry(topology: &Topology, positions: &VertexData<Point3>) -> Result<(), RenderError> {
    if positions.len() != topology.vertex_count() {
        return Err(MeshError::VertexCountMismatch {
            positions: positions.len(),
            vertices: topology.vertex_count(),
        }
        .into());
    }
    crate::mesh::geometry::check_finite(positions.values())?;
    Ok(())
}

/// Draws one frame: `topology` at `positions`, seen by `camera` (whose width and height
/// are the output's). Polygons are drawn as fans from their first corner; faces whose
/// image has zero area are skipped. Deterministic: the same input gives the same pixels.
///
/// # Errors
/// [`RenderError::Mesh`] for a vertex-count mismatch or a non-finite coordinate,
/// [`RenderError::BadSize`] for bad options.
///
/// # Complexity
/// O(faces + covered samples).
pub fn render(
    topology: &Topology,
    positions: &VertexData<Point3>,
    camera: &Camera,
    options: &RenderOptions,
) -> Result<Image, RenderError> {
    options.check()?;
    check_geometry(topology, positions)?;
    let ss = options.supersample as usize;
    let (w, h) = (camera.width as usize * ss, camera.height as usize * ss);
    let mut depth = vec![f64::INFINITY; w * h];
    let mut color = vec![[0f32; 3]; w * h];
    let key = unit(KEY).unwrap_or([0.0, 0.0, 1.0]);
    let fill = unit(FILL).unwrap_or([0.0, 0.0, 1.0]);
    let projected: Vec<Point3> = positions
        .values()
        .iter()
        .map(|&p| {
            let [x, y, z] = camera.project(p);
            [x * ss as f64, y * ss as f64, z * ss as f64]
        })
        .collect();
    let mut corners = Vec::new();
    for f in topology.faces() {
        corners.clear();
        corners.extend(topology.face_vertices(f).map(|v| projected[v.index()]));
        for k in 1..corners.len().saturating_sub(1) {
            let tri = [corners[0], corners[k], corners[k + 1]];
            // Most triangles of a small image cover no sample centre: skip them before
            // shading.
            let Some(samples) = sample_range(tri, w, h) else {
                continue;
            };
            // View space (x right, y up, z towards the viewer) for the normal.
            let view = tri.map(|p| [p[0], -p[1], -p[2]]);
            let (e1, e2) = (
                [0, 1, 2].map(|i| view[1][i] - view[0][i]),
                [0, 1, 2].map(|i| view[2][i] - view[0][i]),
            );
            let n = [
                e1[1] * e2[2] - e1[2] * e2[1],
                e1[2] * e2[0] - e1[0] * e2[2],
                e1[0] * e2[1] - e1[1] * e2[0],
            ];
            let Some(n) = unit(n) else { continue };
            let front = n[2] > 0.0;
            let (n, base) = if front {
                (n, options.front)
            } else {
                (n.map(|x| -x), options.back)
            };
            let light = (0.25 + 0.65 * dot(n, key).max(0.0) + 0.25 * dot(n, fill).max(0.0)).min(1.0);
            let shade = base.map(|c| (c as f64 * light) as f32);
            fill_triangle(tri, samples, w, &mut depth, &mut color, shade);
        }
    }
    if options.outline {
        darken_edges(w, h, &depth, &mut color, 0.04 * w.max(h) as f64);
    }
    Ok(downsample(
        camera.width,
        camera.height,
        ss,
        &depth,
        &color,
        options.background,
    ))
}

/// The samples whose centres (i + ½, j + ½) lie in the triangle's bounding box, as
/// `(i0..i1, j0..j1)`; `None` when there are none. Subtracting ½ from a pixel coordinate is
/// exact (|x| < 2⁵²), so no covered sample is left out.
fn sample_range(tri: [Point3; 3], w: usize, h: usize) -> Option<SampleRange> {
    let [a, b, c] = tri;
    let first = |lo: f64| (lo - 0.5).ceil().max(0.0);
    let last = |hi: f64, n: usize| (hi - 0.5).floor().min(n as f64 - 1.0);
    let (i0, i1) = (first(a[0].min(b[0]).min(c[0])), last(a[0].max(b[0]).max(c[0]), w));
    let (j0, j1) = (first(a[1].min(b[1]).min(c[1])), last(a[1].max(b[1]).max(c[1]), h));
    // NaN compares false, so a non-finite corner gives no samples.
    if i0 <= i1 && j0 <= j1 {
        Some(((i0 as usize, i1 as usize + 1), (j0 as usize, j1 as usize + 1)))
    } else {
        None
    }
}

/// Half-open sample column and row ranges.
type SampleRange = ((usize, usize), (usize, usize));

/// Writes `shade` into every sample of `samples` whose centre lies in the closed triangle
/// and is nearer than what is there.
fn fill_triangle(
    tri: [Point3; 3],
    ((x0, x1), (y0, y1)): SampleRange,
    w: usize,
    depth: &mut [f64],
    color: &mut [[f32; 3]],
    shade: [f32; 3],
) {
    let [a, b, c] = tri;
    let edge = |p: Point3, q: Point3, x: f64, y: f64| (q[0] - p[0]) * (y - p[1]) - (q[1] - p[1]) * (x - p[0]);
    let area = edge(a, b, c[0], c[1]);
    if area == 0.0 || !area.is_finite() {
        return;
    }
    for j in y0..y1 {
        let y = j as f64 + 0.5;
        for i in x0..x1 {
            let x = i as f64 + 0.5;
            let (la, lb, lc) = (
                edge(b, c, x, y) / area,
                edge(c, a, x, y) / area,
                edge(a, b, x, y) / area,
            );
            if la < 0.0 || lb < 0.0 || lc < 0.0 {
                continue;
            }
            let z = la * a[2] + lb * b[2] + lc * c[2];
            let k = j * w + i;
            if z < depth[k] {
                depth[k] = z;
                color[k] = shade;
            }
        }
    }
}

/// Darkens covered samples next to background or to a sample farther by `jump`.
fn darken_edges(w: usize, h: usize, depth: &[f64], color: &mut [[f32; 3]], jump: f64) {
    let mut edge = vec![false; w * h];
    for j in 0..h {
        for i in 0..w {
            let d = depth[j * w + i];
            if d == f64::INFINITY {
                continue;
            }
            let neighbours = [
                (i.wrapping_sub(1), j),
                (i + 1, j),
                (i, j.wrapping_sub(1)),
                (i, j + 1),
            ];
            edge[j * w + i] = neighbours
                .iter()
                .any(|&(x, y)| x < w && y < h && depth[y * w + x] > d + jump);
        }
    }
    for (c, e) in color.iter_mut().zip(edge) {
        if e {
            *c = c.map(|v| v * 0.35);
        }
    }
}

/// Averages each `ss × ss` block; background where no face was drawn.
fn downsample(width: u32, height: u32, ss: usize, depth: &[f64], color: &[[f32; 3]], bg: [u8; 3]) -> Image {
    let w = width as usize * ss;
    let mut image = Image::filled(width, height, bg);
    for y in 0..height as usize {
        for x in 0..width as usize {
            let mut sum = [0f32; 3];
            for j in y * ss..(y + 1) * ss {
                for i in x * ss..(x + 1) * ss {
                    let k = j * w + i;
                    let c = if depth[k] == f64::INFINITY {
                        bg.map(f32::from)
                    } else {
                        color[k]
                    };
                    (0..3).for_each(|t| sum[t] += c[t]);
                }
            }
            let n = (ss * ss) as f32;
            image.set(
                x as u32,
                y as u32,
                sum.map(|s| (s / n).round().clamp(0.0, 255.0) as u8),
            );
        }
    }
    image
}
