//! `simplify` (thesis §2.2.4): collapse edges down to a tetrahedron, embed the tetrahedron
//! on the sphere, and insert the vertices back in reverse order, each inside the kernel of
//! its star.
//!
//! **Collapses.** A half-edge collapse `u → v` removes `u` and joins its other neighbours
//! to `v`; `v` keeps its 3-D position, so an edge's length never changes while it exists
//! and the queue (shortest edge first, a binary heap with lazy deletion) needs no updates,
//! only new entries for the edges the collapse creates. A collapse is legal when
//! - the *link condition* holds: `u` and `v` have exactly the two common neighbours of
//!   their two shared triangles (Dey et al.), and more than four vertices are left. On a
//!   closed triangulated sphere this keeps every link a simple cycle of at least three
//!   vertices, so each intermediate complex is again a triangulated sphere;
//! - no triangle *folds*: each triangle `(u, x, y)` that becomes `(v, x, y)` keeps the
//!   direction of its 3-D normal (the sign of `n_old · n_new`, decided exactly: a
//!   floating-point evaluation with a forward error bound, and `rug` rationals when the
//!   bound cannot decide). This keeps the coarse meshes shaped like the input; once no
//!   fold-free collapse is left, collapses that pass the link condition alone finish the
//!   job (every triangulated sphere with more than four vertices has a contractible edge),
//!   and the report counts them.
//!
//! **Insertions.** Reinserting `u` is a vertex split of `v`: the triangles of `v` from `u`'s
//! first wing `a` to its second wing `b` (a fan whose outline is the polygon
//! `P = v a x₁ … x_k b`, `u`'s link) are replaced by the fan of `u` over the same polygon.
//! When `u` sits strictly inside the kernel of `P` (every `det(u, pᵢ, pᵢ₊₁) > 0`, exact:
//! [`crate::kernel::sphere::orient`], the orientation of three directions against the
//! origin) the new triangles are positive and bounded by the same closed curve as the old
//! fan, so they cover exactly what it covered: the cover count stays 1 everywhere and the
//! result is again an embedding. (The two fans can differ by no multiple of the sphere: no
//! positive triangle with apex `u` contains `−u`, where the old fan of `v` ends up with a
//! count of 0, and the symmetric argument at `−v`.) The kernel is never empty in exact
//! arithmetic: `v` itself is strictly inside every half-space of `P`'s edges that do not
//! end at `v`, and the two edges at `v` leave an open wedge at `v`; but it can be thinner
//! than the floating-point grid. The candidates tried, in order: the combination of `P`'s
//! directions with mean value weights of `u`'s 3-D star (shape-aware), their plain
//! centroid, then points at shrinking distances from `v` along the wedge's bisector. If
//! all fail, `P`'s vertices are relaxed first (guarded single-vertex moves toward their
//! neighbours' centroid, each one exactly checked to keep every triangle around the vertex
//! positive, hence the embedding — see [`super::relax_sphere_with`] for the argument) and
//! the candidates are tried again; [`SimplifyReport::relaxed_insertions`] counts how often
//! that happened. After each insertion `u` and `v` are moved once, guarded the same way,
//! toward the mean value centroid of their new rings, which keeps the fans from thinning
//! out over many splits of one vertex.
//!
//! The result is checked with [`check_sphere`](crate::embed::check_sphere) at the end.
//! Nothing here uses the orientation of the input's faces in space (the fold test compares
//! two normals of the same orientation, the weights are unsigned), so an inward-facing mesh
//! needs no special case: the combinatorial triangles are embedded positively either way.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::{require_sphere, verify, SphereError};
use crate::kernel::sphere::orient;
use crate::kernel::{exact, vec, Point3, Sign};
use crate::mesh::{Mesh, VertexData, VertexId};

/// How many rounds of neighbour relaxation an insertion may ask for before it gives up.
pub const MAX_RELAX_ROUNDS: usize = 12;

/// How many points along the wedge bisector at the kept vertex are tried (each at half the
/// distance of the one before).
const WEDGE_TRIES: usize = 48;

