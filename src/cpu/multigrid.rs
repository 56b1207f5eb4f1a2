//! Aggregation multigrid for the pressure system (DESIGN.md §8.3), as a preconditioner of
//! the conjugate gradient: the CPU twin that a device version follows step for step.
//!
//! Level 0 is the particles. Level 1's unknowns are the aggregates of the two-level
//! preconditioner, square cells of `AGGREGATE_SPACINGS` spacings; each later level groups
//! 2 x 2 cells of the one above, down to at most `COARSEST_ROWS` unknowns. Prolongation is
//! piecewise constant and each coarse operator is the Galerkin product A_c = P^T A P,
//! gathered row by row (members in increasing order, then a stable sort by column), so
//! nothing depends on the thread count and nothing needs a float atomic. Smoothing is one
//! damped-Jacobi sweep before and one after; the coarse correction is scaled by
//! `OVER_CORRECTION`, which holds the iterations flat where plain aggregation does not;
//! the coarsest level is solved exactly by a dense Cholesky factorisation. The cycle is
//! symmetric and positive definite on the range of A, so CG stays valid.
//!
//! Aggregates whose rows have no couplings are left out, as in the two-level: their
//! unknowns are smoothed only. Periodic axes need nothing special: couplings across the
//! seam are entries of A, and the Galerkin product carries them to every level.

use crate::cpu::ppe::Csr;
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use glam::{DVec2, UVec2};
use rayon::prelude::*;

/// At most this many unknowns on the coarsest level: its dense factorisation costs
/// COARSEST_ROWS^3 / 3 flops, under a millisecond.
pub const COARSEST_ROWS: usize = 256;

/// The damped-Jacobi smoother's weight.
pub const OMEGA: f64 = 0.7;

/// The scale of the coarse correction: below 2, so the cycle stays positive definite.
pub const OVER_CORRECTION: f64 = 1.8;

/// Rows per parallel work item; items are joined in order.
const ROWS: usize = 512;

/// One coarse level: the aggregates of the level above and their Galerkin operator.
pub struct CoarseLevel {
    /// Per unknown of the level above: its aggregate (a row here), or `u32::MAX` where
    /// left out.
    pub aggregate_of: Vec<u32>,
    /// The unknowns of the level above in each aggregate, as compressed rows.
    member_ptr: Vec<u32>,
    members: Vec<u32>,
    /// The cell of each aggregate, on this level's grid.
    cell: Vec<UVec2>,
    /// This level's grid of cells.
    cells: UVec2,
    /// P^T A P.
    pub matrix: Csr,
    inv_diag: Vec<f64>,
}

impl CoarseLevel {
    /// The unknowns of the level above in aggregate `g`, in increasing order.
    pub fn members(&self, g: usize) -> &[u32] {
        &self.members[self.member_ptr[g] as usize..self.member_ptr[g + 1] as usize]
    }

    pub fn rows(&self) -> usize {
        self.cell.len()
    }
}

/// The hierarchy, built for one matrix; `apply` takes that matrix again as level 0.
pub struct Multigrid {
    fine_rows: usize,
    fine_inv_diag: Vec<f64>,
    levels: Vec<CoarseLevel>,
    coarsest: DenseSolve,
}

impl Multigrid {
    /// Builds the levels of `a`, whose unknowns sit at `position`, from cells of side
    /// `cell`; or says why it cannot (the solve then falls back to Jacobi alone).
    pub fn new(a: &Csr, position: &[DVec2], cell: f64) -> Result<Multigrid, String> {
        let n = a.n();
        assert_eq!(position.len(), n, "one position per unknown");
        if n == 0 {
            return Err("no unknowns".into());
        }
        let fine_inv_diag = inverse_diagonal(a);
        let mut levels: Vec<CoarseLevel> = Vec::new();
        if n > COARSEST_ROWS {
            let lo = position.iter().fold(DVec2::INFINITY, |m, p| m.min(*p));
            let fine_cell: Vec<UVec2> = position
                .iter()
                .map(|p| ((*p - lo) / cell).floor().as_uvec2())
                .collect();
            let cells = fine_cell.iter().fold(UVec2::ZERO, |m, c| m.max(*c)) + 1;
            let first = coarsen(a, &fine_cell, cells, false);
            if first.rows() == 0 {
                return Err("no aggregate has couplings".into());
            }
            levels.push(first);
            while let Some(last) = levels.last() {
                if last.rows() <= COARSEST_ROWS {
                    break;
                }
                let next = coarsen(&last.matrix, &last.cell, last.cells, true);
                if next.rows() == 0 || next.rows() >= last.rows() {
                    break;
                }
                levels.push(next);
            }
        }
        let coarsest_matrix = levels.last().map_or(a, |l| &l.matrix);
        let coarsest = DenseSolve::new(coarsest_matrix)?;
        Ok(Multigrid {
            fine_rows: n,
            fine_inv_diag,
            levels,
            coarsest,
        })
    }

