//! Fewer Steiner vertices and better triangles, keeping both geometries valid
//! (thesis §2.3; in the spirit of Surazhsky and Gotsman 2004).
//!
//! Every move is accepted only when exact `orient2d` tests on the current coordinates
//! of *both* geometries say that every triangle it creates is counterclockwise:
//! - **reduction**: an edge at a Steiner vertex is flipped when both new triangles are
//!   valid in A and in B, which lowers the vertex's degree; a Steiner vertex of degree 3
//!   lies inside the triangle of its three neighbours in both geometries and is removed;
//! - **flips for shape**: an interior edge is flipped when both geometries stay valid
//!   and the smallest angle of the two triangles grows in the geometry where it is
//!   worse;
//! - **smoothing**: a Steiner vertex moves to the average of its neighbours, in each
//!   geometry separately, only if none of its triangles flips there.
//!
//! Flips keep the boundary (only interior edges flip), so the result is again a
//! [`Dissection`], and its constructor checks it exactly.

use super::{DissectError, Dissection};
use crate::kernel::plane::orient2d;
use crate::kernel::{Point2, Sign};
use crate::mesh::Input;
use crate::mesh::{Topology, VertexData};
use rustc_hash::FxHashMap;

/// Counts before and after [`improve`].
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct ImproveStats {
    /// Steiner vertices before.
    pub steiner_before: usize,
    /// Steiner vertices after.
    pub steiner_after: usize,
    /// Smallest angle (degrees) over both geometries, before.
    pub min_angle_before: f64,
    /// Smallest angle (degrees) over both geometries, after.
    pub min_angle_after: f64,
    /// Mean over triangles of the smaller of its two smallest angles (degrees), before.
    pub mean_min_angle_before: f64,
    /// The same, after.
    pub mean_min_angle_after: f64,
    /// Edge flips made.
    pub flips: usize,
    /// Seconds.
    pub seconds: f64,
}

/// Passes of the Steiner reduction at most.
const REDUCE_PASSES: usize = 6;

/// Which stages [`improve`] runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ImproveOptions {
    /// Remove Steiner vertices.
    pub reduce: bool,
    /// Passes of shape-improving flips.
    pub flip_passes: usize,
    /// Passes of guarded smoothing.
    pub smooth_passes: usize,
}

impl Default for ImproveOptions {
    fn default() -> Self {
        ImproveOptions {
            reduce: true,
            flip_passes: 4,
            smooth_passes: 4,
        }
    }
}

/// A mutable triangle soup with directed-edge lookup, for local moves.
struct Work {
    tris: Vec<[u32; 3]>,
    alive: Vec<bool>,
    edge: FxHashMap<(u32, u32), u32>,
    star: Vec<Vec<u32>>,
    g: [Vec<Point2>; 2],
    boundary: usize,
    flips: usize,
}

fn ccw(p: Point2, q: Point2, r: Point2) -> bool {
    orient2d(p, q, r) == Sign::Positive
}

/// The smallest angle (radians) of triangle p q r (a construction, used only to rank).
fn min_angle(p: Point2, q: Point2, r: Point2) -> f64 {
    let ang = |a: Point2, b: Point2, c: Point2| {
        let (u, v) = ([b[0] - a[0], b[1] - a[1]], [c[0] - a[0], c[1] - a[1]]);
        (u[0] * v[1] - u[1] * v[0]).abs().atan2(u[0] * v[0] + u[1] * v[1])
    };
    ang(p, q, r).min(ang(q, r, p)).min(ang(r, p, q))
}

impl Work {
    fn new(d: &Dissection) -> Work {
        let tris = d.triangles();
        let nv = d.topology.vertex_count();
        let mut w = Work {
            alive: vec![true; tris.len()],
            edge: FxHashMap::default(),
            star: vec![Vec::new(); nv],
            g: [d.a.values().to_vec(), d.b.values().to_vec()],
            boundary: d.boundary,
            tris: Vec::new(),
            flips: 0,
        };
        for (k, t) in tris.iter().enumerate() {
            w.set(k as u32, *t);
        }
        w.tris = tris;
        w
    }

