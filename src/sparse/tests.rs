//! Tests of the multifrontal internals against dense solves and brute-force walks.

use super::matrix::*;
use super::numeric::*;
use super::symbolic::*;
use super::triangular::*;
use rand::{Rng, SeedableRng};

/// A random structurally symmetric M-matrix on a random graph: off-diagonal `−w_ij`
/// with independent `w_ij, w_ji > 0`, diagonal the row sum plus `shift`. Symmetric
/// when `symmetric`. Returns the graph and the rows (diagonal first).
fn random_system(
    n: usize,
    degree: usize,
    symmetric: bool,
    shift: f64,
    seed: u64,
) -> (Graph, Vec<Vec<(u32, f64)>>) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut adj: Vec<Vec<u32>> = vec![Vec::new(); n];
    for i in 0..n {
        for _ in 0..degree {
            let j = rng.random_range(0..n);
            if j != i && !adj[i].contains(&(j as u32)) {
                adj[i].push(j as u32);
                adj[j].push(i as u32);
            }
        }
    }
    let mut w = vec![std::collections::HashMap::new(); n];
    for i in 0..n {
        for &j in &adj[i] {
            let j = j as usize;
            if i < j {
                let a: f64 = rng.random_range(0.1..2.0);
                let b: f64 = if symmetric { a } else { rng.random_range(0.1..2.0) };
                w[i].insert(j, a);
                w[j].insert(i, b);
            }
        }
    }
    let rows = (0..n)
        .map(|i| {
            let mut row = vec![(i as u32, w[i].values().sum::<f64>() + shift)];
            row.extend(adj[i].iter().map(|&j| (j, -w[i][&(j as usize)])));
            row
        })
        .collect();
    let mut g = Graph {
        ptr: vec![0],
        idx: Vec::new(),
    };
    for a in &adj {
        g.idx.extend(a);
        g.ptr.push(g.idx.len());
    }
    (g, rows)
}

fn csr(rows: &[Vec<(u32, f64)>]) -> (Vec<usize>, Vec<u32>, Vec<f64>) {
    let mut ptr = vec![0];
    let (mut col, mut val) = (Vec::new(), Vec::new());
    for r in rows {
        col.extend(r.iter().map(|e| e.0));
        val.extend(r.iter().map(|e| e.1));
        ptr.push(col.len());
    }
    (ptr, col, val)
}

/// Solves through the multifrontal path and returns the max residual relative to
/// ‖A‖∞‖x‖∞ + ‖b‖∞, checked against a dense LU of the same matrix.
fn solve_and_check(
    g: &Graph,
    rows: &[Vec<(u32, f64)>],
    perm: &[u32],
    kind: Kind,
) -> Result<f64, PivotFailure> {
    let n = g.len();
    let sym = Symbolic::new(g, perm).expect("valid permutation");
    let (ptr, col, val) = csr(rows);
    let a = Permuted::new(&sym, &ptr, &col, &val).expect("pattern");
    let b: Vec<[f64; 2]> = (0..n)
        .map(|i| [(i % 7) as f64 - 3.0, 1.0 + (i % 3) as f64])
        .collect();
    let permuted = || -> Vec<[f64; 2]> { sym.perm().iter().map(|&o| b[o as usize]).collect() };
    // Two ways to the same solution: factor, then solve; or factor with the forward
    // elimination, then the backward solve.
    let fac = factor(&sym, &a, kind)?;
    assert!(fac.has_lower());
    let mut y = permuted();
    assert!(solve_in_place(&sym, &fac, &mut y));
    let mut y_fused = permuted();
    let fused = factor_forward(&sym, &a, kind, &mut y_fused)?;
    assert_eq!(fused.has_lower(), kind == Kind::Cholesky);
    solve_upper_in_place(&sym, &fused, &mut y_fused);
    let dense = nalgebra::DMatrix::from_fn(n, n, |i, j| {
        rows[i].iter().find(|e| e.0 as usize == j).map_or(0.0, |e| e.1)
    });
    let lu = dense.clone().lu();
    let mut worst = 0.0f64;
    for y in [&y, &y_fused] {
        let x: Vec<[f64; 2]> = sym.iperm().iter().map(|&p| y[p as usize]).collect();
        for c in 0..2 {
            let bc = nalgebra::DVector::from_fn(n, |i, _| b[i][c]);
            let want = lu.solve(&bc).expect("nonsingular");
            for i in 0..n {
                let scale = want.amax().max(1.0);
                worst = worst.max((x[i][c] - want[i]).abs() / scale);
            }
        }
    }
    Ok(worst)
}

