//! Ordering and symbolic analysis: the matrix graph, a fill-reducing ordering (faer's
//! AMD, or one given), the elimination tree in postorder, relaxed supernodes, their row
//! structures and the storage offsets of the factor. Depends on the pattern alone, so one
//! analysis serves every matrix of that pattern.

/// Sentinel for "no parent".
pub(super) const NONE: u32 = u32::MAX;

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

    #[inline]
    pub(super) fn nbrs(&self, i: usize) -> &[u32] {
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
    pub(super) n: usize,
    /// `perm[new] = old`.
    pub(super) perm: Vec<u32>,
    /// `iperm[old] = new`.
    pub(super) iperm: Vec<u32>,
    /// Supernode `s` has the columns `sn[s]..sn[s + 1]`.
    pub(super) sn: Vec<u32>,
    /// Row structure of supernode `s` below its diagonal block:
    /// `rows[row_ptr[s]..row_ptr[s + 1]]`, increasing.
    pub(super) row_ptr: Vec<usize>,
    pub(super) rows: Vec<u32>,
    /// Children of supernode `s`, increasing (the order in which they are finished).
    pub(super) child_ptr: Vec<usize>,
    pub(super) children: Vec<u32>,
    /// Offsets of the `L` column panels (`(k + r)·k` values each).
    pub(super) l_ptr: Vec<usize>,
    /// Offsets of the `U` row panels (`k·r` values each; LU only).
    pub(super) u_ptr: Vec<usize>,
    /// Offsets of the diagonal blocks alone (`k·k` values each), the storage of an LU
    /// factor that keeps only `U` (see [`factor_forward`](super::numeric::factor_forward)).
    pub(super) d_ptr: Vec<usize>,
    /// Largest front order `k + r`.
    pub(super) max_front: usize,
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
    pub(super) fn tree(g: &Graph, perm: &[u32]) -> Option<(Vec<u32>, Vec<u32>, Vec<u32>)> {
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
        let sn_parent: Vec<u32> = (0..ns)
            .map(|s| match parent[sn[s + 1] as usize - 1] {
                NONE => NONE,
                p => col_sn[p as usize],
            })
            .collect();
        let (child_ptr, children) = children_of(&sn_parent);
        drop((sn_parent, col_sn));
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

/// Off-diagonal column counts of `L` for the postordered tree (Gilbert, Ng and Peyton,
/// 1994): column `j` gains one for each row subtree it is a leaf of and loses one where two
/// leaves of a row subtree meet (their least common ancestor, found with path-compressed
/// `ancestor` links) and where a child's subtree ends, so the sums over subtrees are the
/// counts. Why not walk each row subtree: that costs O(nnz(L)) random steps, this costs
/// O(nnz(A) α(n)) and was the largest part of the symbolic analysis.
pub(super) fn column_counts(g: &Graph, perm: &[u32], iperm: &[u32], parent: &[u32]) -> Vec<u32> {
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

/// The children of every node of a forest given by parents, in increasing order: node
/// `v`'s are `kids[head[v]..head[v + 1]]`.
fn children_of(parent: &[u32]) -> (Vec<usize>, Vec<u32>) {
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
    (head, kids)
}

/// Postorder of a forest given by parents (roots and children in increasing order).
fn postorder(parent: &[u32]) -> Vec<u32> {
    let n = parent.len();
    let (head, kids) = children_of(parent);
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