    fn set(&mut self, k: u32, t: [u32; 3]) {
        if self.tris.len() <= k as usize {
            self.tris.resize(k as usize + 1, [0; 3]);
        }
        self.tris[k as usize] = t;
        for i in 0..3 {
            self.edge.insert((t[i], t[(i + 1) % 3]), k);
            self.star[t[i] as usize].push(k);
        }
    }

    fn unset(&mut self, k: u32) {
        let t = self.tris[k as usize];
        for i in 0..3 {
            self.edge.remove(&(t[i], t[(i + 1) % 3]));
            self.star[t[i] as usize].retain(|&x| x != k);
        }
    }

    fn valid(&self, t: [u32; 3]) -> bool {
        self.g
            .iter()
            .all(|g| ccw(g[t[0] as usize], g[t[1] as usize], g[t[2] as usize]))
    }

    fn third(&self, k: u32, u: u32, v: u32) -> u32 {
        let t = self.tris[k as usize];
        t[0] ^ t[1] ^ t[2] ^ u ^ v
    }

    /// The two triangles a flip of edge u v would make, if it is interior and the new
    /// edge does not exist yet.
    fn flip_candidate(&self, u: u32, v: u32) -> Option<(u32, u32, [u32; 3], [u32; 3])> {
        let (&k1, &k2) = (self.edge.get(&(u, v))?, self.edge.get(&(v, u))?);
        let x = self.third(k1, u, v);
        let y = self.third(k2, v, u);
        if self.edge.contains_key(&(x, y)) || self.edge.contains_key(&(y, x)) {
            return None;
        }
        Some((k1, k2, [y, v, x], [x, u, y]))
    }

    fn flip(&mut self, k1: u32, k2: u32, t1: [u32; 3], t2: [u32; 3]) {
        self.unset(k1);
        self.unset(k2);
        self.set(k1, t1);
        self.set(k2, t2);
        self.flips += 1;
    }

    /// Lowers the degree of Steiner vertex `v` by valid flips, then removes it at degree 3.
    fn try_remove(&mut self, v: u32) -> bool {
        loop {
            let ring: Vec<u32> = self.star[v as usize].clone();
            if ring.len() == 3 {
                let k = ring[0];
                let t = self.tris[k as usize];
                let i = t.iter().position(|&x| x == v).unwrap_or(0);
                let (a, b) = (t[(i + 1) % 3], t[(i + 2) % 3]);
                let Some(&next) = self.edge.get(&(v, b)) else {
                    return false;
                };
                let c = self.third(next, v, b);
                let new = [a, b, c];
                if !self.valid(new) {
                    return false;
                }
                for &k in &ring {
                    self.unset(k);
                    self.alive[k as usize] = false;
                }
                self.alive[ring[0] as usize] = true;
                self.set(ring[0], new);
                return true;
            }
            let mut done = false;
            for &k in &ring {
                let t = self.tris[k as usize];
                let i = t.iter().position(|&x| x == v).unwrap_or(0);
                let w = t[(i + 1) % 3];
                if let Some((k1, k2, t1, t2)) = self.flip_candidate(v, w) {
                    if self.valid(t1) && self.valid(t2) {
                        self.flip(k1, k2, t1, t2);
                        done = true;
                        break;
                    }
                }
            }
            if !done {
                return false;
            }
        }
    }

    fn quality(&self, t: [u32; 3]) -> f64 {
        self.g
            .iter()
            .map(|g| min_angle(g[t[0] as usize], g[t[1] as usize], g[t[2] as usize]))
            .fold(f64::INFINITY, f64::min)
    }

    fn flip_pass(&mut self) -> usize {
        let mut count = 0;
        let edges: Vec<(u32, u32)> = self.edge.keys().copied().filter(|&(u, v)| u < v).collect();
        for (u, v) in edges {
            let Some((k1, k2, t1, t2)) = self.flip_candidate(u, v) else {
                continue;
            };
            let before = self
                .quality(self.tris[k1 as usize])
                .min(self.quality(self.tris[k2 as usize]));
            let after = self.quality(t1).min(self.quality(t2));
            if after > before * (1.0 + 1e-9) && self.valid(t1) && self.valid(t2) {
                self.flip(k1, k2, t1, t2);
                count += 1;
            }
        }
        count
    }

