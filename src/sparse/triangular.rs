//! Triangular solves with a [`Numeric`] factor: forward (`L⁻¹`) and backward (`U⁻¹` or
//! `L⁻ᵀ`) passes supernode by supernode, the backward pass split over independent subtrees.

use super::matrix::carve;
use super::numeric::{plan, subtree_start, Kind, Numeric, PARALLEL_MIN_WORK};
use super::symbolic::Symbolic;

/// Access to the unknowns of a solve.
trait Unknowns<const K: usize> {
    fn get(&self, g: usize) -> [f64; K];
    fn set(&mut self, g: usize, v: [f64; K]);
}

/// `x − c y`, column by column.
#[inline(always)]
fn sub_scaled<const K: usize>(x: [f64; K], c: f64, y: [f64; K]) -> [f64; K] {
    std::array::from_fn(|t| x[t] - c * y[t])
}

/// All unknowns.
struct Whole<'a, const K: usize>(&'a mut [[f64; K]]);

impl<const K: usize> Unknowns<K> for Whole<'_, K> {
    #[inline(always)]
    fn get(&self, g: usize) -> [f64; K] {
        self.0[g]
    }

    #[inline(always)]
    fn set(&mut self, g: usize, v: [f64; K]) {
        self.0[g] = v;
    }
}

/// A subtree's unknowns `lo..lo + own.len()` in a backward solve, beside the final values
/// of all the others it reads (its ancestors').
struct Subtree<'a, const K: usize> {
    lo: usize,
    own: &'a mut [[f64; K]],
    frozen: &'a [[f64; K]],
}

impl<const K: usize> Unknowns<K> for Subtree<'_, K> {
    #[inline(always)]
    fn get(&self, g: usize) -> [f64; K] {
        match g.checked_sub(self.lo) {
            Some(i) if i < self.own.len() => self.own[i],
            _ => self.frozen[g],
        }
    }

    #[inline(always)]
    fn set(&mut self, g: usize, v: [f64; K]) {
        self.own[g - self.lo] = v;
    }
}

/// Columns of a panel whose entries one row of the update below the diagonal block reads
/// in one go: the tile's columns stay in L1 while the rows run.
const COLUMN_TILE: usize = 32;

/// `x ← L⁻¹ x` on supernode `s`: the diagonal block column by column, then every row
/// below it once, its updates in column order. That is the operation sequence of a
/// column-by-column loop (each row's updates come in the same order, and nothing else
/// touches the row in between), so the same bits, with each row below read and written
/// once per tile of [`COLUMN_TILE`] columns instead of once per column. `block` is scratch.
fn forward<const K: usize>(
    sym: &Symbolic,
    fac: &Numeric,
    s: usize,
    x: &mut impl Unknowns<K>,
    block: &mut Vec<[f64; K]>,
) {
    let lu = fac.kind == Kind::Lu;
    let b = sym.sn[s] as usize;
    let k = (sym.sn[s + 1] - sym.sn[s]) as usize;
    let rows = &sym.rows[sym.row_ptr[s]..sym.row_ptr[s + 1]];
    let m = k + rows.len();
    let (panel, _) = fac.panel(sym, s);
    block.clear();
    block.extend((0..k).map(|j| x.get(b + j)));
    for j in 0..k {
        let col = &panel[j * m..(j + 1) * m];
        if !lu {
            block[j] = block[j].map(|v| v / col[j]);
        }
        let xj = block[j];
        for (xi, &c) in block[j + 1..k].iter_mut().zip(&col[j + 1..k]) {
            *xi = sub_scaled(*xi, c, xj);
        }
    }
    for (j, &xj) in block.iter().enumerate() {
        x.set(b + j, xj);
    }
    for lo in (0..k).step_by(COLUMN_TILE) {
        let tile = lo..(lo + COLUMN_TILE).min(k);
        for (r, &g) in rows.iter().enumerate() {
            let mut xg = x.get(g as usize);
            for j in tile.clone() {
                xg = sub_scaled(xg, panel[j * m + k + r], block[j]);
            }
            x.set(g as usize, xg);
        }
    }
}

fn backward<const K: usize>(
    sym: &Symbolic,
    fac: &Numeric,
    s: usize,
    x: &mut impl Unknowns<K>,
    y: &mut Vec<[f64; K]>,
) {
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
                *yj = sub_scaled(*yj, c, xg);
            }
        }
        for c in (0..k).rev() {
            let col = &panel[c * m..c * m + k];
            let d = col[c];
            let xc = y[c].map(|v| v / d);
            y[c] = xc;
            for (yj, &u) in y[..c].iter_mut().zip(&col[..c]) {
                *yj = sub_scaled(*yj, u, xc);
            }
        }
        for (j, &yj) in y.iter().enumerate() {
            x.set(b + j, yj);
        }
        return;
    }
    // The rows below the block are final (ancestors'): gathered once, not once a column.
    y.clear();
    y.extend(rows.iter().map(|&g| x.get(g as usize)));
    for j in (0..k).rev() {
        let mut acc = x.get(b + j);
        let col = &panel[j * m..(j + 1) * m];
        for (&xg, &c) in y.iter().zip(&col[k..]) {
            acc = sub_scaled(acc, c, xg);
        }
        for (i, &c) in (j + 1..k).zip(&col[j + 1..k]) {
            let xi = x.get(b + i);
            acc = sub_scaled(acc, c, xi);
        }
        x.set(b + j, acc.map(|v| v / col[j]));
    }
}

/// Solves `A x = b` in place for `K` right-hand sides stored side by side, `x[i]` for
/// unknown `i` of the solver's order (see [`Symbolic::perm`]). The forward pass is
/// sequential (subtrees that each sum their contributions to the rows outside them were
/// measured slower on two cores, 25 ms against 18 ms on the 100k disk); the backward pass
/// is [`solve_upper_in_place`]'s. Returns `false` (and leaves `x` alone) for a factor
/// without `L` ([`Numeric::has_lower`](super::numeric::Numeric::has_lower)).
///
/// # Complexity
/// O(nnz(L)) (twice for LU).
pub fn solve_in_place<const K: usize>(sym: &Symbolic, fac: &Numeric, x: &mut [[f64; K]]) -> bool {
    if !fac.lower {
        return false;
    }
    let mut whole = Whole(x);
    let mut block = Vec::new();
    for s in 0..sym.supernodes() {
        forward(sym, fac, s, &mut whole, &mut block);
    }
    solve_upper_in_place(sym, fac, x);
    true
}

/// The second half of [`solve_in_place`]: `x ← U⁻¹ x` (LU) or `x ← L⁻ᵀ x` (Cholesky), for
/// the `y = L⁻¹ b` left by [`factor_forward`](super::numeric::factor_forward). With the
/// factorization's split, the top of the tree is solved first and then the subtrees in
/// parallel: each writes only its own unknowns and reads only its ancestors', final by
/// then (bit for bit the sequential result).
///
/// # Complexity
/// O(nnz(U)).
pub fn solve_upper_in_place<const K: usize>(sym: &Symbolic, fac: &Numeric, x: &mut [[f64; K]]) {
    solve_upper_split(sym, fac, x, rayon::current_num_threads(), PARALLEL_MIN_WORK);
}

pub(super) fn solve_upper_split<const K: usize>(
    sym: &Symbolic,
    fac: &Numeric,
    x: &mut [[f64; K]],
    threads: usize,
    min_work: f64,
) {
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
    let (mut rest, mut at): (&mut [[f64; K]], usize) = (x, 0);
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
