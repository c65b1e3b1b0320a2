//! Sparse linear solves for fixed-boundary parameterizations.
//!
//! A fixed-boundary parameterization solves `A x = b` for the free vertices, where row `i`
//! is `Σ_j w_ij (x_i − x_j) = 0` with the fixed neighbours moved to `b`; both right-hand
//! sides (u and v) are solved with one factorization. [`solve_rows`] takes the rows as
//! assembled from the half-edge structure ([`RowSystem`]) and picks the factorization from
//! what the caller knows about the weights ([`Structure`]):
//!
//! - symmetric (uniform weights; cotangent weights, positive or not — a cotangent
//!   Laplacian with some obtuse edges is often still positive definite): the multifrontal
//!   Cholesky of [`crate::sparse`];
//! - positive but not symmetric (mean value): an M-matrix, factored by the multifrontal LU
//!   *without pivoting* on the same symbolic analysis (see that module for why this is
//!   safe);
//! - anything else, and as the fallback whenever a pivot of the above fails or the
//!   residual stays large after one step of iterative refinement: faer's sparse LU with
//!   partial pivoting (`PivotingLu`). The result is never worse than that LU alone.
//!
//! [`Factorization`] records which one solved the system.

use super::error::ParamError;
use crate::sparse::matrix::{transposed_values, Entries, Permuted, Unpermuted};
use crate::sparse::numeric::{self, Kind};
use crate::sparse::pivoting::PivotingLu;
use crate::sparse::symbolic::{amd, Graph, Symbolic};
use crate::sparse::triangular;
use faer::Mat;

/// Which factorization solved a system.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Factorization {
    /// Multifrontal sparse Cholesky of a symmetric positive definite matrix.
    Cholesky,
    /// Multifrontal sparse LU without pivoting of an M-matrix (mean value weights).
    LuNoPivoting,
    /// faer's sparse LU with partial pivoting (general matrices, and the fallback).
    Lu,
}

impl Factorization {
    /// Lower-case name, as in `--stats`.
    pub fn name(self) -> &'static str {
        match self {
            Factorization::Cholesky => "cholesky",
            Factorization::LuNoPivoting => "lu-no-pivoting",
            Factorization::Lu => "lu",
        }
    }
}

/// What the caller knows about a [`RowSystem`]'s matrix; decides the factorization.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Structure {
    /// Symmetric, positive off-diagonal weights, diagonally dominant: symmetric positive
    /// definite (Cholesky).
    SymmetricPositive,
    /// Symmetric, of unknown definiteness (cotangent weights with obtuse edges): Cholesky
    /// is tried, which succeeds exactly when the matrix is numerically positive definite.
    Symmetric,
    /// Structurally symmetric M-matrix: positive weights, row diagonally dominant (LU
    /// without pivoting).
    MMatrix,
    /// Anything else (LU with partial pivoting).
    General,
}

/// A square system by rows: row `i` of `A` is `col[ptr[i]..ptr[i + 1]]` with the values
/// `val` alike (diagonal included, no duplicates; the pattern must be structurally
/// symmetric for the multifrontal paths), and `rhs[i]` holds the two right-hand sides.
#[derive(Clone, Debug, Default)]
pub struct RowSystem {
    /// Row pointers, length `n + 1`.
    pub ptr: Vec<usize>,
    /// Column indices.
    pub col: Vec<u32>,
    /// Values.
    pub val: Vec<f64>,
    /// Right-hand sides (u, v) per row.
    pub rhs: Vec<[f64; 2]>,
}

impl RowSystem {
    /// Number of unknowns.
    pub fn len(&self) -> usize {
        self.rhs.len()
    }

    /// True when there are no unknowns.
    pub fn is_empty(&self) -> bool {
        self.rhs.is_empty()
    }

