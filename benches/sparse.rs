//! The sparse solver beside faer 0.24's own sparse Cholesky (`Llt`, supernodal) and LU
//! (partial pivoting), phase by phase: analysis (ordering + symbolic), numeric
//! factorization, and a solve for 3 right-hand sides.
//!
//! Systems (about 100k unknowns each):
//! - `disk-tutte` and `disk-mean-value`: the fixed-boundary systems `param` solves on the
//!   100k grid disk of `benches/param.rs` (uniform weights: SPD, Cholesky; mean value
//!   weights: a nonsymmetric M-matrix, LU), assembled here by the same formulas;
//! - `sphere-cotan`: the cotangent Laplacian of a 100k-vertex random Delaunay sphere
//!   (`gen::random_sphere`) with vertex 0 pinned (SPD, Cholesky).
//!
//! Ours runs on rayon's pool (all cores); faer twice, with its default parallelism (`faer`)
//! and sequentially (`faer-seq`).
//!
//! # Figures
//! Medians in ms from `cargo bench --bench sparse -- --warm-up-time 1 --measurement-time 3`,
//! on a shared 2-core machine at a load average of about 1.4 (at load 12, with six builds
//! beside it, faer's sequential Cholesky factor had looked faster than ours: parallel
//! code suffers most from a loaded machine):
//!
//! | system (n ≈ 99k) | phase | ours | faer | faer-seq |
//! |---|---|---:|---:|---:|
//! | disk-tutte (Cholesky) | analysis | 51.5 | 53.3 | 63.5 |
//! | | factor | 41.1 | 98.7 | 79.8 |
//! | | solve, 3 columns | 12.5 | 580 | 19.8 |
//! | disk-mean-value (LU) | analysis | 58.5 | 98.9 | 103 |
//! | | factor | 53.4 | 583 | 538 |
//! | | solve, 3 columns | 13.3 | 38.3 | 33.4 |
//! | sphere-cotan (Cholesky) | analysis | 79.6 | 85.9 | 82.2 |
//! | | factor | 61.7 | 102 | 89.8 |
//! | | solve, 3 columns | 15.5 | 96.8 | 19.2 |
//!
//! faer's LU is its general one (COLAMD, partial pivoting); ours factors the mean value
//! matrix on the symmetric pattern without pivoting. Only the Cholesky analysis comes
//! within 10 % of faer's, and there the bulk, the fill-reducing ordering, already is
//! faer's AMD (`sparse::symbolic::amd`); the rest of the phase (elimination tree,
//! relaxed supernodes, row structures) is the structure our numeric factor, the LU on
//! the symmetric pattern and the fused forward elimination read, which faer's symbolic
//! Cholesky does not describe. Factor and solve stay ours: the factor 1.5–11× and the
//! solve 1.2–46× faster.
//! Short settings suffice: `cargo bench --bench sparse -- --warm-up-time 1
//! --measurement-time 3`.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use faer::linalg::solvers::SolveCore;
use faer::sparse::linalg::solvers::{Llt, Lu, SymbolicLlt, SymbolicLu};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, Mat, Par, Side};
use shapespace::kernel::vec::{cross, dot, norm, sub};
use shapespace::kernel::Point3;
use shapespace::mesh::{Mesh, VertexId};
use shapespace::sparse::{Analysis, CsrMatrix, Factor};

/// As the `shapespace` command: large blocks in transparent huge pages.
#[global_allocator]
static ALLOCATOR: shapespace::alloc::HugePages = shapespace::alloc::HugePages;

/// A square system as triplets, and whether it is symmetric positive definite.
struct System {
    name: &'static str,
    n: usize,
    triplets: Vec<(u32, u32, f64)>,
    spd: bool,
}

/// The angle at `a` of the triangle `a b c`.
fn angle(a: Point3, b: Point3, c: Point3) -> f64 {
    let (u, v) = (sub(b, a), sub(c, a));
    norm(cross(u, v)).atan2(dot(u, v))
}

