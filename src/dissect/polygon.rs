//! Simple polygons: reading (`x y` per line, or the boundary of a flat disk mesh),
//! the exact simplicity check and the exact orientation.

use super::DissectError;
use crate::embed::simple_polygon;
use crate::kernel::plane::{lex_cmp, orient2d};
use crate::kernel::{Point2, Sign};
use crate::mesh::io::load;
use crate::mesh::Input;
use std::path::Path;

/// A simple polygon, counterclockwise, as its vertices in order (the closing edge runs
/// from the last vertex back to the first). The constructor is the check.
#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    points: Vec<Point2>,
    reversed: bool,
}

impl Polygon {
    /// Checks exactly that `points` is a simple polygon and orients it counterclockwise.
    /// `name` (Input::A, Input::B) labels errors.
    ///
    /// # Errors
    /// [`DissectError::TooFew`], or [`DissectError::NotSimple`] for two edges that meet
    /// improperly (also a repeated vertex or an edge folding back onto its neighbour).
    ///
    /// # Complexity
    /// O(n log n + P), P the pairs of edges whose x-extents overlap.
    pub fn new(mut points: Vec<Point2>, name: Input) -> Result<Polygon, DissectError> {
        if points.len() < 3 {
            return Err(DissectError::TooFew { count: points.len() });
        }
        if points.iter().any(|p| !(p[0].is_finite() && p[1].is_finite())) {
            return Err(DissectError::NotSimple {
                polygon: name,
                edges: (0, 0),
            });
        }
        simple_polygon(&points).map_err(|edges| DissectError::NotSimple { polygon: name, edges })?;
        // At the lexicographically smallest vertex the corner is convex, and (the polygon
        // being simple) not straight: its orientation is the polygon's.
        let n = points.len();
        let m = (0..n).min_by(|&i, &j| lex_cmp(points[i], points[j])).unwrap_or(0);
        let reversed = orient2d(points[(m + n - 1) % n], points[m], points[(m + 1) % n]) == Sign::Negative;
        if reversed {
            // Counterclockwise from the input's first vertex: p0, p(n-1), …, p1.
            points.reverse();
            points.rotate_right(1);
        }
        Ok(Polygon { points, reversed })
    }

    /// The same polygon with vertex `k` first (simplicity does not depend on where the
    /// cycle starts, so nothing is re-checked).
    pub fn rotated(&self, k: usize) -> Polygon {
        let mut points = self.points.clone();
        let n = points.len();
        points.rotate_left(k % n);
        Polygon {
            points,
            reversed: self.reversed,
        }
    }

    /// The vertices, counterclockwise.
    pub fn points(&self) -> &[Point2] {
        &self.points
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Never true: a polygon has at least three vertices.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// True when the input was clockwise and was reversed: the vertices are then taken
    /// counterclockwise from the input's first, so input vertex `i` is vertex
    /// `(n − i) mod n` here (see [`Self::index_of_input`]).
    pub fn was_reversed(&self) -> bool {
        self.reversed
    }

    /// The index here of the input's vertex `i`.
    pub fn index_of_input(&self, i: usize) -> usize {
        if self.reversed {
            (self.points.len() - i % self.points.len()) % self.points.len()
        } else {
            i
        }
    }
}

/// Parses a polygon text: one `x y` per line; blank lines and lines starting with `#`
/// are skipped. Returns the points (not yet checked for simplicity).
///
/// # Errors
/// [`DissectError::BadLine`] for a line that is not two finite numbers.
pub fn parse_points(text: &[u8]) -> Result<Vec<Point2>, DissectError> {
    let mut points = Vec::new();
    for (k, line) in text.split(|&c| c == b'\n').enumerate() {
        let line = String::from_utf8_lossy(line);
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = || DissectError::BadLine { line: k + 1 };
        let mut it = line.split_whitespace().map(str::parse::<f64>);
        let (Some(Ok(x)), Some(Ok(y)), None) = (it.next(), it.next(), it.next()) else {
            return Err(bad());
        };
        if !(x.is_finite() && y.is_finite()) {
            return Err(bad());
        }
        points.push([x, y]);
    }
    Ok(points)
}

/// Reads a polygon: a mesh file (`.off`, `.obj`, `.ply`) is taken by its boundary (it
/// must be a flat disk: one boundary loop, every z equal); anything else is a text of
/// `x y` lines ([`parse_points`]).
///
/// # Errors
/// Unreadable or malformed files, a mesh that is not a flat disk, and the errors of
/// [`Polygon::new`].
pub fn read_polygon(path: &Path, name: Input) -> Result<Polygon, DissectError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let points = if matches!(ext.as_deref(), Some("off" | "obj" | "ply")) {
        let mesh = load(path)?;
        let t = &mesh.topology;
        let not = |reason| DissectError::NotFlatDisk {
            path: path.to_path_buf(),
            reason,
        };
        if t.boundary_loop_count() != 1 {
            return Err(not("not exactly one boundary loop"));
        }
        let z0 = mesh.positions.values().first().map_or(0.0, |p| p[2]);
        if mesh.positions.values().iter().any(|p| p[2] != z0) {
            return Err(not("not flat (z varies)"));
        }
        let ring = crate::param::disk::boundary_loop(t).ok_or(not("no boundary"))?;
        ring.iter()
            .map(|&v| [mesh.positions[v][0], mesh.positions[v][1]])
            .collect()
    } else {
        let text = std::fs::read(path).map_err(|source| DissectError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        parse_points(&text)?
    };
    Polygon::new(points, name)
}
