//! A mesh: one topology K with one geometry V (positions in space), and what depends on
//! both: which way each closed component faces, from the exact sign of its volume.

use rug::Rational;

use super::data::VertexData;
use super::error::MeshError;
use super::handles::{FaceId, VertexId};
use super::topology::Topology;
use crate::kernel::{exact, robust_safe_3, Point3, Sign, EPSILON};

/// A topology with vertex positions. Positions are finite (checked at construction).
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    /// Connectivity.
    pub topology: Topology,
    /// One position per vertex of `topology`.
    pub positions: VertexData<Point3>,
}

impl Mesh {
    /// Pairs a topology with positions.
    ///
    /// # Errors
    /// [`MeshError::VertexCountMismatch`] or [`MeshError::NonFiniteCoordinate`].
    pub fn new(topology: Topology, positions: VertexData<Point3>) -> Result<Mesh, MeshError> {
        if positions.len() != topology.vertex_count() {
            return Err(MeshError::VertexCountMismatch {
                positions: positions.len(),
                vertices: topology.vertex_count(),
            });
        }
        check_finite(positions.values())?;
        Ok(Mesh { topology, positions })
    }

    /// Builds and validates a triangle mesh from positions and counterclockwise triangles.
    ///
    /// # Errors
    /// Any [`MeshError`]: non-finite coordinates first, then the topology checks.
    pub fn from_triangles(positions: Vec<Point3>, triangles: &[[u32; 3]]) -> Result<Mesh, MeshError> {
        check_finite(&positions)?;
        let topology = Topology::from_triangles(positions.len(), triangles)?;
        Ok(Mesh {
            topology,
            positions: VertexData::from_vec(positions),
        })
    }

    /// Position of vertex `v`.
    #[inline]
    pub fn position(&self, v: VertexId) -> Point3 {
        self.positions[v]
    }

    /// The exact sign of the signed volume of each closed connected component (indexed by
    /// the labels of [`Topology::components`]), `None` for a component with boundary,
    /// which encloses nothing. Positive means the faces (counterclockwise corners) face
    /// outward; `Zero` is possible, e.g. for a flat component covered twice.
    ///
    /// Six times the volume is Σ det(a, b, c) over the triangles (a, b, c) (polygons as
    /// fans from their first corner). The float sum decides when it exceeds a rigorous
    /// error bound; otherwise the sum is formed exactly, so the sign is always right.
    ///
    /// # Errors
    /// [`MeshError::VertexCountMismatch`] or [`MeshError::NonFiniteCoordinate`] if the
    /// positions do not fit the topology.
    ///
    /// # Complexity
    /// O(V + H) for the float sums; a component whose sum the bound cannot decide costs
    /// one exact (GMP) determinant per triangle on top.
    pub fn volume_signs(&self) -> Result<Vec<Option<Sign>>, MeshError> {
        let t = &self.topology;
        if self.positions.len() != t.vertex_count() {
            return Err(MeshError::VertexCountMismatch {
                positions: self.positions.len(),
                vertices: t.vertex_count(),
            });
        }
        check_finite(self.positions.values())?;
        let filter = robust_safe_3(self.positions.values().as_flattened());
        let (faces, closed) = self.component_faces();
        Ok(faces
            .iter()
            .zip(closed)
            .map(|(faces, closed)| closed.then(|| self.volume_sign(faces, filter).0))
            .collect())
    }

    /// Which way each connected component faces ([`Mesh::volume_signs`] read as
    /// outward, inward or open).
    ///
    /// # Errors
    /// [`MeshError::ZeroVolume`] for a closed component of volume exactly 0, whose
    /// orientation is undefined; otherwise as [`Mesh::volume_signs`].
    pub fn facings(&self) -> Result<Vec<Facing>, MeshError> {
        let signs = self.volume_signs()?;
        signs
            .iter()
            .enumerate()
            .map(|(component, sign)| match sign {
                None => Ok(Facing::Open),
                Some(Sign::Positive) => Ok(Facing::Outward),
                Some(Sign::Negative) => Ok(Facing::Inward),
                Some(Sign::Zero) => Err(MeshError::ZeroVolume {
                    component,
                    face: self.first_face(component),
                }),
            })
            .collect()
    }