/// Rows `Σ_j w_ij (x_i − x_j)` of the interior vertices of a disk, the boundary fixed
/// (its columns dropped), interior vertices numbered in vertex order. `weight(a, b, c)`
/// is the contribution of triangle `a b c` to `w_ab`.
fn disk_system(
    mesh: &Mesh,
    name: &'static str,
    spd: bool,
    weight: impl Fn(Point3, Point3, Point3) -> f64,
) -> System {
    let topo = &mesh.topology;
    let nv = topo.vertex_count();
    let mut index = vec![u32::MAX; nv];
    let mut n = 0u32;
    for v in topo.vertices() {
        if !topo.is_boundary_vertex(v) {
            index[v.index()] = n;
            n += 1;
        }
    }
    let p = |v: u32| mesh.positions[VertexId(v)];
    let mut diag = vec![0.0; n as usize];
    let mut triplets = Vec::new();
    for t in topo.triangles() {
        for k in 0..3 {
            let a = t[k];
            let Some(&i) = index.get(a as usize).filter(|&&i| i != u32::MAX) else {
                continue;
            };
            for (b, c) in [(t[(k + 1) % 3], t[(k + 2) % 3]), (t[(k + 2) % 3], t[(k + 1) % 3])] {
                let w = weight(p(a), p(b), p(c));
                diag[i as usize] += w;
                if index[b as usize] != u32::MAX {
                    triplets.push((i, index[b as usize], -w));
                }
            }
        }
    }
    triplets.extend(diag.iter().enumerate().map(|(i, &d)| (i as u32, i as u32, d)));
    System {
        name,
        n: n as usize,
        triplets,
        spd,
    }
}

fn systems() -> Vec<System> {
    let disk = shapespace::gen::grid_disk(179, 2024, 0.4, [4.0, 9.0, 13.0], false).expect("grid disk");
    // Uniform: each interior edge is in two triangles, so each gives ½.
    let tutte = disk_system(&disk, "disk-tutte", true, |_, _, _| 0.5);
    // Mean value: tan(θ_a / 2) / |a − b| from each triangle beside edge ab.
    let mean_value = disk_system(&disk, "disk-mean-value", false, |a, b, c| {
        (angle(a, b, c) / 2.0).tan() / norm(sub(b, a))
    });
    // Cotangent Laplacian of a closed sphere, vertex 0 pinned.
    let sphere = shapespace::gen::random_sphere(100_000, 7).expect("random sphere");
    let p = |v: u32| sphere.positions[VertexId(v)];
    let n = sphere.topology.vertex_count() - 1;
    let mut triplets = Vec::new();
    for t in sphere.topology.triangles() {
        for k in 0..3 {
            let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            let w = 0.5 / angle(p(a), p(b), p(c)).tan();
            // The pinned vertex's row and column are dropped; the others shift down.
            for (i, j) in [(b, c), (c, b)] {
                if i != 0 {
                    triplets.push((i - 1, i - 1, w));
                    if j != 0 {
                        triplets.push((i - 1, j - 1, -w));
                    }
                }
            }
        }
    }
    let cotan = System {
        name: "sphere-cotan",
        n,
        triplets,
        spd: true,
    };
    vec![tutte, mean_value, cotan]
}

