//! Random triangulations in the unit square (z = 0), by spade's Delaunay and constrained
//! Delaunay triangulations. Spade decides with exact predicates, and [`check_plane`] then
//! re-checks the result with ours.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use spade::{ConstrainedDelaunayTriangulation, DelaunayTriangulation, HasPosition, Triangulation};

use super::{check_plane, compact, pick, rng, snap_index, spatially_ordered, GenError, GenOptions, Relation};
use crate::kernel::Point3;
use crate::mesh::{Mesh, VertexId};

/// A point handed to spade, remembering its index in our point list (spade may reorder
/// and merges exact duplicates).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Site {
    pub(crate) pos: spade::Point2<f64>,
    pub(crate) index: u32,
}

impl HasPosition for Site {
    type Scalar = f64;
    fn position(&self) -> spade::Point2<f64> {
        self.pos
    }
}

/// The Delaunay triangulation of `n` uniformly random points of the unit square
/// [0, 1)², counterclockwise faces, z = 0. Deterministic in `seed`.
///
/// # Errors
/// [`GenError::TooFewPoints`] for `n < 3`.
pub fn random_plane(n: usize, seed: u64) -> Result<Mesh, GenError> {
    plane(n, seed, &GenOptions::default())
}

/// A triangulation of `n` new random points of the unit square, with the degenerate
/// options of [`GenOptions`]:
/// - `snap: Some(k)`: the new points are rounded to multiples of `1/k` (coincident points
///   merged), giving many collinear and cocircular points;
/// - [`Relation::ShareVertices`]: a random `fraction` of the other mesh's vertices joins the
///   new points bit-exactly (Delaunay of the union);
/// - [`Relation::ShareEdges`]: a random `fraction` of the other mesh's edges (and their
///   endpoints) join as constraints of a constrained Delaunay triangulation; an edge is
///   kept whole unless a new point lies exactly on it (then it is split there).
///
/// # Errors
/// More than [`super::MAX_POINTS`] points, bad options, too few distinct points, a
/// non-planar other mesh, or crossing constraints.
pub fn plane(n: usize, seed: u64, opts: &GenOptions<'_>) -> Result<Mesh, GenError> {
    super::check_point_count(n)?;
    opts.validate()?;
    let mut r = rng(seed, 0);
    let mut points: Vec<[f64; 2]> = (0..n).map(|_| random_point(&mut r, opts.snap)).collect();
    let mut constraints: Vec<Constraint> = Vec::new();
    match opts.relation {
        Relation::None => {}
        Relation::ShareVertices { other, fraction } => {
            let coords = planar_coords(other)?;
            for i in pick(&mut r, coords.len(), fraction) {
                points.push(coords[i]);
            }
        }
        Relation::ShareEdges { other, fraction } => {
            let coords = planar_coords(other)?;
            let t = &other.topology;
            for e in pick(&mut r, t.edge_count(), fraction) {
                let h = crate::mesh::EdgeId(e as u32).halfedge();
                let (a, b) = (t.origin(h), t.target(h));
                let base = points.len();
                points.push(coords[a.index()]);
                points.push(coords[b.index()]);
                constraints.push(Constraint {
                    points: [base, base + 1],
                    other: [a, b],
                });
            }
        }
    }
    if points.len() < 3 {
        return Err(GenError::TooFewPoints {
            domain: "the plane",
            n: points.len(),
            min: 3,
        });
    }
    let mesh = triangulate(&points, &constraints)?;
    check_plane(&mesh)?;
    Ok(mesh)
}

fn random_point(r: &mut ChaCha8Rng, snap: Option<u32>) -> [f64; 2] {
    let p: [f64; 2] = [r.random(), r.random()];
    match snap {
        None => p,
        Some(k) => p.map(|x| snap_index(x, k) as f64 / f64::from(k)),
    }
}

/// The other mesh's vertices as plane points, checking z = 0.
pub(crate) fn planar_coords(other: &Mesh) -> Result<Vec<[f64; 2]>, GenError> {
    other
        .positions
        .values()
        .iter()
        .enumerate()
        .map(|(i, p)| {
            if p[2] == 0.0 {
                Ok([p[0], p[1]])
            } else {
                Err(GenError::NotPlanar {
                    vertex: VertexId(i as u32),
                    z: p[2],
                })
            }
        })
        .collect()
}

/// A constraint edge: two indices into the point list, and the other mesh's vertices it
/// came from (for error messages).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Constraint {
    pub(crate) points: [usize; 2],
    pub(crate) other: [VertexId; 2],
}

/// Delaunay (or, with constraints, constrained Delaunay) triangulation of `points`.
/// Exact duplicates are merged by spade; unused points are dropped.
pub(crate) fn triangulate(points: &[[f64; 2]], constraints: &[Constraint]) -> Result<Mesh, GenError> {
    let sites: Vec<Site> = points
        .iter()
        .enumerate()
        .map(|(i, p)| Site {
            pos: spade::Point2::new(p[0], p[1]),
            index: i as u32,
        })
        .collect();
    let err = |e: spade::InsertionError| GenError::Triangulation(format!("{e:?}"));
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    if constraints.is_empty() {
        let dt = DelaunayTriangulation::<Site>::bulk_load(sites).map_err(err)?;
        for f in dt.inner_faces() {
            triangles.push(f.vertices().map(|v| v.data().index));
        }
    } else {
        let mut cdt = ConstrainedDelaunayTriangulation::<Site>::new();
        let mut handles = Vec::with_capacity(sites.len());
        for s in sites {
            handles.push(cdt.insert(s).map_err(err)?);
        }
        for c in constraints {
            let (ha, hb) = (handles[c.points[0]], handles[c.points[1]]);
            if ha == hb {
                continue;
            }
            if !cdt.can_add_constraint(ha, hb) {
                return Err(GenError::ConstraintConflict {
                    a: c.other[0],
                    b: c.other[1],
                });
            }
            cdt.add_constraint(ha, hb);
        }
        for f in cdt.inner_faces() {
            triangles.push(f.vertices().map(|v| v.data().index));
        }
    }
    if triangles.is_empty() {
        return Err(GenError::Triangulation("all points are collinear".into()));
    }
    let all: Vec<Point3> = points.iter().map(|p| [p[0], p[1], 0.0]).collect();
    let positions = compact(&all, &mut triangles);
    Ok(spatially_ordered(&Mesh::from_triangles(positions, &triangles)?))
}
