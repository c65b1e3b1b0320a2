//! Numeric factorization by the multifrontal method: fronts assembled in postorder with the
//! update matrices on one stack, factored by scalar loops (small fronts) or faer's dense
//! kernels (large ones), independent subtrees in parallel; optionally with the forward
//! elimination of the right-hand sides fused in.

use super::matrix::{carve, Entries};
use super::symbolic::{Symbolic, NONE};
#[cfg(doc)]
use super::triangular;
use faer::linalg::matmul::triangular::BlockStructure;
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::{Accum, MatMut, Par};

/// Column block size of the dense partial factorization.
pub(super) const NB: usize = 48;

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

/// Which factorization.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `A = L Lᵀ` (symmetric positive definite `A`; only its lower part is read).
    Cholesky,
    /// `A = L U` with `L` unit lower triangular, no pivoting.
    Lu,
}

/// A numeric factorization, for [`triangular::solve_in_place`] and
/// [`triangular::solve_upper_in_place`].
#[derive(Clone, Debug)]
pub struct Numeric {
    pub(super) kind: Kind,
    /// The `L` panels (offsets `l_ptr`), or for an LU factor without `L` only the diagonal
    /// blocks (offsets `d_ptr`), whose upper triangles belong to `U`.
    pub(super) l: Vec<f64>,
    pub(super) u: Vec<f64>,
    pub(super) lower: bool,
}

impl Numeric {
    /// Which factorization this is.
    pub fn kind(&self) -> Kind {
        self.kind
    }

    /// Whether `L` is kept, as [`triangular::solve_in_place`] needs (a Cholesky factor
    /// always keeps it; an LU factor from [`factor_forward`] does not).
    pub fn has_lower(&self) -> bool {
        self.lower
    }

