//! A multifrontal sparse direct solver for the fixed-boundary systems of [`super::disk`]:
//! supernodal Cholesky for symmetric positive definite matrices, and LU *without pivoting*
//! for structurally symmetric M-matrices (mean value weights), both on one symbolic
//! analysis of the mesh graph.
//!
//! # Why not faer's sparse factorizations
//! On a 100k-vertex disk the factor has about 50k supernodes, 46k of them tiny (front
//! order below 16). faer's supernodal Cholesky spends a few µs of set-up per supernode,
//! more than the arithmetic of all small fronts together, and its sparse LU (partial
//! pivoting, COLAMD) takes several times the Cholesky time. Here small fronts cost little
//! more than their arithmetic, large fronts go through faer's dense kernels (`matmul`,
//! triangular solves: that is where the flops are), and the mean value matrix, which is
//! structurally symmetric, is factored on the Cholesky pattern. Measured on the 100k disk
//! of `benches/param.rs`: Cholesky numerics about half of faer's, mean value LU about a
//! sixth of faer's LU (symbolic phase included).
//!
//! # Why no pivoting is safe for mean value weights
//! The mean value matrix `M` (rows `Σ_j w_ij (x_i − x_j)` with `w_ij > 0`, fixed
//! neighbours moved to the right-hand side) is a row diagonally dominant M-matrix, strictly
//! so in every row next to the boundary, and nonsingular when every component reaches the
//! boundary; so is `P M Pᵀ` for any permutation `P`. Gaussian elimination without pivoting
//! keeps every Schur complement of such a matrix an M-matrix: pivots stay positive and the
//! entries do not grow. Pivots are checked anyway: one that is not positive and finite
//! makes [`factor`] fail, and the caller falls back to a pivoting LU.
//!
//! # Layout
//! [`Symbolic`] holds a fill-reducing permutation (AMD from faer, or one given), the
//! elimination tree in postorder, relaxed supernodes and their row structures. [`factor`]
//! runs the multifrontal method in postorder with the update matrices on one stack. Per
//! supernode of `k` columns and `r` rows below its diagonal block the factor keeps the
//! `(k + r) × k` column panel of `L` (column-major; its top `k × k` block holds `L₁₁` and,
//! for LU, `U₁₁` above the diagonal) and, for LU, the `k × r` row panel of `U` (column-major).

use faer::linalg::matmul::triangular::BlockStructure;
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::{Accum, MatMut, Par};

/// Sentinel for "no parent".
const NONE: u32 = u32::MAX;

/// Column block size of the dense partial factorization.
const NB: usize = 48;

/// Below this many entries in the off-diagonal part of a column block (`rows × columns`)
/// the block is finished by scalar loops; above it by faer's dense kernels, whose set-up
/// only pays off on larger blocks.
const DENSE_KERNEL_MIN: usize = 2048;

/// A pivot that is not positive and finite: the matrix is not numerically positive
/// definite (Cholesky), or elimination without pivoting broke down (LU).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PivotFailure {
    /// The unknown (original numbering) whose pivot failed.
    pub unknown: usize,
}

/// A symmetric sparsity pattern by rows: `idx[ptr[i]..ptr[i + 1]]` are the neighbours of
/// `i` (no diagonal, any order, every unordered pair listed in both rows).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Graph {
    /// Row pointers, length `n + 1` (`[0]` for the empty graph).
    pub ptr: Vec<usize>,
    /// Neighbour indices.
    pub idx: Vec<u32>,
}

impl Graph {
    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.ptr.len().saturating_sub(1)
    }

    /// True without vertices.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    #[inline]
    fn nbrs(&self, i: usize) -> &[u32] {
        &self.idx[self.ptr[i]..self.ptr[i + 1]]
    }

    /// The edge graph of a triangle list over `n` vertices (corners `≥ n` are ignored).
    ///
    /// # Complexity
    /// O(n + F), two counting passes and a sort of each (short) row.
    pub fn from_triangles(n: usize, triangles: &[[u32; 3]]) -> Graph {
        let mut ptr = vec![0usize; n + 1];
        let valid = |t: &[u32; 3]| t.iter().all(|&c| (c as usize) < n);
        for t in triangles.iter().filter(|t| valid(t)) {
            for &c in t {
                ptr[c as usize + 1] += 2;
            }
        }
        for i in 0..n {
            ptr[i + 1] += ptr[i];
        }
        let mut fill = ptr.clone();
        let mut idx = vec![0u32; ptr[n]];
        for t in triangles.iter().filter(|t| valid(t)) {
            for k in 0..3 {
                let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
                let slot = &mut fill[a as usize];
                idx[*slot] = b;
                idx[*slot + 1] = c;
                *slot += 2;
            }
        }
        // Sort and deduplicate each row (an interior edge appears in two triangles).
        let mut out_ptr = Vec::with_capacity(n + 1);
        out_ptr.push(0usize);
        let mut w = 0;
        for i in 0..n {
            let (lo, hi) = (ptr[i], ptr[i + 1]);
            idx[lo..hi].sort_unstable();
            let mut last = NONE;
            for t in lo..hi {
                let j = idx[t];
                if j != last && j as usize != i {
                    idx[w] = j;
                    w += 1;
                    last = j;
                }
            }
            out_ptr.push(w);
        }
        idx.truncate(w);
        Graph { ptr: out_ptr, idx }
    }
}

/// An ordering `perm` (`perm[new] = old`) of a graph restricted to the vertices with
/// `index[v] != u32::MAX`, renumbered to `index[v]`, in the same relative order. (If
/// `index` numbers the kept vertices `0..m`, the result orders `0..m`.)
pub fn restrict_ordering(perm: &[u32], index: &[u32]) -> Vec<u32> {
    perm.iter()
        .filter_map(|&v| match index.get(v as usize) {
            Some(&i) if i != NONE => Some(i),
            _ => None,
        })
        .collect()
}

/// Approximate minimum degree ordering of `g` (faer's AMD): `perm[new] = old`. Falls back
/// to the identity if faer refuses (allocation failure).
///
/// # Complexity
/// Near O(nnz) in practice.
pub fn amd(g: &Graph) -> Vec<u32> {
    let n = g.len();
    if n == 0 {
        return Vec::new();
    }
    let identity = || (0..n as u32).collect();
    // faer's constructor asserts these; graphs are built here, so a violation is a bug
    // that may cost the ordering but must not panic.
    let valid = g.ptr.len() == n + 1
        && g.ptr.first() == Some(&0)
        && g.ptr.windows(2).all(|w| w[0] <= w[1])
        && g.ptr.last() == Some(&g.idx.len())
        && g.idx.iter().all(|&i| (i as usize) < n);
    if !valid {
        return identity();
    }
    // 32-bit indices when AMD's workspace (about 1.2 nnz + 8 n) surely stays within faer's
    // signed 32-bit range: half the memory traffic of `usize`, the same ordering (on the
    // 100k disk of `benches/param.rs`, 21 ms instead of 27).
    let ordered = if 2 * (g.idx.len() + 8 * n) < i32::MAX as usize {
        let ptr: Vec<u32> = g.ptr.iter().map(|&p| p as u32).collect();
        amd_with::<u32>(n, &ptr, &g.idx)
    } else {
        let idx: Vec<usize> = g.idx.iter().map(|&x| x as usize).collect();
        amd_with::<usize>(n, &g.ptr, &idx).map(|perm| perm.into_iter().map(|x| x as u32).collect())
    };
    ordered.unwrap_or_else(identity)
}