/// What [`simplify`] did: how it got down to a tetrahedron and how the insertions went.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct SimplifyReport {
    /// Edge collapses made (vertex count − 4).
    pub collapses: usize,
    /// Of those, collapses made by the link condition alone after the fold-free ones ran
    /// out (they may fold a triangle in 3-D; the embedding does not depend on it).
    pub folding_collapses: usize,
    /// Insertions where neither weighted centroid of the link was in the kernel and a
    /// point near the kept vertex, inside the wedge of its two link edges, was used.
    pub wedge_insertions: usize,
    /// Insertions whose kernel was empty on the floating-point grid until the link's
    /// vertices were relaxed.
    pub relaxed_insertions: usize,
    /// Guarded neighbour moves made for those insertions.
    pub neighbour_moves: usize,
}

/// A collapse `u → v`, remembered for the insertion: `link` is `u`'s ring at the time,
/// counterclockwise and starting at `v` (so `link[1]` and the last entry are the wings).
struct Collapse {
    u: u32,
    link: Vec<u32>,
}

/// A closed triangulated sphere as counterclockwise vertex rings that edge collapses and
/// vertex splits edit in place: the triangles around `v` are `(v, ring[i], ring[i + 1])`.
struct Rings {
    ring: Vec<Vec<u32>>,
    alive: Vec<bool>,
    alive_count: usize,
    /// Scratch marks for the link condition (compared against `stamp`).
    mark: Vec<u32>,
    stamp: u32,
}

impl Rings {
    fn new(mesh: &Mesh) -> Rings {
        let topo = &mesh.topology;
        let ring: Vec<Vec<u32>> = topo
            .vertices()
            .map(|v| topo.neighbors(v).map(|w| w.0).collect())
            .collect();
        let n = ring.len();
        Rings {
            ring,
            alive: vec![true; n],
            alive_count: n,
            mark: vec![0; n],
            stamp: 0,
        }
    }

    fn adjacent(&self, x: u32, y: u32) -> bool {
        self.ring[x as usize].contains(&y)
    }

    /// `u`'s ring rotated to start at `v` (a neighbour of `u`).
    fn link_from(&self, u: u32, v: u32) -> Vec<u32> {
        let r = &self.ring[u as usize];
        let i = r.iter().position(|&w| w == v).unwrap_or(0);
        r[i..].iter().chain(&r[..i]).copied().collect()
    }

    /// The link condition for the edge `x y`: exactly two common neighbours, and more than
    /// four vertices left.
    fn link_condition(&mut self, x: u32, y: u32) -> bool {
        if self.alive_count <= 4 {
            return false;
        }
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.mark.fill(0);
            self.stamp = 1;
        }
        for &w in &self.ring[x as usize] {
            self.mark[w as usize] = self.stamp;
        }
        let common = self.ring[y as usize]
            .iter()
            .filter(|&&w| self.mark[w as usize] == self.stamp)
            .count();
        common == 2
    }

    /// Collapses `u` into `v` (the link condition must hold) and returns the record.
    fn collapse(&mut self, u: u32, v: u32) -> Collapse {
        let link = self.link_from(u, v);
        let m = link.len();
        let (a, b) = (link[1], link[m - 1]);
        let inner = &link[2..m - 1];
        // v: [.., a, u, b, ..] becomes [.., a, x₁ … x_k, b, ..].
        let rv = &mut self.ring[v as usize];
        if let Some(i) = rv.iter().position(|&w| w == u) {
            rv.splice(i..=i, inner.iter().copied());
        }
        // a: [.., x₁, u, v, ..] loses u; b: [.., v, u, x_k, ..] loses u.
        for w in [a, b] {
            self.ring[w as usize].retain(|&z| z != u);
        }
        for &x in inner {
            for z in self.ring[x as usize].iter_mut() {
                if *z == u {
                    *z = v;
                }
            }
        }
        self.ring[u as usize].clear();
        self.alive[u as usize] = false;
        self.alive_count -= 1;
        Collapse { u, link }
    }

    /// Undoes [`Rings::collapse`]: splits `v = link[0]` into `v` and `u`.
    fn split(&mut self, c: &Collapse) {
        let (u, link) = (c.u, &c.link);
        let m = link.len();
        let (v, a, b) = (link[0], link[1], link[m - 1]);
        let k = m - 3;
        // v: [.., a, x₁ … x_k, b, ..] becomes [.., a, u, b, ..]; rotate a to the front.
        let rv = &mut self.ring[v as usize];
        if let Some(i) = rv.iter().position(|&w| w == a) {
            rv.rotate_left(i);
            rv.splice(1..1 + k, [u]);
        }
        let ra = &mut self.ring[a as usize];
        if let Some(i) = ra.iter().position(|&w| w == v) {
            ra.insert(i, u);
        }
        let rb = &mut self.ring[b as usize];
        if let Some(i) = rb.iter().position(|&w| w == v) {
            rb.insert(i + 1, u);
        }
        for &x in &link[2..m - 1] {
            for z in self.ring[x as usize].iter_mut() {
                if *z == v {
                    *z = u;
                }
            }
        }
        self.ring[u as usize] = link.clone();
        self.alive[u as usize] = true;
        self.alive_count += 1;
    }
}

