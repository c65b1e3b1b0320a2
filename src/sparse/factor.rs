//! The public solver: [`Analysis`] of a pattern, [`Factor`] of a matrix, solves for any
//! number of right-hand sides.

use super::csr::CsrMatrix;
use super::error::SparseError;
use super::matrix::{transposed_values, Unpermuted};
use super::numeric::{self, Kind, Numeric};
use super::pivoting::PivotingLu;
use super::symbolic::{amd, Graph, Symbolic};
use super::triangular;
use std::sync::Arc;

/// Ordering and symbolic analysis of a matrix pattern (AMD, elimination tree, supernodes),
/// reusable for every matrix with exactly that pattern.
#[derive(Clone, Debug)]
pub struct Analysis {
    n: usize,
    ptr: Vec<usize>,
    col: Vec<u32>,
    /// The multifrontal analysis, when the pattern is structurally symmetric with a full
    /// diagonal; otherwise what keeps it from being so.
    symbolic: Result<Arc<Symbolic>, Defect>,
}

/// Why a pattern cannot be factored by the multifrontal method.
#[derive(Clone, Copy, Debug)]
enum Defect {
    /// Entry `(row, col)` has no transposed partner.
    Unpaired { row: usize, col: usize },
    /// Row `row` has no diagonal entry.
    NoDiagonal { row: usize },
}

impl Analysis {
    /// Analyses the pattern of `a` (its values are not read).
    ///
    /// # Errors
    /// None at present for a [`CsrMatrix`]; the `Result` leaves room for orderings that
    /// can fail.
    ///
    /// # Complexity
    /// O(nnz) to check the pattern, AMD (near O(nnz) in practice), O(nnz(A) α(n) + Σ r log
    /// r) for the symbolic factorization.
    pub fn new(a: &CsrMatrix) -> Result<Analysis, SparseError> {
        let (ptr, col, _) = a.parts();
        let n = a.n();
        let symbolic = match defect(ptr, col) {
            Some(d) => Err(d),
            None => {
                let graph = Graph {
                    // Every row holds its diagonal once: `i` of them precede row `i`.
                    ptr: (0..=n).map(|i| ptr[i] - i).collect(),
                    idx: (0..n)
                        .flat_map(|i| {
                            col[ptr[i]..ptr[i + 1]]
                                .iter()
                                .copied()
                                .filter(move |&c| c as usize != i)
                        })
                        .collect(),
                };
                let symbolic = Symbolic::new(&graph, &amd(&graph)).ok_or(SparseError::PatternMismatch {
                    reason: "the ordering is not a permutation",
                })?;
                Ok(Arc::new(symbolic))
            }
        };
        Ok(Analysis {
            n,
            ptr: ptr.to_vec(),
            col: col.to_vec(),
            symbolic,
        })
    }

    /// The order `n`.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Values the multifrontal factor stores for `L` (explicit zeros of amalgamation
    /// included; LU stores about twice this), or `None` when the pattern is not
    /// structurally symmetric with a full diagonal (LU then goes to faer's pivoting LU).
    pub fn factor_len(&self) -> Option<usize> {
        self.symbolic.as_ref().ok().map(|s| s.factor_len())
    }

    /// `Ok` if `a` has the analysed pattern.
    fn check(&self, a: &CsrMatrix) -> Result<(), SparseError> {
        let (ptr, col, _) = a.parts();
        if a.n() != self.n {
            Err(SparseError::PatternMismatch {
                reason: "the orders differ",
            })
        } else if ptr != self.ptr.as_slice() || col != self.col.as_slice() {
            Err(SparseError::PatternMismatch {
                reason: "the stored entries differ",
            })
        } else {
            Ok(())
        }
    }
}

/// The first thing that keeps the pattern `(ptr, col)` from being structurally symmetric
/// with a full diagonal.
fn defect(ptr: &[usize], col: &[u32]) -> Option<Defect> {
    let n = ptr.len() - 1;
    (0..n).find_map(|i| {
        let row = &col[ptr[i]..ptr[i + 1]];
        if row.binary_search(&(i as u32)).is_err() {
            return Some(Defect::NoDiagonal { row: i });
        }
        row.iter().find_map(|&j| {
            let j = j as usize;
            let partner = col[ptr[j]..ptr[j + 1]].binary_search(&(i as u32)).is_ok();
            (!partner).then_some(Defect::Unpaired { row: i, col: j })
        })
    })
}

/// Which factorization a [`Factor`] holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Multifrontal supernodal Cholesky.
    Cholesky,
    /// Multifrontal LU without pivoting on the symmetric pattern.
    LuNoPivoting,
    /// faer's sparse LU with partial pivoting (a failed pivot, or a pattern that is not
    /// structurally symmetric with a full diagonal).
    PivotingLu,
}

