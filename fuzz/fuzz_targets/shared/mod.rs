//! Pieces the overlay fuzz targets share.

use shapespace::mesh::Mesh;

/// Rust source that rebuilds `m` exactly (`{:?}` prints every f64 round-trip), so that a
/// crashing input can be pasted into a regression test.
pub fn constructor(m: &Mesh) -> String {
    let pos: Vec<String> = m
        .positions
        .values()
        .iter()
        .map(|p| format!("[{:?}, {:?}, {:?}]", p[0], p[1], p[2]))
        .collect();
    let tris: Vec<String> = m
        .topology
        .triangles()
        .iter()
        .map(|t| format!("[{}, {}, {}]", t[0], t[1], t[2]))
        .collect();
    format!(
        "Mesh::from_triangles(vec![{}], &[{}]).unwrap()",
        pos.join(", "),
        tris.join(", ")
    )
}