/// faer's AMD on the validated pattern `(ptr, idx)` with index type `I`; `None` if faer
/// refuses (allocation failure).
fn amd_with<I: faer::Index>(n: usize, ptr: &[I], idx: &[I]) -> Option<Vec<I>> {
    use faer::sparse::linalg::amd;
    let sorted = (0..n).all(|i| idx[ptr[i].zx()..ptr[i + 1].zx()].windows(2).all(|w| w[0] < w[1]));
    let sym = faer::sparse::SymbolicSparseColMatRef::new_unsorted_checked(n, n, ptr, None, idx);
    let mut perm = vec![I::truncate(0); n];
    let mut inv = vec![I::truncate(0); n];
    // Without aggressive absorption: on the 100k disk of `benches/param.rs` as fast, and
    // 3 % fewer flops in the factor.
    let control = amd::Control {
        aggressive: false,
        ..Default::default()
    };
    let req = if sorted {
        amd::order_scratch::<I>(n, idx.len())
    } else {
        amd::order_maybe_unsorted_scratch::<I>(n, idx.len())
    };
    let mut mem = faer::dyn_stack::MemBuffer::try_new(req).ok()?;
    let stack = faer::dyn_stack::MemStack::new(&mut mem);
    // Sorted rows (the triangle graph) skip faer's sorting copy.
    let done = if sorted {
        amd::order(&mut perm, &mut inv, sym, control, stack)
    } else {
        amd::order_maybe_unsorted(&mut perm, &mut inv, sym, control, stack)
    };
    done.ok().map(|_| perm)
}

/// The symbolic analysis: ordering, supernodes, row structures, storage offsets.
#[derive(Clone, Debug)]
pub struct Symbolic {
    n: usize,
    /// `perm[new] = old`.
    perm: Vec<u32>,
    /// `iperm[old] = new`.
    iperm: Vec<u32>,
    /// Supernode `s` has the columns `sn[s]..sn[s + 1]`.
    sn: Vec<u32>,
    /// Row structure of supernode `s` below its diagonal block:
    /// `rows[row_ptr[s]..row_ptr[s + 1]]`, increasing.
    row_ptr: Vec<usize>,
    rows: Vec<u32>,
    /// Children of supernode `s`, increasing (the order in which they are finished).
    child_ptr: Vec<usize>,
    children: Vec<u32>,
    /// Offsets of the `L` column panels (`(k + r)·k` values each).
    l_ptr: Vec<usize>,
    /// Offsets of the `U` row panels (`k·r` values each; LU only).
    u_ptr: Vec<usize>,
    /// Offsets of the diagonal blocks alone (`k·k` values each), the storage of an LU
    /// factor that keeps only `U` (see [`factor_forward`]).
    d_ptr: Vec<usize>,
    /// Largest front order `k + r`.
    max_front: usize,
}

impl Symbolic {
    /// Analyses the graph `g` (the off-diagonal pattern of the matrix) under the ordering
    /// `perm` (`perm[new] = old`), which is postordered here. `None` if `perm` is not a
    /// permutation of `0..g.len()`.
    ///
    /// # Complexity
    /// O(nnz(A) α(n)) for the column counts, plus O(Σ r log r) for the supernodes' row
    /// structures (`r` rows each, at most the factor's size); O(n + nnz(A) + Σ r) memory.
    pub fn new(g: &Graph, perm: &[u32]) -> Option<Symbolic> {
        let (perm, iperm, parent) = Self::tree(g, perm)?;
        Some(Self::structure(g, perm, iperm, &parent))
    }

    /// The elimination tree in postorder: the postordered permutation, its inverse, and
    /// the parents in that order.
    #[allow(clippy::type_complexity)]
    fn tree(g: &Graph, perm: &[u32]) -> Option<(Vec<u32>, Vec<u32>, Vec<u32>)> {
        let n = g.len();
        if perm.len() != n || g.idx.iter().any(|&j| j as usize >= n) {
            return None;
        }
        let mut iperm = vec![NONE; n];
        for (new, &old) in perm.iter().enumerate() {
            match iperm.get_mut(old as usize) {
                Some(slot) if *slot == NONE => *slot = new as u32,
                _ => return None,
            }
        }
        // Elimination tree (Liu's algorithm, path compression through `ancestor`).
        let mut parent = vec![NONE; n];
        let mut ancestor = vec![NONE; n];
        for (j, &pj) in perm.iter().enumerate() {
            for &w in g.nbrs(pj as usize) {
                let mut i = iperm[w as usize] as usize;
                if i >= j {
                    continue;
                }
                loop {
                    let next = ancestor[i];
                    ancestor[i] = j as u32;
                    if next == NONE {
                        parent[i] = j as u32;
                        break;
                    }
                    if next as usize == j {
                        break;
                    }
                    i = next as usize;
                }
            }
        }
        drop(ancestor);
        // Postorder the tree (children in increasing order) and relabel everything by it;
        // the fill does not change, and subtrees become contiguous.
        let post = postorder(&parent);
        let mut rank = vec![0u32; n];
        for (k, &v) in post.iter().enumerate() {
            rank[v as usize] = k as u32;
        }
        let perm: Vec<u32> = post.iter().map(|&v| perm[v as usize]).collect();
        for (new, &old) in perm.iter().enumerate() {
            iperm[old as usize] = new as u32;
        }
        let parent: Vec<u32> = post
            .iter()
            .map(|&v| match parent[v as usize] {
                NONE => NONE,
                p => rank[p as usize],
            })
            .collect();
        drop((rank, post));
        Some((perm, iperm, parent))
    }

    /// Column counts, supernodes and row structures of the postordered tree.
    fn structure(g: &Graph, perm: Vec<u32>, iperm: Vec<u32>, parent: &[u32]) -> Symbolic {
        let n = g.len();
        let count = column_counts(g, &perm, &iperm, parent);
        let mut mark = vec![NONE; n];
        // Fundamental supernodes: j joins j − 1 when j − 1 is its only child and the
        // structures nest; then relaxed amalgamation.
        let mut nchild = vec![0u32; n];
        for &p in parent {
            if p != NONE {
                nchild[p as usize] += 1;
            }
        }
        let mut sn: Vec<u32> = vec![0];
        for j in 1..n {
            let joins = parent[j - 1] == j as u32 && nchild[j] == 1 && count[j - 1] == count[j] + 1;
            if !joins {
                sn.push(j as u32);
            }
        }
        if n == 0 {
            sn.clear();
        } else {
            sn.push(n as u32);
        }
        drop(nchild);
        let sn = amalgamate(&sn, parent, &count);
        drop(count);
        let ns = sn.len().saturating_sub(1);
        let mut col_sn = vec![0u32; n];
        for s in 0..ns {
            for c in sn[s]..sn[s + 1] {
                col_sn[c as usize] = s as u32;
            }
        }
        // Supernode tree (children in increasing order).
        let mut child_ptr = vec![0usize; ns + 1];
        let sn_parent: Vec<u32> = (0..ns)
            .map(|s| match parent[sn[s + 1] as usize - 1] {
                NONE => NONE,
                p => col_sn[p as usize],
            })
            .collect();
        for &p in &sn_parent {
            if p != NONE {
                child_ptr[p as usize + 1] += 1;
            }
        }
        for s in 0..ns {
            child_ptr[s + 1] += child_ptr[s];
        }
        let mut children = vec![0u32; child_ptr[ns]];
        let mut fill = child_ptr.clone();
        for (s, &p) in sn_parent.iter().enumerate() {
            if p != NONE {
                children[fill[p as usize]] = s as u32;
                fill[p as usize] += 1;
            }
        }
        drop((fill, sn_parent, col_sn));
        // Row structures: the matrix rows of the block's columns past the block, and the
        // children's structures past the block.
        let mut row_ptr = Vec::with_capacity(ns + 1);
        row_ptr.push(0usize);
        let mut rows: Vec<u32> = Vec::new();
        mark.fill(NONE);
        for s in 0..ns {
            let (b, e) = (sn[s] as usize, sn[s + 1] as usize);
            let start = rows.len();
            for &pj in &perm[b..e] {
                for &w in g.nbrs(pj as usize) {
                    let i = iperm[w as usize];
                    if i as usize >= e && mark[i as usize] != s as u32 {
                        mark[i as usize] = s as u32;
                        rows.push(i);
                    }
                }
            }
            for &c in &children[child_ptr[s]..child_ptr[s + 1]] {
                let c = c as usize;
                for t in row_ptr[c]..row_ptr[c + 1] {
                    let i = rows[t];
                    if i as usize >= e && mark[i as usize] != s as u32 {
                        mark[i as usize] = s as u32;
                        rows.push(i);
                    }
                }
            }
            rows[start..].sort_unstable();
            row_ptr.push(rows.len());
        }
        let mut l_ptr = Vec::with_capacity(ns + 1);
        let mut u_ptr = Vec::with_capacity(ns + 1);
        let mut d_ptr = Vec::with_capacity(ns + 1);
        l_ptr.push(0usize);
        u_ptr.push(0usize);
        d_ptr.push(0usize);
        let mut max_front = 0;
        for s in 0..ns {
            let k = (sn[s + 1] - sn[s]) as usize;
            let r = row_ptr[s + 1] - row_ptr[s];
            l_ptr.push(l_ptr[s] + (k + r) * k);
            u_ptr.push(u_ptr[s] + k * r);
            d_ptr.push(d_ptr[s] + k * k);
            max_front = max_front.max(k + r);
        }
        Symbolic {
            n,
            perm,
            iperm,
            sn,
            row_ptr,
            rows,
            child_ptr,
            children,
            l_ptr,
            u_ptr,
            d_ptr,
            max_front,
        }
    }

