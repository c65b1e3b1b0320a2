//! The public sparse solver against dense solves (nalgebra's LU) and closed forms: k = 1,
//! 3, 5 columns on random SPD matrices and M-matrices, repeated solves, re-factoring with
//! one analysis, the pivoting fallback, and every error.

use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use shapespace::sparse::{Analysis, CsrMatrix, Factor, Method, SparseError};

/// Triplets of a random matrix on a random graph of `n` vertices (about `degree` edges
/// each, pattern symmetric): off-diagonal `−w_ij` with `w_ij > 0`, `w_ji = w_ij` when
/// `symmetric`, diagonal the row sum plus `shift`. With `shift > 0` a strictly
/// diagonally dominant M-matrix (SPD when symmetric). The edges come from `seed`, the
/// weights from `weight_seed`, so two weight seeds give two matrices of one pattern.
fn random_matrix(
    n: usize,
    degree: usize,
    symmetric: bool,
    shift: f64,
    seed: u64,
    weight_seed: u64,
) -> Vec<(u32, u32, f64)> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut edges = std::collections::BTreeSet::new();
    for i in 0..n {
        for _ in 0..degree {
            let j = rng.random_range(0..n);
            if j != i {
                edges.insert((i.min(j), i.max(j)));
            }
        }
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(weight_seed);
    let mut diag = vec![shift; n];
    let mut t = Vec::new();
    for &(i, j) in &edges {
        let a: f64 = rng.random_range(0.1..2.0);
        let b: f64 = if symmetric { a } else { rng.random_range(0.1..2.0) };
        t.push((i as u32, j as u32, -a));
        t.push((j as u32, i as u32, -b));
        diag[i] += a;
        diag[j] += b;
    }
    // The diagonal in two halves: duplicates must be summed.
    for (i, d) in diag.iter().enumerate() {
        t.push((i as u32, i as u32, d / 2.0));
        t.push((i as u32, i as u32, d - d / 2.0));
    }
    t
}

fn dense(n: usize, triplets: &[(u32, u32, f64)]) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(n, n);
    for &(r, c, v) in triplets {
        m[(r as usize, c as usize)] += v;
    }
    m
}

/// Right-hand sides with `K` columns, varied per row and column.
fn rhs<const K: usize>(n: usize, seed: u64) -> Vec<[f64; K]> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| std::array::from_fn(|_| rng.random_range(-3.0..3.0)))
        .collect()
}

/// Largest error of `x` against nalgebra's dense LU solve of `a x = b`, relative to the
/// largest entry of the dense solution.
fn error_vs_dense<const K: usize>(a: &DMatrix<f64>, b: &[[f64; K]], x: &[[f64; K]]) -> f64 {
    let lu = a.clone().lu();
    let mut worst = 0.0f64;
    for c in 0..K {
        let bc = DVector::from_fn(b.len(), |i, _| b[i][c]);
        let want = lu.solve(&bc).expect("nonsingular reference");
        let scale = want.amax().max(1.0);
        for (i, xi) in x.iter().enumerate() {
            worst = worst.max((xi[c] - want[i]).abs() / scale);
        }
    }
    worst
}

fn solve<const K: usize>(f: &Factor, b: &[[f64; K]]) -> Vec<[f64; K]> {
    let mut x = b.to_vec();
    f.solve(&mut x).expect("solve");
    x
}

fn check_columns<const K: usize>(f: &Factor, a: &DMatrix<f64>, n: usize, seed: u64, what: &str) {
    let b = rhs::<K>(n, seed);
    let x = solve(f, &b);
    let err = error_vs_dense(a, &b, &x);
    assert!(err < 1e-11, "{what}, K = {K}: error {err:e}");
    // The run-time column count gives the same bits.
    let mut flat: Vec<f64> = b.iter().flatten().copied().collect();
    f.solve_columns(&mut flat, K).expect("solve_columns");
    let bits: Vec<u64> = x.iter().flatten().map(|v| v.to_bits()).collect();
    assert_eq!(
        flat.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        bits,
        "{what}, K = {K}"
    );
}

