//! How many times the triangles of a closed mesh, read as spherical triangles of their
//! vertex directions, cover the sphere.
//!
//! With every triangle positively oriented, the map from the mesh to the sphere is a local
//! homeomorphism, so it is a covering and every direction is covered the same number of
//! times: counting at one *regular* direction (on no triangle's boundary) gives that degree
//! exactly, and degree 1 makes the directions an embedding. This is the last step of every
//! sphere embedding check (`param::check`, the overlay's input validation, `gen`'s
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

#[cfg(test)]
mod tests {
    use super::*;

    fn octahedron() -> (Topology, Vec<Point3>) {
        let m = crate::gen::octahedron();
        (m.topology, m.positions.values().to_vec())
    }

    #[test]
    fn the_octahedron_covers_once_and_its_edges_are_not_regular() {
        let (t, dirs) = octahedron();
        let (count, d) = sphere_cover_count(&t, &dirs, 64).expect("a regular direction");
        assert_eq!(count, 1, "at {d:?}");
        assert_eq!(faces_covering(&t, &dirs, [1.0, 2.0, 3.0]), Some(1));
        // On the arc between +x and +y (an edge), and at a vertex.
        assert_eq!(faces_covering(&t, &dirs, [1.0, 1.0, 0.0]), None);
        assert_eq!(faces_covering(&t, &dirs, [0.0, 0.0, 1.0]), None);
    }

    #[test]
    fn two_copies_of_a_sphere_cover_twice() {
        let (t, dirs) = octahedron();
        let tris: Vec<[u32; 3]> = t
            .faces()
            .map(|f| t.triangle(f).map(|v| v.0))
            .chain(t.faces().map(|f| t.triangle(f).map(|v| v.0 + 6)))
            .collect();
        let two = Topology::from_triangles(12, &tris).expect("two octahedra");
        let dirs2: Vec<Point3> = dirs.iter().chain(&dirs).copied().collect();
        assert_eq!(sphere_cover_count(&two, &dirs2, 64).map(|c| c.0), Some(2));
        // Half of one: four faces around +z cover only the upper hemisphere.
        let cap = Topology::from_triangles(5, &tris[..4]).expect("cap");
        let (count, d) = sphere_cover_count(&cap, &dirs[..5], 64).expect("regular");
        assert_eq!(count, usize::from(d[2] > 0.0), "at {d:?}");
    }
}
