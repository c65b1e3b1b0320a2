//! Measured quality of a morph's frames: how rigid each frame is relative to V0, its area
//! and (for closed meshes) its volume.
//!
//! Rigidity distortion of a triangle is `‖J − R‖_F`, J its map from V0 to the frame (the
//! 3×3 map of [`crate::paths::triangle_map`], which also carries the normal) and R the
//! rotation of J's polar decomposition ([`super::rigidity`]): 0 exactly when the triangle
//! moved rigidly.

use rayon::prelude::*;

use super::rigidity::rigidity_distortion;
use crate::bvh::{hausdorff, BvhError, Hausdorff, TriangleBvh};
use crate::kernel::linalg::Matrix3;
use crate::kernel::{vec, Point3};
use crate::mesh::{Mesh, Topology, VertexData};
use crate::paths::triangle_frame;

/// Measures of one frame.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct FrameQuality {
    /// The frame's time.
    pub t: f64,
    /// Mean of `‖J − R‖_F` over the triangles, weighted by their area in V0 (so that the
    /// overlay's slivers count as little as they cover).
    pub rigidity_mean: f64,
    /// The median triangle's `‖J − R‖_F`.
    pub rigidity_median: f64,
    /// The 99th percentile of `‖J − R‖_F` over the triangles.
    pub rigidity_p99: f64,
    /// Largest `‖J − R‖_F` (usually a sliver of the overlay).
    pub rigidity_max: f64,
    /// Total area.
    pub area: f64,
    /// Signed volume (meaningful for closed meshes).
    pub volume: f64,
    /// Pairs of triangles that intersect (exact), when counted.
    pub self_intersections: Option<usize>,
}

/// How faithfully the common mesh carries both inputs: the Hausdorff distance between
/// V0 and A and between V1 and B (from vertices, closest points on the other surface).
/// Both should be at rounding level, since every common vertex lies on the input's
/// surface by construction.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Fidelity {
    /// V0 against A.
    pub a: Hausdorff,
    /// V1 against B.
    pub b: Hausdorff,
}

/// The [`Fidelity`] of common geometries `v0`, `v1` on `topology` to the inputs.
///
/// # Errors
/// [`BvhError`] if a hierarchy cannot be built (a non-finite coordinate).
pub fn fidelity(
    topology: &Topology,
    v0: &VertexData<Point3>,
    v1: &VertexData<Point3>,
    a: &Mesh,
    b: &Mesh,
) -> Result<Fidelity, BvhError> {
    // The four hierarchies are built, and the two distances measured, side by side (the
    // builds are mostly sequential); errors are reported in the order of a sequential run.
    let ((common0, ta), (common1, tb)) = rayon::join(
        || {
            rayon::join(
                || TriangleBvh::new(topology, v0),
                || TriangleBvh::new(&a.topology, &a.positions),
            )
        },
        || {
            rayon::join(
                || TriangleBvh::new(topology, v1),
                || TriangleBvh::new(&b.topology, &b.positions),
            )
        },
    );
    let (common0, common1, ta, tb) = (common0?, common1?, ta?, tb?);
    let (a, b) = rayon::join(|| hausdorff(&common0, &ta), || hausdorff(&common1, &tb));
    Ok(Fidelity { a: a?, b: b? })
}

/// The measures of `frame` (time `t`) against the rest geometry `v0` (for many frames of
/// one rest geometry, [`FrameMeasure`] does the per-face set-up once).
pub fn frame_quality(topology: &Topology, v0: &[Point3], frame: &[Point3], t: f64) -> FrameQuality {
    FrameMeasure::new(topology, v0).measure(frame, t)
}

/// What every frame's measures share: per face its corners, the inverse of its rest frame
/// ([`crate::paths::triangle_map`]'s, so each frame's maps are the same bits) and its rest
/// area.
pub struct FrameMeasure {
    faces: Vec<RestFace>,
}

/// One face of the rest geometry.
struct RestFace {
    corners: [u32; 3],
    /// `None` for a rest triangle whose frame has no inverse (no map).
    frame_inverse: Option<Matrix3<f64>>,
    area: f64,
}

