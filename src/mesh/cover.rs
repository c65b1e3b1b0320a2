//! How many times the triangles of a closed mesh, read as spherical triangles of their
//! vertex directions, cover the sphere.
//!
//! With every triangle positively oriented, the map from the mesh to the sphere is a local
//! homeomorphism, so it is a covering and every direction is covered the same number of
//! times: counting at one *regular* direction (on no triangle's boundary) gives that degree
//! exactly, and degree 1 makes the directions an embedding. This is the last step of every
//! sphere embedding check (`embed`, the overlay's input validation, `gen`'s
//! self-check), so it lives here, below all of them.

use crate::kernel::sphere::orient;
use crate::kernel::{Point3, Sign};
use crate::mesh::Topology;

/// The number of faces whose spherical triangle (taken as positively oriented) contains
/// `d` in its interior, or `None` when `d` lies on the boundary of one of them (`d` is not
/// a regular value: try another direction). Exact orientation signs only.
///
/// # Complexity
/// O(F), at most three orientation tests per face.
pub fn faces_covering(topology: &Topology, dirs: &[Point3], d: Point3) -> Option<usize> {
    let mut count = 0;
    for f in topology.faces() {
        let [a, b, c] = topology.triangle(f).map(|v| dirs[v.index()]);
        let s0 = orient(a, b, d);
        if s0 == Sign::Negative {
            continue;
        }
        let s1 = orient(b, c, d);
        if s1 == Sign::Negative {
            continue;
        }
        let s2 = orient(c, a, d);
        if s2 == Sign::Negative {
            continue;
        }
        if s0 == Sign::Zero || s1 == Sign::Zero || s2 == Sign::Zero {
            return None;
        }
        count += 1;
    }
    Some(count)
}

/// The cover count at the first regular direction among `tries` fixed pseudo-random ones
/// (a splitmix64 sequence, so the answer is reproducible), with that direction; `None` if
/// every try lay on a triangle's boundary, which takes a mesh built to defeat it.
///
/// # Complexity
/// O(F) per try; one try unless a direction hits a great circle of an arc.
pub fn sphere_cover_count(topology: &Topology, dirs: &[Point3], tries: usize) -> Option<(usize, Point3)> {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut unit = || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0 // [-1, 1)
    };
    for _ in 0..tries {
        let d: Point3 = [unit(), unit(), unit()];
        if d == [0.0; 3] {
            continue;
        }
        if let Some(count) = faces_covering(topology, dirs, d) {
            return Some((count, d));
        }
    }
    None
}
