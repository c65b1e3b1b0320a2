//! Dropping vertices no face uses, and the map back to the file's vertex numbering.
//!
//! A file may list vertices that no face refers to (left over from editing, or written
//! on purpose as markers). A [`Mesh`](crate::mesh::Mesh) is a manifold whose every vertex
//! has a face, so such a vertex makes the builder refuse the whole file
//! ([`MeshError::IsolatedVertex`](crate::mesh::MeshError::IsolatedVertex)). Dropping them
//! keeps the surviving vertices in file order and renumbers them densely;
//! [`VertexRemap`] remembers which file vertex each mesh vertex is, so per-vertex outputs
//! can be written back in the file's numbering ([`VertexRemap::to_input_numbering`]).

use super::Soup;

/// Which file vertices a mesh kept after its unreferenced vertices were dropped.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VertexRemap {
    /// The number of vertices in the file.
    input_count: usize,
    /// For each mesh vertex, its 0-based index in the file (increasing).
    kept: Vec<u32>,
}

impl VertexRemap {
    /// The file's vertex count (kept and dropped).
    pub fn input_count(&self) -> usize {
        self.input_count
    }

    /// The file index of mesh vertex `v` (so messages and outputs can name it as the
    /// user numbered it).
    pub fn input_index(&self, v: usize) -> Option<u32> {
        self.kept.get(v).copied()
    }

    /// The number of mesh vertices (the file's vertices that were kept).
    pub fn kept_count(&self) -> usize {
        self.kept.len()
    }

    /// The file indices of the dropped vertices, increasing.
    pub fn dropped(&self) -> Vec<u32> {
        let mut out = Vec::with_capacity(self.input_count - self.kept.len());
        let mut next = 0u32;
        for &k in self
            .kept
            .iter()
            .chain(std::iter::once(&(self.input_count as u32)))
        {
            out.extend(next..k);
            next = k + 1;
        }
        out
    }

    /// Per-vertex values of the mesh laid out in the file's numbering: value `i` of the
    /// result belongs to file vertex `i`, and dropped vertices get `fill`.
    pub fn to_input_numbering<T: Clone>(&self, per_mesh_vertex: &[T], fill: T) -> Vec<T> {
        let mut out = vec![fill; self.input_count];
        for (value, &k) in per_mesh_vertex.iter().zip(&self.kept) {
            out[k as usize] = value.clone();
        }
        out
    }

    /// The mesh vertex that file vertex `i` became, or `None` if it was dropped (or is
    /// past the file's count).
    pub fn mesh_index(&self, i: u32) -> Option<usize> {
        self.kept.binary_search(&i).ok()
    }

    /// This map for a mesh that gained `extra` vertices after its own (edge splits, say):
    /// they follow the file's vertices, as file vertices `input_count()..`.
    pub fn with_appended(&self, extra: usize) -> VertexRemap {
        let start = self.input_count as u32;
        let kept = self
            .kept
            .iter()
            .copied()
            .chain((0..extra as u32).map(|k| start + k))
            .collect();
        VertexRemap {
            input_count: self.input_count + extra,
            kept,
        }
    }

    /// A mesh-numbered triangle in the file's numbering.
    pub fn triangle_to_input(&self, t: [u32; 3]) -> [u32; 3] {
        t.map(|v| self.kept[v as usize])
    }
}

impl Soup {
    /// Drops the vertices no triangle uses and renumbers the triangles, returning the map
    /// back to the file's numbering; `None` (and the soup unchanged) when every vertex is
    /// used, or when a triangle refers to a vertex the soup does not have (that error is
    /// the mesh builder's to report, in the file's numbering).
    pub fn drop_unreferenced_vertices(&mut self) -> Option<VertexRemap> {
        let n = self.positions.len();
        let mut used = vec![false; n];
        for t in &self.triangles {
            for &v in t {
                *used.get_mut(v as usize)? = true;
            }
        }
        if used.iter().all(|&u| u) {
            return None;
        }
        let mut new_index = vec![u32::MAX; n];
        let mut kept = Vec::with_capacity(n);
        for (old, _) in used.iter().enumerate().filter(|(_, &u)| u) {
            new_index[old] = kept.len() as u32;
            kept.push(old as u32);
        }
        let mut flags = used.iter();
        self.positions.retain(|_| flags.next().copied().unwrap_or(false));
        for t in &mut self.triangles {
            *t = t.map(|v| new_index[v as usize]);
        }
        Some(VertexRemap { input_count: n, kept })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mesh_index_inverts_input_index_and_appended_vertices_follow_the_file() {
        let mut soup = Soup {
            positions: vec![[0.0; 3]; 6],
            triangles: vec![[1, 2, 4], [2, 5, 4]],
        };
        let remap = soup.drop_unreferenced_vertices().expect("0 and 3 are unused");
        assert_eq!(
            [0, 1, 2, 3, 4, 5].map(|i| remap.mesh_index(i)),
            [None, Some(0), Some(1), None, Some(2), Some(3)]
        );
        assert_eq!(remap.mesh_index(6), None);
        let grown = remap.with_appended(2);
        assert_eq!(grown.input_count(), 8);
        assert_eq!(
            (0..6).map(|v| grown.input_index(v)).collect::<Vec<_>>(),
            [1, 2, 4, 5, 6, 7].map(Some)
        );
        assert_eq!(grown.dropped(), vec![0, 3]);
    }

    #[test]
    fn dropping_keeps_file_order_and_maps_back() {
        // Vertices 0 and 3 are unreferenced.
        let mut soup = Soup {
            positions: (0..5).map(|i| [f64::from(i), 0.0, 0.0]).collect(),
            triangles: vec![[1, 2, 4]],
        };
        let remap = soup.drop_unreferenced_vertices().expect("two are unused");
        assert_eq!(
            soup.positions,
            vec![[1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [4.0, 0.0, 0.0]]
        );
        assert_eq!(soup.triangles, vec![[0, 1, 2]]);
        assert_eq!(remap.dropped(), vec![0, 3]);
        assert_eq!(remap.triangle_to_input([0, 1, 2]), [1, 2, 4]);
        assert_eq!(
            remap.to_input_numbering(&['a', 'b', 'c'], '-'),
            vec!['-', 'a', 'b', '-', 'c']
        );
    }

    #[test]
    fn nothing_to_drop_or_out_of_range_leaves_the_soup_alone() {
        let mut soup = Soup {
            positions: vec![[0.0; 3]; 3],
            triangles: vec![[0, 1, 2]],
        };
        assert_eq!(soup.drop_unreferenced_vertices(), None);
        let mut bad = Soup {
            positions: vec![[0.0; 3]; 4],
            triangles: vec![[0, 1, 7]],
        };
        let before = bad.clone();
        assert_eq!(bad.drop_unreferenced_vertices(), None);
        assert_eq!(bad, before);
    }
}
