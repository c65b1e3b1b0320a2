//! Distortion of a planar or spherical embedding against the mesh's own geometry.
//!
//! Per face `f`, with `A_f` its 3-D area and `A'_f` its area in the embedding (planar area,
//! or the spherical triangle's area for directions on the sphere):
//!
//! - **area distortion** `r_f = (A'_f / ΣA') / (A_f / ΣA)`: the face's share of the domain
//!   over its share of the surface (1 = area preserving; the normalisation makes the
//!   measure independent of the domain's size). Its area-weighted mean is 1 by
//!   construction, so its plain mean says little; **`|ln r_f|`** (0 = area preserving,
//!   `e^x` = off by that factor either way, capped at [`LOG_CAP`] for faces that rounding
//!   made flat) is the symmetric measure whose mean is a distortion: [`Distortion::area_log`];
//! - **angle distortion** `K_f = σ₁ / σ₂ ≥ 1`, the ratio of the singular values of the
//!   affine map from the 3-D triangle to its image (the quasi-conformal dilatation:
//!   1 = conformal, i.e. all three angles kept). For the sphere the image is the flat
//!   triangle of the unit directions (the chordal triangle); `K_f = ∞` for an image that
//!   is degenerate or reversed;
//! - **L² stretch** (Sander, Snyder, Gortler and Hoppe 2001), of the inverse map from the
//!   domain back to the surface, whose singular values are `1/σ₂ ≥ 1/σ₁`: per face
//!   `L²(f)² = (σ₁⁻² + σ₂⁻²)/2`, over the mesh `√(Σ A_f L²(f)² / Σ A_f)`, times
//!   `√(Σ A'_f / Σ A_f)` (with `A'_f = σ₁σ₂ A_f`, the image triangle's area) so that it does
//!   not depend on the domain's size: 1 exactly for an isometry up to one scale, larger
//!   otherwise, ∞ with a reversed or degenerate image: [`Distortion::stretch`].
//!
//! Faces of zero 3-D area have no defined distortion; they are skipped in the summaries
//! and counted. These are measurements (floating point), never decisions.

use crate::kernel::vec::{cross, dot, norm, normalize, sub};
use crate::kernel::{Point2, Point3};
use crate::mesh::{FaceData, Mesh, VertexData};

/// `{min, mean, max}` of one measure over the faces.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Summary {
    /// Smallest value.
    pub min: f64,
    /// Arithmetic mean over the counted faces.
    pub mean: f64,
    /// Largest value.
    pub max: f64,
}

impl Summary {
    /// The summary of `values` (NaN-free); `{NaN, NaN, NaN}` when empty.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Summary {
        let (mut min, mut max, mut sum, mut n) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0usize);
        for x in values {
            min = min.min(x);
            max = max.max(x);
            sum += x;
            n += 1;
        }
        if n == 0 {
            return Summary {
                min: f64::NAN,
                mean: f64::NAN,
                max: f64::NAN,
            };
        }
        Summary {
            min,
            mean: sum / n as f64,
            max,
        }
    }
}

/// Cap of `|ln r_f|`: a face whose image has (numerically) zero area counts as shrunk by
/// `e^40 ≈ 2·10^17`, not infinitely.
pub const LOG_CAP: f64 = 40.0;

/// `|ln r|`, capped at [`LOG_CAP`].
pub fn log_ratio(r: f64) -> f64 {
    if r > 0.0 {
        r.ln().abs().min(LOG_CAP)
    } else {
        LOG_CAP
    }
}