    /// `b − A x`, and the scale `‖A‖∞ ‖x‖∞ + ‖b‖∞` that makes it relative (rows in
    /// parallel blocks).
    fn residual(&self, x: &[[f64; 2]]) -> (Vec<[f64; 2]>, f64) {
        use rayon::prelude::*;
        let entries = |i: usize| (self.ptr[i]..self.ptr[i + 1]).map(|t| (self.col[t] as usize, self.val[t]));
        let rows = || (0..self.len()).into_par_iter().with_min_len(4096);
        let max_abs = |p: &[[f64; 2]]| {
            p.par_iter()
                .map(|q| q[0].abs().max(q[1].abs()))
                .reduce(|| 0.0, f64::max)
        };
        let r = rows()
            .map(|i| {
                entries(i).fold(self.rhs[i], |acc, (c, v)| {
                    [acc[0] - v * x[c][0], acc[1] - v * x[c][1]]
                })
            })
            .collect();
        let norm_a = rows()
            .map(|i| entries(i).map(|(_, v)| v.abs()).sum::<f64>())
            .reduce(|| 0.0, f64::max);
        (r, norm_a * max_abs(x) + max_abs(&self.rhs))
    }

    /// The column part of every stored entry (see [`transposed_values`]): `None` unless the
    /// pattern is structurally symmetric.
    fn transposed(&self) -> Option<Vec<f64>> {
        transposed_values(&self.ptr, &self.col, &self.val)
    }

    /// The off-diagonal pattern, row by row in the rows' order.
    fn graph(&self) -> Graph {
        let n = self.len();
        let mut graph = Graph {
            ptr: Vec::with_capacity(n + 1),
            idx: Vec::with_capacity(self.col.len().saturating_sub(n)),
        };
        graph.ptr.push(0);
        for i in 0..n {
            graph.idx.extend(
                self.col[self.ptr[i]..self.ptr[i + 1]]
                    .iter()
                    .filter(|&&c| c as usize != i),
            );
            graph.ptr.push(graph.idx.len());
        }
        graph
    }

    /// Whether `g` is the off-diagonal pattern, row by row in the rows' order, with every
    /// row's diagonal entry first.
    fn has_pattern(&self, g: &Graph) -> bool {
        let n = self.len();
        g.ptr.len() == n + 1
            && self.ptr.len() == n + 1
            && (0..n).all(|i| {
                let row = &self.col[self.ptr[i]..self.ptr[i + 1]];
                row.first() == Some(&(i as u32)) && row[1..] == g.idx[g.ptr[i]..g.ptr[i + 1]]
            })
    }

    /// The rows with their columns in increasing order, as faer's LU reads them (as the
    /// columns of `Aᵀ`).
    fn sorted_rows(&self) -> (Vec<usize>, Vec<u32>, Vec<f64>) {
        let mut col = Vec::with_capacity(self.col.len());
        let mut val = Vec::with_capacity(self.val.len());
        let mut buf: Vec<(u32, f64)> = Vec::with_capacity(16);
        for i in 0..self.len() {
            buf.clear();
            buf.extend((self.ptr[i]..self.ptr[i + 1]).map(|t| (self.col[t], self.val[t])));
            buf.sort_unstable_by_key(|e| e.0);
            col.extend(buf.iter().map(|e| e.0));
            val.extend(buf.iter().map(|e| e.1));
        }
        (self.ptr.clone(), col, val)
    }
}

/// Largest relative residual `‖b − A x‖∞ / (‖A‖∞ ‖x‖∞ + ‖b‖∞)` accepted from the
/// multifrontal paths (after at most one step of iterative refinement). A backward-stable
/// solve gives a few units of roundoff (~1e-16); this only catches a breakdown.
pub const MAX_RELATIVE_RESIDUAL: f64 = 1e-12;

/// Where the multifrontal paths get their symbolic analysis from.
#[derive(Clone, Copy, Debug)]
pub enum Analysis<'a> {
    /// AMD on the matrix's own pattern, computed here.
    Amd,
    /// This fill-reducing ordering (`perm[new] = old` over `0..n`); AMD if it is not a
    /// permutation.
    Ordering(&'a [u32]),
    /// An analysis made beforehand (for instance while the rows were being assembled) of
    /// `graph`, which must be the matrix's off-diagonal pattern row by row, in the rows'
    /// order; if it is not, AMD on the matrix's own pattern is used instead.
    Made(&'a Graph, &'a Symbolic),
}