/// True when `q` is strictly inside the kernel of the closed spherical polygon `link`:
/// every triangle `(q, link[i], link[i + 1])` positively oriented (exact).
fn in_kernel(q: Point3, link: &[u32], dirs: &[Point3]) -> bool {
    let m = link.len();
    (0..m).all(|i| orient(q, dirs[link[i] as usize], dirs[link[(i + 1) % m] as usize]) == Sign::Positive)
}

/// `n_old · n_new > 0` for the triangle `(u, x, y)` becoming `(v, x, y)`, exactly.
///
/// The float value is trusted when it exceeds a forward error bound: with every input
/// difference rounded once, each monomial of the degree-4 polynomial carries at most 11
/// roundings, so the error is below `γ₁₁ · Σ|monomials| < 16 ε · Σ|monomials|` (ε = 2⁻⁵³;
/// the bound uses 4·10⁻¹⁵ for the rounding of the bound itself), unless something
/// underflowed, which the lower limit on the bound excludes. Otherwise `rug` decides.
fn normals_agree(u: Point3, v: Point3, x: Point3, y: Point3) -> bool {
    let (p, q) = (vec::sub(x, u), vec::sub(y, u));
    let (r, s) = (vec::sub(x, v), vec::sub(y, v));
    let d = vec::dot(vec::cross(p, q), vec::cross(r, s));
    let abs = |a: Point3| a.map(f64::abs);
    let abs_cross = |a: Point3, b: Point3| {
        [
            a[1] * b[2] + a[2] * b[1],
            a[2] * b[0] + a[0] * b[2],
            a[0] * b[1] + a[1] * b[0],
        ]
    };
    let magnitude = vec::dot(abs_cross(abs(p), abs(q)), abs_cross(abs(r), abs(s)));
    let bound = 4e-15 * magnitude;
    if bound.is_finite() && bound > 1e-280 {
        if d > bound {
            return true;
        }
        if d < -bound {
            return false;
        }
    }
    let (Some(u), Some(v), Some(x), Some(y)) = (
        exact::rational3(u),
        exact::rational3(v),
        exact::rational3(x),
        exact::rational3(y),
    ) else {
        return false;
    };
    let n_old = exact::cross(&exact::sub(&x, &u), &exact::sub(&y, &u));
    let n_new = exact::cross(&exact::sub(&x, &v), &exact::sub(&y, &v));
    exact::sign_of(&exact::dot(&n_old, &n_new)) == Sign::Positive
}

/// True when collapsing `u` into `v` folds no triangle of `u`'s star in 3-D.
fn fold_free(rings: &Rings, u: u32, v: u32, pos: &[Point3]) -> bool {
    let r = &rings.ring[u as usize];
    let m = r.len();
    let (pu, pv) = (pos[u as usize], pos[v as usize]);
    (0..m).all(|i| {
        let (x, y) = (r[i], r[(i + 1) % m]);
        x == v || y == v || normals_agree(pu, pv, pos[x as usize], pos[y as usize])
    })
}

/// Heap key of an edge: its squared 3-D length as ordered bits (non-negative floats order
/// like their bit patterns; NaN goes last).
fn edge_key(pos: &[Point3], x: u32, y: u32) -> u64 {
    let d = vec::sub(pos[x as usize], pos[y as usize]);
    let l = vec::dot(d, d);
    if l.is_nan() {
        u64::MAX
    } else {
        l.to_bits()
    }
}