    fn smooth_pass(&mut self) {
        for v in self.boundary..self.star.len() {
            let ring = &self.star[v];
            if ring.is_empty() {
                continue;
            }
            for gi in 0..2 {
                let g = &self.g[gi];
                let (mut s, mut m) = ([0.0, 0.0], 0.0);
                for &k in ring {
                    for &x in &self.tris[k as usize] {
                        if x as usize != v {
                            s[0] += g[x as usize][0];
                            s[1] += g[x as usize][1];
                            m += 1.0;
                        }
                    }
                }
                let p = [s[0] / m, s[1] / m];
                let ok = ring.iter().all(|&k| {
                    let t = self.tris[k as usize].map(|x| if x as usize == v { p } else { g[x as usize] });
                    ccw(t[0], t[1], t[2])
                });
                if ok {
                    self.g[gi][v] = p;
                }
            }
        }
    }

    fn angles(&self) -> (f64, f64) {
        let q: Vec<f64> = (0..self.tris.len())
            .filter(|&k| self.alive[k])
            .map(|k| self.quality(self.tris[k]))
            .collect();
        let min = q.iter().copied().fold(f64::INFINITY, f64::min);
        (
            min.to_degrees(),
            (q.iter().sum::<f64>() / q.len().max(1) as f64).to_degrees(),
        )
    }
}

/// Reduces the Steiner vertices and improves the triangles of a dissection, keeping both
/// geometries valid (the module doc lists the moves).
///
/// # Errors
/// [`DissectError::Invalid`] should the result fail its exact check (not expected:
/// every move was checked).
///
/// # Complexity
/// O(k·d) per reduction pass for k Steiner vertices of degree d, O(E) per flip or
/// smoothing pass.
pub fn improve(d: &Dissection, opts: &ImproveOptions) -> Result<(Dissection, ImproveStats), DissectError> {
    let t0 = std::time::Instant::now();
    let mut w = Work::new(d);
    let (min_before, mean_before) = w.angles();
    let nv = w.star.len() as u32;
    if opts.reduce {
        // A failed attempt leaves its flips in place, so later passes find new chances;
        // the first passes remove nearly all that can be, and a few bound the cost.
        for _ in 0..REDUCE_PASSES {
            let mut removed = 0;
            for v in w.boundary as u32..nv {
                if !w.star[v as usize].is_empty() && w.try_remove(v) {
                    removed += 1;
                }
            }
            if removed == 0 {
                break;
            }
        }
    }
    for _ in 0..opts.flip_passes {
        if w.flip_pass() == 0 {
            break;
        }
    }
    for _ in 0..opts.smooth_passes {
        w.smooth_pass();
    }
    let (min_after, mean_after) = w.angles();
    // Compact: keep vertices with triangles, in order (the boundary stays 0..n).
    let mut index = vec![u32::MAX; nv as usize];
    let mut keep = Vec::new();
    for (v, slot) in index.iter_mut().enumerate() {
        if v < w.boundary || !w.star[v].is_empty() {
            *slot = keep.len() as u32;
            keep.push(v);
        }
    }
    let tris: Vec<[u32; 3]> = (0..w.tris.len())
        .filter(|&k| w.alive[k])
        .map(|k| w.tris[k].map(|x| index[x as usize]))
        .collect();
    let topology = Topology::from_triangles(keep.len(), &tris).map_err(|e| DissectError::Invalid {
        polygon: Input::A,
        reason: e.to_string(),
    })?;
    let a = VertexData::from_vec(keep.iter().map(|&v| w.g[0][v]).collect());
    let b = VertexData::from_vec(keep.iter().map(|&v| w.g[1][v]).collect());
    let mut stats = d.stats;
    stats.triangles = tris.len();
    let out = Dissection::new(topology, a, b, d.boundary, stats)?;
    let s = ImproveStats {
        steiner_before: d.steiner(),
        steiner_after: out.steiner(),
        min_angle_before: min_before,
        min_angle_after: min_after,
        mean_min_angle_before: mean_before,
        mean_min_angle_after: mean_after,
        flips: w.flips,
        seconds: t0.elapsed().as_secs_f64(),
    };
    Ok((out, s))
}