/// A factored matrix: solve with it as often as needed, from any number of threads.
#[derive(Debug)]
pub struct Factor {
    n: usize,
    inner: Inner,
}

#[derive(Debug)]
enum Inner {
    /// The 0 × 0 matrix (factored as asked).
    Empty(Method),
    Multifrontal {
        symbolic: Arc<Symbolic>,
        numeric: Numeric,
    },
    Pivoting(Box<PivotingLu>),
}

impl Factor {
    /// Supernodal Cholesky of a symmetric positive definite matrix.
    ///
    /// # Errors
    /// [`SparseError::PatternMismatch`] unless `a` has the analysed pattern,
    /// [`SparseError::NotSymmetric`] naming an entry whose transposed partner is missing
    /// or differs, [`SparseError::NotPositiveDefinite`] naming the unknown of the first
    /// pivot that is not positive (a missing diagonal entry included).
    ///
    /// # Complexity
    /// O(nnz) checks, then the flops of the factor (parallel over the elimination tree).
    pub fn cholesky(analysis: &Analysis, a: &CsrMatrix) -> Result<Factor, SparseError> {
        analysis.check(a)?;
        let symbolic = match &analysis.symbolic {
            _ if a.n() == 0 => return Ok(Factor::empty(Method::Cholesky)),
            Ok(s) => s,
            Err(Defect::Unpaired { row, col }) => {
                return Err(SparseError::NotSymmetric { row: *row, col: *col })
            }
            Err(Defect::NoDiagonal { row }) => {
                return Err(SparseError::NotPositiveDefinite { unknown: *row })
            }
        };
        let (ptr, col, val) = a.parts();
        let transposed = transposed(ptr, col, val)?;
        if let Some(t) = (0..val.len()).find(|&t| val[t] != transposed[t]) {
            let row = ptr.partition_point(|&p| p <= t) - 1;
            return Err(SparseError::NotSymmetric {
                row,
                col: col[t] as usize,
            });
        }
        let view = view(symbolic, ptr, col, val, &transposed)?;
        let numeric = numeric::factor(symbolic, &view, Kind::Cholesky)
            .map_err(|e| SparseError::NotPositiveDefinite { unknown: e.unknown })?;
        Ok(Factor::multifrontal(a.n(), symbolic, numeric))
    }

    /// LU of a matrix with a structurally symmetric pattern, without pivoting (stable for
    /// M-matrices and diagonally dominant matrices); faer's LU with partial pivoting takes
    /// over when a pivot is not positive and finite, and for any other pattern.
    ///
    /// # Errors
    /// [`SparseError::PatternMismatch`] unless `a` has the analysed pattern,
    /// [`SparseError::Singular`] when the pivoting LU fails.
    ///
    /// # Complexity
    /// O(nnz) checks, then the flops of the factor.
    pub fn lu(analysis: &Analysis, a: &CsrMatrix) -> Result<Factor, SparseError> {
        analysis.check(a)?;
        if a.n() == 0 {
            return Ok(Factor::empty(Method::LuNoPivoting));
        }
        let (ptr, col, val) = a.parts();
        if let Ok(symbolic) = &analysis.symbolic {
            let transposed = transposed(ptr, col, val)?;
            let view = view(symbolic, ptr, col, val, &transposed)?;
            if let Ok(numeric) = numeric::factor(symbolic, &view, Kind::Lu) {
                return Ok(Factor::multifrontal(a.n(), symbolic, numeric));
            }
        }
        Ok(Factor {
            n: a.n(),
            inner: Inner::Pivoting(Box::new(PivotingLu::new(a.n(), ptr, col, val)?)),
        })
    }

    fn empty(method: Method) -> Factor {
        Factor {
            n: 0,
            inner: Inner::Empty(method),
        }
    }

    fn multifrontal(n: usize, symbolic: &Arc<Symbolic>, numeric: Numeric) -> Factor {
        Factor {
            n,
            inner: Inner::Multifrontal {
                symbolic: Arc::clone(symbolic),
                numeric,
            },
        }
    }

    /// The order `n`.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Which factorization this is.
    pub fn method(&self) -> Method {
        match &self.inner {
            Inner::Empty(method) => *method,
            Inner::Multifrontal { numeric, .. } => match numeric.kind() {
                Kind::Cholesky => Method::Cholesky,
                Kind::Lu => Method::LuNoPivoting,
            },
            Inner::Pivoting(_) => Method::PivotingLu,
        }
    }

