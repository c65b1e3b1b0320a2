//! The matrix as the numeric factorization reads it: rows in the solver's order, each entry
//! with its transposed partner's value ([`Permuted`], or a view of rows left where they are),
//! and the helpers that cut row-laid-out arrays into blocks for parallel jobs.

use super::symbolic::Symbolic;

/// A square matrix with the pattern of the analysed graph plus the diagonal, in the
/// solver's order: row `i` lists `(j, a_ij, a_ji)` for the `j` of its pattern, increasing.
#[derive(Clone, Debug, Default)]
pub struct Permuted {
    ptr: Vec<usize>,
    col: Vec<u32>,
    /// `a_ij` (the row part).
    row_val: Vec<f64>,
    /// `a_ji` (the column part).
    col_val: Vec<f64>,
}

impl Permuted {
    /// Permutes a matrix given by rows in the original numbering (`col[ptr[i]..ptr[i + 1]]`
    /// and `val` alike; the diagonal included, no duplicates). `None` unless it has the
    /// analysed pattern (structurally symmetric, within the graph, full diagonal).
    ///
    /// # Complexity
    /// O(nnz), one sort of each (short) row.
    pub fn new(sym: &Symbolic, ptr: &[usize], col: &[u32], val: &[f64]) -> Option<Permuted> {
        use rayon::prelude::*;
        let (perm, iperm) = (&sym.perm, &sym.iperm);
        let n = perm.len();
        if iperm.len() != n || ptr.len() != n + 1 || col.len() != val.len() || ptr.last() != Some(&col.len())
        {
            return None;
        }
        // The column part in the rows' own numbering (this also checks the symmetry).
        let transposed = transposed_values(ptr, col, val)?;
        let mut out_ptr = Vec::with_capacity(n + 1);
        out_ptr.push(0usize);
        for &old in perm {
            let old = old as usize;
            let len = ptr.get(old + 1)?.checked_sub(*ptr.get(old)?)?;
            out_ptr.push(out_ptr[out_ptr.len() - 1] + len);
        }
        let nnz = col.len();
        if out_ptr[n] != nnz {
            return None; // `perm` is not a permutation
        }
        let mut out_col = vec![0u32; nnz];
        let mut row_val = vec![0.0f64; nnz];
        let mut col_val = vec![0.0f64; nnz];
        // Rows in parallel blocks: each block owns the slices of its rows.
        let blocks: Vec<_> = row_blocks(&out_ptr, &mut out_col, PERMUTE_BLOCK)
            .into_iter()
            .zip(row_blocks(&out_ptr, &mut row_val, PERMUTE_BLOCK))
            .zip(row_blocks(&out_ptr, &mut col_val, PERMUTE_BLOCK))
            .collect();
        let ok = blocks
            .into_par_iter()
            .all(|(((rows, cols), (_, vals)), (_, tvals))| {
                let base = out_ptr[rows.start];
                let mut buf: Vec<(u32, f64, f64)> = Vec::with_capacity(16);
                rows.into_iter().all(|new| {
                    let old = perm[new] as usize;
                    buf.clear();
                    // In range: `transposed_values` checked every column.
                    buf.extend(
                        (ptr[old]..ptr[old + 1]).map(|t| (iperm[col[t] as usize], val[t], transposed[t])),
                    );
                    buf.sort_unstable_by_key(|e| e.0);
                    if buf.windows(2).any(|w| w[0].0 == w[1].0)
                        || buf.binary_search_by_key(&(new as u32), |e| e.0).is_err()
                    {
                        return false;
                    }
                    let at = out_ptr[new] - base;
                    for (k, &(c, v, tv)) in buf.iter().enumerate() {
                        cols[at + k] = c;
                        vals[at + k] = v;
                        tvals[at + k] = tv;
                    }
                    true
                })
            });
        ok.then_some(Permuted {
            ptr: out_ptr,
            col: out_col,
            row_val,
            col_val,
        })
    }
}

/// The column part of every stored entry of a matrix given by rows (`col[ptr[i]..ptr[i +
/// 1]]` and `val` alike): for `a_ij` at `t`, the value `a_ji` from row `j`. `None` unless
/// every column is in range and the pattern is structurally symmetric, which this checks.
/// Rows in parallel blocks.
pub(crate) fn transposed_values(ptr: &[usize], col: &[u32], val: &[f64]) -> Option<Vec<f64>> {
    use rayon::prelude::*;
    let n = ptr.len().checked_sub(1)?;
    if ptr.last() != Some(&col.len()) || val.len() != col.len() {
        return None;
    }
    let mut out = vec![0.0; col.len()];
    let ok = row_blocks(ptr, &mut out, PERMUTE_BLOCK)
        .into_par_iter()
        .all(|(rows, dst)| {
            let base = ptr[rows.start];
            rows.into_iter().all(|i| {
                (ptr[i]..ptr[i + 1]).all(|t| {
                    let j = col[t] as usize;
                    if j >= n {
                        return false;
                    }
                    let (lo, hi) = (ptr[j], ptr[j + 1]);
                    match col[lo..hi].iter().position(|&c| c as usize == i) {
                        Some(q) => {
                            dst[t - base] = val[lo + q];
                            true
                        }
                        None => false,
                    }
                })
            })
        });
    ok.then_some(out)
}

