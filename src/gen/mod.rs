//! Seeded generators of embedded triangulations: random Delaunay triangulations in the unit
//! square and on the sphere, and the degenerate classes an overlay must survive
//! (coordinates snapped to a coarse grid, vertices or edges shared bit-exactly with another
//! mesh, a refinement of another mesh).
//!
//! Everything is deterministic in the `u64` seed (ChaCha8 streams), so a failing overlay
//! test can be replayed from `(n, seed, options)` alone. Triangulating uses floating point
//! (spade in the plane, a stereographic projection on the sphere), but **validity is decided
//! exactly**: every generated mesh passes [`check_plane`] / [`check_sphere`], which use only
//! the kernel's exact predicates on the stored coordinates. A rare near-degenerate input
//! that the floating-point construction gets wrong is retried with another seed-derived
//! stream, never returned.

pub(crate) mod degenerate;
pub(crate) mod disk;
pub(crate) mod plane;
pub mod sphere;

pub use degenerate::{refine_plane, refine_sphere, rotate_plane, rotate_sphere};
pub use disk::grid_disk;
pub use plane::{plane, random_plane};
pub use sphere::{octahedron, random_sphere, sphere, OCTAHEDRON_DIRECTIONS, OCTAHEDRON_FACES};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::kernel::plane::orient2d;
use crate::kernel::{Point3, Sign};
use crate::mesh::{FaceId, Mesh, MeshError, Renumbering, VertexId};

/// How many seed-derived streams a generator tries before giving up.
pub const MAX_ATTEMPTS: u64 = 16;

/// The most new points a generator accepts (2^24): a triangulation of that many takes
/// gigabytes, and larger counts would only exhaust memory (or overflow a capacity).
pub const MAX_POINTS: usize = 1 << 24;

/// Refuses a point count above [`MAX_POINTS`] before anything is allocated.
///
/// # Errors
/// [`GenError::TooManyPoints`].
pub fn check_point_count(n: usize) -> Result<(), GenError> {
    if n > MAX_POINTS {
        return Err(GenError::TooManyPoints { n, max: MAX_POINTS });
    }
    Ok(())
}

/// Why a mesh could not be generated, or why a mesh is not a valid embedding.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GenError {
    /// Too few points for a triangulation of the domain.
    #[error("{domain} needs at least {min} points, got {n}")]
    TooFewPoints {
        /// "the plane" or "the sphere".
        domain: &'static str,
        /// Requested (or remaining, after merging duplicates) point count.
        n: usize,
        /// The minimum.
        min: usize,
    },
    /// More new points than [`MAX_POINTS`].
    #[error("{n} points requested; at most {max} can be generated")]
    TooManyPoints {
        /// Requested point count.
        n: usize,
        /// The maximum, [`MAX_POINTS`].
        max: usize,
    },
    /// `--snap 0`.
    #[error("the snapping grid must have at least 1 cell per unit (got 0)")]
    ZeroGrid,
    /// A fraction outside [0, 1].
    #[error("fraction {0} is not in [0, 1]")]
    BadFraction(f64),
    /// A plane mesh with a vertex off z = 0.
    #[error("vertex {vertex} has z = {z}; plane meshes must lie in z = 0")]
    NotPlanar {
        /// The vertex.
        vertex: VertexId,
        /// Its z coordinate.
        z: f64,
    },
    /// A sphere mesh with the zero vector as a direction.
    #[error("vertex {vertex} is the zero vector, which is no direction")]
    ZeroDirection {
        /// The vertex.
        vertex: VertexId,
    },
    /// The mesh builder rejected the faces.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// Spade refused a point.
    #[error("triangulation failed: {0}")]
    Triangulation(String),
    /// A face that is not exactly positively oriented.
    #[error("face {face} is not positively oriented (exact orientation {sign:?})")]
    NotPositive {
        /// The face.
        face: FaceId,
        /// Its exact orientation.
        sign: Sign,
    },
    /// Wrong topology for the domain.
    #[error("wrong topology: {0}")]
    Topology(String),
    /// Positive faces that still cover the domain more than once (or not at all).
    #[error("not an embedding: {0}")]
    NotEmbedding(String),
    /// The directions are not a sphere embedding, as the exact check found.
    #[error("not a sphere embedding: {0}")]
    NotASphereEmbedding(#[source] crate::embed::EmbeddingDefect),
    /// A midpoint that floating point cannot represent exactly on its edge.
    #[error(
        "the midpoint of edge {a}–{b} is not exactly representable, so the refinement would not be \
         exact; refine meshes with coordinates on a power-of-two grid (e.g. `--snap 1024`)"
    )]
    InexactMidpoint {
        /// One endpoint.
        a: VertexId,
        /// The other endpoint.
        b: VertexId,
    },
    /// An edge of the other mesh crosses another of its edges, so it cannot be a constraint.
    #[error("edge {a}–{b} of the other mesh crosses another of its edges (is it an embedding?)")]
    ConstraintConflict {
        /// One endpoint.
        a: VertexId,
        /// The other endpoint.
        b: VertexId,
    },
    /// Every seed-derived attempt produced an invalid triangulation.
    #[error("no valid triangulation after {attempts} attempts; last problem: {last}")]
    GaveUp {
        /// Number of attempts.
        attempts: u64,
        /// The last error, as text.
        last: String,
    },
}

