//! Triangulation of a simple polygon by its diagonals alone (no interior vertex): the
//! constrained Delaunay triangulation of its vertices with its edges as constraints
//! (`spade`, whose predicates are exact), restricted to the inside.

use super::{DissectError, Polygon};
use crate::mesh::Input;
use spade::handles::FixedFaceHandle;
use spade::{ConstrainedDelaunayTriangulation, Point2 as SPoint, Triangulation};

/// The triangles (counterclockwise vertex indices of `polygon`) of a triangulation of
/// the polygon without interior vertices: n − 2 triangles.
///
/// # Errors
/// [`DissectError::Range`] for coordinates the triangulator cannot take (below 2⁻¹⁴²
/// or above 2²⁰¹ in magnitude), [`DissectError::Invalid`] should the triangulation not
/// have the polygon's edges (impossible for a simple polygon; checked, not assumed).
///
/// # Complexity
/// O(n log n) expected.
pub fn triangulate(polygon: &Polygon, name: Input) -> Result<Vec<[u32; 3]>, DissectError> {
    let pts = polygon.points();
    let n = pts.len();
    let vertices: Vec<SPoint<f64>> = pts.iter().map(|p| SPoint::new(p[0], p[1])).collect();
    let edges: Vec<[usize; 2]> = (0..n).map(|i| [i, (i + 1) % n]).collect();
    let mut conflict = None;
    let cdt = ConstrainedDelaunayTriangulation::<SPoint<f64>>::try_bulk_load_cdt(vertices, edges, |e| {
        conflict.get_or_insert(e);
    })
    .map_err(|source| DissectError::Range {
        polygon: name,
        source,
    })?;
    let invalid = |reason: String| DissectError::Invalid {
        polygon: name,
        reason,
    };
    if let Some(e) = conflict {
        return Err(invalid(format!("triangulator found crossing edges {e:?}")));
    }
    if cdt.num_vertices() != n {
        return Err(invalid("triangulator merged vertices".into()));
    }
    // Flood the inside from the left of each polygon edge, never crossing a constraint.
    let mut inside = vec![false; cdt.num_all_faces()];
    let mut stack: Vec<FixedFaceHandle<spade::handles::InnerTag>> = Vec::new();
    for i in 0..n {
        let (a, b) = (
            spade::handles::FixedVertexHandle::from_index(i),
            spade::handles::FixedVertexHandle::from_index((i + 1) % n),
        );
        let e = cdt
            .get_edge_from_neighbors(a, b)
            .ok_or_else(|| invalid(format!("edge {i} missing from the triangulation")))?;
        let f = e
            .face()
            .as_inner()
            .ok_or_else(|| invalid(format!("edge {i} has no triangle inside")))?;
        if !inside[f.fix().index()] {
            inside[f.fix().index()] = true;
            stack.push(f.fix());
        }
    }
    while let Some(f) = stack.pop() {
        for e in cdt.face(f).adjacent_edges() {
            if e.is_constraint_edge() {
                continue;
            }
            if let Some(g) = e.rev().face().as_inner() {
                if !inside[g.fix().index()] {
                    inside[g.fix().index()] = true;
                    stack.push(g.fix());
                }
            }
        }
    }
    let triangles: Vec<[u32; 3]> = cdt
        .inner_faces()
        .filter(|f| inside[f.fix().index()])
        .map(|f| f.vertices().map(|v| v.fix().index() as u32))
        .collect();
    if triangles.len() != n - 2 {
        return Err(invalid(format!(
            "{} triangles inside, expected {}",
            triangles.len(),
            n - 2
        )));
    }
    Ok(triangles)
}
