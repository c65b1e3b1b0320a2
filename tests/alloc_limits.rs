//! Counts claimed by a caller or a file header never size an allocation by themselves:
//! under an allocator that refuses every block over 256 MiB (a refusal aborts the test
//! process), absurd counts give typed errors. The `.ssp` case was found by
//! `fuzz/campaign.sh` (`space_decode`, out of memory: a TOPO section claiming about 1.1
//! billion vertices for a handful of faces made the topology builder allocate 4.4 GB).

use std::alloc::{GlobalAlloc, Layout, System};

use shapespace::mesh::{MeshError, ShapeSet, Topology, VertexId};
use shapespace::space::file::FileError;
use shapespace::space::{Origin, Space};
use shapespace::VertexData;

const CAP: usize = 256 << 20;

struct Capped;

// SAFETY: forwards to `System` unchanged, except that requests over CAP get a null
// pointer, which `GlobalAlloc` allows (the caller then reports the failure).
unsafe impl GlobalAlloc for Capped {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if layout.size() > CAP {
            return std::ptr::null_mut();
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if layout.size() > CAP {
            return std::ptr::null_mut();
        }
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size > CAP {
            return std::ptr::null_mut();
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Capped = Capped;

#[test]
fn a_vertex_count_far_beyond_the_corners_is_an_isolated_vertex() {
    // Vertex 3 is the smallest that no corner uses, as the full check would report.
    assert!(matches!(
        Topology::from_triangles(u32::MAX as usize - 2, &[[0, 1, 2], [0, 2, 4]]),
        Err(MeshError::IsolatedVertex { vertex: VertexId(3) })
    ));
    assert!(matches!(
        Topology::from_triangles(4_000_000_000, &[[0, 1, 2]]),
        Err(MeshError::IsolatedVertex { vertex: VertexId(3) })
    ));
}

/// The `.ssp` of a tetrahedron space with TOPO's vertex count replaced by `vertices`, its
/// section and file checksums made valid again (layout: README, "The `.ssp` file").
fn ssp_claiming(vertices: u32) -> Vec<u8> {
    let tetra =
        Topology::from_triangles(4, &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]]).expect("tetrahedron");
    let g = VertexData::from_vec(vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ]);
    let shapes = ShapeSet::new(tetra, vec!["a".into(), "b".into()], vec![g.clone(), g]).expect("set");
    let mut bytes = Space::new(shapes, Origin::SameConnectivity)
        .to_bytes()
        .expect("encode");
    let count = u32::from_le_bytes(bytes[12..16].try_into().expect("4 bytes")) as usize;
    let body_end = bytes.len() - 4;
    for i in 0..count {
        let e = 16 + 24 * i;
        let offset = u64::from_le_bytes(bytes[e + 4..e + 12].try_into().expect("8 bytes")) as usize;
        let length = u64::from_le_bytes(bytes[e + 12..e + 20].try_into().expect("8 bytes")) as usize;
        if &bytes[e..e + 4] == b"TOPO" {
            bytes[offset..offset + 4].copy_from_slice(&vertices.to_le_bytes());
            let crc = crc32fast::hash(&bytes[offset..offset + length]);
            bytes[e + 20..e + 24].copy_from_slice(&crc.to_le_bytes());
        }
    }
    let crc = crc32fast::hash(&bytes[..body_end]);
    bytes[body_end..].copy_from_slice(&crc.to_le_bytes());
    bytes
}

#[test]
fn an_ssp_claiming_a_billion_vertices_is_refused_without_allocating_them() {
    assert!(
        Space::from_bytes(&ssp_claiming(4)).is_ok(),
        "the patching keeps a valid file valid"
    );
    for claim in [5, 1_104_916_913, u32::MAX - 1] {
        match Space::from_bytes(&ssp_claiming(claim)) {
            Err(FileError::Topology(MeshError::IsolatedVertex { vertex })) => assert_eq!(vertex, VertexId(4)),
            other => panic!("{claim}: {other:?}"),
        }
    }
}