/// Relation of the generated mesh to another mesh (the degenerate classes).
#[derive(Clone, Copy, Debug)]
pub enum Relation<'a> {
    /// Independent random points.
    None,
    /// Include `fraction` of the other mesh's vertices, bit-exactly, among the new points.
    ShareVertices {
        /// The other mesh.
        other: &'a Mesh,
        /// Share of its vertices to include, in [0, 1].
        fraction: f64,
    },
    /// Keep `fraction` of the other mesh's edges as edges of the new mesh (plane: constrained
    /// Delaunay; sphere: the other mesh with inserted points and flipped edges).
    ShareEdges {
        /// The other mesh.
        other: &'a Mesh,
        /// Share of its edges to keep, in [0, 1].
        fraction: f64,
    },
}

/// Options of [`plane()`] and [`sphere()`].
#[derive(Clone, Copy, Debug)]
pub struct GenOptions<'a> {
    /// Round each new coordinate to a multiple of `1/k` (exact when `k` is a power of two).
    /// Points that then coincide are merged, so the mesh may have fewer than `n` new points.
    pub snap: Option<u32>,
    /// Relation to another mesh.
    pub relation: Relation<'a>,
}

impl Default for GenOptions<'_> {
    fn default() -> Self {
        GenOptions {
            snap: None,
            relation: Relation::None,
        }
    }
}

impl GenOptions<'_> {
    pub(crate) fn validate(&self) -> Result<(), GenError> {
        if self.snap == Some(0) {
            return Err(GenError::ZeroGrid);
        }
        match self.relation {
            Relation::ShareVertices { fraction, .. } | Relation::ShareEdges { fraction, .. }
                if !(0.0..=1.0).contains(&fraction) =>
            {
                Err(GenError::BadFraction(fraction))
            }
            _ => Ok(()),
        }
    }
}

/// The random stream `stream` of `seed`: attempt `i` of a generator uses stream `i`, so a
/// retry is deterministic too.
pub(crate) fn rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(stream);
    r
}

/// Round `x` to the nearest multiple of `1/k`, returned as the integer multiple.
pub(crate) fn snap_index(x: f64, k: u32) -> i64 {
    (x * f64::from(k)).round() as i64
}

/// Vertices of the (single) boundary loop, counterclockwise, or an error if there is not
/// exactly one loop.
fn boundary_loop(mesh: &Mesh) -> Result<Vec<VertexId>, GenError> {
    let t = &mesh.topology;
    let loops = t.boundary_loops();
    let [only] = loops.as_slice() else {
        return Err(GenError::Topology(format!(
            "a plane mesh must be a disk with one boundary loop, found {} loops",
            loops.len()
        )));
    };
    let mut lp: Vec<VertexId> = only.vertices(t).collect();
    // Boundary half-edges have the interior on their right: reverse to counterclockwise.
    lp.reverse();
    Ok(lp)
}

fn xy(p: Point3) -> [f64; 2] {
    [p[0], p[1]]
}

/// True when the direction q − p lies in the "upper" half-turn [0, π): exact, it compares
/// input coordinates only.
fn upper(p: [f64; 2], q: [f64; 2]) -> bool {
    q[1] > p[1] || (q[1] == p[1] && q[0] > p[0])
}

/// For collinear p, q, r: true when r continues beyond q (no fold-back). Exact: compares
/// coordinates along an axis on which p and q differ.
fn continues(p: [f64; 2], q: [f64; 2], r: [f64; 2]) -> bool {
    let axis = if p[0] != q[0] { 0 } else { 1 };
    (q[axis] > p[axis]) == (r[axis] > q[axis]) && r[axis] != q[axis]
}