/// `max |b − A x| / (‖A‖∞ ‖x‖∞ + ‖b‖∞)` over the columns.
fn relative_residual(a: &CsrMatrix, b: &[[f64; 3]], x: &[[f64; 3]]) -> f64 {
    let mut ax = vec![[0.0; 3]; a.n()];
    a.mul_vec(x, &mut ax);
    let max = |v: &[[f64; 3]]| v.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let norm_a = (0..a.n())
        .map(|i| a.row(i).1.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let r = ax
        .iter()
        .zip(b)
        .flat_map(|(p, q)| (0..3).map(move |c| (p[c] - q[c]).abs()))
        .fold(0.0, f64::max);
    r / (norm_a * max(x) + max(b))
}

fn bench(c: &mut Criterion) {
    for sys in systems() {
        let a = CsrMatrix::from_triplets(sys.n, &sys.triplets).expect("valid system");
        let faer_triplets: Vec<Triplet<usize, usize, f64>> = sys
            .triplets
            .iter()
            .map(|&(r, c, v)| Triplet::new(r as usize, c as usize, v))
            .collect();
        let fa = SparseColMat::<usize, f64>::try_new_from_triplets(sys.n, sys.n, &faer_triplets)
            .expect("faer matrix");
        let b: Vec<[f64; 3]> = (0..sys.n)
            .map(|i| [1.0, (i % 7) as f64 - 3.0, (i as f64).sin()])
            .collect();
        let b_mat = Mat::from_fn(sys.n, 3, |i, j| b[i][j]);
        let analysis = Analysis::new(&a).expect("analysis");
        let factor = |an: &Analysis| {
            if sys.spd {
                Factor::cholesky(an, &a)
            } else {
                Factor::lu(an, &a)
            }
            .expect("factor")
        };
        let ours = factor(&analysis);
        // Both solutions are checked before anything is timed.
        let mut x = b.clone();
        ours.solve(&mut x).expect("solve");
        let faer_x: Vec<[f64; 3]> = if sys.spd {
            let llt = Llt::try_new_with_symbolic(
                SymbolicLlt::try_new(fa.symbolic(), Side::Lower).expect("faer symbolic"),
                fa.as_ref(),
                Side::Lower,
            )
            .expect("faer llt");
            let mut m = b_mat.clone();
            llt.solve_in_place_with_conj(Conj::No, m.as_mut());
            (0..sys.n).map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]]).collect()
        } else {
            let lu = Lu::try_new_with_symbolic(
                SymbolicLu::try_new(fa.symbolic()).expect("faer symbolic"),
                fa.as_ref(),
            )
            .expect("faer lu");
            let mut m = b_mat.clone();
            lu.solve_in_place_with_conj(Conj::No, m.as_mut());
            (0..sys.n).map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]]).collect()
        };
        println!(
            "{}: n {}, nnz {}, L values {:?}, relative residual ours {:.1e}, faer {:.1e}",
            sys.name,
            sys.n,
            a.nnz(),
            analysis.factor_len(),
            relative_residual(&a, &b, &x),
            relative_residual(&a, &b, &faer_x)
        );
        let mut g = c.benchmark_group(sys.name);
        g.sample_size(10);
        g.bench_function("ours/analysis", |bch| {
            bch.iter(|| Analysis::new(&a).expect("analysis"))
        });
        g.bench_function("ours/factor", |bch| bch.iter(|| factor(&analysis)));
        g.bench_function("ours/solve3", |bch| {
            bch.iter_batched_ref(
                || b.clone(),
                |x| ours.solve(x).expect("solve"),
                BatchSize::LargeInput,
            )
        });
        // faer with its default parallelism, and sequential (as `param`'s fallback runs it).
        let default = faer::get_global_parallelism();
        for (label, par) in [("faer", default), ("faer-seq", Par::Seq)] {
            faer::set_global_parallelism(par);
            if sys.spd {
                let symbolic = SymbolicLlt::try_new(fa.symbolic(), Side::Lower).expect("faer symbolic");
                let llt =
                    Llt::try_new_with_symbolic(symbolic.clone(), fa.as_ref(), Side::Lower).expect("faer llt");
                g.bench_function(format!("{label}/analysis"), |bch| {
                    bch.iter(|| SymbolicLlt::try_new(fa.symbolic(), Side::Lower).expect("faer symbolic"))
                });
                g.bench_function(format!("{label}/factor"), |bch| {
                    bch.iter(|| {
                        Llt::try_new_with_symbolic(symbolic.clone(), fa.as_ref(), Side::Lower)
                            .expect("faer llt")
                    })
                });
                g.bench_function(format!("{label}/solve3"), |bch| {
                    bch.iter_batched_ref(
                        || b_mat.clone(),
                        |m| llt.solve_in_place_with_conj(Conj::No, m.as_mut()),
                        BatchSize::LargeInput,
                    )
                });
            } else {
                let symbolic = SymbolicLu::try_new(fa.symbolic()).expect("faer symbolic");
                let lu = Lu::try_new_with_symbolic(symbolic.clone(), fa.as_ref()).expect("faer lu");
                g.bench_function(format!("{label}/analysis"), |bch| {
                    bch.iter(|| SymbolicLu::try_new(fa.symbolic()).expect("faer symbolic"))
                });
                g.bench_function(format!("{label}/factor"), |bch| {
                    bch.iter(|| Lu::try_new_with_symbolic(symbolic.clone(), fa.as_ref()).expect("faer lu"))
                });
                g.bench_function(format!("{label}/solve3"), |bch| {
                    bch.iter_batched_ref(
                        || b_mat.clone(),
                        |m| lu.solve_in_place_with_conj(Conj::No, m.as_mut()),
                        BatchSize::LargeInput,
                    )
                });
            }
        }
        faer::set_global_parallelism(default);
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