type Queue = BinaryHeap<Reverse<(u64, u32, u32)>>;

fn push_ring_edges(queue: &mut Queue, rings: &Rings, pos: &[Point3], w: u32) {
    for &z in &rings.ring[w as usize] {
        queue.push(Reverse((edge_key(pos, w, z), w.min(z), w.max(z))));
    }
}

/// Collapses edges, shortest first, down to a tetrahedron. Returns the collapses in order.
fn collapse_to_tetrahedron(
    rings: &mut Rings,
    pos: &[Point3],
    report: &mut SimplifyReport,
) -> Result<Vec<Collapse>, SphereError> {
    let n = rings.ring.len();
    let mut records = Vec::with_capacity(n.saturating_sub(4));
    let mut queue: Queue = BinaryHeap::new();
    let mut fold_test = true;
    loop {
        // (Re)fill with every current edge: at the start, and when the queue ran dry.
        for w in 0..n as u32 {
            if rings.alive[w as usize] {
                for &z in &rings.ring[w as usize] {
                    if w < z {
                        queue.push(Reverse((edge_key(pos, w, z), w, z)));
                    }
                }
            }
        }
        let mut progress = false;
        while let Some(Reverse((_, x, y))) = queue.pop() {
            if rings.alive_count <= 4 {
                break;
            }
            if !rings.alive[x as usize] || !rings.alive[y as usize] || !rings.adjacent(x, y) {
                continue;
            }
            if !rings.link_condition(x, y) {
                continue;
            }
            // Remove the endpoint of lower degree (keeps degrees even) if it may go.
            let (first, second) = if rings.ring[x as usize].len() <= rings.ring[y as usize].len() {
                ((x, y), (y, x))
            } else {
                ((y, x), (x, y))
            };
            let chosen = [first, second]
                .into_iter()
                .find(|&(u, v)| !fold_test || fold_free(rings, u, v, pos));
            let Some((u, v)) = chosen else {
                continue;
            };
            let record = rings.collapse(u, v);
            let m = record.link.len();
            let (a, b) = (record.link[1], record.link[m - 1]);
            records.push(record);
            report.collapses += 1;
            if !fold_test {
                report.folding_collapses += 1;
            }
            progress = true;
            // The new edges, and v's others (their fold test changed with v's star). Edges
            // elsewhere whose link condition changed wait for the next refill.
            let _ = (a, b);
            push_ring_edges(&mut queue, rings, pos, v);
        }
        if rings.alive_count <= 4 {
            return Ok(records);
        }
        if !progress {
            if !fold_test {
                // Cannot happen on a triangulated sphere (it always has a contractible edge).
                return Err(SphereError::SimplificationStuck {
                    vertices: rings.alive_count,
                });
            }
            fold_test = false;
        }
        queue.clear();
    }
}

/// Mean value weights of `u`'s 3-D star over `link` (Floater): positive, and reproducing
/// `u`'s position for a flat star. `None` when a weight is not finite (a degenerate star).
fn mean_value_weights(u: u32, link: &[u32], pos: &[Point3]) -> Option<Vec<f64>> {
    let m = link.len();
    let pu = pos[u as usize];
    let e: Vec<Point3> = link.iter().map(|&w| vec::sub(pos[w as usize], pu)).collect();
    let len: Vec<f64> = e.iter().map(|&x| vec::norm(x)).collect();
    // tan(αᵢ/2) for the angle αᵢ between eᵢ and eᵢ₊₁: |a × b| / (|a||b| + a·b).
    let half_tan: Vec<f64> = (0..m)
        .map(|i| {
            let j = (i + 1) % m;
            vec::norm(vec::cross(e[i], e[j])) / (len[i] * len[j] + vec::dot(e[i], e[j]))
        })
        .collect();
    let w: Vec<f64> = (0..m)
        .map(|i| (half_tan[(i + m - 1) % m] + half_tan[i]) / len[i])
        .collect();
    w.iter().all(|x| x.is_finite() && *x > 0.0).then_some(w)
}

