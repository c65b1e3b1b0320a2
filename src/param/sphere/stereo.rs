//! `stereo`: cut out one vertex star, embed the disk by Tutte's method, map it back by
//! inverse stereographic projection (or the gnomonic map when that is not an embedding).

use super::{require_sphere, verify, SphereError, SphereMap, GNOMONIC_SCALE};
use crate::embed::{check_sphere, flipped_faces_sphere};
use crate::kernel::{Point2, Point3};
use crate::mesh::{MeshError, Topology, VertexData, VertexId};
use crate::param::disk::{boundary_loop, circle_positions, tutte_disk, Spacing};
use crate::param::ParamError;

/// Cut, Tutte disk, inverse stereographic map (gnomonic if that is not an embedding).
///
/// # Errors
/// As [`embed_sphere`](super::embed_sphere).
pub fn stereo(
    topology: &Topology,
    pole: Option<VertexId>,
) -> Result<(VertexData<Point3>, SphereMap), SphereError> {
    require_sphere(topology)?;
    let pole = match pole {
        Some(p) if p.index() < topology.vertex_count() => p,
        Some(p) => {
            return Err(SphereError::Mesh(MeshError::VertexOutOfRange {
                vertex: p,
                vertex_count: topology.vertex_count(),
            }))
        }
        None => topology
            .vertices()
            .max_by_key(|&v| (topology.degree(v), std::cmp::Reverse(v.0)))
            .unwrap_or(VertexId(0)),
    };
    let (disk, remap) = topology.remove_vertex_star(pole)?;
    let boundary = boundary_loop(&disk).ok_or(ParamError::DegenerateBoundary)?;
    // Uniform spacing needs no positions; pass an empty geometry of the right length.
    let no_positions = VertexData::filled(disk.vertex_count(), [0.0; 3]);
    let circle = circle_positions(&boundary, &no_positions, Spacing::Uniform)?;
    let mut fixed: VertexData<Option<Point2>> = VertexData::filled(disk.vertex_count(), None);
    for (&v, &p) in boundary.iter().zip(&circle) {
        fixed[v] = Some(p);
    }
    let uv = tutte_disk(&disk, &fixed)?;
    let place = |f: &dyn Fn(Point2) -> Point3| -> VertexData<Point3> {
        topology
            .vertices()
            .map(|v| match remap.to_new(v) {
                Some(w) if v != pole => f(uv[w]),
                _ => [0.0, 0.0, -1.0],
            })
            .collect()
    };
    // Inverse stereographic projection from the south pole, counterclockwise seen from
    // outside. The disk is first scaled by k = 1 / (median radius) so that half of the
    // vertices land in each hemisphere: a Möbius normalisation (scaling is conformal) that
    // keeps the pole's star from covering a whole hemisphere.
    let mut radii: Vec<f64> = uv
        .values()
        .iter()
        .map(|p| (p[0] * p[0] + p[1] * p[1]).sqrt())
        .collect();
    let mid = radii.len() / 2;
    let median = if radii.is_empty() {
        1.0
    } else {
        *radii.select_nth_unstable_by(mid, f64::total_cmp).1
    };
    let k = if median > 1e-150 && median < 1.0 {
        1.0 / median
    } else {
        1.0
    };
    // Stereographic images of straight edges are circular arcs, so a scale can fail the
    // exact check; try a few before giving up on the stereographic map.
    let mut defects = 0;
    for scale in [k, 2.0 * k, 0.5 * k, 1.0] {
        let stereographic = place(&|[u, v]: Point2| {
            let (u, v) = (scale * u, scale * v);
            let r2 = u * u + v * v;
            let d = 1.0 + r2;
            [2.0 * u / d, 2.0 * v / d, (1.0 - r2) / d]
        });
        if check_sphere(topology, &stereographic).is_ok() {
            return Ok((stereographic, SphereMap::Stereographic { pole, scale }));
        }
        if scale == k {
            defects = flipped_faces_sphere(topology, &stereographic).len();
        }
    }
    // Gnomonic: a power of two near 2k (exact scaling), at least GNOMONIC_SCALE, so that
    // the median radius lands about 63° from the north pole.
    let e = ((2.0 * k).log2().round() as i32).clamp(GNOMONIC_SCALE.log2() as i32, 60);
    let s = 2f64.powi(e);
    let gnomonic = place(&|[u, v]: Point2| [s * u, s * v, 1.0]);
    verify(topology, &gnomonic, "gnomonic")?;
    Ok((
        gnomonic,
        SphereMap::Gnomonic {
            pole,
            scale: s,
            stereographic_defects: defects,
        },
    ))
}