#[test]
fn cholesky_and_lu_match_a_dense_solve_under_several_orderings() {
    for (n, degree, seed) in [
        (1, 0, 1),
        (2, 1, 2),
        (10, 2, 3),
        (60, 3, 4),
        (300, 3, 5),
        (400, 1, 6),
    ] {
        for symmetric in [true, false] {
            let (g, rows) = random_system(n, degree, symmetric, 0.05, seed);
            let identity: Vec<u32> = (0..n as u32).collect();
            let reversed: Vec<u32> = (0..n as u32).rev().collect();
            for perm in [amd(&g), identity, reversed] {
                let kinds: &[Kind] = if symmetric {
                    &[Kind::Cholesky, Kind::Lu]
                } else {
                    &[Kind::Lu]
                };
                for &kind in kinds {
                    let err = solve_and_check(&g, &rows, &perm, kind).expect("M-matrix pivots");
                    assert!(err < 1e-12, "n {n} sym {symmetric} {kind:?}: error {err:e}");
                }
            }
        }
    }
}

#[test]
fn large_fronts_use_the_dense_kernels_correctly() {
    // A dense-ish random graph makes fronts of order well above NB and DENSE_KERNEL_MIN.
    for symmetric in [true, false] {
        let (g, rows) = random_system(400, 12, symmetric, 0.01, 9);
        let perm = amd(&g);
        let sym = Symbolic::new(&g, &perm).expect("perm");
        assert!(sym.max_front > 2 * NB, "front order {}", sym.max_front);
        let kind = if symmetric { Kind::Cholesky } else { Kind::Lu };
        let err = solve_and_check(&g, &rows, &perm, kind).expect("pivots");
        assert!(err < 1e-11, "sym {symmetric}: error {err:e}");
    }
}

#[test]
fn the_parallel_split_gives_the_sequential_factor_bit_for_bit() {
    for symmetric in [true, false] {
        let (g, rows) = random_system(600, 3, symmetric, 0.05, 21);
        let sym = Symbolic::new(&g, &amd(&g)).expect("perm");
        let (ptr, col, val) = csr(&rows);
        let a = Permuted::new(&sym, &ptr, &col, &val).expect("pattern");
        let kind = if symmetric { Kind::Cholesky } else { Kind::Lu };
        let (tasks, top, _) = plan(&sym, 4, 0.0);
        assert!(
            tasks.len() > 4 && top.iter().any(|&t| t),
            "a real split: {} tasks",
            tasks.len()
        );
        let seq = factor_split::<0>(&sym, &a, kind, None, 1, 0.0).expect("pivots");
        let par = factor_split::<0>(&sym, &a, kind, None, 4, 0.0).expect("pivots");
        let bits = |f: &Numeric| f.l.iter().chain(&f.u).map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&seq), bits(&par), "sym {symmetric}");
        // With the forward elimination: the same factor and the same eliminated sides.
        let b: Vec<[f64; 2]> = (0..600).map(|i| [i as f64 * 0.01 - 2.0, 1.0]).collect();
        let (mut y_seq, mut y_par) = (b.clone(), b);
        let seq = factor_split(&sym, &a, kind, Some(&mut y_seq), 1, 0.0).expect("pivots");
        let par = factor_split(&sym, &a, kind, Some(&mut y_par), 4, 0.0).expect("pivots");
        assert_eq!(bits(&seq), bits(&par), "sym {symmetric}, forward");
        let pair_bits = |y: &[[f64; 2]]| y.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(pair_bits(&y_seq), pair_bits(&y_par), "sym {symmetric}, forward");
        // The backward solve over the same split: the sequential bits again.
        solve_upper_split(&sym, &seq, &mut y_seq, 1, 0.0);
        solve_upper_split(&sym, &par, &mut y_par, 4, 0.0);
        assert_eq!(pair_bits(&y_seq), pair_bits(&y_par), "sym {symmetric}, backward");
    }
}

#[test]
fn an_lu_factor_without_lower_refuses_the_whole_solve() {
    let (g, rows) = random_system(80, 3, false, 0.05, 13);
    let sym = Symbolic::new(&g, &amd(&g)).expect("perm");
    let (ptr, col, val) = csr(&rows);
    let a = Permuted::new(&sym, &ptr, &col, &val).expect("pattern");
    let mut y = vec![[1.0, 2.0]; 80];
    let fac = factor_forward(&sym, &a, Kind::Lu, &mut y).expect("pivots");
    assert!(!fac.has_lower());
    let mut x = vec![[1.0, 2.0]; 80];
    assert!(!solve_in_place(&sym, &fac, &mut x));
    assert!(x.iter().all(|&p| p == [1.0, 2.0]), "left alone");
}

#[test]
fn an_indefinite_matrix_fails_cholesky_with_the_unknown() {
    // A negative diagonal shift large enough to make the matrix indefinite.
    let (g, rows) = random_system(50, 3, true, -3.0, 11);
    let perm = amd(&g);
    let err = solve_and_check(&g, &rows, &perm, Kind::Cholesky).expect_err("indefinite");
    assert!(err.unknown < 50);
}