    /// Number of unknowns.
    pub fn len(&self) -> usize {
        self.n
    }

    /// True without unknowns.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Number of supernodes.
    pub fn supernodes(&self) -> usize {
        self.sn.len().saturating_sub(1)
    }

    /// Values stored for `L` (the factor's size, explicit zeros of amalgamation included;
    /// LU stores about twice this).
    pub fn factor_len(&self) -> usize {
        self.l_ptr.last().copied().unwrap_or(0)
    }

    /// The final (postordered) ordering, `perm[new] = old`.
    pub fn perm(&self) -> &[u32] {
        &self.perm
    }

    /// Its inverse, `iperm[old] = new`.
    pub fn iperm(&self) -> &[u32] {
        &self.iperm
    }
}

/// Relaxed amalgamation: a supernode merges into its parent when it is the parent's last
/// child (their columns are contiguous) and the merged panel stays mostly nonzero, by
/// CHOLMOD's (and faer's) thresholds: always up to 4 columns, up to 16 with under 80 %
/// explicit zeros, up to 48 with under 10 %, beyond with under 5 %. Fewer, larger fronts
/// cost less set-up than their extra zeros cost arithmetic.
fn amalgamate(sn: &[u32], parent: &[u32], count: &[u32]) -> Vec<u32> {
    let ns = sn.len().saturating_sub(1);
    if ns == 0 {
        return sn.to_vec();
    }
    let mut col_sn = vec![0u32; parent.len()];
    for s in 0..ns {
        for c in sn[s]..sn[s + 1] {
            col_sn[c as usize] = s as u32;
        }
    }
    // Per current supernode: first column, columns, rows below the block, explicit zeros.
    let mut first: Vec<u32> = sn[..ns].to_vec();
    let mut cols: Vec<u64> = (0..ns).map(|s| u64::from(sn[s + 1] - sn[s])).collect();
    let rows: Vec<u64> = (0..ns)
        .map(|s| u64::from(count[sn[s + 1] as usize - 1]))
        .collect();
    let mut zeros: Vec<u64> = vec![0; ns];
    let mut merged = vec![false; ns];
    let stored = |k: u64, r: u64| k * (k + 1) / 2 + k * r;
    for s in 0..ns {
        let p = match parent[sn[s + 1] as usize - 1] {
            NONE => continue,
            p => col_sn[p as usize] as usize,
        };
        if sn[p] != sn[s + 1] {
            continue; // not the parent's last child
        }
        let k = cols[s] + cols[p];
        let r = rows[p];
        let total = stored(k, r);
        let kept = (stored(cols[s], rows[s]) - zeros[s]) + (stored(cols[p], rows[p]) - zeros[p]);
        let z = total.saturating_sub(kept);
        let frac = z as f64 / total as f64;
        if k <= 4 || (k <= 16 && frac < 0.8) || (k <= 48 && frac < 0.1) || frac < 0.05 {
            merged[s] = true;
            first[p] = first[s];
            cols[p] = k;
            zeros[p] = z;
        }
    }
    let mut out: Vec<u32> = (0..ns).filter(|&s| !merged[s]).map(|s| first[s]).collect();
    out.push(sn[ns]);
    out
}

/// Postorder of a forest given by parents (roots and children in increasing order).
/// Off-diagonal column counts of `L` for the postordered tree (Gilbert, Ng and Peyton,
/// 1994): column `j` gains one for each row subtree it is a leaf of and loses one where two
/// leaves of a row subtree meet (their least common ancestor, found with path-compressed
/// `ancestor` links) and where a child's subtree ends, so the sums over subtrees are the
/// counts. Why not walk each row subtree: that costs O(nnz(L)) random steps, this costs
/// O(nnz(A) α(n)) and was the largest part of the symbolic analysis.
fn column_counts(g: &Graph, perm: &[u32], iperm: &[u32], parent: &[u32]) -> Vec<u32> {
    let n = g.len();
    // first[j]: the first descendant of j in postorder (the postorder is the identity).
    let mut first = vec![NONE; n];
    let mut delta = vec![0i64; n];
    for k in 0..n {
        delta[k] = i64::from(first[k] == NONE);
        let mut j = k;
        while j != NONE as usize && first[j] == NONE {
            first[j] = k as u32;
            j = parent[j] as usize;
        }
    }
    let mut ancestor: Vec<u32> = (0..n as u32).collect();
    let mut max_first = vec![NONE; n];
    let mut prev_leaf = vec![NONE; n];
    for j in 0..n {
        if parent[j] != NONE {
            delta[parent[j] as usize] -= 1;
        }
        for &w in g.nbrs(perm[j] as usize) {
            let i = iperm[w as usize] as usize;
            // Is j a leaf of row i's subtree (an entry a_ij, i > j, not below an earlier
            // leaf)? `max_first[i]` is the latest first descendant seen for row i.
            if i <= j || (max_first[i] != NONE && first[j] <= max_first[i]) {
                continue;
            }
            max_first[i] = first[j];
            let previous = prev_leaf[i];
            prev_leaf[i] = j as u32;
            delta[j] += 1;
            if previous != NONE {
                // Not the first leaf: the least common ancestor of this leaf and the
                // previous one counts row i twice.
                let mut q = previous as usize;
                while ancestor[q] as usize != q {
                    q = ancestor[q] as usize;
                }
                let mut s = previous as usize;
                while s != q {
                    let next = ancestor[s] as usize;
                    ancestor[s] = q as u32;
                    s = next;
                }
                delta[q] -= 1;
            }
        }
        if parent[j] != NONE {
            ancestor[j] = parent[j];
        }
    }
    for j in 0..n {
        if parent[j] != NONE {
            delta[parent[j] as usize] += delta[j];
        }
    }
    // `delta` now holds the counts with the diagonal.
    delta.into_iter().map(|c| (c - 1) as u32).collect()
}