impl FrameMeasure {
    /// The per-face data of `topology` in the rest geometry `v0`.
    pub fn new(topology: &Topology, v0: &[Point3]) -> FrameMeasure {
        let faces = topology
            .triangles()
            .par_iter()
            .with_min_len(1024)
            .map(|&corners| {
                let p = corners.map(|v| v0[v as usize]);
                RestFace {
                    corners,
                    frame_inverse: triangle_frame(p).try_inverse(),
                    area: 0.5 * vec::norm(vec::cross(vec::sub(p[1], p[0]), vec::sub(p[2], p[0]))),
                }
            })
            .collect();
        FrameMeasure { faces }
    }

    /// The measures of `frame` (time `t`).
    pub fn measure(&self, frame: &[Point3], t: f64) -> FrameQuality {
        let per_face: Vec<(f64, f64, f64)> = self
            .faces
            .par_iter()
            .with_min_len(1024)
            .map(|f| {
                let q = f.corners.map(|v| frame[v as usize]);
                let rigidity = f
                    .frame_inverse
                    .map_or(f64::NAN, |rest| rigidity_distortion(&(triangle_frame(q) * rest)));
                let e1 = vec::sub(q[1], q[0]);
                let e2 = vec::sub(q[2], q[0]);
                let area = 0.5 * vec::norm(vec::cross(e1, e2));
                let volume = vec::dot(q[0], vec::cross(q[1], q[2])) / 6.0;
                (rigidity, area, volume)
            })
            .collect();
        // Faces without area in V0 have no map; they are left out of the rigidity figures.
        let defined = |(f, x): &(&RestFace, &(f64, f64, f64))| f.area > 0.0 && x.0.is_finite();
        let rigidities = || self.faces.iter().zip(&per_face).filter(defined);
        let rest_total: f64 = rigidities().map(|(f, _)| f.area).sum();
        let weighted: f64 = rigidities().map(|(f, x)| x.0 * f.area).sum();
        let mut values: Vec<f64> = rigidities().map(|(_, x)| x.0).collect();
        // The ranks of a full sort, by selection: O(n) a rank instead of O(n log n).
        let mut rank = |q: f64| {
            if values.is_empty() {
                return 0.0;
            }
            let k = ((values.len() as f64 - 1.0) * q).round() as usize;
            *values.select_nth_unstable_by(k, f64::total_cmp).1
        };
        let (median, p99, max) = (rank(0.5), rank(0.99), rank(1.0));
        FrameQuality {
            t,
            rigidity_mean: weighted / rest_total.max(f64::MIN_POSITIVE),
            rigidity_median: median,
            rigidity_p99: p99,
            rigidity_max: max,
            area: per_face.iter().map(|x| x.1).sum(),
            volume: per_face.iter().map(|x| x.2).sum(),
            self_intersections: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra() -> (Topology, Vec<Point3>) {
        let t = Topology::from_triangles(4, &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]]).expect("valid");
        (
            t,
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        )
    }

    #[test]
    fn a_rigid_motion_has_no_distortion_and_keeps_area_and_volume() {
        let (t, p) = tetra();
        let r = nalgebra::Rotation3::from_euler_angles(0.3, 1.2, -0.4);
        let q: Vec<Point3> = p
            .iter()
            .map(|x| vec::add((r * nalgebra::Vector3::from(*x)).into(), [5.0, -2.0, 1.0]))
            .collect();
        let fq = frame_quality(&t, &p, &q, 1.0);
        assert!(fq.rigidity_max < 1e-14, "{fq:?}");
        // Closed forms: area 3/2 + √3/2, volume 1/6.
        assert!((fq.area - (1.5 + 3f64.sqrt() / 2.0)).abs() < 1e-14);
        assert!((fq.volume - 1.0 / 6.0).abs() < 1e-14);
    }

    #[test]
    fn a_uniform_scaling_by_two_has_distortion_of_the_closed_form() {
        // J = 2I on every face (the fourth point scales by √2 · √2 = 2 as well): ‖2I − I‖ = √3.
        let (t, p) = tetra();
        let q: Vec<Point3> = p.iter().map(|x| vec::scale(*x, 2.0)).collect();
        let fq = frame_quality(&t, &p, &q, 0.5);
        assert!((fq.rigidity_mean - 3f64.sqrt()).abs() < 1e-13, "{fq:?}");
        assert!((fq.volume - 8.0 / 6.0).abs() < 1e-14);
    }
}