#[test]
fn one_three_and_five_columns_match_a_dense_solve() {
    for (n, degree, seed) in [(1, 0, 1), (2, 1, 2), (40, 2, 3), (300, 3, 4), (500, 8, 5)] {
        for symmetric in [true, false] {
            let t = random_matrix(n, degree, symmetric, 0.05, seed, seed + 100);
            let a = CsrMatrix::from_triplets(n, &t).expect("valid triplets");
            let reference = dense(n, &t);
            let analysis = Analysis::new(&a).expect("analysis");
            let mut factors = vec![("lu", Factor::lu(&analysis, &a).expect("M-matrix"))];
            assert_eq!(factors[0].1.method(), Method::LuNoPivoting);
            if symmetric {
                let f = Factor::cholesky(&analysis, &a).expect("SPD");
                assert_eq!(f.method(), Method::Cholesky);
                factors.push(("cholesky", f));
            }
            for (name, f) in &factors {
                let what = format!("n {n} {name} symmetric {symmetric}");
                check_columns::<1>(f, &reference, n, seed, &what);
                check_columns::<3>(f, &reference, n, seed + 1, &what);
                check_columns::<5>(f, &reference, n, seed + 2, &what);
            }
        }
    }
}

/// Columns are independent: column `c` of a 3-column solve is bit for bit the 1-column
/// solve of that column (a different instance of the solve code).
#[test]
fn each_column_of_a_wide_solve_is_the_narrow_solve_of_that_column() {
    let n = 800;
    for symmetric in [true, false] {
        let t = random_matrix(n, 4, symmetric, 0.05, 8, 9);
        let a = CsrMatrix::from_triplets(n, &t).expect("valid triplets");
        let analysis = Analysis::new(&a).expect("analysis");
        let f = if symmetric {
            Factor::cholesky(&analysis, &a)
        } else {
            Factor::lu(&analysis, &a)
        }
        .expect("factor");
        let b = rhs::<3>(n, 10);
        let wide = solve(&f, &b);
        for c in 0..3 {
            let column: Vec<[f64; 1]> = b.iter().map(|r| [r[c]]).collect();
            let narrow = solve(&f, &column);
            assert!(
                narrow
                    .iter()
                    .zip(&wide)
                    .all(|(x, w)| x[0].to_bits() == w[c].to_bits()),
                "symmetric {symmetric}, column {c}"
            );
        }
    }
}

#[test]
fn one_factor_solves_many_times_and_from_many_threads() {
    let n = 400;
    let t = random_matrix(n, 3, true, 0.05, 11, 12);
    let a = CsrMatrix::from_triplets(n, &t).expect("valid triplets");
    let reference = dense(n, &t);
    let f = Factor::cholesky(&Analysis::new(&a).expect("analysis"), &a).expect("SPD");
    let first = solve(&f, &rhs::<3>(n, 0));
    for round in 0..10u64 {
        let b = rhs::<3>(n, round);
        let x = solve(&f, &b);
        assert!(error_vs_dense(&reference, &b, &x) < 1e-11, "round {round}");
        if round == 0 {
            assert_eq!(x, first, "the same right-hand sides give the same solution");
        }
    }
    // Send + Sync: solves from several threads at once agree with the sequential one.
    std::thread::scope(|s| {
        let handles: Vec<_> = (0..4).map(|_| s.spawn(|| solve(&f, &rhs::<3>(n, 0)))).collect();
        for h in handles {
            assert_eq!(h.join().expect("thread"), first);
        }
    });
}

#[test]
fn one_analysis_serves_a_second_matrix_of_the_same_pattern() {
    let n = 300;
    for symmetric in [true, false] {
        let t1 = random_matrix(n, 3, symmetric, 0.05, 13, 1);
        let t2 = random_matrix(n, 3, symmetric, 0.5, 13, 2);
        let a1 = CsrMatrix::from_triplets(n, &t1).expect("valid triplets");
        let a2 = CsrMatrix::from_triplets(n, &t2).expect("valid triplets");
        assert_ne!(a1, a2, "other values");
        let analysis = Analysis::new(&a1).expect("analysis");
        for (a, t) in [(&a1, &t1), (&a2, &t2)] {
            let f = if symmetric {
                Factor::cholesky(&analysis, a)
            } else {
                Factor::lu(&analysis, a)
            }
            .expect("same pattern");
            let b = rhs::<3>(n, 14);
            let err = error_vs_dense(&dense(n, t), &b, &solve(&f, &b));
            assert!(err < 1e-11, "symmetric {symmetric}: error {err:e}");
        }
    }
}

/// `[[0, 1], [1, 0]] x = b` has `x = (b₁, b₀)`: the first pivot is zero, so LU falls back
/// to partial pivoting, and Cholesky reports the matrix as not positive definite.
#[test]
fn a_zero_pivot_falls_back_to_the_pivoting_lu() {
    let a =
        CsrMatrix::from_triplets(2, &[(0, 0, 0.0), (0, 1, 1.0), (1, 0, 1.0), (1, 1, 0.0)]).expect("valid");
    let analysis = Analysis::new(&a).expect("analysis");
    let f = Factor::lu(&analysis, &a).expect("nonsingular");
    assert_eq!(f.method(), Method::PivotingLu);
    let mut b = [[3.0, -1.0], [5.0, 7.0]];
    f.solve(&mut b).expect("solve");
    assert_eq!(b, [[5.0, 7.0], [3.0, -1.0]]);
    assert!(matches!(
        Factor::cholesky(&analysis, &a),
        Err(SparseError::NotPositiveDefinite { unknown: 0 | 1 })
    ));
}