fn postorder(parent: &[u32]) -> Vec<u32> {
    let n = parent.len();
    let mut head = vec![0usize; n + 1];
    for &p in parent {
        if p != NONE {
            head[p as usize + 1] += 1;
        }
    }
    for i in 0..n {
        head[i + 1] += head[i];
    }
    let mut kids = vec![0u32; head[n]];
    let mut fill = head.clone();
    for (v, &p) in parent.iter().enumerate() {
        if p != NONE {
            kids[fill[p as usize]] = v as u32;
            fill[p as usize] += 1;
        }
    }
    let mut post = Vec::with_capacity(n);
    let mut stack: Vec<(u32, usize)> = Vec::new();
    for root in (0..n).filter(|&v| parent[v] == NONE) {
        stack.push((root as u32, head[root]));
        while let Some(top) = stack.last_mut() {
            let v = top.0 as usize;
            if top.1 < head[v + 1] {
                let c = kids[top.1];
                top.1 += 1;
                stack.push((c, head[c as usize]));
            } else {
                post.push(v as u32);
                stack.pop();
            }
        }
    }
    post
}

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
pub(super) fn transposed_values(ptr: &[usize], col: &[u32], val: &[f64]) -> Option<Vec<f64>> {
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
fn carve<'a, T>(rest: &mut &'a mut [T], at: &mut usize, lo: usize, hi: usize) -> &'a mut [T] {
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

/// Which factorization.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `A = L Lᵀ` (symmetric positive definite `A`; only its lower part is read).
    Cholesky,
    /// `A = L U` with `L` unit lower triangular, no pivoting.
    Lu,
}

/// A numeric factorization, for [`solve_in_place`] and [`solve_upper_in_place`].
#[derive(Clone, Debug)]
pub struct Factor {
    kind: Kind,
    /// The `L` panels (offsets `l_ptr`), or for an LU factor without `L` only the diagonal
    /// blocks (offsets `d_ptr`), whose upper triangles belong to `U`.
    l: Vec<f64>,
    u: Vec<f64>,
    lower: bool,
}

impl Factor {
    /// Which factorization this is.
    pub fn kind(&self) -> Kind {
        self.kind
    }

    /// Whether `L` is kept, as [`solve_in_place`] needs (a Cholesky factor always keeps it;
    /// an LU factor from [`factor_forward`] does not).
    pub fn has_lower(&self) -> bool {
        self.lower
    }

    /// Offsets into `l` and the row stride of its panels for supernode `s`.
    fn panel<'a>(&'a self, sym: &Symbolic, s: usize) -> (&'a [f64], usize) {
        let k = (sym.sn[s + 1] - sym.sn[s]) as usize;
        if self.lower {
            let m = k + sym.row_ptr[s + 1] - sym.row_ptr[s];
            (&self.l[sym.l_ptr[s]..sym.l_ptr[s + 1]], m)
        } else {
            (&self.l[sym.d_ptr[s]..sym.d_ptr[s + 1]], k)
        }
    }
}

/// Reusable buffers of the numeric phase.
struct Work {
    front: Vec<f64>,
    /// The front's right-hand sides, when the forward elimination runs with the factor.
    b: Option<Vec<[f64; 2]>>,
    map: Vec<u32>,
    stack: Vec<f64>,
    starts: Vec<usize>,
    loc: Vec<usize>,
    runs: Vec<(usize, usize)>,
}

/// Assembles the front of supernode `s` into `w.front` (`m × m`, column-major, zeroed
/// here): the matrix entries of the block's columns (and, for LU, rows), then the children's
/// update matrices, which are the top entries of the stack (popped). With a forward
/// elimination, also the front's right-hand sides into `w.b`: `rhs` (the block's own) and
/// the children's eliminated ones.
fn assemble(sym: &Symbolic, s: usize, a: &impl Entries, kind: Kind, w: &mut Work, rhs: &[[f64; 2]]) {
    let (b, e) = (sym.sn[s] as usize, sym.sn[s + 1] as usize);
    let k = e - b;
    let rows = &sym.rows[sym.row_ptr[s]..sym.row_ptr[s + 1]];
    let m = k + rows.len();
    let (f, map) = (&mut w.front, &mut w.map);
    for t in 0..k {
        map[b + t] = t as u32;
    }
    for (p, &g) in rows.iter().enumerate() {
        map[g as usize] = (k + p) as u32;
    }
    f[..m * m].fill(0.0);
    let lu = kind == Kind::Lu;
    for j in b..e {
        let lj = j - b;
        a.row(j, |i, a_ji, a_ij| {
            // Columns left of the block were eliminated in earlier fronts; a pair inside
            // the block is taken once, from its smaller row.
            if i < b || (i < e && i < j) {
                return;
            }
            let li = map[i] as usize;
            if i == j {
                f[lj + lj * m] += a_ji;
            } else {
                f[li + lj * m] += a_ij;
                if lu {
                    f[lj + li * m] += a_ji;
                }
            }
        });
    }
    if let Some(bf) = &mut w.b {
        bf[..m].fill([0.0; 2]);
        bf[..k].copy_from_slice(rhs);
    }
    let kids = &sym.children[sym.child_ptr[s]..sym.child_ptr[s + 1]];
    if kids.is_empty() {
        return;
    }
    let first = w.starts.len() - kids.len();
    for (t, &c) in kids.iter().enumerate() {
        let c = c as usize;
        let crow = &sym.rows[sym.row_ptr[c]..sym.row_ptr[c + 1]];
        let rc = crow.len();
        let st = w.starts[first + t];
        let upd = &w.stack[st..st + rc * rc];
        w.loc.clear();
        w.loc.extend(crow.iter().map(|&g| map[g as usize] as usize));
        // The child's eliminated right-hand sides follow its update matrix.
        if let Some(bf) = &mut w.b {
            let vec = &w.stack[st + rc * rc..st + rc * rc + 2 * rc];
            for (q, &lq) in w.loc.iter().enumerate() {
                bf[lq][0] += vec[2 * q];
                bf[lq][1] += vec[2 * q + 1];
            }
        }
        // Runs of consecutive local rows: each is added as one slice.
        w.runs.clear();
        let mut p = 0;
        while p < rc {
            let mut e = p + 1;
            while e < rc && w.loc[e] == w.loc[e - 1] + 1 {
                e += 1;
            }
            w.runs.push((p, e));
            p = e;
        }
        for (q, &lq) in w.loc.iter().enumerate() {
            let col = &upd[q * rc..(q + 1) * rc];
            let dst = lq * m;
            // Cholesky keeps the lower triangle only; local indices increase with global
            // ones, so the child's lower triangle lands in the parent's.
            let from = if lu { 0 } else { q };
            for &(p0, p1) in &w.runs {
                if p1 <= from {
                    continue;
                }
                let p0 = p0.max(from);
                let at = w.loc[p0] + dst;
                for (x, &v) in f[at..at + (p1 - p0)].iter_mut().zip(&col[p0..p1]) {
                    *x += v;
                }
            }
        }
    }
    w.stack.truncate(w.starts[first]);
    w.starts.truncate(first);
}

