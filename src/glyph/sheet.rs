//! Glyphs as pictures and scenes: synthesis `V(w) = Σ wᵢVᵢ`, a PNG sheet of shaded glyphs
//! in a labelled grid, and a glTF scene with one node per row (thesis §6.4).

use std::path::Path;

use rayon::prelude::*;
use serde_json::json;

use super::error::GlyphError;
use crate::kernel::Point3;
use crate::mesh::io::{write_gltf_instances, GltfInstance, GltfMesh};
use crate::mesh::{ShapeSet, VertexData};
use crate::render::{self, Camera, Image, RenderOptions};

/// Writes `Σ wᵢVᵢ` over the bases of `shapes` into `out` (resized to the vertex count).
///
/// # Errors
/// [`GlyphError::Dimension`] when `weights` does not have one entry per base.
pub fn synthesize_into(shapes: &ShapeSet, weights: &[f64], out: &mut Vec<Point3>) -> Result<(), GlyphError> {
    if weights.len() != shapes.len() {
        return Err(GlyphError::Dimension {
            found: weights.len(),
            expected: shapes.len(),
        });
    }
    out.resize(shapes.vertex_count(), [0.0; 3]);
    shapes
        .blend_into(weights, out)
        .map_err(|_| GlyphError::Dimension {
            found: weights.len(),
            expected: shapes.len(),
        })
}

/// The shape `V(w) = Σ wᵢVᵢ` of the bases of `shapes` (a plain weighted sum: affine
/// combinations when the weights sum to one).
///
/// # Errors
/// As [`synthesize_into`].
pub fn synthesize(shapes: &ShapeSet, weights: &[f64]) -> Result<VertexData<Point3>, GlyphError> {
    let mut out = Vec::new();
    synthesize_into(shapes, weights, &mut out)?;
    Ok(VertexData::from_vec(out))
}

/// Layout of a glyph sheet.
#[derive(Clone, Debug, PartialEq)]
pub struct SheetOptions {
    /// How each glyph is drawn; `width` × `height` is the glyph's part of a cell.
    pub render: RenderOptions,
    /// Cells per grid row; 0 chooses `⌈√n⌉` for n glyphs.
    pub columns: usize,
    /// Font pixel size of the labels under the glyphs (8 × 8 font); 0 draws no labels.
    pub label_scale: u32,
    /// Colour of the labels.
    pub label_color: [u8; 3],
}

impl Default for SheetOptions {
    fn default() -> Self {
        SheetOptions {
            render: RenderOptions {
                width: 160,
                height: 160,
                supersample: 2,
                labels: false,
                ..RenderOptions::default()
            },
            columns: 0,
            label_scale: 1,
            label_color: [40, 40, 40],
        }
    }
}

impl SheetOptions {
    /// The number of grid columns for `n` glyphs.
    pub fn grid_columns(&self, n: usize) -> usize {
        if self.columns > 0 {
            self.columns.min(n.max(1))
        } else {
            (1..=n.max(1)).find(|c| c * c >= n).unwrap_or(1)
        }
    }

    /// Height of the label strip under each glyph, in pixels.
    pub fn label_height(&self) -> u32 {
        if self.label_scale == 0 {
            0
        } else {
            8 * self.label_scale + 4
        }
    }

    /// Size `(width, height)` of one cell: the glyph and its label strip.
    pub fn cell_size(&self) -> (u32, u32) {
        (self.render.width, self.render.height + self.label_height())
    }
}

/// Bounding box of every glyph, synthesising each once (in parallel, one buffer per task).
fn glyph_bounds(
    shapes: &ShapeSet,
    weights: &[Vec<f64>],
    labels: &[String],
) -> Result<(Point3, Point3), GlyphError> {
    let boxes: Vec<(Point3, Point3)> = weights
        .par_iter()
        .enumerate()
        .map_init(Vec::new, |buf, (i, w)| {
            synthesize_into(shapes, w, buf)?;
            render::bounds([buf.as_slice()]).map_err(|_| GlyphError::NonFiniteGlyph {
                label: labels.get(i).cloned().unwrap_or_else(|| i.to_string()),
            })
        })
        .collect::<Result<_, _>>()?;
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for (a, b) in boxes {
        for k in 0..3 {
            lo[k] = lo[k].min(a[k]);
            hi[k] = hi[k].max(b[k]);
        }
    }
    for k in 0..3 {
        if !(hi[k] - lo[k]).is_finite() {
            return Err(GlyphError::Render(render::RenderError::CoordinateRange {
                axis: k,
            }));
        }
    }
    Ok((lo, hi))
}