/// A pattern that is not structurally symmetric (an upper bidiagonal matrix) goes to the
/// pivoting LU; Cholesky names the unpaired entry.
#[test]
fn a_nonsymmetric_pattern_is_solved_by_the_pivoting_lu() {
    let n = 50;
    let mut t: Vec<(u32, u32, f64)> = (0..n as u32).map(|i| (i, i, 2.0 + f64::from(i % 3))).collect();
    t.extend((0..n as u32 - 1).map(|i| (i, i + 1, -1.0)));
    let a = CsrMatrix::from_triplets(n, &t).expect("valid");
    let analysis = Analysis::new(&a).expect("analysis");
    assert_eq!(analysis.factor_len(), None);
    let f = Factor::lu(&analysis, &a).expect("nonsingular");
    assert_eq!(f.method(), Method::PivotingLu);
    for k in [1usize, 3, 5] {
        let b: Vec<f64> = (0..n * k).map(|i| (i % 7) as f64 - 3.0).collect();
        let mut x = b.clone();
        f.solve_columns(&mut x, k).expect("solve");
        let lu = dense(n, &t).lu();
        for c in 0..k {
            let want = lu
                .solve(&DVector::from_fn(n, |i, _| b[i * k + c]))
                .expect("nonsingular");
            for i in 0..n {
                assert!((x[i * k + c] - want[i]).abs() < 1e-12, "k {k}, ({i}, {c})");
            }
        }
    }
    assert_eq!(
        Factor::cholesky(&analysis, &a).map(|_| ()),
        Err(SparseError::NotSymmetric { row: 0, col: 1 })
    );
}

#[test]
fn triplets_are_sorted_and_summed_and_mul_vec_is_the_product() {
    let a = CsrMatrix::from_triplets(
        3,
        &[
            (2, 0, 1.0),
            (0, 2, 4.0),
            (0, 0, 1.5),
            (2, 0, 2.0),
            (0, 0, 0.5),
            (1, 1, 0.0),
        ],
    )
    .expect("valid");
    assert_eq!((a.n(), a.nnz()), (3, 4));
    assert_eq!(a.row(0), (&[0u32, 2][..], &[2.0, 4.0][..]));
    assert_eq!(a.row(1), (&[1u32][..], &[0.0][..]), "an explicit zero is kept");
    assert_eq!(a.row(2), (&[0u32][..], &[3.0][..]));
    // [[2, 0, 4], [0, 0, 0], [3, 0, 0]] · [[1, 2], [10, 20], [100, 200]].
    let x = [[1.0, 2.0], [10.0, 20.0], [100.0, 200.0]];
    let mut y = [[9.0; 2]; 3];
    a.mul_vec(&x, &mut y);
    assert_eq!(y, [[402.0, 804.0], [0.0, 0.0], [3.0, 6.0]]);
}

#[test]
fn the_empty_and_the_one_by_one_matrix() {
    let empty = CsrMatrix::from_triplets(0, &[]).expect("empty");
    let analysis = Analysis::new(&empty).expect("analysis");
    for f in [Factor::cholesky(&analysis, &empty), Factor::lu(&analysis, &empty)] {
        let f = f.expect("empty factor");
        let mut b: [[f64; 3]; 0] = [];
        f.solve(&mut b).expect("nothing to solve");
        f.solve_columns(&mut [], 4).expect("nothing to solve");
    }
    let one = CsrMatrix::from_triplets(1, &[(0, 0, 4.0)]).expect("valid");
    let f = Factor::cholesky(&Analysis::new(&one).expect("analysis"), &one).expect("SPD");
    let mut b = [[2.0, -8.0, 1.0]];
    f.solve(&mut b).expect("solve");
    assert_eq!(b, [[0.5, -2.0, 0.25]]);
}

