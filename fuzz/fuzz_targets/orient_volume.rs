//! Differential fuzzing of the exact volume sign behind `shapespace orient`
//! (`Mesh::volume_signs`, `Mesh::facings`, `Topology::reversed_components`) on closed
//! meshes built from bytes: octahedra and small random sphere triangulations, each
//! component moved by its own power-of-two scale and offset, some vertices replaced by
//! raw f64 bits (the whole exponent range, where the float filter must stand aside) or
//! flattened onto z = 0 (volumes near or exactly 0), and an optional open component.
//!
//! Invariants: no panic; each closed component's sign equals the sign of its volume summed
//! exactly with `rug` here; open components are `None`; `facings` is an error exactly when
//! some closed component has volume 0; reversing chosen components negates exactly their
//! signs, keeps every position, and reversing them again gives the original topology.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use rug::Rational;
use shapespace::gen::{octahedron, random_sphere};
use shapespace::kernel::{exact, Point3, Sign};
use shapespace::mesh::{FaceId, Mesh, Topology};

#[derive(Arbitrary, Debug)]
enum Shape {
    Octahedron,
    /// A random Delaunay sphere of 4 + `n % 40` vertices.
    Sphere {
        n: u8,
        seed: u64,
    },
}

#[derive(Arbitrary, Debug)]
struct Component {
    shape: Shape,
    /// Every coordinate times 2^`scale` (then offset).
    scale: i8,
    /// Added to every coordinate: `m` · 2^`e`.
    offset: [(i8, i8); 3],
    /// Vertex (mod count) and the raw bits of its new coordinates.
    raw: Vec<(u8, [u64; 3])>,
    /// Put every vertex on z = 0 (a closed surface of volume exactly 0).
    flatten: bool,
    inward: bool,
}

#[derive(Arbitrary, Debug)]
struct Input {
    components: Vec<Component>,
    /// Add an open triangle as a last component.
    open: bool,
    /// Which components to reverse (bit k: component k).
    reverse: u16,
}

fn pow2(e: i32) -> f64 {
    f64::from_bits(((e.clamp(-1022, 1023) + 1023) as u64) << 52)
}

/// Builds the component's positions and triangles, or `None` when it fails to generate.
fn build(c: &Component) -> Option<(Vec<Point3>, Vec<[u32; 3]>)> {
    let mesh = match c.shape {
        Shape::Octahedron => octahedron(),
        Shape::Sphere { n, seed } => random_sphere(4 + usize::from(n % 40), seed).ok()?,
    };
    let s = pow2(i32::from(c.scale) * 4);
    let off: Vec<f64> = c
        .offset
        .iter()
        .map(|&(m, e)| f64::from(m) * pow2(i32::from(e)))
        .collect();
    let mut p: Vec<Point3> = mesh
        .positions
        .values()
        .iter()
        .map(|q| [0, 1, 2].map(|k| q[k] * s + off[k]))
        .collect();
    for &(v, bits) in c.raw.iter().take(4) {
        let n = p.len();
        p[usize::from(v) % n] = bits.map(|b| {
            let x = f64::from_bits(b);
            if x.is_finite() {
                x
            } else {
                0.0
            }
        });
    }
    if c.flatten {
        p.iter_mut().for_each(|q| q[2] = 0.0);
    }
    if p.iter().flatten().any(|x| !x.is_finite()) {
        return None;
    }
    let mut t = mesh.topology.triangles();
    if c.inward {
        t.iter_mut().for_each(|f| f.swap(1, 2));
    }
    Some((p, t))
}

/// The exact sign of Σ det(a, b, c) over `faces`.
fn reference(m: &Mesh, faces: &[FaceId]) -> Sign {
    let mut sum = Rational::new();
    for &f in faces {
        let [a, b, c] = m
            .topology
            .triangle(f)
            .map(|v| exact::rational3(m.positions[v]).expect("finite"));
        sum += exact::dot(&a, &exact::cross(&b, &c));
    }
    exact::sign_of(&sum)
}

fuzz_target!(|input: Input| {
    let mut positions: Vec<Point3> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    for c in input.components.iter().take(4) {
        let Some((p, t)) = build(c) else { return };
        let base = positions.len() as u32;
        positions.extend(p);
        triangles.extend(t.iter().map(|f| f.map(|v| v + base)));
    }
    if input.open {
        let base = positions.len() as u32;
        positions.extend([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        triangles.push([base, base + 1, base + 2]);
    }
    if triangles.is_empty() {
        return;
    }
    let Ok(mesh) = Mesh::from_triangles(positions, &triangles) else {
        return;
    };
    let signs = mesh.volume_signs().expect("finite positions of the right count");
    let labels = mesh.topology.components();
    assert_eq!(signs.len(), labels.count);
    let mut faces: Vec<Vec<FaceId>> = vec![Vec::new(); labels.count];
    for (f, &c) in labels.face.iter() {
        faces[c as usize].push(f);
    }
    let t: &Topology = &mesh.topology;
    let mut closed = vec![true; labels.count];
    for h in t.halfedges().filter(|&h| t.is_boundary_halfedge(h)) {
        closed[labels.face[t.face(h.twin())] as usize] = false;
    }
    for c in 0..labels.count {
        if closed[c] {
            assert_eq!(signs[c], Some(reference(&mesh, &faces[c])), "component {c}");
        } else {
            assert_eq!(signs[c], None, "open component {c}");
        }
    }
    let zero = signs.contains(&Some(Sign::Zero));
    assert_eq!(mesh.facings().is_err(), zero);

    let reverse: Vec<bool> = (0..labels.count)
        .map(|c| c < 16 && input.reverse >> c & 1 == 1)
        .collect();
    let flipped = Mesh::new(t.reversed_components(&reverse), mesh.positions.clone()).expect("same vertices");
    assert_eq!(flipped.topology.validate(), Ok(()));
    let after = flipped.volume_signs().expect("finite");
    for c in 0..labels.count {
        let want = if reverse[c] {
            signs[c].map(Sign::reversed)
        } else {
            signs[c]
        };
        assert_eq!(after[c], want, "component {c} after reversal");
    }
    assert_eq!(&flipped.topology.reversed_components(&reverse), t);
});