/// Per-face distortion and its summaries.
#[derive(Clone, Debug, PartialEq)]
pub struct Distortion {
    /// Area distortion `r_f` (NaN for a face of zero 3-D area).
    pub area: FaceData<f64>,
    /// Angle distortion `K_f` (NaN for a face of zero 3-D area).
    pub angle: FaceData<f64>,
    /// Summary of `area` over the faces with positive 3-D area.
    pub area_summary: Summary,
    /// Summary of `|ln r_f|` ([`log_ratio`]) over the same faces: the symmetric area
    /// distortion (0 = area preserving); its mean is the number to compare embeddings by.
    pub area_log: Summary,
    /// Summary of `angle` over the same faces.
    pub angle_summary: Summary,
    /// Root mean square of `ln r_f` over the same faces (each capped at [`LOG_CAP`]):
    /// 0 = area preserving.
    pub area_log_rms: f64,
    /// The normalized L² stretch (see the module doc): 1 = isometric up to scale.
    pub stretch: f64,
    /// Faces of zero 3-D area, left out of the summaries.
    pub degenerate_faces: usize,
}

/// Distortion of a planar embedding `uv` of `mesh` (triangles; first three corners of a
/// polygon).
///
/// # Complexity
/// O(F).
pub fn disk_distortion(mesh: &Mesh, uv: &VertexData<Point2>) -> Distortion {
    let lift = |p: Point2| [p[0], p[1], 0.0];
    measure(mesh, |a, b, c| {
        let (pa, pb, pc) = (lift(uv[a]), lift(uv[b]), lift(uv[c]));
        let signed = 0.5 * ((pb[0] - pa[0]) * (pc[1] - pa[1]) - (pb[1] - pa[1]) * (pc[0] - pa[0]));
        (signed, [pa, pb, pc])
    })
}

/// Distortion of a spherical embedding `dirs` (any non-zero lengths; normalised here).
///
/// # Complexity
/// O(F).
pub fn sphere_distortion(mesh: &Mesh, dirs: &VertexData<Point3>) -> Distortion {
    measure(mesh, |a, b, c| {
        let (pa, pb, pc) = (normalize(dirs[a]), normalize(dirs[b]), normalize(dirs[c]));
        // Van Oosterom–Strackee: tan(E/2) = det / (1 + a·b + b·c + c·a).
        let det = dot(pa, cross(pb, pc));
        let den = 1.0 + dot(pa, pb) + dot(pb, pc) + dot(pc, pa);
        (2.0 * det.atan2(den), [pa, pb, pc])
    })
}

/// Shared loop: `image(a, b, c)` gives the signed image area and the image triangle in
/// space (for the angle measure).
fn measure(
    mesh: &Mesh,
    image: impl Fn(crate::mesh::VertexId, crate::mesh::VertexId, crate::mesh::VertexId) -> (f64, [Point3; 3]),
) -> Distortion {
    let topo = &mesh.topology;
    let nf = topo.face_count();
    let mut a3 = Vec::with_capacity(nf);
    let mut a2 = Vec::with_capacity(nf);
    let mut k = Vec::with_capacity(nf);
    let (mut stretch_sum, mut image_sum) = (0.0, 0.0);
    for f in topo.faces() {
        let [a, b, c] = topo.triangle(f);
        let src = [mesh.positions[a], mesh.positions[b], mesh.positions[c]];
        let area3 = 0.5 * norm(cross(sub(src[1], src[0]), sub(src[2], src[0])));
        let (area2, dst) = image(a, b, c);
        a3.push(area3);
        a2.push(area2);
        let sigma = if area3 > 0.0 && area2 > 0.0 {
            singular_values(src, dst)
        } else {
            None
        };
        k.push(sigma.map_or(f64::INFINITY, |(s1, s2)| s1 / s2));
        // Stretch sums: Σ A (σ₁⁻² + σ₂⁻²)/2 and Σ A σ₁σ₂ (∞ for a reversed image).
        match sigma {
            Some((s1, s2)) => {
                stretch_sum += area3 * 0.5 * (s1.powi(-2) + s2.powi(-2));
                image_sum += area3 * s1 * s2;
            }
            None if area3 > 0.0 => stretch_sum = f64::INFINITY,
            None => {}
        }
    }
    let total3: f64 = a3.iter().sum();
    let total2: f64 = a2.iter().map(|x| x.max(0.0)).sum();
    let mut degenerate_faces = 0;
    let mut area = Vec::with_capacity(nf);
    for f in 0..nf {
        if a3[f] > 0.0 {
            area.push((a2[f].max(0.0) / total2) / (a3[f] / total3));
        } else {
            degenerate_faces += 1;
            area.push(f64::NAN);
            k[f] = f64::NAN;
        }
    }
    let area_summary = Summary::of(area.iter().copied().filter(|x| !x.is_nan()));
    let area_log = Summary::of(area.iter().copied().filter(|x| !x.is_nan()).map(log_ratio));
    let angle_summary = Summary::of(k.iter().copied().filter(|x| !x.is_nan()));
    let (square_sum, counted) = area
        .iter()
        .filter(|x| !x.is_nan())
        .fold((0.0, 0usize), |(s, n), &r| (s + log_ratio(r).powi(2), n + 1));
    let area_log_rms = if counted > 0 {
        (square_sum / counted as f64).sqrt()
    } else {
        f64::NAN
    };
    let stretch = if total3 > 0.0 {
        (stretch_sum / total3).sqrt() * (image_sum / total3).sqrt()
    } else {
        f64::NAN
    };
    Distortion {
        area: FaceData::from_vec(area),
        angle: FaceData::from_vec(k),
        area_summary,
        area_log,
        angle_summary,
        area_log_rms,
        stretch,
        degenerate_faces,
    }
}

