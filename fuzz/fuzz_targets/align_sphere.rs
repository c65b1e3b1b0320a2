//! Fuzzes feature alignment on pairs of sphere embeddings built from bytes, with the
//! feature pairs given as a features file (so the parser is fuzzed too).
//!
//! Each embedding is a seeded random Delaunay sphere (`gen::random_sphere`, its own
//! directions), optionally snapped to a coarse grid before the triangulation (degenerate
//! but valid) or after it (often no longer an embedding: `align` must say so); B may be
//! A's mesh, and may be turned by a seeded random rotation. The features file is
//! arbitrary text, pairs `ia ib` from bytes (indices reduced modulo the vertex counts, so
//! repeats and every order are common), or up to 12 seeded random pairs, which may pair
//! each vertex with itself (consistent when B is A).
//!
//! `align_refining` runs, with `refine` allowed to split edges of B (without, it is
//! `align`).
//!
//! Invariants: no panic; a text the parser accepts names existing, distinct vertices; and
//! whenever `align` succeeds, its result is an embedding (the exact `check_sphere`),
//! every feature of B sits bitwise on its partner in A, every direction is finite, and
//! the report counts every feature placed. A refined B is a valid topology with one new
//! vertex and two new faces per split, each new vertex joined to both ends of its split
//! edge, and the same invariants hold on it.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use shapespace::align::{
    align_refining, parse_features, AlignOptions, LayoutOptions, WarpOptions, MAX_REFINEMENTS,
};
use shapespace::gen::{self, GenOptions};
use shapespace::mesh::Mesh;
use shapespace::embed::{check_sphere, SphereEmbedding};

#[derive(Arbitrary, Debug)]
struct Sphere {
    /// Vertex count 6..=69.
    n: u8,
    seed: u64,
    /// Snap directions to multiples of 2^-k (k = 1..=4): before the triangulation
    /// (`GenOptions::snap`, an embedding full of coplanar and cocircular points), or with
    /// `.1` after it (often no longer an embedding).
    snap: Option<(u8, bool)>,
}

#[derive(Arbitrary, Debug)]
enum Features {
    Text(String),
    Pairs(Vec<(u8, u8)>),
    /// `count % 13` pairs of vertices drawn from a seeded generator (repeats possible);
    /// with `same`, pairs `v v` (consistent when B is A, turned: see `Input::b_is_a`).
    Seeded {
        count: u8,
        seed: u64,
        same: bool,
    },
}

#[derive(Arbitrary, Debug)]
struct Input {
    a: Sphere,
    b: Sphere,
    /// B is A's mesh (before the turn), not `b`.
    b_is_a: bool,
    /// Seed of a random rotation of B (`gen::rotate_sphere`; skipped if B is no embedding).
    turn: Option<u64>,
    features: Features,
    rotate: bool,
    check_order: bool,
    layout: bool,
    refine: bool,
}

fn sphere(s: &Sphere) -> Option<Mesh> {
    let n = 6 + usize::from(s.n % 64);
    let Some((k, after)) = s.snap else {
        return gen::random_sphere(n, s.seed).ok();
    };
    let grid = 1u32 << (1 + k % 4);
    if !after {
        let opts = GenOptions {
            snap: Some(grid),
            ..GenOptions::default()
        };
        return gen::sphere(n, s.seed, &opts).ok();
    }
    let mut m = gen::random_sphere(n, s.seed).ok()?;
    let scale = f64::from(grid);
    for p in m.positions.values_mut() {
        *p = p.map(|x| (x * scale).round() / scale);
    }
    Some(m)
}

fuzz_target!(|input: Input| {
    let (Some(a), Some(mut b)) = (
        sphere(&input.a),
        if input.b_is_a {
            sphere(&input.a)
        } else {
            sphere(&input.b)
        },
    ) else {
        return;
    };
    if let Some(seed) = input.turn {
        if let Ok(turned) = gen::rotate_sphere(&b, seed) {
            b = turned;
        }
    }
    let (na, nb) = (a.topology.vertex_count(), b.topology.vertex_count());
    let text = match &input.features {
        Features::Text(t) => t.clone(),
        Features::Pairs(p) => p
            .iter()
            .take(12)
            .map(|&(i, j)| format!("{} {}\n", usize::from(i) % na, usize::from(j) % nb))
            .collect(),
        Features::Seeded { count, seed, same } => {
            // A 64-bit LCG is enough to spread the indices.
            let mut x = *seed;
            let mut next = |n: usize| {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (x >> 33) as usize % n
            };
            (0..count % 13)
                .map(|_| {
                    let i = next(na);
                    let j = if *same { i % nb } else { next(nb) };
                    format!("{i} {j}\n")
                })
                .collect()
        }
    };
    let Ok(pairs) = parse_features(&text, na, nb) else {
        return;
    };
    let (mut seen_a, mut seen_b) = (vec![false; na], vec![false; nb]);
    for p in &pairs {
        assert!(
            p.a.index() < na && p.b.index() < nb,
            "parsed an index out of range"
        );
        assert!(
            !seen_a[p.a.index()] && !seen_b[p.b.index()],
            "parsed a repeated vertex"
        );
        seen_a[p.a.index()] = true;
        seen_b[p.b.index()] = true;
    }
    let opts = AlignOptions {
        rotate: input.rotate,
        check_order: input.check_order,
        layout: input.layout.then(LayoutOptions::default),
        // Few iterations: the invariants hold for any budget, and runs stay fast.
        warp: WarpOptions {
            max_iterations: 40,
            ..WarpOptions::default()
        },
        // Without `refine` this is `align` itself.
        max_refinements: if input.refine { MAX_REFINEMENTS } else { 0 },
    };
    // Inputs that are not embeddings are refused before the alignment (the typed entry).
    let (Ok(ea), Ok(eb)) = (
        SphereEmbedding::new(a.topology.clone(), a.positions.clone()),
        SphereEmbedding::new(b.topology.clone(), b.positions.clone()),
    ) else {
        return;
    };
    let result = align_refining(&ea, &eb, &pairs, &opts, &mut |_, _| {}).map(|(r, report)| {
        let m = r.embedding.into_mesh();
        (m.topology, m.positions, r.splits, report)
    });
    let Ok((topology, dirs, splits, report)) = result else {
        return;
    };
    assert_eq!(topology.validate(), Ok(()));
    assert_eq!(topology.vertex_count(), nb + splits.len());
    assert_eq!(topology.face_count(), b.topology.face_count() + 2 * splits.len());
    for s in &splits {
        assert!(s
            .ends
            .iter()
            .all(|e| topology.neighbors(s.vertex).any(|x| x == *e)));
    }
    assert_eq!(dirs.len(), topology.vertex_count());
    if let Err(e) = check_sphere(&topology, &dirs) {
        panic!("align returned a non-embedding: {e}");
    }
    for p in &pairs {
        let (x, y) = (dirs[p.b], a.positions[p.a]);
        assert_eq!(
            x.map(f64::to_bits),
            y.map(f64::to_bits),
            "feature {:?} not on its target",
            p
        );
    }
    assert!(dirs.values().iter().all(|d| d.iter().all(|c| c.is_finite())));
    assert_eq!(report.placed, pairs.len());
});