    /// Offsets into `l` and the row stride of its panels for supernode `s`.
    pub(super) fn panel<'a>(&'a self, sym: &Symbolic, s: usize) -> (&'a [f64], usize) {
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
struct Work<const K: usize> {
    front: Vec<f64>,
    /// The front's right-hand sides, when the forward elimination runs with the factor.
    b: Option<Vec<[f64; K]>>,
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
fn assemble<const K: usize>(
    sym: &Symbolic,
    s: usize,
    a: &impl Entries,
    kind: Kind,
    w: &mut Work<K>,
    rhs: &[[f64; K]],
) {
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
        bf[..m].fill([0.0; K]);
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
            let vec = &w.stack[st + rc * rc..st + rc * rc + K * rc];
            for (q, &lq) in w.loc.iter().enumerate() {
                for (x, &v) in bf[lq].iter_mut().zip(&vec[K * q..K * (q + 1)]) {
                    *x += v;
                }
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
pub(super) fn clear_upper_vector_state() {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: `vzeroupper` needs AVX, checked just above; it only clears the upper
            // halves of the vector registers, which no live value of this function uses.
            unsafe { std::arch::x86_64::_mm256_zeroupper() }
        }
    }
}

impl<const K: usize> Work<K> {
    fn new(n: usize, max_front: usize, forward: bool) -> Work<K> {
        Work {
            front: vec![0.0; max_front * max_front],
            b: forward.then(|| vec![[0.0; K]; max_front]),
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
fn front<const K: usize>(
    sym: &Symbolic,
    a: &impl Entries,
    kind: Kind,
    s: usize,
    w: &mut Work<K>,
    l: &mut [f64],
    u: &mut [f64],
    rhs: &mut [[f64; K]],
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
                bj = bj.map(|x| x / col[j]);
                bf[j] = bj;
            }
            for (bi, &c) in bf[j + 1..m].iter_mut().zip(&col[j + 1..]) {
                for (x, &y) in bi.iter_mut().zip(&bj) {
                    *x -= c * y;
                }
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
pub(super) const PARALLEL_MIN_WORK: f64 = 2e7;

/// A split of the supernodal tree for two or more threads: disjoint subtrees (`tasks`, by
/// root, in postorder), each factored by one thread, and the supernodes above them
/// (`top`), each factored as soon as its children are. Greedy: the largest subtree is
/// split into its children's subtrees (its root goes to the top) while it holds more than
/// a `1 / (4 · threads)` share of the work. Also returns the estimated work of every
/// subtree, by root.
pub(super) fn plan(sym: &Symbolic, threads: usize, min_work: f64) -> (Vec<usize>, Vec<bool>, Vec<f64>) {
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
pub(super) fn subtree_start(sym: &Symbolic, mut s: usize) -> usize {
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
pub fn factor(sym: &Symbolic, a: &impl Entries, kind: Kind) -> Result<Numeric, PivotFailure> {
    factor_split::<0>(
        sym,
        a,
        kind,
        None,
        rayon::current_num_threads(),
        PARALLEL_MIN_WORK,
    )
}

/// [`factor`] with the forward elimination of the right-hand sides `y` (`b` in the
/// solver's order, `K` columns, as for [`triangular::solve_in_place`]) done front by front
/// while the fronts are factored: afterwards `y = L⁻¹ b`, and
/// [`triangular::solve_upper_in_place`] finishes the solve. An LU factor made so keeps
/// only `U` (a Cholesky factor needs `L` for the backward solve and keeps it): on the
/// 100k disk of `benches/param.rs` that is about a quarter of the
/// factor's memory and its forward pass not written or read again.
///
/// # Errors
/// As [`factor`]; `y` is then unspecified.
///
/// # Panics
/// If `y.len()` is not the number of unknowns.
pub fn factor_forward<const K: usize>(
    sym: &Symbolic,
    a: &impl Entries,
    kind: Kind,
    y: &mut [[f64; K]],
) -> Result<Numeric, PivotFailure> {
    assert_eq!(y.len(), sym.n, "one row of right-hand sides per unknown");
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
struct Job<'a, const K: usize> {
    first: usize,
    root: usize,
    top: bool,
    l: &'a mut [f64],
    u: &'a mut [f64],
    y: &'a mut [[f64; K]],
}

/// The shared state of the parallel factorization's workers.
struct Board<'a, const K: usize> {
    /// Jobs whose inputs are all there, and how many jobs are not finished.
    ready: Vec<Job<'a, K>>,
    unfinished: usize,
    /// Per top supernode: children whose update matrices are still missing.
    pending: Vec<u32>,
    /// The update matrix (and eliminated right-hand sides) of each finished job's root.
    updates: Vec<Option<Vec<f64>>>,
    /// Top jobs by root, until ready.
    waiting: Vec<Option<Job<'a, K>>>,
    failed: Option<PivotFailure>,
}

/// [`factor`] (with `y`: [`factor_forward`]) with the split planned for `threads` threads
/// above `min_work`. The subtrees and the top supernodes form a dependency tree that
/// `threads` workers go through, each taking the ready job that matters most (a top
/// supernode, on the critical path, before any subtree; larger subtrees first), so that
/// the top of the tree overlaps the last subtrees instead of waiting for all of them.
pub(super) fn factor_split<const K: usize>(
    sym: &Symbolic,
    a: &impl Entries,
    kind: Kind,
    y: Option<&mut [[f64; K]]>,
    threads: usize,
    min_work: f64,
) -> Result<Numeric, PivotFailure> {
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
    let mut no_rhs: Vec<[f64; K]> = Vec::new();
    let rhs_all: &mut [[f64; K]] = match y {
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
    let run = |job: &mut Job<'_, K>, w: &mut Work<K>| -> Result<(), PivotFailure> {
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
        return Ok(Numeric { kind, l, u, lower });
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
        let (mut l_rest, mut u_rest, mut y_rest): (&mut [f64], &mut [f64], &mut [[f64; K]]) =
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
    let urgency = |j: &Job<'_, K>| (j.top, work[j.root]);
    let worker = || {
        let mut w = Work::<K>::new(sym.n, sym.max_front, forward);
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
    Ok(Numeric { kind, l, u, lower })
}