fn check_counts(shapes: &ShapeSet, weights: &[Vec<f64>], labels: &[String]) -> Result<(), GlyphError> {
    if weights.is_empty() {
        return Err(GlyphError::NoRows);
    }
    if labels.len() != weights.len() {
        return Err(GlyphError::Shape {
            what: format!("{} labels for {} glyphs", labels.len(), weights.len()),
        });
    }
    if let Some(w) = weights.iter().find(|w| w.len() != shapes.len()) {
        return Err(GlyphError::Dimension {
            found: w.len(),
            expected: shapes.len(),
        });
    }
    Ok(())
}

/// Draws the glyph of every weight vector in a grid, row-major in the given order, each
/// cell the glyph over its label (cut to the cell's width). One camera, fitted to the
/// union of all glyphs' boxes, draws every cell, so sizes and positions compare.
///
/// # Errors
/// [`GlyphError::NoRows`], [`GlyphError::Shape`] when labels and weights differ in
/// number, [`GlyphError::Dimension`] for a weight vector of the wrong length,
/// [`GlyphError::NonFiniteGlyph`], [`GlyphError::Render`] for bad options or a sheet
/// larger than 2³² pixels.
///
/// # Complexity
/// Two syntheses per glyph (bounds, then drawing), O(n · m · vertices), and one raster
/// pass per glyph; glyphs are drawn in parallel.
pub fn sheet(
    shapes: &ShapeSet,
    weights: &[Vec<f64>],
    labels: &[String],
    options: &SheetOptions,
) -> Result<Image, GlyphError> {
    check_counts(shapes, weights, labels)?;
    let (lo, hi) = glyph_bounds(shapes, weights, labels)?;
    let ro = &options.render;
    let camera = Camera::fit(lo, hi, ro.width, ro.height, ro.margin);
    let n = weights.len();
    let columns = options.grid_columns(n);
    let rows = n.div_ceil(columns);
    let (cw, ch) = options.cell_size();
    let too_big = || {
        GlyphError::Render(render::RenderError::BadSize {
            message: format!("{columns} × {rows} cells of {cw} × {ch} pixels"),
        })
    };
    let width = u32::try_from(columns)
        .ok()
        .and_then(|c| c.checked_mul(cw))
        .ok_or_else(too_big)?;
    let height = u32::try_from(rows)
        .ok()
        .and_then(|r| r.checked_mul(ch))
        .ok_or_else(too_big)?;
    if u64::from(width) * u64::from(height) > u64::from(u32::MAX) {
        return Err(too_big());
    }
    let topology = shapes.topology();
    let cells: Vec<Image> = weights
        .par_iter()
        .zip(labels)
        .map_init(Vec::new, |buf, (w, label)| {
            synthesize_into(shapes, w, buf)?;
            let positions = VertexData::from_vec(std::mem::take(buf));
            let drawn = render::render(topology, &positions, &camera, ro);
            *buf = positions.into_vec();
            let glyph = drawn?;
            let mut cell = Image::filled(cw, ch, ro.background);
            cell.blit(&glyph, 0, 0);
            if options.label_scale > 0 {
                let s = options.label_scale;
                // Leave a font pixel of space on each side, so neighbours' labels part.
                let fit = (cw.saturating_sub(2 * s) / (8 * s)) as usize;
                let text: String = if label.chars().count() > fit {
                    label.chars().take(fit.saturating_sub(1)).chain(['.']).collect()
                } else {
                    label.clone()
                };
                let x = cw.saturating_sub(render::label_width(&text, s)) / 2;
                render::draw_label(&mut cell, &text, x, ro.height + 2, s, options.label_color);
            }
            Ok(cell)
        })
        .collect::<Result<_, GlyphError>>()?;
    let mut image = Image::filled(width, height, ro.background);
    for (i, cell) in cells.iter().enumerate() {
        let (c, r) = ((i % columns) as u32, (i / columns) as u32);
        image.blit(cell, c * cw, r * ch);
    }
    Ok(image)
}

