//! The PLY reader on arbitrary bytes: it must return a typed error or a soup, never panic
//! or allocate by a header's claims. A soup that forms a valid mesh must survive a
//! write/read round trip with bit-identical positions and the same triangles.
#![no_main]

use libfuzzer_sys::fuzz_target;
use shapespace::mesh::io::{self, Format};
use shapespace::mesh::Mesh;

fuzz_target!(|data: &[u8]| {
    let Ok(soup) = io::from_bytes(Format::Ply, data) else {
        return;
    };
    let Ok(mesh) = Mesh::from_triangles(soup.positions, &soup.triangles) else {
        return;
    };
    let mut out = Vec::new();
    io::write::write_ply_to(&mut out, &mesh.topology, &mesh.positions).expect("write to memory");
    let back = io::from_bytes(Format::Ply, &out).expect("re-read what was written");
    let bits = |p: &[[f64; 3]]| p.iter().map(|q| q.map(f64::to_bits)).collect::<Vec<_>>();
    assert_eq!(bits(&back.positions), bits(mesh.positions.values()));
    assert_eq!(back.triangles, mesh.topology.triangles());
});