/// Solves a fixed-boundary system for both right-hand sides; see the module doc for the
/// choice of factorization, and [`Analysis`] for where its ordering comes from.
///
/// # Errors
/// [`ParamError::Solver`] when even the pivoting LU fails (a singular matrix).
///
/// # Complexity
/// One symbolic analysis (unless made beforehand) and one numeric factorization;
/// O(nnz(L)) per solve.
pub fn solve_rows(
    sys: &RowSystem,
    structure: Structure,
    analysis: Analysis<'_>,
) -> Result<(Vec<[f64; 2]>, Factorization), ParamError> {
    solve_rows_with(sys, structure, analysis, None)
}

/// [`solve_rows`] for rows still to be assembled: `assemble` (the rows and what is known
/// of their matrix) and `analyse` (a symbolic analysis of the rows' pattern, see
/// [`Analysis::Made`]; `None` for AMD on the rows' own pattern) run in parallel, and the
/// assembling side, once done, prepares the matrix's column part for the factorization
/// while the analysis finishes.
///
/// # Errors
/// Those of `assemble`, and as [`solve_rows`].
pub fn solve_assembled<A, S>(assemble: A, analyse: S) -> Result<(Vec<[f64; 2]>, Factorization), ParamError>
where
    A: FnOnce() -> Result<(RowSystem, Structure), ParamError> + Send,
    S: FnOnce() -> Option<(Graph, Symbolic)> + Send,
{
    let (rows, analysis) = rayon::join(
        || {
            assemble().map(|(sys, structure)| {
                let transposed = (structure != Structure::General)
                    .then(|| sys.transposed())
                    .flatten();
                (sys, structure, transposed)
            })
        },
        analyse,
    );
    let (sys, structure, transposed) = rows?;
    let analysis = match &analysis {
        Some((graph, symbolic)) => Analysis::Made(graph, symbolic),
        None => Analysis::Amd,
    };
    solve_rows_with(&sys, structure, analysis, transposed.as_deref())
}

/// [`solve_rows`] with the column part of the matrix (from [`RowSystem::transposed`]) if
/// it was prepared.
fn solve_rows_with(
    sys: &RowSystem,
    structure: Structure,
    analysis: Analysis<'_>,
    transposed: Option<&[f64]>,
) -> Result<(Vec<[f64; 2]>, Factorization), ParamError> {
    let n = sys.len();
    if n == 0 {
        return Ok((Vec::new(), Factorization::Cholesky));
    }
    let kind = match structure {
        Structure::SymmetricPositive | Structure::Symmetric => Some(Kind::Cholesky),
        Structure::MMatrix => Some(Kind::Lu),
        Structure::General => None,
    };
    if let Some(kind) = kind {
        if let Some(x) = multifrontal_solve(sys, kind, analysis, transposed) {
            let f = match kind {
                Kind::Cholesky => Factorization::Cholesky,
                Kind::Lu => Factorization::LuNoPivoting,
            };
            return Ok((x, f));
        }
    }
    let mut rhs = Mat::from_fn(n, 2, |i, j| sys.rhs[i][j]);
    let (ptr, col, val) = sys.sorted_rows();
    PivotingLu::new(n, &ptr, &col, &val)
        .and_then(|lu| lu.solve_in_place(rhs.as_mut()))
        .map_err(|source| ParamError::Solver { solver: "LU", source })?;
    Ok((
        (0..n).map(|i| [rhs[(i, 0)], rhs[(i, 1)]]).collect(),
        Factorization::Lu,
    ))
}