/// `F[start..end, dst] −= Σ_j F[start..end, srcs.start + j] · alpha[j]` (sources left of
/// `dst`), four sources at a time so that the destination is read and written once per
/// four.
#[inline]
fn axpy_cols(
    f: &mut [f64],
    m: usize,
    dst: usize,
    srcs: std::ops::Range<usize>,
    start: usize,
    end: usize,
    alpha: &[f64],
) {
    let (left, right) = f.split_at_mut(dst * m);
    let x = &mut right[start..end];
    let base = srcs.start;
    let mut j = srcs.start;
    while j + 4 <= srcs.end {
        let a = &alpha[j - base..j - base + 4];
        let y0 = &left[j * m + start..j * m + end];
        let y1 = &left[(j + 1) * m + start..(j + 1) * m + end];
        let y2 = &left[(j + 2) * m + start..(j + 2) * m + end];
        let y3 = &left[(j + 3) * m + start..(j + 3) * m + end];
        for ((((x, &y0), &y1), &y2), &y3) in x.iter_mut().zip(y0).zip(y1).zip(y2).zip(y3) {
            *x -= y0 * a[0] + y1 * a[1] + y2 * a[2] + y3 * a[3];
        }
        j += 4;
    }
    while j < srcs.end {
        let a = alpha[j - base];
        if a != 0.0 {
            let y = &left[j * m + start..j * m + end];
            for (x, &y) in x.iter_mut().zip(y) {
                *x -= y * a;
            }
        }
        j += 1;
    }
}

/// Factors the first `k` columns of the `m × m` front in place (blocked, right-looking);
/// afterwards its trailing `(m − k) × (m − k)` block is the Schur complement (lower
/// triangle only for Cholesky). Returns the local column of a bad pivot.
fn partial(f: &mut [f64], m: usize, k: usize, kind: Kind) -> Result<(), usize> {
    let lu = kind == Kind::Lu;
    let mut alpha = [0.0f64; NB];
    let mut jb = 0;
    while jb < k {
        let je = (jb + NB).min(k);
        let nb = je - jb;
        let rest = m - je;
        let dense = rest * nb > DENSE_KERNEL_MIN;
        // The block's columns: all rows by scalar loops, or only the diagonal block when
        // the dense kernels finish the rows below.
        let panel_end = if dense { je } else { m };
        for j in jb..je {
            let d = f[j + j * m];
            if !(d > 0.0 && d.is_finite()) {
                return Err(j);
            }
            let (pivot, scale) = if lu {
                (d, 1.0 / d)
            } else {
                let r = d.sqrt();
                (r, 1.0 / r)
            };
            f[j + j * m] = pivot;
            for x in &mut f[j * m + j + 1..j * m + panel_end] {
                *x *= scale;
            }
            for c in j + 1..je {
                let a = if lu { f[j + c * m] } else { f[c + j * m] };
                if a != 0.0 {
                    axpy_cols(f, m, c, j..j + 1, if lu { j + 1 } else { c }, panel_end, &[a]);
                }
            }
        }
        if rest == 0 {
            break;
        }
        if dense {
            let fm = MatMut::from_column_major_slice_mut(&mut f[..m * m], m, m);
            let (left, right) = fm.split_at_col_mut(je);
            let (left_top, left_bot) = left.split_at_row_mut(je);
            let dbb = left_top.rb().submatrix(jb, jb, nb, nb);
            let mut l21 = left_bot.submatrix_mut(0, jb, rest, nb);
            let (top, f22) = right.split_at_row_mut(je);
            if lu {
                // L21 ← F21 U_bb⁻¹ (as U_bbᵀ L21ᵀ = F21ᵀ), U12 ← L_bb⁻¹ F12.
                faer::linalg::triangular_solve::solve_lower_triangular_in_place(
                    dbb.transpose(),
                    l21.rb_mut().transpose_mut(),
                    Par::Seq,
                );
                let mut u12 = top.submatrix_mut(jb, 0, nb, rest);
                faer::linalg::triangular_solve::solve_unit_lower_triangular_in_place(
                    dbb,
                    u12.rb_mut(),
                    Par::Seq,
                );
                faer::linalg::matmul::matmul(f22, Accum::Add, l21.rb(), u12.rb(), -1.0, Par::Seq);
            } else {
                // L21 ← F21 L_bb⁻ᵀ (as L_bb L21ᵀ = F21ᵀ), F22 −= L21 L21ᵀ (lower half).
                faer::linalg::triangular_solve::solve_lower_triangular_in_place(
                    dbb,
                    l21.rb_mut().transpose_mut(),
                    Par::Seq,
                );
                faer::linalg::matmul::triangular::matmul(
                    f22,
                    BlockStructure::TriangularLower,
                    Accum::Add,
                    l21.rb(),
                    BlockStructure::Rectangular,
                    l21.rb().transpose(),
                    BlockStructure::Rectangular,
                    -1.0,
                    Par::Seq,
                );
            }
            clear_upper_vector_state();
        } else {
            if lu {
                // U's block row: F[jb..je, je..m] ← L_bb⁻¹ F[jb..je, je..m].
                for c in je..m {
                    for j in jb..je {
                        let a = f[j + c * m];
                        if a != 0.0 {
                            let (left, right) = f.split_at_mut(c * m);
                            let y = &left[j * m + j + 1..j * m + je];
                            for (x, &y) in right[j + 1..je].iter_mut().zip(y) {
                                *x -= y * a;
                            }
                        }
                    }
                }
            }
            for c in je..m {
                for j in jb..je {
                    alpha[j - jb] = if lu { f[j + c * m] } else { f[c + j * m] };
                }
                axpy_cols(f, m, c, jb..je, if lu { je } else { c }, m, &alpha[..nb]);
            }
        }
        jb = je;
    }
    Ok(())
}

/// Marks the upper halves of the vector registers clean (`vzeroupper`) after faer's dense
/// kernels. Their hand-written AVX-512 microkernels return with the upper state dirty, and
/// until it is cleared every legacy-SSE instruction the rest of the program runs on this
/// thread (the scalar fronts, the solve, number formatting: Rust's baseline x86-64 code)
/// pays a merge penalty: measured, formatting the output after a factorization took 6×
/// as long.
#[inline]
#[allow(unsafe_code)]
fn clear_upper_vector_state() {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: `vzeroupper` needs AVX, checked just above; it only clears the upper
            // halves of the vector registers, which no live value of this function uses.
            unsafe { std::arch::x86_64::_mm256_zeroupper() }
        }
    }
}

impl Work {
    fn new(n: usize, max_front: usize, forward: bool) -> Work {
        Work {
            front: vec![0.0; max_front * max_front],
            b: forward.then(|| vec![[0.0; 2]; max_front]),
            map: vec![0u32; n],
            stack: Vec::new(),
            starts: Vec::new(),
            loc: Vec::new(),
            runs: Vec::new(),
        }
    }
}