#[test]
fn column_counts_equal_the_row_subtree_walk() {
    for (n, degree, seed) in [(1, 1, 1), (2, 1, 2), (60, 2, 3), (300, 3, 4), (500, 1, 5)] {
        let (g, _) = random_system(n, degree, true, 1.0, seed);
        for perm in [amd(&g), (0..n as u32).rev().collect()] {
            let (perm, iperm, parent) = Symbolic::tree(&g, &perm).expect("permutation");
            // Row i of L holds the tree nodes on the paths from each neighbour k < i
            // up to i.
            let mut walked = vec![0u32; n];
            let mut mark = vec![NONE; n];
            for i in 0..n {
                mark[i] = i as u32;
                for &w in g.nbrs(perm[i] as usize) {
                    let mut k = iperm[w as usize] as usize;
                    while k < i && mark[k] != i as u32 {
                        mark[k] = i as u32;
                        walked[k] += 1;
                        k = parent[k] as usize;
                    }
                }
            }
            assert_eq!(
                column_counts(&g, &perm, &iperm, &parent),
                walked,
                "n {n} seed {seed}"
            );
        }
    }
}

#[test]
fn symbolic_rejects_what_is_not_a_permutation() {
    let (g, _) = random_system(5, 2, true, 1.0, 12);
    assert!(Symbolic::new(&g, &[0, 1, 2, 3]).is_none());
    assert!(Symbolic::new(&g, &[0, 1, 2, 3, 3]).is_none());
    assert!(Symbolic::new(&g, &[0, 1, 2, 3, 5]).is_none());
    let empty = Graph {
        ptr: vec![0],
        idx: vec![],
    };
    let sym = Symbolic::new(&empty, &[]).expect("empty");
    assert_eq!((sym.len(), sym.supernodes(), sym.factor_len()), (0, 0, 0));
}

#[test]
fn permuted_rejects_a_pattern_that_is_not_symmetric() {
    let g = Graph {
        ptr: vec![0, 1, 2],
        idx: vec![1, 0],
    };
    let sym = Symbolic::new(&g, &[0, 1]).expect("perm");
    // Row 0 has (0, 1), row 1 only its diagonal.
    assert!(Permuted::new(&sym, &[0, 2, 3], &[0, 1, 1], &[2.0, -1.0, 2.0]).is_none());
    // A missing diagonal.
    assert!(Permuted::new(&sym, &[0, 1, 3], &[1, 0, 1], &[-1.0, -1.0, 2.0]).is_none());
    assert!(Permuted::new(&sym, &[0, 2, 4], &[0, 1, 0, 1], &[2.0, -1.0, -1.0, 2.0]).is_some());
}

#[test]
fn triangle_graph_lists_each_edge_once_per_side() {
    // Two triangles sharing the edge 1–2; corner 9 is out of range and ignored.
    let g = Graph::from_triangles(4, &[[0, 1, 2], [2, 1, 3], [0, 1, 9]]);
    let rows: Vec<Vec<u32>> = (0..4).map(|i| g.nbrs(i).to_vec()).collect();
    assert_eq!(rows, vec![vec![1, 2], vec![0, 2, 3], vec![0, 1, 3], vec![1, 2]]);
    assert_eq!(
        restrict_ordering(&[3, 0, 2, 1], &[u32::MAX, 0, u32::MAX, 1]),
        vec![1, 0]
    );
}

/// The 1-D Laplacian tridiag(−1, 2, −1) with x = (1, 2, 3) in two columns scaled by 1 and
/// 2: b = (0, 0, 4) and (0, 0, 8).
#[test]
fn pivoting_lu_solves_a_small_laplacian() {
    use super::pivoting::PivotingLu;
    let ptr = [0, 2, 5, 7];
    let col = [0, 1, 0, 1, 2, 1, 2];
    let val = [2.0, -1.0, -1.0, 2.0, -1.0, -1.0, 2.0];
    let lu = PivotingLu::new(3, &ptr, &col, &val).expect("nonsingular");
    let mut b = faer::Mat::from_fn(3, 2, |i, j| if i == 2 { 4.0 * (j + 1) as f64 } else { 0.0 });
    lu.solve_in_place(b.as_mut()).expect("finite");
    for i in 0..3 {
        for j in 0..2 {
            let want = (i + 1) as f64 * (j + 1) as f64;
            assert!((b[(i, j)] - want).abs() < 1e-14, "{i},{j}");
        }
    }
}

/// A nonsymmetric 2×2 system: rows (2, 1; 0, 1) x = (3, 1) gives x = (1, 1); solving with
/// the transpose instead would give (3/2, −1/2).
#[test]
fn pivoting_lu_solves_rows_not_columns() {
    use super::pivoting::PivotingLu;
    let lu = PivotingLu::new(2, &[0, 2, 3], &[0, 1, 1], &[2.0, 1.0, 1.0]).expect("nonsingular");
    let mut b = faer::Mat::from_fn(2, 1, |i, _| if i == 0 { 3.0 } else { 1.0 });
    lu.solve_in_place(b.as_mut()).expect("finite");
    assert!((b[(0, 0)] - 1.0).abs() < 1e-15 && (b[(1, 0)] - 1.0).abs() < 1e-15);
}
