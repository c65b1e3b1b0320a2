//! Sampling a base at the vertices of a refinement: locate every refined vertex in the
//! base's sphere embedding, then map it to 3-D by its barycentric coordinates in the face
//! found (thesis §3.7).
//!
//! Locations run level by level: a vertex of level 0 walks from the previous one's face,
//! a vertex of level k + 1 from its first parent's face (one edge of level k away, so
//! walks get shorter as levels get finer). Within a level the queries are independent and
//! run in parallel. The barycentric coordinates are the overlay's sphere constructions
//! ([`overlay::Sphere`](crate::overlay::Sphere)): central (gnomonic) coordinates, with
//! fallbacks that stay right for faces too small for the triple products. A vertex located
//! *at* a base vertex takes that vertex's position bit for bit; one on an edge is
//! interpolated along the edge alone.

use rayon::prelude::*;

use super::error::RemeshError;
use super::locate::{Located, Locator, Position, WalkStats};
use super::refinement::Refinement;
use crate::kernel::{vec, Point3};
use crate::mesh::{FaceId, Topology, VertexData, VertexId};
use crate::overlay::{Domain, Sphere};

/// Locates every vertex of `refinement` in the embedding of `locator`.
///
/// # Errors
/// As [`Locator::locate`] ([`RemeshError::Uncovered`] only for directions that are not
/// an embedding).
///
/// # Complexity
/// O(V) walks of expected length O(1) at fine levels (a few faces per level-0 vertex more).
pub fn locate_refinement(
    refinement: &Refinement,
    locator: &Locator<'_>,
) -> Result<(VertexData<Located>, WalkStats), RemeshError> {
    let positions = refinement.positions();
    let mut stats = WalkStats::default();
    let mut located: Vec<Located> = Vec::with_capacity(positions.len());
    let mut hint = FaceId(0);
    for v in refinement.new_at(0).unwrap_or(0..0) {
        let l = locator
            .locate_counted(positions.values()[v], hint, &mut stats)
            .map_err(|e| with_vertex(e, v))?;
        hint = l.face;
        located.push(l);
    }
    for k in 1..=refinement.depth() {
        let Some(range) = refinement.new_at(k) else { break };
        let done = &located;
        let level: Vec<(Located, WalkStats)> = range
            .into_par_iter()
            .map(|v| {
                let mut s = WalkStats::default();
                let [p, _] = refinement.parents(VertexId(v as u32));
                let l = locator
                    .locate_counted(positions.values()[v], done[p.index()].face, &mut s)
                    .map_err(|e| with_vertex(e, v))?;
                Ok((l, s))
            })
            .collect::<Result<_, RemeshError>>()?;
        for (l, s) in level {
            stats.add(&s);
            located.push(l);
        }
    }
    Ok((VertexData::from_vec(located), stats))
}

fn with_vertex(e: RemeshError, v: usize) -> RemeshError {
    match e {
        RemeshError::BadDirection { source, .. } => RemeshError::BadDirection {
            vertex: v as u32,
            source,
        },
        e => e,
    }
}

/// The 3-D point of base geometry `positions` at direction `q`, located at `l` in the
/// embedding `dirs` of `topology`.
pub fn interpolate(
    topology: &Topology,
    dirs: &[Point3],
    positions: &[Point3],
    q: Point3,
    l: &Located,
) -> Point3 {
    match l.position {
        Position::Vertex(v) => positions[v.index()],
        Position::Edge(h) => {
            let (a, b) = (topology.origin(h).index(), topology.target(h).index());
            let t = Sphere::parameter(dirs[a], dirs[b], q);
            vec::lerp(positions[a], positions[b], t)
        }
        Position::Face(f) => {
            let [a, b, c] = topology.triangle(f).map(|v| v.index());
            let w = Sphere::barycentric(dirs[a], dirs[b], dirs[c], q);
            let mut p = vec::scale(positions[a], w[0]);
            p = vec::add(p, vec::scale(positions[b], w[1]));
            vec::add(p, vec::scale(positions[c], w[2]))
        }
    }
}

/// The base (`base_topology` embedded by `base_directions`, with 3-D geometry
/// `base_positions`) sampled at the vertices of `refinement`: one position per refined
/// vertex, on the base's surface.
///
/// The directions must be a sphere embedding of the base; this is checked exactly
/// (`embed::check_sphere`) first.
///
/// # Errors
/// [`RemeshError::BadInput`] for count mismatches or a non-triangle / open base,
/// [`RemeshError::BadDirection`], [`RemeshError::NotAnEmbedding`].
///
/// # Complexity
/// O(F) for the check, then as [`locate_refinement`].
pub fn sample(
    refinement: &Refinement,
    base_topology: &Topology,
    base_directions: &VertexData<Point3>,
    base_positions: &VertexData<Point3>,
) -> Result<VertexData<Point3>, RemeshError> {
    let locator = Locator::new(base_topology, base_directions)?;
    crate::embed::check_sphere(base_topology, base_directions).map_err(RemeshError::NotAnEmbedding)?;
    sample_with(refinement, &locator, base_positions).map(|(p, _)| p)
}

/// [`sample`] over a locator whose directions are known to be an embedding (no check),
/// with the walk's counts.
///
/// # Errors
/// [`RemeshError::BadInput`] when `base_positions` does not fit; as
/// [`locate_refinement`].
pub fn sample_with(
    refinement: &Refinement,
    locator: &Locator<'_>,
    base_positions: &VertexData<Point3>,
) -> Result<(VertexData<Point3>, WalkStats), RemeshError> {
    let topology = locator.topology();
    if base_positions.len() != topology.vertex_count() {
        return Err(RemeshError::BadInput(format!(
            "{} positions for a base of {} vertices",
            base_positions.len(),
            topology.vertex_count()
        )));
    }
    let (located, stats) = locate_refinement(refinement, locator)?;
    let dirs = locator.directions();
    let q = refinement.positions().values();
    let out: Vec<Point3> = located
        .values()
        .par_iter()
        .zip(q.par_iter())
        .map(|(l, &q)| interpolate(topology, dirs, base_positions.values(), q, l))
        .collect();
    Ok((VertexData::from_vec(out), stats))
}