/// Rows per parallel block of [`Permuted::new`] and [`transposed_values`].
const PERMUTE_BLOCK: usize = 4096;

/// Splits an array laid out by the row offsets `ptr` into blocks of `rows` rows each:
/// `(row range, its slice)`, for filling the blocks in parallel.
pub(super) fn row_blocks<'a, T>(
    ptr: &[usize],
    values: &'a mut [T],
    rows: usize,
) -> Vec<(std::ops::Range<usize>, &'a mut [T])> {
    let n = ptr.len() - 1;
    let mut out = Vec::with_capacity(n.div_ceil(rows));
    let (mut rest, mut at) = (values, 0);
    for start in (0..n).step_by(rows) {
        let end = (start + rows).min(n);
        out.push((start..end, carve(&mut rest, &mut at, ptr[start], ptr[end])));
    }
    out
}

/// The part `lo..hi` of an array of which `rest` is the tail not yet handed out, starting
/// at index `at`: for cutting one array into disjoint parts, in increasing order, that
/// parallel jobs then own.
pub(super) fn carve<'a, T>(rest: &mut &'a mut [T], at: &mut usize, lo: usize, hi: usize) -> &'a mut [T] {
    let (_, tail) = std::mem::take(rest).split_at_mut(lo - *at);
    let (part, tail) = tail.split_at_mut(hi - lo);
    (*rest, *at) = (tail, hi);
    part
}

/// A square matrix as the numeric factorization reads it: each row of the solver's order
/// with, for every stored entry, its column and both its value and its transposed partner's.
/// Sealed: [`Permuted`] is the public one; the solve uses a view of the assembled rows
/// whose pattern it has checked.
pub trait Entries: sealed::Sealed + Sync {
    /// Calls `f(i, a_ji, a_ij)` for each entry `a_ji` of row `j` (solver's order).
    fn row(&self, j: usize, f: impl FnMut(usize, f64, f64));
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for super::Permuted {}
    impl Sealed for super::Unpermuted<'_> {}
}

impl Entries for Permuted {
    #[inline]
    fn row(&self, j: usize, mut f: impl FnMut(usize, f64, f64)) {
        for t in self.ptr[j]..self.ptr[j + 1] {
            f(self.col[t] as usize, self.row_val[t], self.col_val[t]);
        }
    }
}

/// The rows of a system in their own numbering, read in the solver's order through the
/// analysis' permutation, with their transposed values: what [`Permuted`] would hold,
/// without building it. Only the solve makes one, for rows whose pattern is the analysed
/// graph's and structurally symmetric (both checked), so that every entry lands in its
/// front.
pub(crate) struct Unpermuted<'a> {
    perm: &'a [u32],
    iperm: &'a [u32],
    ptr: &'a [usize],
    col: &'a [u32],
    val: &'a [f64],
    transposed: &'a [f64],
}

impl<'a> Unpermuted<'a> {
    /// The view; `None` if the lengths do not fit `sym`.
    pub(crate) fn new(
        sym: &'a Symbolic,
        ptr: &'a [usize],
        col: &'a [u32],
        val: &'a [f64],
        transposed: &'a [f64],
    ) -> Option<Unpermuted<'a>> {
        let n = sym.n;
        let fits = ptr.len() == n + 1
            && ptr.last() == Some(&col.len())
            && val.len() == col.len()
            && transposed.len() == col.len()
            && col.iter().all(|&c| (c as usize) < n);
        fits.then_some(Unpermuted {
            perm: &sym.perm,
            iperm: &sym.iperm,
            ptr,
            col,
            val,
            transposed,
        })
    }
}

impl Entries for Unpermuted<'_> {
    #[inline]
    fn row(&self, j: usize, mut f: impl FnMut(usize, f64, f64)) {
        let old = self.perm[j] as usize;
        for t in self.ptr[old]..self.ptr[old + 1] {
            f(
                self.iperm[self.col[t] as usize] as usize,
                self.val[t],
                self.transposed[t],
            );
        }
    }
}