    /// The coarse levels, finest first.
    pub fn levels(&self) -> &[CoarseLevel] {
        &self.levels
    }

    /// Rows of the coarsest level, solved exactly.
    pub fn coarsest_rows(&self) -> usize {
        self.coarsest.n
    }

    /// z = M r: one V-cycle from zero on A z = r, `a` being the matrix the levels were
    /// built from.
    pub fn apply(&self, a: &Csr, r: &[f64], z: &mut [f64]) {
        assert_eq!(
            a.n(),
            self.fine_rows,
            "the matrix the levels were built from"
        );
        let x = self.cycle(0, a, r);
        z.copy_from_slice(&x);
    }

    fn cycle(&self, level: usize, a: &Csr, b: &[f64]) -> Vec<f64> {
        if level == self.levels.len() {
            return self.coarsest.solve(b);
        }
        let inv_diag = if level == 0 {
            &self.fine_inv_diag
        } else {
            &self.levels[level - 1].inv_diag
        };
        let coarse = &self.levels[level];
        let mut x: Vec<f64> = b
            .par_iter()
            .with_min_len(ROWS)
            .zip(inv_diag)
            .map(|(b, d)| OMEGA * d * b)
            .collect();
        let residual = |x: &[f64]| -> Vec<f64> {
            b.par_iter()
                .with_min_len(ROWS)
                .enumerate()
                .map(|(i, bi)| bi - a.row_dot(i, x))
                .collect()
        };
        let r = residual(&x);
        let restricted: Vec<f64> = (0..coarse.rows())
            .into_par_iter()
            .with_min_len(ROWS)
            .map(|g| coarse.members(g).iter().map(|&i| r[i as usize]).sum())
            .collect();
        let e = self.cycle(level + 1, &coarse.matrix, &restricted);
        x.par_iter_mut()
            .with_min_len(ROWS)
            .zip(&coarse.aggregate_of)
            .for_each(|(xi, &g)| {
                if g != u32::MAX {
                    *xi += OVER_CORRECTION * e[g as usize];
                }
            });
        let r = residual(&x);
        x.par_iter_mut()
            .with_min_len(ROWS)
            .zip(r.par_iter().zip(inv_diag))
            .for_each(|(xi, (ri, d))| *xi += OMEGA * d * ri);
        x
    }
}

fn inverse_diagonal(a: &Csr) -> Vec<f64> {
    a.diagonal()
        .into_iter()
        .map(|d| if d > 0.0 { 1.0 / d } else { 0.0 })
        .collect()
}

/// The next level: unknowns at `cell` on a grid of `cells` grouped into cells of the
/// grid one step coarser (`halve`: 2 x 2 cells each; otherwise the cells themselves).
fn coarsen(a: &Csr, cell: &[UVec2], cells: UVec2, halve: bool) -> CoarseLevel {
    let (coarse_cell, coarse_cells): (Vec<UVec2>, UVec2) = if halve {
        (cell.iter().map(|c| *c / 2).collect(), (cells + 1) / 2)
    } else {
        (cell.to_vec(), cells)
    };
    let slot = |c: UVec2| c.y as usize * coarse_cells.x as usize + c.x as usize;
    // Aggregates numbered in cell order.
    let mut aggregate_of_cell = vec![u32::MAX; coarse_cells.x as usize * coarse_cells.y as usize];
    for c in &coarse_cell {
        aggregate_of_cell[slot(*c)] = 0;
    }
    let mut count = 0u32;
    for g in aggregate_of_cell.iter_mut().filter(|g| **g == 0) {
        *g = count;
        count += 1;
    }
    let mut aggregate_of: Vec<u32> = coarse_cell
        .iter()
        .map(|c| aggregate_of_cell[slot(*c)])
        .collect();
    // An aggregate without couplings to the rest has a zero row in P^T A P (up to
    // round-off): it is left out and the rest renumbered.
    let (ptr, members) = group(&aggregate_of, count as usize);
    let keep: Vec<bool> = (0..count as usize)
        .into_par_iter()
        .with_min_len(ROWS)
        .map(|g| {
            let mine = &members[ptr[g] as usize..ptr[g + 1] as usize];
            let (mut diag, mut scale) = (0.0f64, 0.0f64);
            for &i in mine {
                for (j, v) in a.row_entries(i as usize) {
                    scale += v.abs();
                    if aggregate_of[j as usize] == g as u32 {
                        diag += v;
                    }
                }
            }
            diag > 1e-12 * scale
        })
        .collect();
    let mut renumber = vec![u32::MAX; count as usize];
    let mut kept = 0u32;
    let mut cell_of_aggregate = Vec::new();
    for (g, _) in keep.iter().enumerate().filter(|(_, k)| **k) {
        renumber[g] = kept;
        kept += 1;
        cell_of_aggregate.push(coarse_cell[members[ptr[g] as usize] as usize]);
    }
    for g in aggregate_of.iter_mut().filter(|g| **g != u32::MAX) {
        *g = renumber[*g as usize];
    }
    let (member_ptr, members) = group(&aggregate_of, kept as usize);
    let matrix = galerkin(a, &aggregate_of, &member_ptr, &members);
    let inv_diag = inverse_diagonal(&matrix);
    CoarseLevel {
        aggregate_of,
        member_ptr,
        members,
        cell: cell_of_aggregate,
        cells: coarse_cells,
        matrix,
        inv_diag,
    }
}