    /// The mesh with every inward-facing closed component reversed, and whether any was:
    /// what a morph or a space wants of meshes whose files face the wrong way.
    ///
    /// # Errors
    /// As [`Mesh::facings`].
    pub fn outward(&self) -> Result<(Mesh, bool), MeshError> {
        let inward: Vec<bool> = self.facings()?.iter().map(|&f| f == Facing::Inward).collect();
        if !inward.contains(&true) {
            return Ok((self.clone(), false));
        }
        let mesh = Mesh {
            topology: self.topology.reversed_components(&inward),
            positions: self.positions.clone(),
        };
        Ok((mesh, true))
    }

    /// The faces of each component, and whether it is closed.
    fn component_faces(&self) -> (Vec<Vec<FaceId>>, Vec<bool>) {
        let t = &self.topology;
        let components = t.components();
        let mut faces: Vec<Vec<FaceId>> = vec![Vec::new(); components.count];
        for (f, &c) in components.face.iter() {
            faces[c as usize].push(f);
        }
        let mut closed = vec![true; components.count];
        for h in t.halfedges().filter(|&h| t.is_boundary_halfedge(h)) {
            closed[components.face[t.face(h.twin())] as usize] = false;
        }
        (faces, closed)
    }

    /// The smallest face of a component (labels are in order of it), for error messages.
    fn first_face(&self, component: usize) -> FaceId {
        let labels = self.topology.components().face;
        let first = labels.values().iter().position(|&c| c as usize == component);
        first.map_or(FaceId::NONE, FaceId::new)
    }

    /// The exact sign of 6 × the signed volume of the surface made of `faces`,
    /// Σ det(a, b, c) over its triangles (polygons as fans from their first corner), and
    /// whether the exact sum was needed. For a closed surface the sum does not depend on
    /// the origin. The coordinates must be finite.
    ///
    /// The float sum is certain when it exceeds its error bound. That bound is only
    /// rigorous without overflow or underflow, so the filter is used only when every
    /// coordinate is 0 or of magnitude in [2⁻²⁰⁰, 2²⁰⁰] (the caller says so in `filter`);
    /// otherwise, or when the sum is within the bound, the sum is formed exactly from the
    /// `f64`s (dyadic rationals) with GMP.
    fn volume_sign(&self, faces: &[FaceId], filter: bool) -> (Sign, bool) {
        if filter {
            let (mut sum, mut permanent, mut n) = (0.0, 0.0, 0usize);
            for [a, b, c] in self.fan(faces) {
                let m = [
                    b[1] * c[2] - b[2] * c[1],
                    b[2] * c[0] - b[0] * c[2],
                    b[0] * c[1] - b[1] * c[0],
                ];
                let pm = [
                    (b[1] * c[2]).abs() + (b[2] * c[1]).abs(),
                    (b[2] * c[0]).abs() + (b[0] * c[2]).abs(),
                    (b[0] * c[1]).abs() + (b[1] * c[0]).abs(),
                ];
                sum += a[0] * m[0] + a[1] * m[1] + a[2] * m[2];
                permanent += a[0].abs() * pm[0] + a[1].abs() * pm[1] + a[2].abs() * pm[2];
                n += 1;
            }
            // Each determinant is off by at most γ₅ times its permanent (five roundings on
            // the way to each product term), and summing n of them adds γₙ₋₁ of their
            // absolute sum: γₙ₊₄·P with γₖ = kε / (1 − kε). The factor 4 instead of 1
            // covers the denominator and the rounding of the permanent sum P itself.
            let bound = 4.0 * (n as f64 + 4.0) * EPSILON * permanent;
            if sum.abs() > bound {
                return (Sign::of(sum), false);
            }
        }
        let mut sum = Rational::new();
        for p in self.fan(faces) {
            let [Some(a), Some(b), Some(c)] = p.map(exact::rational3) else {
                // A non-finite coordinate (which `facings` rules out) has no exact value:
                // Zero, as in the exact kernel.
                return (Sign::Zero, true);
            };
            sum += exact::dot(&a, &exact::cross(&b, &c));
        }
        (exact::sign_of(&sum), true)
    }