/// Assembles, factors and stores supernode `s`: its `L` panel into `l` (or, without `L`,
/// its diagonal block) and (LU) its `U` panel into `u` (all exactly the supernode's
/// slices), its update matrix onto the stack. With a forward elimination (`w.b`), `rhs`
/// (the block's right-hand sides) becomes the block's part of `L⁻¹ b`, and the rows'
/// part follows the update matrix onto the stack.
#[allow(clippy::too_many_arguments)]
fn front(
    sym: &Symbolic,
    a: &impl Entries,
    kind: Kind,
    s: usize,
    w: &mut Work,
    l: &mut [f64],
    u: &mut [f64],
    rhs: &mut [[f64; 2]],
) -> Result<(), PivotFailure> {
    let b = sym.sn[s] as usize;
    let k = (sym.sn[s + 1] - sym.sn[s]) as usize;
    let r = sym.row_ptr[s + 1] - sym.row_ptr[s];
    let m = k + r;
    assemble(sym, s, a, kind, w, rhs);
    let f = &mut w.front;
    partial(f, m, k, kind).map_err(|j| PivotFailure {
        unknown: sym.perm[b + j] as usize,
    })?;
    if l.len() == m * k {
        l.copy_from_slice(&f[..m * k]);
    } else {
        for (c, dcol) in l.chunks_exact_mut(k).enumerate() {
            dcol.copy_from_slice(&f[c * m..c * m + k]);
        }
    }
    if kind == Kind::Lu && r > 0 {
        for (p, ucol) in u.chunks_exact_mut(k).enumerate() {
            ucol.copy_from_slice(&f[(k + p) * m..(k + p) * m + k]);
        }
    }
    if let Some(bf) = &mut w.b {
        // L's columns are in the front just factored: b₁ ← L₁₁⁻¹ b₁, b₂ −= L₂₁ b₁.
        let lu = kind == Kind::Lu;
        for j in 0..k {
            let col = &f[j * m..(j + 1) * m];
            let mut bj = bf[j];
            if !lu {
                bj = [bj[0] / col[j], bj[1] / col[j]];
                bf[j] = bj;
            }
            for (bi, &c) in bf[j + 1..m].iter_mut().zip(&col[j + 1..]) {
                bi[0] -= c * bj[0];
                bi[1] -= c * bj[1];
            }
        }
        rhs.copy_from_slice(&bf[..k]);
    }
    if r > 0 {
        w.starts.push(w.stack.len());
        for q in 0..r {
            w.stack.extend_from_slice(&f[(k + q) * m + k..(k + q + 1) * m]);
        }
        if let Some(bf) = &w.b {
            w.stack.extend(bf[k..m].iter().flatten());
        }
    }
    Ok(())
}

/// Below this much estimated work (multiply-adds) a factorization runs on one thread.
const PARALLEL_MIN_WORK: f64 = 2e7;

/// A split of the supernodal tree for two or more threads: disjoint subtrees (`tasks`, by
/// root, in postorder), each factored by one thread, and the supernodes above them
/// (`top`), each factored as soon as its children are. Greedy: the largest subtree is
/// split into its children's subtrees (its root goes to the top) while it holds more than
/// a `1 / (4 · threads)` share of the work. Also returns the estimated work of every
/// subtree, by root.
fn plan(sym: &Symbolic, threads: usize, min_work: f64) -> (Vec<usize>, Vec<bool>, Vec<f64>) {
    let ns = sym.supernodes();
    let mut work = vec![0.0f64; ns];
    let mut parent = vec![usize::MAX; ns];
    for s in 0..ns {
        let k = f64::from(sym.sn[s + 1] - sym.sn[s]);
        let r = (sym.row_ptr[s + 1] - sym.row_ptr[s]) as f64;
        // Dense arithmetic, plus a per-front constant for set-up and assembly.
        work[s] += k * r * r + k * k * r + k * k * k / 3.0 + 64.0 + (k + r) * (k + r);
        for &c in &sym.children[sym.child_ptr[s]..sym.child_ptr[s + 1]] {
            work[s] += work[c as usize];
            parent[c as usize] = s;
        }
    }
    let mut top = vec![false; ns];
    let roots: Vec<usize> = (0..ns).filter(|&s| parent[s] == usize::MAX).collect();
    let total: f64 = roots.iter().map(|&r| work[r]).sum();
    if threads < 2 || total < min_work {
        return (Vec::new(), top, work);
    }
    let limit = total / (4.0 * threads as f64);
    let mut tasks = roots;
    while let Some((i, &big)) = tasks
        .iter()
        .enumerate()
        .max_by(|a, b| work[*a.1].total_cmp(&work[*b.1]))
    {
        let kids = &sym.children[sym.child_ptr[big]..sym.child_ptr[big + 1]];
        if work[big] <= limit || kids.is_empty() {
            break;
        }
        top[big] = true;
        tasks.swap_remove(i);
        tasks.extend(kids.iter().map(|&c| c as usize));
    }
    tasks.sort_unstable();
    (tasks, top, work)
}

/// First supernode of the subtree rooted at `s` (subtrees are contiguous in postorder).
fn subtree_start(sym: &Symbolic, mut s: usize) -> usize {
    while sym.child_ptr[s + 1] > sym.child_ptr[s] {
        s = sym.children[sym.child_ptr[s]] as usize;
    }
    s
}

/// Numeric factorization of `a`. Independent subtrees of the supernodal tree are factored
/// in parallel (rayon) when there is enough work; the result does not depend on the thread
/// count (each front is computed by the same operations in the same order).
///
/// # Errors
/// [`PivotFailure`] naming the unknown of a pivot that is not positive and finite
/// (Cholesky: the matrix is not numerically positive definite; LU: elimination without
/// pivoting broke down, which an M-matrix excludes).
///
/// # Complexity
/// The flops of the factor (`Σ` over fronts of `k r² + k² r + k³/3`, twice that for LU),
/// plus O(nnz(L)) assembly.
pub fn factor(sym: &Symbolic, a: &impl Entries, kind: Kind) -> Result<Factor, PivotFailure> {
    factor_split(
        sym,
        a,
        kind,
        None,
        rayon::current_num_threads(),
        PARALLEL_MIN_WORK,
    )
}

/// [`factor`] with the forward elimination of the right-hand sides `y` (`b` in the
/// solver's order, as for [`solve_in_place`]) done front by front while the fronts are
/// factored: afterwards `y = L⁻¹ b`, and [`solve_upper_in_place`] finishes the solve. An LU
/// factor made so keeps only `U` (a Cholesky factor needs `L` for the backward solve and
/// keeps it): on the 100k disk of `benches/param.rs` that is about a quarter of the
/// factor's memory and its forward pass not written or read again.
///
/// # Errors
/// As [`factor`]; `y` is then unspecified.
///
/// # Panics
/// If `y.len()` is not the number of unknowns.
pub fn factor_forward(
    sym: &Symbolic,
    a: &impl Entries,
    kind: Kind,
    y: &mut [[f64; 2]],
) -> Result<Factor, PivotFailure> {
    assert_eq!(y.len(), sym.n, "one right-hand side pair per unknown");
    factor_split(
        sym,
        a,
        kind,
        Some(y),
        rayon::current_num_threads(),
        PARALLEL_MIN_WORK,
    )
}

/// One unit of the parallel factorization: a whole subtree (supernodes `first..=root`) or
/// one supernode of the top (`first == root`), with its slices of the factor and of the
/// right-hand sides.
struct Job<'a> {
    first: usize,
    root: usize,
    top: bool,
    l: &'a mut [f64],
    u: &'a mut [f64],
    y: &'a mut [[f64; 2]],
}

/// The shared state of the parallel factorization's workers.
struct Board<'a> {
    /// Jobs whose inputs are all there, and how many jobs are not finished.
    ready: Vec<Job<'a>>,
    unfinished: usize,
    /// Per top supernode: children whose update matrices are still missing.
    pending: Vec<u32>,
    /// The update matrix (and eliminated right-hand sides) of each finished job's root.
    updates: Vec<Option<Vec<f64>>>,
    /// Top jobs by root, until ready.
    waiting: Vec<Option<Job<'a>>>,
    failed: Option<PivotFailure>,
}