/// The unknowns of each of `m` aggregates, in increasing order, as compressed rows.
fn group(aggregate_of: &[u32], m: usize) -> (Vec<u32>, Vec<u32>) {
    let mut ptr = vec![0u32; m + 1];
    for &g in aggregate_of.iter().filter(|&&g| g != u32::MAX) {
        ptr[g as usize + 1] += 1;
    }
    for g in 0..m {
        ptr[g + 1] += ptr[g];
    }
    let mut fill = ptr.clone();
    let mut members = vec![0u32; ptr[m] as usize];
    for (i, &g) in aggregate_of.iter().enumerate() {
        if g != u32::MAX {
            members[fill[g as usize] as usize] = i as u32;
            fill[g as usize] += 1;
        }
    }
    (ptr, members)
}

/// P^T A P, one row per aggregate: its members' entries in order, stably sorted by
/// coarse column and summed run by run, so each sum has a fixed order.
fn galerkin(a: &Csr, aggregate_of: &[u32], member_ptr: &[u32], members: &[u32]) -> Csr {
    let m = member_ptr.len() - 1;
    let chunks: Vec<(Vec<u32>, Vec<u32>, Vec<f64>)> = (0..m.div_ceil(ROWS))
        .into_par_iter()
        .map(|c| {
            let (mut len, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
            let mut entries: Vec<(u32, f64)> = Vec::new();
            for g in c * ROWS..((c + 1) * ROWS).min(m) {
                entries.clear();
                for &i in &members[member_ptr[g] as usize..member_ptr[g + 1] as usize] {
                    for (j, v) in a.row_entries(i as usize) {
                        let h = aggregate_of[j as usize];
                        if h != u32::MAX {
                            entries.push((h, v));
                        }
                    }
                }
                entries.sort_by_key(|e| e.0);
                let start = cols.len();
                for &(h, v) in &entries {
                    if cols.len() > start && *cols.last().unwrap() == h {
                        *vals.last_mut().unwrap() += v;
                    } else {
                        cols.push(h);
                        vals.push(v);
                    }
                }
                len.push((cols.len() - start) as u32);
            }
            (len, cols, vals)
        })
        .collect();
    let mut row_ptr = Vec::with_capacity(m + 1);
    row_ptr.push(0u32);
    let (mut col, mut val) = (Vec::new(), Vec::new());
    for (len, cols, vals) in chunks {
        for l in len {
            row_ptr.push(row_ptr.last().unwrap() + l);
        }
        col.extend(cols);
        val.extend(vals);
    }
    let symbolic = SymbolicSparseColMat::new_checked(m, m, row_ptr, None, col);
    Csr {
        matrix: SparseColMat::new(symbolic, val),
    }
}

/// The coarsest level's exact solve: a dense Cholesky factorisation, in a fixed order.
/// Where the operator is singular by constants (its rows sum to zero), the constants'
/// rank-one term is added before factorising and the mean is removed from the right-hand
/// side and the solution: the pseudo-inverse on the range. A pivot that vanishes all the
/// same (a second component) pins its unknown to zero, which keeps the solve symmetric.
struct DenseSolve {
    n: usize,
    /// Row-major lower triangle; a dropped pivot leaves its column zero.
    l: Vec<f64>,
    singular: bool,
}

impl DenseSolve {
    fn new(a: &Csr) -> Result<DenseSolve, String> {
        let n = a.n();
        let mut l = vec![0.0; n * n];
        let (mut largest_diag, mut largest_sum, mut diag_sum) = (0.0f64, 0.0f64, 0.0f64);
        for i in 0..n {
            let mut sum = 0.0;
            for (j, v) in a.row_entries(i) {
                l[i * n + j as usize] = v;
                sum += v;
            }
            let d = l[i * n + i];
            largest_diag = largest_diag.max(d.abs());
            largest_sum = largest_sum.max(sum.abs());
            diag_sum += d;
        }
        if largest_diag == 0.0 {
            return Err("the coarsest level has no couplings".into());
        }
        let singular = largest_sum <= 1e-10 * largest_diag;
        if singular {
            let shift = diag_sum / (n * n) as f64;
            l.iter_mut().for_each(|v| *v += shift);
        }
        let original: Vec<f64> = (0..n).map(|i| l[i * n + i]).collect();
        for k in 0..n {
            let pivot = l[k * n + k] - (0..k).map(|j| l[k * n + j] * l[k * n + j]).sum::<f64>();
            if pivot <= 1e-12 * original[k].abs().max(1e-300) {
                for i in k..n {
                    l[i * n + k] = 0.0;
                }
                continue;
            }
            let root = pivot.sqrt();
            l[k * n + k] = root;
            for i in k + 1..n {
                let s = l[i * n + k] - (0..k).map(|j| l[i * n + j] * l[k * n + j]).sum::<f64>();
                l[i * n + k] = s / root;
            }
        }
        Ok(DenseSolve { n, l, singular })
    }

    fn solve(&self, b: &[f64]) -> Vec<f64> {
        let n = self.n;
        let l = &self.l;
        let mut y = b.to_vec();
        if self.singular {
            remove_mean(&mut y);
        }
        for k in 0..n {
            let d = l[k * n + k];
            y[k] = if d == 0.0 {
                0.0
            } else {
                (y[k] - (0..k).map(|j| l[k * n + j] * y[j]).sum::<f64>()) / d
            };
        }
        for k in (0..n).rev() {
            let d = l[k * n + k];
            y[k] = if d == 0.0 {
                0.0
            } else {
                (y[k] - (k + 1..n).map(|i| l[i * n + k] * y[i]).sum::<f64>()) / d
            };
        }
        if self.singular {
            remove_mean(&mut y);
        }
        y
    }
}

fn remove_mean(x: &mut [f64]) {
    let mean = x.iter().sum::<f64>() / x.len().max(1) as f64;
    x.iter_mut().for_each(|v| *v -= mean);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cpu::ppe::{Preconditioning, pcg_preconditioned};

    /// A chain of `n` unknowns one spacing apart with unit couplings.
    fn chain(n: usize, extra: usize) -> Csr {
        let (mut ptr, mut col, mut val) = (vec![0u32], Vec::new(), Vec::new());
        for i in 0..n + extra {
            if i < n {
                let left = i > 0;
                let right = i + 1 < n;
                if left {
                    col.push(i as u32 - 1);
                    val.push(-1.0);
                }
                col.push(i as u32);
                val.push(left as u8 as f64 + right as u8 as f64);
                if right {
                    col.push(i as u32 + 1);
                    val.push(-1.0);
                }
            }
            ptr.push(col.len() as u32);
        }
        let symbolic = SymbolicSparseColMat::new_checked(n + extra, n + extra, ptr, None, col);
        Csr {
            matrix: SparseColMat::new(symbolic, val),
        }
    }

    #[test]
    fn an_aggregate_without_couplings_is_left_out() {
        // 600 unknowns in a chain and one far away with no couplings: its aggregate is
        // left out on the first level, and the chain's solve is unaffected.
        let a = chain(600, 1);
        let mut position: Vec<DVec2> = (0..600).map(|i| DVec2::new(i as f64, 0.0)).collect();
        position.push(DVec2::new(1000.0, 0.0));
        let mg = Multigrid::new(&a, &position, 2.0).unwrap();
        let first = &mg.levels()[0];
        assert_eq!(first.rows(), 300);
        assert_eq!(first.aggregate_of[600], u32::MAX);
        assert!(mg.coarsest_rows() <= COARSEST_ROWS);
        let mean = (0..600).map(|i| (i as f64).sin()).sum::<f64>() / 600.0;
        let b: Vec<f64> = (0..601)
            .map(|i| {
                if i < 600 {
                    (i as f64).sin() - mean
                } else {
                    0.0
                }
            })
            .collect();
        let mut x = vec![0.0; 601];
        let r = pcg_preconditioned(&a, &b, &mut x, Preconditioning::Multigrid(&mg), 1e-10, 200);
        assert!(r.converged, "{r:?}");
        let mut ax = vec![0.0; 601];
        a.matvec(&x, &mut ax);
        for i in 0..600 {
            assert!(
                (ax[i] - b[i]).abs() < 1e-8,
                "row {i}: {} against {}",
                ax[i],
                b[i]
            );
        }
    }

    #[test]
    fn no_couplings_at_all_is_an_error() {
        let a = chain(0, 300);
        let position: Vec<DVec2> = (0..300).map(|i| DVec2::new(3.0 * i as f64, 0.0)).collect();
        assert!(Multigrid::new(&a, &position, 2.0).is_err());
    }
}
