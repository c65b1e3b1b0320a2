//! Summary counts of a mesh, as printed by `shapespace info` and compared with OpenMesh.
//!
//! [`MeshInfo::from_triangles`] never fails: a face list that is not a valid oriented
//! 2-manifold still gets its counts, with `manifold: false` and `None` for what only a
//! manifold defines (boundary loops, genus).
//!
//! # Isolated (unreferenced) vertices
//! OpenMesh keeps every vertex of a file, used or not, so `vertices` is the vertex count
//! given (as in the file), never the number of referenced vertices. The [`Topology`]
//! builder rejects unreferenced vertices ([`MeshError::IsolatedVertex`]), because every
//! algorithm downstream assumes each vertex has a fan of faces; such input is therefore
//! reported with `manifold: false`, and each isolated vertex counts as one component of
//! its own. (None of the meshes in `../shared/data/meshes` has unreferenced vertices.)
//!
//! [`MeshError::IsolatedVertex`]: super::MeshError::IsolatedVertex

use super::query::genus_from_counts;
use super::topology::Topology;

/// The counts of `shapespace info --json`; field names and order are the JSON keys.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct MeshInfo {
    /// Number of vertices, including any not used by a face (as OpenMesh counts them).
    pub vertices: usize,
    /// Number of distinct undirected edges (vertex pairs adjacent in some face).
    pub edges: usize,
    /// Number of faces.
    pub faces: usize,
    /// Number of boundary loops; `None` when the input is not a manifold.
    pub boundary_loops: Option<usize>,
    /// Number of connected components (faces sharing a vertex are connected; an
    /// isolated vertex is a component of its own).
    pub components: usize,
    /// Total genus (sum over components); `None` when the input is not a manifold.
    pub genus: Option<u32>,
    /// True when no edge has a face on one side only (vacuously true without faces).
    pub closed: bool,
    /// True when [`Topology::from_polygons`] accepts the face list: an oriented
    /// 2-manifold, possibly with boundary, with every vertex used.
    pub manifold: bool,
}

impl MeshInfo {
    /// The counts of a (valid) topology.
    ///
    /// # Complexity
    /// O(V + H).
    pub fn of(topo: &Topology) -> MeshInfo {
        let components = topo.component_count();
        let boundary_loops = topo.boundary_loop_count();
        MeshInfo {
            vertices: topo.vertex_count(),
            edges: topo.edge_count(),
            faces: topo.face_count(),
            boundary_loops: Some(boundary_loops),
            components,
            genus: genus_from_counts(topo.euler_characteristic(), components, boundary_loops),
            closed: boundary_loops == 0,
            manifold: true,
        }
    }

    /// The counts of `vertex_count` vertices and triangles `faces`. Never fails: if the
    /// builder accepts the input this is [`MeshInfo::of`] its topology; otherwise
    /// `manifold` is false, `boundary_loops` and `genus` are `None`, and the rest is
    /// counted directly from the face list (see [`MeshInfo::from_polygons`]).
    ///
    /// # Example
    /// ```
    /// use shapespace::mesh::MeshInfo;
    /// // Two triangles sharing only vertex 0: a bow-tie, counted but not a manifold.
    /// let i = MeshInfo::from_triangles(5, &[[0, 1, 2], [0, 3, 4]]);
    /// assert_eq!((i.vertices, i.edges, i.faces, i.components), (5, 6, 2, 1));
    /// assert_eq!((i.manifold, i.genus, i.boundary_loops), (false, None, None));
    /// ```
    pub fn from_triangles(vertex_count: usize, faces: &[[u32; 3]]) -> MeshInfo {
        let offsets: Vec<usize> = (0..=faces.len()).map(|f| 3 * f).collect();
        Self::from_polygons(vertex_count, &offsets, faces.as_flattened())
    }

    /// As [`MeshInfo::from_triangles`] for polygons (`corners[offsets[f]..offsets[f + 1]]`
    /// is face `f`, as in [`Topology::from_polygons`]).
    ///
    /// For non-manifold input: `edges` counts distinct unordered pairs of different
    /// vertices that follow each other in a face; `closed` means every such edge is used
    /// by at least two faces; components are found by union-find over faces sharing a
    /// vertex. Corner indices at or past `vertex_count` are counted as vertices of
    /// their own for edges and components but not in `vertices`. Malformed offsets are
    /// clamped to the corner list.
    ///
    /// # Complexity
    /// O(V + C log C) for C corners.
    pub fn from_polygons(vertex_count: usize, offsets: &[usize], corners: &[u32]) -> MeshInfo {
        match Topology::from_polygons(vertex_count, offsets, corners) {
            Ok(t) => Self::of(&t),
            Err(_) => Self::counted(vertex_count, offsets, corners),
        }
    }