/// The singular values `σ₁ ≥ σ₂ > 0` of the linear map taking triangle `src` to triangle
/// `dst` (both in space, each expressed in an orthonormal frame of its own plane); `None`
/// when either is degenerate or the map reverses orientation.
fn singular_values(src: [Point3; 3], dst: [Point3; 3]) -> Option<(f64, f64)> {
    let frame = |t: [Point3; 3]| -> Option<[[f64; 2]; 2]> {
        let e1 = sub(t[1], t[0]);
        let e2 = sub(t[2], t[0]);
        let x = normalize(e1);
        let n = cross(e1, e2);
        let y = normalize(cross(n, e1));
        if norm(x) == 0.0 || norm(y) == 0.0 {
            return None;
        }
        // Columns: the two edge vectors in the (x, y) frame.
        Some([[dot(e1, x), dot(e2, x)], [dot(e1, y), dot(e2, y)]])
    };
    let (p, q) = (frame(src)?, frame(dst)?);
    // J = Q P⁻¹.
    let det_p = p[0][0] * p[1][1] - p[0][1] * p[1][0];
    let inv = [
        [p[1][1] / det_p, -p[0][1] / det_p],
        [-p[1][0] / det_p, p[0][0] / det_p],
    ];
    let j = |r: usize, c: usize| q[r][0] * inv[0][c] + q[r][1] * inv[1][c];
    let (a, b, c, d) = (j(0, 0), j(0, 1), j(1, 0), j(1, 1));
    let s_plus = ((a + d).powi(2) + (c - b).powi(2)).sqrt();
    let s_minus = ((a - d).powi(2) + (b + c).powi(2)).sqrt();
    let (s1, s2) = ((s_plus + s_minus) / 2.0, (s_plus - s_minus) / 2.0);
    (s2 > 0.0 && s1.is_finite()).then_some((s1, s2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn similarity_has_no_distortion_and_a_stretch_has_its_ratio() {
        let mesh = Mesh::from_triangles(
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]],
            &[[0, 1, 2], [1, 3, 2]],
        )
        .expect("valid");
        // Rotate by 30° and scale by 3: conformal and area-preserving after normalisation.
        let (c, s) = (3.0 * 30f64.to_radians().cos(), 3.0 * 30f64.to_radians().sin());
        let uv = mesh.positions.map(|p| [c * p[0] - s * p[1], s * p[0] + c * p[1]]);
        let d = disk_distortion(&mesh, &uv);
        assert!((d.angle_summary.max - 1.0).abs() < 1e-12);
        assert!((d.area_summary.min - 1.0).abs() < 1e-12 && (d.area_summary.max - 1.0).abs() < 1e-12);
        // Stretch x by 2: dilatation 2 on both faces.
        let uv = mesh.positions.map(|p| [2.0 * p[0], p[1]]);
        let d = disk_distortion(&mesh, &uv);
        assert!((d.angle_summary.min - 2.0).abs() < 1e-12 && (d.angle_summary.max - 2.0).abs() < 1e-12);
    }

    /// Closed forms: a similarity has stretch 1 and log area ratio 0; the affine map
    /// diag(2, 1) has σ = (2, 1) on every face, so angle 2, log area ratio 0 (all areas
    /// double) and normalized stretch √(2 · (1/4 + 1)/2) = √1.25.
    #[test]
    fn stretch_and_log_area_of_a_similarity_and_of_an_affine_map() {
        let mesh = Mesh::from_triangles(
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.3, 1.0, 0.0], [1.4, 0.9, 0.0]],
            &[[0, 1, 2], [1, 3, 2]],
        )
        .expect("valid");
        let (c, s) = (0.7 * 1.1f64.cos(), 0.7 * 1.1f64.sin());
        let uv = mesh
            .positions
            .map(|p| [c * p[0] - s * p[1] + 5.0, s * p[0] + c * p[1]]);
        let d = disk_distortion(&mesh, &uv);
        assert!((d.stretch - 1.0).abs() < 1e-12, "{}", d.stretch);
        assert!(d.area_log_rms < 1e-12 && d.area_log.max < 1e-12);
        let uv = mesh.positions.map(|p| [2.0 * p[0], p[1]]);
        let d = disk_distortion(&mesh, &uv);
        assert!((d.stretch - 1.25f64.sqrt()).abs() < 1e-12, "{}", d.stretch);
        assert!(d.area_log_rms < 1e-12);
        assert!((d.angle_summary.mean - 2.0).abs() < 1e-12);
    }

    /// A map that is the identity on one triangle of the unit square and moves the other's
    /// corner (1, 0) to (2, 0): J = [[2, −1], [0, 1]] there, JᵀJ has eigenvalues 3 ± √5, so
    /// σ₁/σ₂ = (3 + √5)/2 and σ₁⁻² + σ₂⁻² = 6/4. Areas 1/2 → 1 and 1/2 → 1/2 give ratios
    /// 4/3 and 2/3; stretch √((0.75 + 1)/2) · √(1.5 / 1).
    #[test]
    fn distortion_of_a_piecewise_linear_map_matches_its_closed_form() {
        let mesh = Mesh::from_triangles(
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
            &[[0, 1, 2], [0, 2, 3]],
        )
        .expect("valid");
        let uv = VertexData::from_vec(vec![[0.0, 0.0], [2.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        let d = disk_distortion(&mesh, &uv);
        let (l1, l2) = ((4.0f64 / 3.0).ln(), (2.0f64 / 3.0).ln());
        assert!((d.area_log.max - l2.abs()).abs() < 1e-12);
        assert!((d.area_log_rms - ((l1 * l1 + l2 * l2) / 2.0).sqrt()).abs() < 1e-12);
        let golden2 = (3.0 + 5f64.sqrt()) / 2.0;
        assert!((d.angle_summary.mean - (golden2 + 1.0) / 2.0).abs() < 1e-12);
        assert!(
            (d.stretch - (0.875f64 * 1.5).sqrt()).abs() < 1e-12,
            "{}",
            d.stretch
        );
    }

    #[test]
    fn octant_has_an_eighth_of_the_sphere() {
        let mesh = Mesh::from_triangles(
            vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            &[[0, 1, 2]],
        )
        .expect("valid");
        let d = sphere_distortion(&mesh, &mesh.positions);
        assert!((d.area_summary.mean - 1.0).abs() < 1e-12);
        assert!(
            (d.angle_summary.mean - 1.0).abs() < 1e-12,
            "equilateral to equilateral"
        );
    }
}
