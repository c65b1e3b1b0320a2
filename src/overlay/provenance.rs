//! Where each overlay vertex lies in each input (CGAL's `OverlayTraits` case list, as
//! data): at a vertex, inside an edge at a parameter, inside a face at barycentric
//! coordinates — or, in the plane, outside that input.

use crate::kernel::{vec, Point3};
use crate::mesh::{FaceId, HalfedgeId, Topology, VertexData, VertexId};

/// The location of an overlay vertex in one input mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Location {
    /// At this vertex of the input.
    Vertex(VertexId),
    /// In the interior of the edge of `halfedge`, at parameter `t` from its origin
    /// (0) to its target (1).
    Edge {
        /// The half-edge (its origin is the `t = 0` end).
        halfedge: HalfedgeId,
        /// Parameter along it, in (0, 1) up to rounding.
        t: f64,
    },
    /// In the interior of a triangle, with barycentric coordinates for its corners in
    /// [`Topology::triangle`] order.
    Face {
        /// The triangle.
        face: FaceId,
        /// Barycentric coordinates (sum 1).
        bary: [f64; 3],
    },
    /// Not covered by this input (plane only).
    Outside,
}

impl Location {
    /// Evaluates a per-vertex geometry of the input at this location (linear
    /// interpolation on edges and faces); `None` for [`Location::Outside`].
    pub fn eval(&self, topo: &Topology, geometry: &VertexData<Point3>) -> Option<Point3> {
        Some(match *self {
            Location::Vertex(v) => geometry[v],
            Location::Edge { halfedge, t } => vec::lerp(
                geometry[topo.origin(halfedge)],
                geometry[topo.target(halfedge)],
                t,
            ),
            Location::Face { face, bary } => {
                let [a, b, c] = topo.triangle(face);
                let (pa, pb, pc) = (geometry[a], geometry[b], geometry[c]);
                [0, 1, 2].map(|i| bary[0] * pa[i] + bary[1] * pb[i] + bary[2] * pc[i])
            }
            Location::Outside => return None,
        })
    }

    /// The input vertex, if the point is one.
    pub fn vertex(&self) -> Option<VertexId> {
        match *self {
            Location::Vertex(v) => Some(v),
            _ => None,
        }
    }
}

/// Where an overlay vertex comes from: its location in input A and in input B.
///
/// The cases of a map overlay: vertex of both (`a` and `b` are `Vertex`), a vertex of
/// one inside an edge or face of the other, or a proper crossing of two edges (both
/// `Edge`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Provenance {
    /// Location in A.
    pub a: Location,
    /// Location in B.
    pub b: Location,
}

impl Provenance {
    /// True for a proper crossing of an edge of A with an edge of B.
    pub fn is_crossing(&self) -> bool {
        matches!((self.a, self.b), (Location::Edge { .. }, Location::Edge { .. }))
    }
}