/// The unit direction of `Σ wᵢ dirs[link[i]]` (uniform weights without `weights`).
fn combination(link: &[u32], weights: Option<&[f64]>, dirs: &[Point3]) -> Point3 {
    let mut c = [0.0; 3];
    for (i, &w) in link.iter().enumerate() {
        let weight = weights.map_or(1.0, |ws| ws[i]);
        c = vec::add(c, vec::scale(dirs[w as usize], weight));
    }
    vec::normalize(c)
}

/// A point of the kernel of `link` (whose first entry is the kept vertex `v`), or `None`
/// when no candidate passes the exact test. The flag says whether it came from the wedge.
fn kernel_point(u: u32, link: &[u32], pos: &[Point3], dirs: &[Point3]) -> Option<(Point3, bool)> {
    let weights = mean_value_weights(u, link, pos);
    for w in [weights.as_deref(), None] {
        let q = combination(link, w, dirs);
        if q.iter().all(|x| x.is_finite()) && in_kernel(q, link, dirs) {
            return Some((q, false));
        }
    }
    // Near v, inside the wedge of its two link edges (b v) and (v a): the tangent bisector
    // of the two inner normals b × v and v × a.
    let m = link.len();
    let (v, a, b) = (
        dirs[link[0] as usize],
        dirs[link[1] as usize],
        dirs[link[m - 1] as usize],
    );
    let n1 = vec::normalize(vec::cross(b, v));
    let n2 = vec::normalize(vec::cross(v, a));
    let bisector = vec::add(n1, n2);
    let tangent = vec::sub(bisector, vec::scale(v, vec::dot(bisector, v)));
    let t = vec::normalize(tangent);
    if !t.iter().all(|x| x.is_finite()) {
        return None;
    }
    let reach = link[1..]
        .iter()
        .map(|&w| vec::norm(vec::sub(dirs[w as usize], v)))
        .fold(f64::INFINITY, f64::min);
    let mut eps = 0.5 * reach.min(1.0);
    for _ in 0..WEDGE_TRIES {
        let q = vec::normalize(vec::add(v, vec::scale(t, eps)));
        if in_kernel(q, link, dirs) {
            return Some((q, true));
        }
        eps *= 0.5;
    }
    None
}

/// Moves vertex `w` (alive, with its current ring) toward the unit direction `target`,
/// halving the step until every triangle around it stays positive; true if it moved.
fn guarded_move(w: u32, target: Point3, rings: &Rings, dirs: &mut [Point3]) -> bool {
    let p = dirs[w as usize];
    let step = vec::sub(target, p);
    let mut lambda = 1.0;
    for _ in 0..6 {
        let q = vec::normalize(vec::add(p, vec::scale(step, lambda)));
        if q != p && q.iter().all(|x| x.is_finite()) && in_kernel(q, &rings.ring[w as usize], dirs) {
            dirs[w as usize] = q;
            return true;
        }
        lambda *= 0.5;
    }
    false
}

/// Places the four vertices left after the collapses on a regular tetrahedron, oriented so
/// that their four triangles are positive.
fn embed_tetrahedron(rings: &Rings, dirs: &mut [Point3]) -> Result<(), SphereError> {
    let left: Vec<u32> = (0..rings.ring.len() as u32)
        .filter(|&w| rings.alive[w as usize])
        .collect();
    let corners = [
        [1.0, 1.0, 1.0],
        [1.0, -1.0, -1.0],
        [-1.0, 1.0, -1.0],
        [-1.0, -1.0, 1.0],
    ]
    .map(vec::normalize);
    let stuck = || SphereError::SimplificationStuck { vertices: left.len() };
    let &first = left.first().ok_or_else(stuck)?;
    let ring = &rings.ring[first as usize];
    if left.len() != 4 || ring.len() != 3 {
        return Err(stuck());
    }
    // Triangle (first, ring[0], ring[1]) on corners 0, 1, 2, swapped if that is negative.
    let (c1, c2) = if orient(corners[0], corners[1], corners[2]) == Sign::Positive {
        (1, 2)
    } else {
        (2, 1)
    };
    dirs[first as usize] = corners[0];
    dirs[ring[0] as usize] = corners[c1];
    dirs[ring[1] as usize] = corners[c2];
    dirs[ring[2] as usize] = corners[3];
    for &w in &left {
        if !in_kernel(dirs[w as usize], &rings.ring[w as usize], dirs) {
            return Err(stuck());
        }
    }
    Ok(())
}