/// The multifrontal path: `None` when it cannot vouch for its result (a failed pivot, a
/// pattern it cannot use, a residual that one refinement step does not bring below
/// [`MAX_RELATIVE_RESIDUAL`]).
fn multifrontal_solve(
    sys: &RowSystem,
    kind: Kind,
    analysis: Analysis<'_>,
    transposed: Option<&[f64]>,
) -> Option<Vec<[f64; 2]>> {
    let n = sys.len();
    if sys.ptr.len() != n + 1 {
        return None;
    }
    let made;
    let symbolic = match analysis {
        Analysis::Made(graph, symbolic) if symbolic.len() == n && sys.has_pattern(graph) => symbolic,
        Analysis::Ordering(perm) => {
            let graph = sys.graph();
            made = Symbolic::new(&graph, perm).or_else(|| Symbolic::new(&graph, &amd(&graph)))?;
            &made
        }
        Analysis::Amd | Analysis::Made(..) => {
            let graph = sys.graph();
            made = Symbolic::new(&graph, &amd(&graph))?;
            &made
        }
    };
    // With the column part prepared (which also checked the pattern's symmetry), the factor
    // reads the rows where they are; otherwise they are permuted (and checked) first.
    match transposed.and_then(|t| Unpermuted::new(symbolic, &sys.ptr, &sys.col, &sys.val, t)) {
        Some(a) => factor_and_solve(sys, symbolic, &a, kind),
        None => factor_and_solve(
            sys,
            symbolic,
            &Permuted::new(symbolic, &sys.ptr, &sys.col, &sys.val)?,
            kind,
        ),
    }
}