/// Writes [`sheet`] as a PNG, atomically.
///
/// # Errors
/// As [`sheet`] and [`Image::write_png`]; on any error the target is unchanged.
#[cfg(feature = "png")]
pub fn write_sheet(
    path: impl AsRef<Path>,
    shapes: &ShapeSet,
    weights: &[Vec<f64>],
    labels: &[String],
    options: &SheetOptions,
) -> Result<(), GlyphError> {
    sheet(shapes, weights, labels, options)?.write_png(path)?;
    Ok(())
}

/// Writes a glTF scene (`.glb` binary, otherwise `.gltf` with an embedded buffer) with
/// one node per glyph, named by its label and laid out in the grid of [`sheet`] (x to the
/// right, rows downwards along −y, spaced 1.2 × the largest side of all glyphs' box).
///
/// The bases are stored once, as one mesh with morph targets: the mesh's own positions
/// are `V₀`, target 0 is `V₀` again and target i ≥ 1 is `Vᵢ − V₀`; a node with glyph
/// weights `w` has morph weights `(Σw − 1, w₁, …, wₘ₋₁)`, so it shows exactly
/// `V₀ + (Σw − 1)V₀ + Σᵢ wᵢ(Vᵢ − V₀) = Σ wᵢVᵢ` (target 0 is needed only when the weights
/// do not sum to one). Each node keeps its glyph weights in `extras.weights`. Positions
/// and weights are stored as f32.
///
/// # Errors
/// As [`sheet`] for the counts, and [`GlyphError::Write`].
pub fn write_scene(
    path: impl AsRef<Path>,
    shapes: &ShapeSet,
    weights: &[Vec<f64>],
    labels: &[String],
    columns: usize,
) -> Result<(), GlyphError> {
    check_counts(shapes, weights, labels)?;
    let (lo, hi) = glyph_bounds(shapes, weights, labels)?;
    let side = (0..3).map(|k| hi[k] - lo[k]).fold(0.0f64, f64::max);
    let spacing = if side > 0.0 { 1.2 * side } else { 1.0 };
    let bases = shapes.geometries();
    let base = &bases[0];
    let mut targets = Vec::with_capacity(bases.len());
    targets.push(base.clone());
    for b in &bases[1..] {
        targets.push(VertexData::from_vec(
            b.values()
                .iter()
                .zip(base.values())
                .map(|(p, q)| [p[0] - q[0], p[1] - q[1], p[2] - q[2]])
                .collect(),
        ));
    }
    let names: Vec<String> = std::iter::once(format!("{} (scale)", shapes.names()[0]))
        .chain(shapes.names()[1..].iter().cloned())
        .collect();
    let name_refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let mesh = GltfMesh {
        topology: shapes.topology(),
        positions: base,
        normals: None,
        targets: &targets,
        target_names: &name_refs,
        target_normals: &[],
        animation: None,
    };
    let columns = if columns > 0 {
        columns
    } else {
        (1..=weights.len()).find(|c| c * c >= weights.len()).unwrap_or(1)
    };
    let morph: Vec<Vec<f32>> = weights
        .iter()
        .map(|w| {
            std::iter::once((w.iter().sum::<f64>() - 1.0) as f32)
                .chain(w[1..].iter().map(|&x| x as f32))
                .collect()
        })
        .collect();
    let instances: Vec<GltfInstance<'_>> = labels
        .iter()
        .zip(&morph)
        .zip(weights)
        .enumerate()
        .map(|(i, ((label, m), w))| GltfInstance {
            name: label,
            translation: [
                ((i % columns) as f64 * spacing) as f32,
                (-((i / columns) as f64) * spacing) as f32,
                0.0,
            ],
            weights: m,
            extras: Some(json!({ "weights": w })),
        })
        .collect();
    write_gltf_instances(path, &mesh, &instances)?;
    Ok(())
}