#[test]
fn every_error_is_reported() {
    use SparseError::*;
    let err = |r: Result<CsrMatrix, SparseError>| r.expect_err("invalid");
    assert_eq!(
        err(CsrMatrix::from_triplets(3, &[(0, 0, 1.0), (1, 3, 1.0)])),
        IndexOutOfRange { row: 1, col: 3, n: 3 }
    );
    assert_eq!(
        err(CsrMatrix::from_triplets(2, &[(1, 0, f64::NAN)])),
        NonFiniteEntry { row: 1, col: 0 }
    );
    // Two finite duplicates whose sum overflows.
    assert_eq!(
        err(CsrMatrix::from_triplets(2, &[(0, 1, 1e308), (0, 1, 1e308)])),
        NonFiniteEntry { row: 0, col: 1 }
    );
    assert_eq!(
        err(CsrMatrix::from_triplets(u32::MAX as usize, &[])),
        TooLarge { n: u32::MAX as usize }
    );

    // tridiag(−1, 3, −1) of order 20, and the same with the corners (0, 19), (19, 0) too.
    let mut t: Vec<(u32, u32, f64)> = (0..20).map(|i| (i, i, 3.0)).collect();
    t.extend((0..19).flat_map(|i| [(i, i + 1, -1.0), (i + 1, i, -1.0)]));
    let a = CsrMatrix::from_triplets(20, &t).expect("valid");
    let analysis = Analysis::new(&a).expect("analysis");
    let mut more = t.clone();
    more.extend([(0, 19, -1.0), (19, 0, -1.0)]);
    let other = CsrMatrix::from_triplets(20, &more).expect("valid");
    assert!(matches!(
        Factor::cholesky(&analysis, &other),
        Err(PatternMismatch { .. })
    ));
    assert!(matches!(
        Factor::lu(&analysis, &other),
        Err(PatternMismatch { .. })
    ));
    let smaller = CsrMatrix::from_triplets(19, &[]).expect("valid");
    assert!(matches!(
        Factor::lu(&analysis, &smaller),
        Err(PatternMismatch { .. })
    ));

    // Symmetric pattern, values not symmetric.
    let skew =
        CsrMatrix::from_triplets(2, &[(0, 0, 2.0), (0, 1, -1.0), (1, 0, -0.5), (1, 1, 2.0)]).expect("valid");
    assert_eq!(
        Factor::cholesky(&Analysis::new(&skew).expect("analysis"), &skew).map(|_| ()),
        Err(NotSymmetric { row: 0, col: 1 })
    );
    // Symmetric, indefinite (eigenvalues 3 and −1).
    let indefinite =
        CsrMatrix::from_triplets(2, &[(0, 0, 1.0), (0, 1, 2.0), (1, 0, 2.0), (1, 1, 1.0)]).expect("valid");
    assert!(matches!(
        Factor::cholesky(&Analysis::new(&indefinite).expect("analysis"), &indefinite),
        Err(NotPositiveDefinite { .. })
    ));
    // A missing diagonal entry: no positive pivot there.
    let hollow = CsrMatrix::from_triplets(2, &[(0, 0, 1.0), (0, 1, 0.5), (1, 0, 0.5)]).expect("valid");
    assert_eq!(
        Factor::cholesky(&Analysis::new(&hollow).expect("analysis"), &hollow).map(|_| ()),
        Err(NotPositiveDefinite { unknown: 1 })
    );
    // Exactly singular: the pivoting LU fails, at the factorization or at the solve.
    let singular =
        CsrMatrix::from_triplets(2, &[(0, 0, 1.0), (0, 1, 1.0), (1, 0, 1.0), (1, 1, 1.0)]).expect("valid");
    let outcome = Factor::lu(&Analysis::new(&singular).expect("analysis"), &singular).and_then(|f| {
        let mut b = [[1.0], [0.0]];
        f.solve(&mut b)
    });
    assert!(matches!(outcome, Err(Singular { .. })), "{outcome:?}");

    let f = Factor::cholesky(&analysis, &a).expect("SPD");
    let mut short = vec![[1.0; 3]; 19];
    assert_eq!(
        f.solve(&mut short),
        Err(RhsLength {
            given: 57,
            expected: 60
        })
    );
    assert_eq!(
        f.solve_columns(&mut [0.0; 59], 3),
        Err(RhsLength {
            given: 59,
            expected: 60
        })
    );
    let mut b = vec![[1.0; 3]; 20];
    b[7][2] = f64::INFINITY;
    assert_eq!(f.solve(&mut b), Err(NonFiniteRhs { row: 7, column: 2 }));
    let mut flat = vec![0.0; 100];
    flat[5 * 5 + 4] = f64::NAN;
    assert_eq!(
        f.solve_columns(&mut flat, 5),
        Err(NonFiniteRhs { row: 5, column: 4 })
    );
}

#[test]
fn factors_are_send_and_sync() {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<Factor>();
    send_sync::<Analysis>();
    send_sync::<CsrMatrix>();
}