/// [`factor`] (with `y`: [`factor_forward`]) with the split planned for `threads` threads
/// above `min_work`. The subtrees and the top supernodes form a dependency tree that
/// `threads` workers go through, each taking the ready job that matters most (a top
/// supernode, on the critical path, before any subtree; larger subtrees first), so that
/// the top of the tree overlaps the last subtrees instead of waiting for all of them.
fn factor_split(
    sym: &Symbolic,
    a: &impl Entries,
    kind: Kind,
    y: Option<&mut [[f64; 2]]>,
    threads: usize,
    min_work: f64,
) -> Result<Factor, PivotFailure> {
    let ns = sym.supernodes();
    let lu = kind == Kind::Lu;
    let forward = y.is_some();
    let lower = !(forward && lu);
    let l_ptr = if lower { &sym.l_ptr } else { &sym.d_ptr };
    let mut l = vec![0.0; l_ptr[ns]];
    let mut u = match kind {
        Kind::Lu => vec![0.0; sym.u_ptr[ns]],
        Kind::Cholesky => Vec::new(),
    };
    // Without right-hand sides, every front gets an empty slice of this.
    let mut no_rhs: Vec<[f64; 2]> = Vec::new();
    let rhs_all: &mut [[f64; 2]] = match y {
        Some(y) => y,
        None => &mut no_rhs,
    };
    let cols = |s: usize| -> (usize, usize) {
        if forward {
            (sym.sn[s] as usize, sym.sn[s + 1] as usize)
        } else {
            (0, 0)
        }
    };
    let u_range = |s: usize| -> (usize, usize) {
        if lu {
            (sym.u_ptr[s], sym.u_ptr[s + 1])
        } else {
            (0, 0)
        }
    };
    // Runs supernodes `first..=root` (a subtree in postorder, or one top supernode whose
    // children's updates are on the stack) into the job's slices.
    let run = |job: &mut Job<'_>, w: &mut Work| -> Result<(), PivotFailure> {
        let (l0, u0, y0) = (l_ptr[job.first], u_range(job.first).0, cols(job.first).0);
        for s in job.first..=job.root {
            let (ul, uh) = u_range(s);
            let (yl, yh) = cols(s);
            front(
                sym,
                a,
                kind,
                s,
                w,
                &mut job.l[l_ptr[s] - l0..l_ptr[s + 1] - l0],
                &mut job.u[ul - u0..uh - u0],
                &mut job.y[yl - y0..yh - y0],
            )?;
        }
        Ok(())
    };
    let (tasks, top, work) = plan(sym, threads, min_work);
    if tasks.is_empty() {
        let mut job = Job {
            first: 0,
            root: ns.saturating_sub(1),
            top: false,
            l: &mut l,
            u: &mut u,
            y: rhs_all,
        };
        if ns > 0 {
            run(&mut job, &mut Work::new(sym.n, sym.max_front, forward))?;
        }
        return Ok(Factor { kind, l, u, lower });
    }
    // Cut the jobs' slices in postorder (a subtree's supernodes are contiguous).
    let mut parent = vec![NONE; ns];
    for s in 0..ns {
        for &c in &sym.children[sym.child_ptr[s]..sym.child_ptr[s + 1]] {
            parent[c as usize] = s as u32;
        }
    }
    let mut roots: Vec<(usize, bool)> = tasks.iter().map(|&t| (t, false)).collect();
    roots.extend((0..ns).filter(|&s| top[s]).map(|s| (s, true)));
    roots.sort_unstable();
    let mut jobs = Vec::with_capacity(roots.len());
    {
        let (mut l_rest, mut u_rest, mut y_rest): (&mut [f64], &mut [f64], &mut [[f64; 2]]) =
            (&mut l, &mut u, rhs_all);
        let (mut l_at, mut u_at, mut y_at) = (0usize, 0usize, 0usize);
        for &(root, is_top) in &roots {
            let first = if is_top { root } else { subtree_start(sym, root) };
            jobs.push(Job {
                first,
                root,
                top: is_top,
                l: carve(&mut l_rest, &mut l_at, l_ptr[first], l_ptr[root + 1]),
                u: carve(&mut u_rest, &mut u_at, u_range(first).0, u_range(root).1),
                y: carve(&mut y_rest, &mut y_at, cols(first).0, cols(root).1),
            });
        }
    }
    let mut board = Board {
        ready: Vec::new(),
        unfinished: jobs.len(),
        pending: (0..ns)
            .map(|s| (sym.child_ptr[s + 1] - sym.child_ptr[s]) as u32)
            .collect(),
        updates: (0..ns).map(|_| None).collect(),
        waiting: (0..ns).map(|_| None).collect(),
        failed: None,
    };
    for job in jobs {
        if job.top {
            let root = job.root;
            board.waiting[root] = Some(job);
        } else {
            board.ready.push(job);
        }
    }
    let board = std::sync::Mutex::new(board);
    let wake = std::sync::Condvar::new();
    // The most urgent ready job: a top supernode first, then the largest subtree.
    let urgency = |j: &Job<'_>| (j.top, work[j.root]);
    let worker = || {
        let mut w = Work::new(sym.n, sym.max_front, forward);
        loop {
            let mut job = {
                let Ok(mut b) = board.lock() else { return };
                loop {
                    if b.unfinished == 0 || b.failed.is_some() {
                        return;
                    }
                    let best = (0..b.ready.len()).max_by(|&i, &j| {
                        let (ti, wi) = urgency(&b.ready[i]);
                        let (tj, wj) = urgency(&b.ready[j]);
                        ti.cmp(&tj).then(wi.total_cmp(&wj))
                    });
                    if let Some(i) = best {
                        break b.ready.swap_remove(i);
                    }
                    let Ok(next) = wake.wait(b) else { return };
                    b = next;
                }
            };
            // A top supernode's children's updates go onto the stack in child order, as
            // the sequential postorder would have left them.
            w.stack.clear();
            w.starts.clear();
            if job.top {
                let kids = &sym.children[sym.child_ptr[job.root]..sym.child_ptr[job.root + 1]];
                let updates: Vec<Vec<f64>> = {
                    let Ok(mut b) = board.lock() else { return };
                    kids.iter()
                        .filter_map(|&c| b.updates[c as usize].take())
                        .collect()
                };
                for upd in updates.into_iter().filter(|u| !u.is_empty()) {
                    w.starts.push(w.stack.len());
                    if w.stack.is_empty() {
                        w.stack = upd; // the first one moves in, uncopied
                    } else {
                        w.stack.extend_from_slice(&upd);
                    }
                }
            }
            let done = run(&mut job, &mut w);
            let Ok(mut b) = board.lock() else { return };
            match done {
                Err(e) => b.failed = Some(e),
                Ok(()) => {
                    b.unfinished -= 1;
                    b.updates[job.root] = Some(std::mem::take(&mut w.stack));
                    let p = parent[job.root];
                    if p != NONE {
                        let p = p as usize;
                        b.pending[p] -= 1;
                        if b.pending[p] == 0 {
                            if let Some(next) = b.waiting[p].take() {
                                b.ready.push(next);
                            }
                        }
                    }
                }
            }
            drop(b);
            wake.notify_all();
        }
    };
    rayon::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|_| worker());
        }
    });
    let board = board
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if let Some(e) = board.failed {
        return Err(e);
    }
    drop(board);
    Ok(Factor { kind, l, u, lower })
}

/// Access to the unknowns of a solve.
trait Unknowns {
    fn get(&self, g: usize) -> [f64; 2];
    fn set(&mut self, g: usize, v: [f64; 2]);
}

/// All unknowns.
struct Whole<'a>(&'a mut [[f64; 2]]);