    /// The corner positions of every triangle of `faces` (a polygon as the fan from its
    /// first corner).
    fn fan<'a>(&'a self, faces: &'a [FaceId]) -> impl Iterator<Item = [Point3; 3]> + 'a {
        let (t, p) = (&self.topology, &self.positions);
        faces.iter().flat_map(move |&f| {
            let h0 = t.face_halfedge(f);
            let (a, last) = (p[t.origin(h0)], t.prev(h0));
            t.loop_from(t.next(h0))
                .take_while(move |&h| h != last)
                .map(move |h| [a, p[t.origin(h)], p[t.target(h)]])
        })
    }
}

/// Checks that every coordinate is finite.
///
/// # Errors
/// [`MeshError::NonFiniteCoordinate`] for the first NaN or infinity.
pub fn check_finite(positions: &[Point3]) -> Result<(), MeshError> {
    for (i, p) in positions.iter().enumerate() {
        for (axis, &value) in p.iter().enumerate() {
            if !value.is_finite() {
                return Err(MeshError::NonFiniteCoordinate {
                    vertex: VertexId(i as u32),
                    axis,
                    value,
                });
            }
        }
    }
    Ok(())
}

/// Which way a connected component of a mesh faces; see [`Mesh::facings`].
///
/// A closed mesh facing inward has a sphere embedding that is the mirror image of an
/// outward one's, so its features cannot be aligned with an outward mesh's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Facing {
    /// Closed, with positive signed volume: the faces' normals point out of the solid.
    Outward,
    /// Closed, with negative signed volume: the normals point in (reversing the faces
    /// with [`Topology::reversed_components`] turns it outward).
    Inward,
    /// Has boundary, so it encloses no volume and faces neither way.
    Open,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Outward from (0,0,0), e₁, e₂, e₃.
    const TETRA: [[u32; 3]; 4] = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]];

    fn mesh(positions: Vec<Point3>, triangles: &[[u32; 3]]) -> Mesh {
        Mesh::from_triangles(positions, triangles).expect("valid mesh")
    }

    fn tetra(scale: f64, offset: f64) -> Mesh {
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        mesh(p.map(|q| q.map(|x| x * scale + offset)).to_vec(), &TETRA)
    }

    /// The plain float sum Σ det(a, b, c) that the filter must not trust blindly.
    fn naive_sum(m: &Mesh) -> f64 {
        let all: Vec<FaceId> = m.topology.faces().collect();
        m.fan(&all)
            .map(|[a, b, c]| crate::kernel::vec::dot(a, crate::kernel::vec::cross(b, c)))
            .sum()
    }

    fn sign(m: &Mesh) -> (Sign, bool) {
        let all: Vec<FaceId> = m.topology.faces().collect();
        m.volume_sign(&all, robust_safe_3(m.positions.values().as_flattened()))
    }

    #[test]
    fn a_plain_tetrahedron_is_decided_by_the_filter() {
        let m = tetra(1.0, 0.0);
        assert_eq!(sign(&m), (Sign::Positive, false));
        assert_eq!(m.facings(), Ok(vec![Facing::Outward]));
        let inward = Mesh::new(m.topology.reversed(), m.positions.clone()).expect("same size");
        assert_eq!(inward.facings(), Ok(vec![Facing::Inward]));
    }

    #[test]
    fn far_from_the_origin_the_exact_sum_decides() {
        // 6V = 1, but each det(a, b, c) is about 2⁸¹ and the float sum has the wrong sign.
        let m = tetra(1.0, 2f64.powi(27) + 1.0);
        let naive = naive_sum(&m);
        assert!(
            naive < 0.0,
            "the float sum {naive:e} should have the wrong sign here"
        );
        assert_eq!(sign(&m), (Sign::Positive, true));
        let inward = Mesh::new(m.topology.reversed(), m.positions.clone()).expect("same size");
        assert_eq!(inward.facings(), Ok(vec![Facing::Inward]));
    }

    #[test]
    fn huge_and_tiny_coordinates_are_decided_exactly() {
        // Products overflow (∞ − ∞ = NaN) or underflow (to 0) in floating point.
        for scale in [2f64.powi(600), 2f64.powi(-600)] {
            let m = tetra(scale, scale);
            let naive = naive_sum(&m);
            assert!(
                naive.is_nan() || naive == 0.0,
                "scale {scale:e}: float sum {naive:e}"
            );
            assert_eq!(sign(&m), (Sign::Positive, true), "scale {scale:e}");
        }
        // A needle mixing both: 6V = 2⁻⁶⁰⁰ · 2⁻⁶⁰⁰ · 2⁶⁰⁰ > 0, but the float sum is 0.
        let (s, l) = (2f64.powi(-600), 2f64.powi(600));
        let m = mesh(vec![[l, 0.0, 0.0], [l, 0.0, s], [l, s, 0.0], [0.0; 3]], &TETRA);
        assert_eq!(naive_sum(&m), 0.0);
        assert_eq!(sign(&m), (Sign::Positive, true));
        assert_eq!(m.facings(), Ok(vec![Facing::Outward]));
    }

    #[test]
    fn a_flat_doubly_covered_square_has_no_orientation() {
        // A square in the plane z = 0.7, covered on top by one diagonal and underneath by
        // the other: closed (a sphere), volume exactly 0, float sum rounding noise.
        let p = [[0.1, 0.2], [1.7, 0.3], [1.9, 1.1], [0.3, 1.3]].map(|[x, y]| [x, y, 0.7]);
        let square = [[0, 1, 2], [0, 2, 3], [1, 0, 3], [1, 3, 2]];
        let m = mesh(p.to_vec(), &square);
        assert!(m.topology.is_sphere());
        assert_ne!(naive_sum(&m), 0.0, "the float sum should be noise, not 0");
        assert_eq!(sign(&m), (Sign::Zero, true));
        assert_eq!(m.volume_signs(), Ok(vec![Some(Sign::Zero)]));
        // As the second component, next to an outward tetrahedron.
        let mut positions = tetra(1.0, 0.0).positions.into_vec();
        positions.extend(p);
        let faces: Vec<[u32; 3]> = TETRA
            .iter()
            .chain(&square.map(|f| f.map(|v| v + 4)))
            .copied()
            .collect();
        let two = mesh(positions, &faces);
        assert_eq!(
            two.facings(),
            Err(MeshError::ZeroVolume {
                component: 1,
                face: FaceId(4)
            })
        );
    }

    #[test]
    fn components_with_boundary_are_open_and_each_component_counts_alone() {
        // An inward tetrahedron, an open triangle, an outward tetrahedron far away (the
        // two tetrahedra's volumes must not be summed).
        let big = tetra(8.0, 100.0);
        let small = tetra(1.0, 0.0);
        let mut positions = small.positions.into_vec();
        positions.extend([[5.0, 0.0, 0.0], [6.0, 0.0, 0.0], [5.0, 1.0, 0.0]]);
        positions.extend(big.positions.values());
        let mut faces: Vec<[u32; 3]> = TETRA.map(|[a, b, c]| [a, c, b]).to_vec();
        faces.push([4, 5, 6]);
        faces.extend(TETRA.map(|f| f.map(|v| v + 7)));
        let m = mesh(positions, &faces);
        assert_eq!(
            m.facings(),
            Ok(vec![Facing::Inward, Facing::Open, Facing::Outward])
        );
        let fixed = m.topology.reversed_components(&[true, false, false]);
        let fixed = Mesh::new(fixed, m.positions.clone()).expect("same size");
        assert_eq!(
            fixed.facings(),
            Ok(vec![Facing::Outward, Facing::Open, Facing::Outward])
        );
    }

    #[test]
    fn polygons_count_as_fans() {
        // A cube of quads, outward.
        let p: Vec<Point3> = (0..8)
            .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, (i >> 2) as f64])
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let offsets: Vec<usize> = (0..=6).map(|f| 4 * f).collect();
        let t = Topology::from_polygons(8, &offsets, quads.as_flattened()).expect("cube");
        let m = Mesh::new(t, VertexData::from_vec(p)).expect("cube");
        assert_eq!(m.facings(), Ok(vec![Facing::Outward]));
        let r = Mesh::new(m.topology.reversed(), m.positions.clone()).expect("cube");
        assert_eq!(r.facings(), Ok(vec![Facing::Inward]));
    }

    #[test]
    fn inconsistent_positions_are_errors_not_panics() {
        let mut m = tetra(1.0, 0.0);
        m.positions.values_mut()[2][1] = f64::NAN;
        assert!(matches!(m.facings(), Err(MeshError::NonFiniteCoordinate { .. })));
        m.positions = VertexData::from_vec(vec![[0.0; 3]; 3]);
        assert!(matches!(m.facings(), Err(MeshError::VertexCountMismatch { .. })));
    }
}