/// Inserts the collapsed vertices back in reverse order (see the module doc).
fn insert_back(
    rings: &mut Rings,
    records: &[Collapse],
    pos: &[Point3],
    dirs: &mut [Point3],
    report: &mut SimplifyReport,
) -> Result<(), SphereError> {
    for record in records.iter().rev() {
        let (u, link) = (record.u, &record.link);
        let mut placed = kernel_point(u, link, pos, dirs);
        let mut round = 0;
        while placed.is_none() && round < MAX_RELAX_ROUNDS {
            if round == 0 {
                report.relaxed_insertions += 1;
            }
            for &w in link {
                let target = combination(&rings.ring[w as usize], None, dirs);
                if target.iter().all(|x| x.is_finite()) && guarded_move(w, target, rings, dirs) {
                    report.neighbour_moves += 1;
                }
            }
            placed = kernel_point(u, link, pos, dirs);
            round += 1;
        }
        let Some((q, wedge)) = placed else {
            return Err(SphereError::EmptyKernel {
                vertex: VertexId(u),
                rounds: MAX_RELAX_ROUNDS,
            });
        };
        if wedge {
            report.wedge_insertions += 1;
        }
        dirs[u as usize] = q;
        rings.split(record);
        // Even out the two vertices of the split (guarded; staying put is fine).
        for w in [u, link[0]] {
            let ring = &rings.ring[w as usize];
            if let Some(weights) = mean_value_weights(w, ring, pos) {
                let target = combination(ring, Some(&weights), dirs);
                if target.iter().all(|x| x.is_finite()) {
                    guarded_move(w, target, rings, dirs);
                }
            }
        }
    }
    Ok(())
}

/// The `simplify` embedding of a closed genus-0 triangle mesh: see the module doc.
///
/// # Errors
/// [`SphereError::Param`] for a wrong topology or non-triangle faces;
/// [`SphereError::SimplificationStuck`] or [`SphereError::EmptyKernel`] if the
/// simplification or an insertion cannot go on (not seen on the shared meshes);
/// [`SphereError::NotAnEmbedding`] if the final exact check fails (which the construction
/// excludes).
///
/// # Complexity
/// O(n log n) for the collapses (a heap of O(E) entries plus O(degree) new entries per
/// collapse) and O(Σ degree) exact orientation tests for the insertions, for bounded
/// vertex degrees; one O(F) exact check at the end.
pub fn simplify(mesh: &Mesh) -> Result<(VertexData<Point3>, SimplifyReport), SphereError> {
    require_sphere(&mesh.topology)?;
    let pos = mesh.positions.values();
    let mut rings = Rings::new(mesh);
    let mut report = SimplifyReport::default();
    let records = collapse_to_tetrahedron(&mut rings, pos, &mut report)?;
    let mut dirs = vec![[0.0; 3]; pos.len()];
    embed_tetrahedron(&rings, &mut dirs)?;
    insert_back(&mut rings, &records, pos, &mut dirs, &mut report)?;
    let dirs = VertexData::from_vec(dirs);
    verify(&mesh.topology, &dirs, "simplification")?;
    Ok((dirs, report))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fold_test_agrees_with_exact_arithmetic_near_zero() {
        // x y on the z axis side; moving u across the plane through x, y and the normal
        // flips the triangle: exactly on the plane the dot is zero (a fold).
        let (x, y) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
        let u = [0.5, 1.0, 0.0];
        assert!(normals_agree(u, [0.25, 2.0, 0.0], x, y));
        assert!(!normals_agree(u, [0.25, -2.0, 0.0], x, y));
        assert!(
            !normals_agree(u, [0.25, 0.0, 0.0], x, y),
            "degenerate new triangle"
        );
        let tiny = f64::from_bits(1);
        assert!(
            normals_agree(u, [0.25, tiny, 0.0], x, y),
            "subnormal but positive"
        );
        assert!(!normals_agree(u, [0.25, -tiny, 0.0], x, y));
    }
}