    fn counted(vertex_count: usize, offsets: &[usize], corners: &[u32]) -> MeshInfo {
        let n = corners
            .iter()
            .map(|&c| c as usize + 1)
            .max()
            .unwrap_or(0)
            .max(vertex_count);
        let faces = offsets.len().saturating_sub(1);
        let face_corners = |f: usize| {
            let s = offsets[f].min(corners.len());
            let e = offsets[f + 1].clamp(s, corners.len());
            &corners[s..e]
        };
        let mut parent: Vec<u32> = (0..n as u32).collect();
        let mut referenced = vec![false; n];
        let mut keys: Vec<u64> = Vec::with_capacity(corners.len());
        for f in 0..faces {
            let c = face_corners(f);
            for (i, &a) in c.iter().enumerate() {
                referenced[a as usize] = true;
                let b = c[(i + 1) % c.len()];
                if a != b {
                    keys.push((u64::from(a.min(b)) << 32) | u64::from(a.max(b)));
                }
                union(&mut parent, a, c[0]);
            }
        }
        keys.sort_unstable();
        let mut edges = 0usize;
        let mut closed = true;
        let mut i = 0;
        while i < keys.len() {
            let mut j = i + 1;
            while j < keys.len() && keys[j] == keys[i] {
                j += 1;
            }
            edges += 1;
            if j - i == 1 {
                closed = false;
            }
            i = j;
        }
        let components = (0..n)
            .filter(|&v| (v < vertex_count || referenced[v]) && find(&mut parent, v as u32) == v as u32)
            .count();
        MeshInfo {
            vertices: vertex_count,
            edges,
            faces,
            boundary_loops: None,
            components,
            genus: None,
            closed,
            manifold: false,
        }
    }
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let g = parent[parent[x as usize] as usize];
        parent[x as usize] = g;
        x = g;
    }
    x
}

fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        parent[ra.max(rb) as usize] = ra.min(rb);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TETRA: [[u32; 3]; 4] = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]];

    #[test]
    fn valid_input_equals_topology_info() {
        let t = Topology::from_triangles(4, &TETRA).expect("valid");
        let a = MeshInfo::of(&t);
        assert_eq!(a, MeshInfo::from_triangles(4, &TETRA));
        assert_eq!(
            a,
            MeshInfo {
                vertices: 4,
                edges: 6,
                faces: 4,
                boundary_loops: Some(0),
                components: 1,
                genus: Some(0),
                closed: true,
                manifold: true
            }
        );
    }

    #[test]
    fn json_keys_in_order() {
        let j = serde_json::to_string(&MeshInfo::from_triangles(4, &TETRA)).expect("json");
        assert_eq!(
            j,
            r#"{"vertices":4,"edges":6,"faces":4,"boundary_loops":0,"components":1,"genus":0,"closed":true,"manifold":true}"#
        );
    }

    #[test]
    fn isolated_vertex_is_counted_and_not_manifold() {
        let i = MeshInfo::from_triangles(5, &TETRA);
        assert_eq!((i.vertices, i.edges, i.faces, i.components), (5, 6, 4, 2));
        assert!(!i.manifold && i.closed);
        assert_eq!((i.boundary_loops, i.genus), (None, None));
    }

    #[test]
    fn two_tetrahedra_sharing_a_vertex() {
        // Second tetrahedron on vertices 3, 4, 5, 6 (3 shared): an interior bow-tie.
        let mut f = TETRA.to_vec();
        f.extend(TETRA.iter().map(|t| t.map(|v| v + 3)));
        let i = MeshInfo::from_triangles(7, &f);
        assert_eq!((i.vertices, i.edges, i.faces, i.components), (7, 12, 8, 1));
        assert!(!i.manifold && i.closed);
    }

    #[test]
    fn out_of_range_and_malformed_input_do_not_panic() {
        // Vertex 7 does not exist; vertex 2 is isolated: components {0, 1, 7} and {2}.
        let i = MeshInfo::from_triangles(3, &[[0, 1, 7]]);
        assert_eq!((i.vertices, i.edges, i.faces, i.components), (3, 3, 1, 2));
        assert!(!i.closed && !i.manifold);
        let i = MeshInfo::from_polygons(3, &[0, 5, 2], &[0, 1, 2]);
        assert_eq!((i.faces, i.manifold), (2, false));
        let i = MeshInfo::from_triangles(2, &[]);
        assert_eq!(
            (i.vertices, i.edges, i.faces, i.components, i.closed),
            (2, 0, 0, 2, true)
        );
    }
}
