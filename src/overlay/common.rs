//! The common mesh: the overlay's faces inside both inputs, triangulated, with one
//! topology and two geometries (thesis §3.1, §3.6).

use super::error::{OverlayError, Subdivision};
use super::provenance::Provenance;
use super::Overlay;
use crate::kernel::Point3;
use crate::mesh::{FaceId, HalfedgeId, Topology, VertexData, VertexId};

/// One triangle topology K on which both inputs' geometries live.
#[derive(Clone, Debug)]
pub struct CommonMesh {
    /// Triangles (every face of the overlay inside both inputs, fan-triangulated: such
    /// faces are convex, with no straight corner, so no triangle is degenerate).
    pub topology: Topology,
    /// Where each vertex lies in A and in B.
    pub provenance: VertexData<Provenance>,
    /// Positions in the common domain (plane z = 0 or unit sphere).
    pub domain_positions: VertexData<Point3>,
    /// The overlay vertex each vertex comes from.
    pub overlay_vertex: VertexData<VertexId>,
}

impl Overlay {
    /// Triangulates the faces that lie inside both inputs.
    ///
    /// Where the common part is pinched at a vertex (two planar inputs whose common
    /// region touches itself at one point), that vertex appears once per fan of common
    /// faces around it, so the result is always a manifold triangle mesh; the copies
    /// share the overlay vertex (see `overlay_vertex`) and its provenance.
    ///
    /// # Errors
    /// [`OverlayError::NothingInCommon`] if no face lies inside both inputs.
    pub fn common_mesh(&self) -> Result<CommonMesh, OverlayError> {
        let t = &self.topology;
        let common = |f: FaceId| f.is_some() && self.face_a[f].is_some() && self.face_b[f].is_some();
        // One common vertex per fan: per outgoing half-edge of a common face, the id of
        // its origin's copy. Fans are runs of common faces in the rotation about a vertex.
        let mut corner = vec![u32::MAX; t.halfedge_count()];
        let mut back = Vec::new();
        let mut ring: Vec<HalfedgeId> = Vec::new();
        for v in t.vertices() {
            ring.clear();
            ring.extend(t.outgoing(v));
            let n = ring.len();
            // Start after a non-common face, if there is one (else one fan all round).
            let s = (0..n).find(|&i| !common(t.face(ring[i]))).map_or(0, |i| i + 1);
            let mut open = false;
            for k in 0..n {
                let h = ring[(s + k) % n];
                if common(t.face(h)) {
                    if !open {
                        back.push(v);
                        open = true;
                    }
                    corner[h.index()] = back.len() as u32 - 1;
                } else {
                    open = false;
                }
            }
        }
        let mut triangles = Vec::new();
        let mut corners = Vec::new();
        for f in t.faces().filter(|&f| common(f)) {
            corners.clear();
            corners.extend(t.face_halfedges(f).map(|h| corner[h.index()]));
            for i in 1..corners.len() - 1 {
                triangles.push([corners[0], corners[i], corners[i + 1]]);
            }
        }
        if triangles.is_empty() {
            return Err(OverlayError::NothingInCommon);
        }
        let topology = Topology::from_triangles(back.len(), &triangles)
            .map_err(|e| OverlayError::NonManifoldResult(Subdivision::CommonMesh(e)))?;
        Ok(CommonMesh {
            topology,
            provenance: back.iter().map(|&v| self.provenance[v]).collect(),
            domain_positions: back.iter().map(|&v| self.positions[v]).collect(),
            overlay_vertex: VertexData::from_vec(back),
        })
    }
}

impl CommonMesh {
    /// Geometry V0: A's per-vertex geometry (e.g. its 3-D positions) carried to every
    /// common vertex through its location in A.
    pub fn geometry_a(&self, a: &Topology, geometry: &VertexData<Point3>) -> VertexData<Point3> {
        self.provenance
            .map(|p| p.a.eval(a, geometry).unwrap_or([f64::NAN; 3]))
    }

    /// Geometry V1: B's per-vertex geometry carried through the locations in B.
    pub fn geometry_b(&self, b: &Topology, geometry: &VertexData<Point3>) -> VertexData<Point3> {
        self.provenance
            .map(|p| p.b.eval(b, geometry).unwrap_or([f64::NAN; 3]))
    }
}
