//! Disks with zero-area triangles: vertices lying exactly on an edge, once or repeatedly,
//! inside the disk and on its border (for the mean value weights' degenerate rows).

use shapespace::kernel::Point3;

/// An `n × n` grid of squares with corner `(4i, 4j)`, each cut by its rising diagonal,
/// lifted to `z = 4 ((i j) mod 3)` (not planar, so mean value weights are not
/// reproduction weights). Coordinates are multiples of 4, so the points a quarter, half
/// and three quarters along any edge are exact: splits below are exactly on the edge.
pub fn lifted_grid(n: u32) -> (Vec<Point3>, Vec<[u32; 3]>) {
    let id = |i: u32, j: u32| j * (n + 1) + i;
    let mut positions = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            positions.push([f64::from(4 * i), f64::from(4 * j), f64::from(4 * ((i * j) % 3))]);
        }
    }
    let mut triangles = Vec::new();
    for j in 0..n {
        for i in 0..n {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    (positions, triangles)
}

/// Splits the directed edge `a → b` of its triangle `(a, b, c)` at the `k` points
/// `a + s (b − a) / (k + 1)` without moving them off the edge: the triangle becomes the
/// fan `(m_s, m_{s+1}, c)`, and the gap between the chain and the edge `a b` (still used
/// by the triangle on the other side, or the border) is closed by the zero-area triangles
/// `(a, b, m_k), (a, m_k, m_{k−1}), …, (a, m_2, m_1)`. Every new vertex is interior.
pub fn split_flat(positions: &mut Vec<Point3>, triangles: &mut Vec<[u32; 3]>, a: u32, b: u32, k: u32) {
    let t = triangles
        .iter()
        .position(|t| (0..3).any(|r| t[r] == a && t[(r + 1) % 3] == b))
        .expect("a triangle with the edge a → b");
    let tri = triangles.remove(t);
    let r = (0..3).position(|r| tri[r] == a).expect("a");
    let c = tri[(r + 2) % 3];
    let (pa, pb) = (positions[a as usize], positions[b as usize]);
    let mut chain = vec![a];
    for s in 1..=k {
        let f = f64::from(s) / f64::from(k + 1);
        let m: Point3 = std::array::from_fn(|x| pa[x] + f * (pb[x] - pa[x]));
        chain.push(positions.len() as u32);
        positions.push(m);
    }
    chain.push(b);
    for w in chain.windows(2) {
        triangles.push([w[0], w[1], c]);
    }
    // Flat triangles, as in the doc.
    for s in (1..=k as usize).rev() {
        triangles.push([a, chain[s + 1], chain[s]]);
    }
}

/// The cases of the tests: (name, edge `a → b` of [`lifted_grid`]`(4)`, points on it).
pub fn cases() -> Vec<(&'static str, u32, u32, u32)> {
    let n = 4;
    let id = |i: u32, j: u32| j * (n + 1) + i;
    vec![
        ("interior edge, one split", id(1, 3), id(2, 3), 1),
        ("interior lifted edge, one split", id(1, 2), id(2, 2), 1),
        ("border edge, one split", id(1, 0), id(2, 0), 1),
        ("interior edge, three splits", id(2, 1), id(2, 2), 3),
        ("border edge, three splits", id(0, 3), id(0, 2), 3),
        ("interior diagonal, three splits", id(1, 1), id(2, 2), 3),
    ]
}

/// Case `(a, b, k)` of [`cases`] as a mesh.
pub fn disk(a: u32, b: u32, k: u32) -> shapespace::mesh::Mesh {
    let (mut positions, mut triangles) = lifted_grid(4);
    split_flat(&mut positions, &mut triangles, a, b, k);
    shapespace::mesh::Mesh::from_triangles(positions, &triangles).expect("a valid disk")
}
