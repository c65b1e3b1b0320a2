//! Triangulated grid disks: disk-topology meshes with a 3-D bump, for parameterization
//! tests and benchmarks (one boundary loop, mixed diagonals, optional shuffled order).

use crate::kernel::Point3;
use crate::mesh::{Mesh, MeshError};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The grid squares of radius `radius` (grid units) around the origin, triangulated with
/// alternating diagonals. Each vertex is jittered in the plane by up to ±`jitter`/2 and
/// lifted to `bump[0] · sin(x / bump[1]) · cos(y / bump[2])`. With `shuffle` the vertex
/// order is permuted (seeded), so the boundary does not start at vertex 0.
///
/// # Errors
/// [`MeshError::Empty`] for a radius too small to hold a square.
pub fn grid_disk(
    radius: i64,
    seed: u64,
    jitter: f64,
    bump: [f64; 3],
    shuffle: bool,
) -> Result<Mesh, MeshError> {
    let r = radius.max(0);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let inside = |i: i64, j: i64| i * i + j * j <= r * r;
    let w = (2 * r + 2) as usize;
    let id = |i: i64, j: i64| ((j + r) as usize) * w + (i + r) as usize;
    let mut used = vec![false; w * w];
    let mut quads = Vec::new();
    for j in -r..r {
        for i in -r..r {
            if inside(i, j) && inside(i + 1, j) && inside(i + 1, j + 1) && inside(i, j + 1) {
                for (a, b) in [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)] {
                    used[id(a, b)] = true;
                }
                quads.push((i, j));
            }
        }
    }
    let mut order: Vec<usize> = (0..w * w).filter(|&k| used[k]).collect();
    if shuffle {
        for k in (1..order.len()).rev() {
            order.swap(k, rng.random_range(0..=k));
        }
    }
    let mut index = vec![u32::MAX; w * w];
    for (n, &k) in order.iter().enumerate() {
        index[k] = n as u32;
    }
    let positions: Vec<Point3> = order
        .iter()
        .map(|&k| {
            let (i, j) = ((k % w) as f64 - r as f64, (k / w) as f64 - r as f64);
            let dx = jitter * (rng.random::<f64>() - 0.5);
            let dy = jitter * (rng.random::<f64>() - 0.5);
            [
                i + dx,
                j + dy,
                bump[0] * (i / bump[1]).sin() * (j / bump[2]).cos(),
            ]
        })
        .collect();
    let mut tris = Vec::with_capacity(2 * quads.len());
    for (i, j) in quads {
        let [a, b, c, d] = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)].map(|(x, y)| index[id(x, y)]);
        if (i + j) % 2 == 0 {
            tris.extend([[a, b, c], [a, c, d]]);
        } else {
            tris.extend([[a, b, d], [b, c, d]]);
        }
    }
    Mesh::from_triangles(positions, &tris)
}