    /// Solves `A X = B` in place; `b` has one row per unknown and `K` columns.
    ///
    /// # Errors
    /// [`SparseError::RhsLength`] unless `b` has `n` rows, [`SparseError::NonFiniteRhs`]
    /// naming a value that is not finite, [`SparseError::Singular`] when the solution is
    /// not finite (`b` is then unspecified).
    ///
    /// # Complexity
    /// O(nnz(L) · K) (twice for LU), O(n · K) scratch.
    pub fn solve<const K: usize>(&self, b: &mut [[f64; K]]) -> Result<(), SparseError> {
        if b.len() != self.n {
            return Err(SparseError::RhsLength {
                given: b.len() * K,
                expected: self.n * K,
            });
        }
        finite(b.iter().flatten(), K)?;
        match &self.inner {
            Inner::Empty(_) => {}
            Inner::Multifrontal { symbolic, numeric } => {
                let mut y: Vec<[f64; K]> = symbolic.perm().iter().map(|&old| b[old as usize]).collect();
                // A factor from `numeric::factor` keeps `L`, so the whole solve runs.
                triangular::solve_in_place(symbolic, numeric, &mut y);
                for (bi, &new) in b.iter_mut().zip(symbolic.iperm()) {
                    *bi = y[new as usize];
                }
            }
            Inner::Pivoting(lu) => {
                let mut m = faer::Mat::from_fn(self.n, K, |i, j| b[i][j]);
                lu.solve_in_place(m.as_mut())?;
                for (i, bi) in b.iter_mut().enumerate() {
                    *bi = std::array::from_fn(|j| m[(i, j)]);
                }
            }
        }
        if b.iter().flatten().any(|x| !x.is_finite()) {
            return Err(SparseError::Singular {
                reason: "non-finite solution".into(),
            });
        }
        Ok(())
    }

    /// [`Factor::solve`] for a row-major `n × k` slice (`b[i * k + j]` is row `i` of
    /// column `j`), `k` chosen at run time; the columns are solved four at a time.
    ///
    /// # Errors
    /// As [`Factor::solve`]; [`SparseError::RhsLength`] unless `b.len() == n · k`.
    ///
    /// # Complexity
    /// As [`Factor::solve`], with O(n · min(k, 4)) more scratch.
    pub fn solve_columns(&self, b: &mut [f64], k: usize) -> Result<(), SparseError> {
        if Some(b.len()) != self.n.checked_mul(k) {
            return Err(SparseError::RhsLength {
                given: b.len(),
                expected: self.n.saturating_mul(k),
            });
        }
        finite(b.iter(), k)?;
        let mut c = 0;
        while c < k {
            match k - c {
                1 => self.solve_group::<1>(b, k, c)?,
                2 => self.solve_group::<2>(b, k, c)?,
                3 => self.solve_group::<3>(b, k, c)?,
                _ => self.solve_group::<4>(b, k, c)?,
            }
            c += 4;
        }
        Ok(())
    }

    /// Columns `c..c + W` of the row-major `n × k` slice `b`.
    fn solve_group<const W: usize>(&self, b: &mut [f64], k: usize, c: usize) -> Result<(), SparseError> {
        let mut g: Vec<[f64; W]> = b
            .chunks_exact(k)
            .map(|row| std::array::from_fn(|j| row[c + j]))
            .collect();
        self.solve(&mut g)?;
        for (row, gi) in b.chunks_exact_mut(k).zip(&g) {
            row[c..c + W].copy_from_slice(gi);
        }
        Ok(())
    }
}

/// `Ok` when every value is finite, else the first one's row and column (values in rows
/// of `k`).
fn finite<'a>(values: impl Iterator<Item = &'a f64>, k: usize) -> Result<(), SparseError> {
    match values.enumerate().find(|(_, x)| !x.is_finite()) {
        Some((t, _)) => Err(SparseError::NonFiniteRhs {
            row: t / k,
            column: t % k,
        }),
        None => Ok(()),
    }
}

/// The transposed partner of every entry of a pattern checked to be symmetric.
fn transposed(ptr: &[usize], col: &[u32], val: &[f64]) -> Result<Vec<f64>, SparseError> {
    transposed_values(ptr, col, val).ok_or(SparseError::PatternMismatch {
        reason: "the pattern is not structurally symmetric",
    })
}

/// The factorization's view of the rows (in place, read through the permutation).
fn view<'a>(
    symbolic: &'a Symbolic,
    ptr: &'a [usize],
    col: &'a [u32],
    val: &'a [f64],
    transposed: &'a [f64],
) -> Result<Unpermuted<'a>, SparseError> {
    Unpermuted::new(symbolic, ptr, col, val, transposed).ok_or(SparseError::PatternMismatch {
        reason: "the rows do not fit the analysis",
    })
}