impl Unknowns for Whole<'_> {
    #[inline(always)]
    fn get(&self, g: usize) -> [f64; 2] {
        self.0[g]
    }

    #[inline(always)]
    fn set(&mut self, g: usize, v: [f64; 2]) {
        self.0[g] = v;
    }
}

/// A subtree's unknowns `lo..lo + own.len()` in a backward solve, beside the final values
/// of all the others it reads (its ancestors').
struct Subtree<'a> {
    lo: usize,
    own: &'a mut [[f64; 2]],
    frozen: &'a [[f64; 2]],
}

impl Unknowns for Subtree<'_> {
    #[inline(always)]
    fn get(&self, g: usize) -> [f64; 2] {
        match g.checked_sub(self.lo) {
            Some(i) if i < self.own.len() => self.own[i],
            _ => self.frozen[g],
        }
    }

    #[inline(always)]
    fn set(&mut self, g: usize, v: [f64; 2]) {
        self.own[g - self.lo] = v;
    }
}

fn forward(sym: &Symbolic, fac: &Factor, s: usize, x: &mut impl Unknowns) {
    let lu = fac.kind == Kind::Lu;
    let b = sym.sn[s] as usize;
    let k = (sym.sn[s + 1] - sym.sn[s]) as usize;
    let rows = &sym.rows[sym.row_ptr[s]..sym.row_ptr[s + 1]];
    let m = k + rows.len();
    let (panel, _) = fac.panel(sym, s);
    for j in 0..k {
        let col = &panel[j * m..(j + 1) * m];
        let mut xj = x.get(b + j);
        if !lu {
            xj = [xj[0] / col[j], xj[1] / col[j]];
            x.set(b + j, xj);
        }
        for (i, &c) in (j + 1..k).zip(&col[j + 1..k]) {
            let xi = x.get(b + i);
            x.set(b + i, [xi[0] - c * xj[0], xi[1] - c * xj[1]]);
        }
        for (&g, &c) in rows.iter().zip(&col[k..]) {
            let xg = x.get(g as usize);
            x.set(g as usize, [xg[0] - c * xj[0], xg[1] - c * xj[1]]);
        }
    }
}

fn backward(sym: &Symbolic, fac: &Factor, s: usize, x: &mut impl Unknowns, y: &mut Vec<[f64; 2]>) {
    let b = sym.sn[s] as usize;
    let k = (sym.sn[s + 1] - sym.sn[s]) as usize;
    let rows = &sym.rows[sym.row_ptr[s]..sym.row_ptr[s + 1]];
    let (panel, m) = fac.panel(sym, s);
    if fac.kind == Kind::Lu {
        // Column-oriented: y −= U₁₂ x_rows (U₁₂ column-major), then U₁₁ x = y column by
        // column, so that every inner loop runs down a contiguous column.
        y.clear();
        y.extend((0..k).map(|j| x.get(b + j)));
        let upanel = &fac.u[sym.u_ptr[s]..sym.u_ptr[s + 1]];
        for (&g, ucol) in rows.iter().zip(upanel.chunks_exact(k.max(1))) {
            let xg = x.get(g as usize);
            for (yj, &c) in y.iter_mut().zip(ucol) {
                yj[0] -= c * xg[0];
                yj[1] -= c * xg[1];
            }
        }
        for c in (0..k).rev() {
            let col = &panel[c * m..c * m + k];
            let d = col[c];
            let xc = [y[c][0] / d, y[c][1] / d];
            y[c] = xc;
            for (yj, &u) in y[..c].iter_mut().zip(&col[..c]) {
                yj[0] -= u * xc[0];
                yj[1] -= u * xc[1];
            }
        }
        for (j, &yj) in y.iter().enumerate() {
            x.set(b + j, yj);
        }
        return;
    }
    for j in (0..k).rev() {
        let mut acc = x.get(b + j);
        let col = &panel[j * m..(j + 1) * m];
        for (&g, &c) in rows.iter().zip(&col[k..]) {
            let xg = x.get(g as usize);
            acc[0] -= c * xg[0];
            acc[1] -= c * xg[1];
        }
        for (i, &c) in (j + 1..k).zip(&col[j + 1..k]) {
            let xi = x.get(b + i);
            acc[0] -= c * xi[0];
            acc[1] -= c * xi[1];
        }
        x.set(b + j, [acc[0] / col[j], acc[1] / col[j]]);
    }
}

/// Solves `A x = b` in place for two right-hand sides stored side by side, `x[i]` for
/// unknown `i` of the solver's order (see [`Symbolic::perm`]). The forward pass is
/// sequential (subtrees that each sum their contributions to the rows outside them were
/// measured slower on two cores, 25 ms against 18 ms on the 100k disk); the backward pass
/// is [`solve_upper_in_place`]'s. Returns `false` (and leaves `x` alone) for a factor
/// without `L` ([`Factor::has_lower`]).
///
/// # Complexity
/// O(nnz(L)) (twice for LU).
pub fn solve_in_place(sym: &Symbolic, fac: &Factor, x: &mut [[f64; 2]]) -> bool {
    if !fac.lower {
        return false;
    }
    let mut whole = Whole(x);
    for s in 0..sym.supernodes() {
        forward(sym, fac, s, &mut whole);
    }
    solve_upper_in_place(sym, fac, x);
    true
}

/// The second half of [`solve_in_place`]: `x ← U⁻¹ x` (LU) or `x ← L⁻ᵀ x` (Cholesky), for
/// the `y = L⁻¹ b` left by [`factor_forward`]. With the factorization's split, the top of
/// the tree is solved first and then the subtrees in parallel: each writes only its own
/// unknowns and reads only its ancestors', final by then (bit for bit the sequential
/// result).
///
/// # Complexity
/// O(nnz(U)).
pub fn solve_upper_in_place(sym: &Symbolic, fac: &Factor, x: &mut [[f64; 2]]) {
    solve_upper_split(sym, fac, x, rayon::current_num_threads(), PARALLEL_MIN_WORK);
}

fn solve_upper_split(sym: &Symbolic, fac: &Factor, x: &mut [[f64; 2]], threads: usize, min_work: f64) {
    use rayon::prelude::*;
    let ns = sym.supernodes();
    let (tasks, top, _) = plan(sym, threads, min_work);
    // Without a split, every supernode is solved here (the top is the whole tree).
    let mut y = Vec::new();
    let mut whole = Whole(x);
    for s in (0..ns).rev().filter(|&s| tasks.is_empty() || top[s]) {
        backward(sym, fac, s, &mut whole, &mut y);
    }
    if tasks.is_empty() {
        return;
    }
    let frozen = x.to_vec();
    let mut parts = Vec::with_capacity(tasks.len());
    let (mut rest, mut at): (&mut [[f64; 2]], usize) = (x, 0);
    for &t in &tasks {
        let first = subtree_start(sym, t);
        let (lo, hi) = (sym.sn[first] as usize, sym.sn[t + 1] as usize);
        let own = carve(&mut rest, &mut at, lo, hi);
        parts.push((
            first,
            t,
            Subtree {
                lo,
                own,
                frozen: &frozen,
            },
        ));
    }
    parts.into_par_iter().for_each(|(first, t, mut part)| {
        let mut y = Vec::new();
        for s in (first..=t).rev() {
            backward(sym, fac, s, &mut part, &mut y);
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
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
            let seq = factor_split(&sym, &a, kind, None, 1, 0.0).expect("pivots");
            let par = factor_split(&sym, &a, kind, None, 4, 0.0).expect("pivots");
            let bits = |f: &Factor| f.l.iter().chain(&f.u).map(|x| x.to_bits()).collect::<Vec<_>>();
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
}