/// Checks exactly that `mesh` is an embedded triangulation of a convex polygon in z = 0:
/// every face counterclockwise (exact orient2d > 0), disk topology (one boundary loop,
/// V − E + F = 1), and a boundary that turns left or goes straight at every vertex and
/// winds exactly once. Positive faces make the map a local homeomorphism away from
/// vertices; a boundary that is a convex simple curve gives degree 1 everywhere inside,
/// which rules out branch points too — so the faces tile the polygon exactly once.
///
/// # Errors
/// The first violation found.
pub fn check_plane(mesh: &Mesh) -> Result<(), GenError> {
    let t = &mesh.topology;
    for v in t.vertices() {
        let z = mesh.position(v)[2];
        if z != 0.0 {
            return Err(GenError::NotPlanar { vertex: v, z });
        }
    }
    for f in t.faces() {
        let [a, b, c] = t.triangle(f).map(|v| xy(mesh.position(v)));
        let sign = orient2d(a, b, c);
        if sign != Sign::Positive {
            return Err(GenError::NotPositive { face: f, sign });
        }
    }
    let chi = t.vertex_count() as i64 - t.edge_count() as i64 + t.face_count() as i64;
    if chi != 1 {
        return Err(GenError::Topology(format!("V − E + F = {chi}, a disk has 1")));
    }
    let lp: Vec<[f64; 2]> = boundary_loop(mesh)?
        .into_iter()
        .map(|v| xy(mesh.position(v)))
        .collect();
    let m = lp.len();
    let mut rises = 0usize;
    for i in 0..m {
        let (p, q, r) = (lp[i], lp[(i + 1) % m], lp[(i + 2) % m]);
        match orient2d(p, q, r) {
            Sign::Negative => {
                return Err(GenError::NotEmbedding(format!(
                    "the boundary turns right at {q:?}"
                )));
            }
            Sign::Zero if !continues(p, q, r) => {
                return Err(GenError::NotEmbedding(format!(
                    "the boundary folds back at {q:?}"
                )));
            }
            _ => {}
        }
        if !upper(p, q) && upper(q, r) {
            rises += 1;
        }
    }
    if rises != 1 {
        return Err(GenError::NotEmbedding(format!(
            "the boundary winds {rises} times"
        )));
    }
    Ok(())
}

/// Checks exactly that `mesh` is an embedded triangulation of the sphere: no zero
/// direction, then [`crate::embed::check_sphere`] (closed genus 0, every face with
/// det(a, b, c) > 0, one generic direction covered once).
///
/// # Errors
/// [`GenError::ZeroDirection`], or [`GenError::NotASphereEmbedding`] with the defect.
pub fn check_sphere(mesh: &Mesh) -> Result<(), GenError> {
    let t = &mesh.topology;
    for v in t.vertices() {
        if mesh.position(v) == [0.0; 3] {
            return Err(GenError::ZeroDirection { vertex: v });
        }
    }
    crate::embed::check_sphere(t, &mesh.positions).map_err(GenError::NotASphereEmbedding)
}

/// The mesh numbered in Z-order (vertices; edges and faces by their smallest vertex), as
/// meshes from files and other generators usually are: random point sets would otherwise
/// give randomly numbered meshes, which make every traversal miss the cache for no reason.
pub(crate) fn spatially_ordered(mesh: &Mesh) -> Mesh {
    mesh.renumbered(&Renumbering::spatial(&mesh.topology, mesh.positions.values()))
}

/// Keeps only the vertices that the triangles use, renumbered in their original order.
pub(crate) fn compact(positions: &[Point3], triangles: &mut [[u32; 3]]) -> Vec<Point3> {
    let mut map = vec![u32::MAX; positions.len()];
    for tri in triangles.iter() {
        for &v in tri {
            map[v as usize] = 0;
        }
    }
    let mut out = Vec::new();
    for (i, m) in map.iter_mut().enumerate() {
        if *m == 0 {
            *m = out.len() as u32;
            out.push(positions[i]);
        }
    }
    for tri in triangles.iter_mut() {
        for v in tri.iter_mut() {
            *v = map[*v as usize];
        }
    }
    out
}

/// A random subset of `count` indices of `0..total` (`fraction` of them, rounded).
pub(crate) fn pick(rng: &mut ChaCha8Rng, total: usize, fraction: f64) -> Vec<usize> {
    use rand::seq::SliceRandom;
    let mut idx: Vec<usize> = (0..total).collect();
    idx.shuffle(rng);
    let count = ((total as f64) * fraction).round() as usize;
    idx.truncate(count.min(total));
    idx.sort_unstable();
    idx
}