/// The numeric part of [`multifrontal_solve`]: factor (with the first solve's forward
/// elimination), solve, check the residual, refine once if needed.
fn factor_and_solve(
    sys: &RowSystem,
    symbolic: &Symbolic,
    a: &impl Entries,
    kind: Kind,
) -> Option<Vec<[f64; 2]>> {
    // A refinement step, if one is needed, solves again from a factor that keeps `L`.
    let perm = symbolic.perm();
    let iperm = symbolic.iperm();
    let mut y: Vec<[f64; 2]> = perm.iter().map(|&old| sys.rhs[old as usize]).collect();
    let first = numeric::factor_forward(symbolic, a, kind, &mut y).ok()?;
    triangular::solve_upper_in_place(symbolic, &first, &mut y);
    let mut x: Vec<[f64; 2]> = iperm.iter().map(|&new| y[new as usize]).collect();
    drop(y);
    let mut factor = Some(first).filter(|f| f.has_lower());
    let mut solve = |b: &[[f64; 2]]| -> Option<Vec<[f64; 2]>> {
        if factor.is_none() {
            factor = Some(numeric::factor(symbolic, a, kind).ok()?);
        }
        let factor = factor.as_ref()?;
        let mut y: Vec<[f64; 2]> = perm.iter().map(|&old| b[old as usize]).collect();
        triangular::solve_in_place(symbolic, factor, &mut y).then_some(())?;
        Some(iperm.iter().map(|&new| y[new as usize]).collect())
    };
    for step in 0..2 {
        let (r, scale) = sys.residual(&x);
        let worst = r.iter().fold(0.0f64, |m, ri| m.max(ri[0].abs()).max(ri[1].abs()));
        if !worst.is_finite() {
            return None;
        }
        if worst <= MAX_RELATIVE_RESIDUAL * scale {
            return Some(x);
        }
        if step == 1 {
            return None;
        }
        let d = solve(&r)?;
        for (xi, di) in x.iter_mut().zip(&d) {
            xi[0] += di[0];
            xi[1] += di[1];
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows of tridiag(−1, d, −1) (diagonal first), right-hand sides (1, i).
    fn tridiagonal(n: usize, d: f64) -> RowSystem {
        let mut sys = RowSystem {
            ptr: vec![0],
            ..RowSystem::default()
        };
        for i in 0..n {
            sys.col.push(i as u32);
            sys.val.push(d);
            for j in [i.wrapping_sub(1), i + 1] {
                if j < n {
                    sys.col.push(j as u32);
                    sys.val.push(-1.0);
                }
            }
            sys.ptr.push(sys.col.len());
            sys.rhs.push([1.0, i as f64]);
        }
        sys
    }

    /// A nonsymmetric M-matrix on a `w × w` grid graph with random positive weights.
    fn grid_m_matrix(w: usize, seed: u64) -> RowSystem {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut sys = RowSystem::default();
        sys.ptr.push(0);
        for i in 0..w * w {
            let (x, y) = (i % w, i / w);
            let mut nbrs = Vec::new();
            if x > 0 {
                nbrs.push(i - 1);
            }
            if x + 1 < w {
                nbrs.push(i + 1);
            }
            if y > 0 {
                nbrs.push(i - w);
            }
            if y + 1 < w {
                nbrs.push(i + w);
            }
            let weights: Vec<f64> = nbrs.iter().map(|_| rng.random_range(0.5..2.0)).collect();
            sys.col.push(i as u32);
            sys.val.push(weights.iter().sum::<f64>() + 0.1);
            for (&j, &wt) in nbrs.iter().zip(&weights) {
                sys.col.push(j as u32);
                sys.val.push(-wt);
            }
            sys.ptr.push(sys.col.len());
            sys.rhs.push([1.0, (i % 5) as f64]);
        }
        sys
    }

    #[test]
    fn transposed_values_need_a_symmetric_pattern() {
        let sys = grid_m_matrix(6, 3);
        let t = sys.transposed().expect("symmetric pattern");
        for i in 0..sys.len() {
            let (lo, hi) = (sys.ptr[i], sys.ptr[i + 1]);
            for (&j, &tk) in sys.col[lo..hi].iter().zip(&t[lo..hi]) {
                let j = j as usize;
                let back = (sys.ptr[j]..sys.ptr[j + 1])
                    .find(|&q| sys.col[q] as usize == i)
                    .expect("partner");
                assert_eq!(tk.to_bits(), sys.val[back].to_bits());
            }
        }
        // Drop one off-diagonal entry: the pattern is no longer symmetric.
        let mut broken = sys.clone();
        broken.col.remove(1);
        broken.val.remove(1);
        for p in &mut broken.ptr[1..] {
            *p -= 1;
        }
        assert!(broken.transposed().is_none());
    }

    #[test]
    fn the_overlapped_solve_reads_the_rows_in_place_and_gives_the_same_bits() {
        let sys = grid_m_matrix(30, 7);
        let graph = sys.graph();
        let perm = amd(&graph);
        let symbolic = Symbolic::new(&graph, &perm).expect("permutation");
        let bits = |x: &[[f64; 2]]| x.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
        let (permuted, f) =
            solve_rows(&sys, Structure::MMatrix, Analysis::Made(&graph, &symbolic)).expect("m-matrix");
        assert_eq!(f, Factorization::LuNoPivoting);
        let (in_place, f) = solve_assembled(
            || Ok((sys.clone(), Structure::MMatrix)),
            || Some((graph.clone(), symbolic.clone())),
        )
        .expect("m-matrix");
        assert_eq!(f, Factorization::LuNoPivoting);
        assert_eq!(bits(&permuted), bits(&in_place));
        // An assembly error is passed on; an analysis of another pattern is replaced.
        let err = solve_assembled(|| Err(ParamError::DegenerateBoundary), || None);
        assert!(matches!(err, Err(ParamError::DegenerateBoundary)));
        let other = Graph {
            ptr: vec![0; sys.len() + 1],
            idx: Vec::new(),
        };
        let wrong = Symbolic::new(&other, &perm).expect("permutation");
        let (x, _) = solve_assembled(|| Ok((sys.clone(), Structure::MMatrix)), || Some((other, wrong)))
            .expect("m-matrix");
        let (r, scale) = sys.residual(&x);
        assert!(r.iter().flatten().all(|v| v.abs() <= 1e-14 * scale));
    }

    #[test]
    fn solve_rows_picks_the_factorization_and_falls_back() {
        let check = |sys: &RowSystem, x: &[[f64; 2]]| {
            let (r, scale) = sys.residual(x);
            let worst = r.iter().fold(0.0f64, |m, ri| m.max(ri[0].abs()).max(ri[1].abs()));
            assert!(worst <= 1e-14 * scale, "residual {worst:e}");
        };
        let spd = tridiagonal(50, 2.0);
        let (x, f) = solve_rows(&spd, Structure::SymmetricPositive, Analysis::Amd).expect("spd");
        assert_eq!(f, Factorization::Cholesky);
        check(&spd, &x);
        let (x, f) = solve_rows(&spd, Structure::MMatrix, Analysis::Amd).expect("m-matrix");
        assert_eq!(f, Factorization::LuNoPivoting);
        check(&spd, &x);
        let (x, f) = solve_rows(&spd, Structure::General, Analysis::Amd).expect("general");
        assert_eq!(f, Factorization::Lu);
        check(&spd, &x);
        // A given ordering is used; a bad one is ignored.
        let reversed: Vec<u32> = (0..50).rev().collect();
        let (x, f) =
            solve_rows(&spd, Structure::SymmetricPositive, Analysis::Ordering(&reversed)).expect("spd");
        assert_eq!(f, Factorization::Cholesky);
        check(&spd, &x);
        let (_, f) =
            solve_rows(&spd, Structure::SymmetricPositive, Analysis::Ordering(&[0, 0, 1])).expect("spd");
        assert_eq!(f, Factorization::Cholesky);
        // An analysis made beforehand is used when it is of the matrix's pattern, and
        // replaced when it is of another one (here: no edges at all).
        for graph in [
            spd.graph(),
            Graph {
                ptr: vec![0; 51],
                idx: Vec::new(),
            },
        ] {
            let symbolic = Symbolic::new(&graph, &reversed).expect("permutation");
            for structure in [Structure::SymmetricPositive, Structure::MMatrix] {
                let (x, _) = solve_rows(&spd, structure, Analysis::Made(&graph, &symbolic)).expect("spd");
                check(&spd, &x);
            }
        }
        assert!(spd.has_pattern(&spd.graph()));
        assert!(!spd.has_pattern(&tridiagonal(49, 2.0).graph()));
        // Indefinite (diagonal 1.5 < 2): Cholesky and LU without pivoting break down (or
        // cannot vouch for the result); pivoting LU solves it.
        let indefinite = tridiagonal(50, 1.5);
        for structure in [
            Structure::SymmetricPositive,
            Structure::Symmetric,
            Structure::MMatrix,
        ] {
            let (x, f) = solve_rows(&indefinite, structure, Analysis::Amd).expect("nonsingular");
            assert_eq!(f, Factorization::Lu, "{structure:?}");
            check(&indefinite, &x);
        }
        assert_eq!(
            solve_rows(&RowSystem::default(), Structure::General, Analysis::Amd).map(|r| r.0.len()),
            Ok(0)
        );
    }

    /// A symmetric matrix with positive off-diagonal entries (as cotangent weights across
    /// obtuse edges give) that is still positive definite is factored by Cholesky.
    #[test]
    fn symmetric_with_positive_off_diagonals_uses_cholesky_when_definite() {
        let mut sys = tridiagonal(20, 3.0);
        // Flip the signs of the pair (4, 5) and (5, 4): still strictly diagonally dominant.
        for i in [4usize, 5] {
            for t in sys.ptr[i]..sys.ptr[i + 1] {
                if sys.col[t] as usize == 9 - i {
                    sys.val[t] = 1.0;
                }
            }
        }
        let (x, f) = solve_rows(&sys, Structure::Symmetric, Analysis::Amd).expect("spd");
        assert_eq!(f, Factorization::Cholesky);
        let (r, scale) = sys.residual(&x);
        let worst = r.iter().fold(0.0f64, |m, ri| m.max(ri[0].abs()).max(ri[1].abs()));
        assert!(worst <= 1e-14 * scale, "residual {worst:e}");
    }

    /// An exactly singular symmetric matrix: Cholesky meets a zero pivot, and the
    /// pivoting LU it falls back to reports the singularity as an error (no panic).
    #[test]
    fn singular_symmetric_matrix_is_an_error() {
        let sys = RowSystem {
            ptr: vec![0, 2, 4],
            col: vec![0, 1, 1, 0],
            val: vec![1.0, 1.0, 1.0, 1.0],
            rhs: vec![[1.0, 0.0], [0.0, 1.0]],
        };
        for structure in [Structure::Symmetric, Structure::General] {
            assert!(
                matches!(
                    solve_rows(&sys, structure, Analysis::Amd),
                    Err(ParamError::Solver { .. })
                ),
                "{structure:?}"
            );
        }
    }
}
