//! [`CsrMatrix`], the square sparse matrix of the public solver API.

use super::error::SparseError;

/// An `n × n` sparse matrix by compressed rows: the columns of each row strictly
/// increasing (duplicates summed when built), every value finite.
#[derive(Clone, Debug, PartialEq)]
pub struct CsrMatrix {
    n: usize,
    ptr: Vec<usize>,
    col: Vec<u32>,
    val: Vec<f64>,
}

impl CsrMatrix {
    /// From `(row, col, value)` triplets in any order; duplicates are summed. Entries are
    /// kept even when they (or their sums) are zero, so that the pattern depends on the
    /// triplets' positions alone and matrices built from the same positions share an
    /// [`Analysis`](super::Analysis).
    ///
    /// # Errors
    /// [`SparseError::TooLarge`] for `n ≥ 2³² − 1`, [`SparseError::IndexOutOfRange`] for a
    /// row or column `≥ n`, [`SparseError::NonFiniteEntry`] for an entry that is not
    /// finite after summing (a NaN or infinite value, or a sum that overflows).
    ///
    /// # Complexity
    /// O(n + t + Σ r log r) for `t` triplets and rows of `r` triplets.
    pub fn from_triplets(n: usize, triplets: &[(u32, u32, f64)]) -> Result<CsrMatrix, SparseError> {
        if n >= u32::MAX as usize {
            return Err(SparseError::TooLarge { n });
        }
        if let Some(&(row, col, _)) = triplets
            .iter()
            .find(|&&(r, c, _)| r as usize >= n || c as usize >= n)
        {
            return Err(SparseError::IndexOutOfRange { row, col, n });
        }
        // Counting sort by row, then each (short) row by column, summing duplicates.
        let mut start = vec![0usize; n + 1];
        for &(r, _, _) in triplets {
            start[r as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut entries = vec![(0u32, 0.0f64); triplets.len()];
        for &(r, c, v) in triplets {
            entries[fill[r as usize]] = (c, v);
            fill[r as usize] += 1;
        }
        drop(fill);
        let mut ptr = Vec::with_capacity(n + 1);
        let mut col = Vec::with_capacity(triplets.len());
        let mut val = Vec::with_capacity(triplets.len());
        ptr.push(0);
        for i in 0..n {
            let row = &mut entries[start[i]..start[i + 1]];
            row.sort_by_key(|e| e.0);
            for &(c, v) in row.iter() {
                if col.len() > ptr[i] && col.last() == Some(&c) {
                    if let Some(last) = val.last_mut() {
                        *last += v;
                    }
                } else {
                    col.push(c);
                    val.push(v);
                }
            }
            if let Some(t) = (ptr[i]..col.len()).find(|&t| !val[t].is_finite()) {
                return Err(SparseError::NonFiniteEntry {
                    row: i,
                    col: col[t] as usize,
                });
            }
            ptr.push(col.len());
        }
        Ok(CsrMatrix { n, ptr, col, val })
    }

    /// The order `n`.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.col.len()
    }

    /// Row `i`: its columns (increasing) and values.
    ///
    /// # Panics
    /// If `i ≥ n`.
    pub fn row(&self, i: usize) -> (&[u32], &[f64]) {
        let (lo, hi) = (self.ptr[i], self.ptr[i + 1]);
        (&self.col[lo..hi], &self.val[lo..hi])
    }

    /// `y = A x` for `K` columns side by side (rows in parallel blocks).
    ///
    /// # Panics
    /// If `x` or `y` does not have `n` rows (a caller's bug, like an index out of range).
    pub fn mul_vec<const K: usize>(&self, x: &[[f64; K]], y: &mut [[f64; K]]) {
        use rayon::prelude::*;
        assert!(
            x.len() == self.n && y.len() == self.n,
            "mul_vec: x has {} rows and y {}, the matrix {}",
            x.len(),
            y.len(),
            self.n
        );
        y.par_iter_mut()
            .with_min_len(4096)
            .enumerate()
            .for_each(|(i, yi)| {
                let mut acc = [0.0; K];
                for t in self.ptr[i]..self.ptr[i + 1] {
                    let (v, xc) = (self.val[t], &x[self.col[t] as usize]);
                    for (a, &xv) in acc.iter_mut().zip(xc) {
                        *a += v * xv;
                    }
                }
                *yi = acc;
            });
    }

    /// Row pointers, columns and values (for the factorizations).
    pub(super) fn parts(&self) -> (&[usize], &[u32], &[f64]) {
        (&self.ptr, &self.col, &self.val)
    }
}
