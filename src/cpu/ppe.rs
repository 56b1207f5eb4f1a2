//! The pressure Poisson equation as a symmetric system (DESIGN.md §4), its
//! preconditioned conjugate gradient solver (Jacobi, Jacobi plus a coarse correction, or
//! the V-cycle of `cpu::multigrid`),
//! and faer's sparse Cholesky as the exact reference.
//!
//! Unknowns are the pressures of all particles. Row i is the Laplacian (Eq. 8) multiplied
//! by -V_i, so that each coupling is a_ij = V_i V_j k(r_ij) with the positive weight
//! k = -2 W' r / (r^2 + eta^2): the matrix is a weighted graph Laplacian, symmetric
//! positive semi-definite, whose null space is the constants (closed or periodic domains
//! have no Dirichlet condition).
//! A ghost of mother j couples i to j itself, so the sparsity is the neighbour lists'.

use crate::cpu::multigrid::Multigrid;
use crate::cpu::stages::Neighbourhood;
use crate::sph::operators::laplacian_weight;
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use glam::DVec2;
use rayon::prelude::*;

/// The PPE matrix as a faer sparse matrix. It is symmetric, so its compressed columns
/// are also its compressed rows: row i's columns are `col()[row_ptr()[i]..row_ptr()[i + 1]]`.
#[derive(Clone, Debug)]
pub struct Csr {
    pub matrix: SparseColMat<u32, f64>,
}

impl Csr {
    pub fn n(&self) -> usize {
        self.matrix.nrows()
    }

    pub fn row_ptr(&self) -> &[u32] {
        self.matrix.symbolic().col_ptr()
    }

    pub fn col(&self) -> &[u32] {
        self.matrix.symbolic().row_idx()
    }

    pub fn val(&self) -> &[f64] {
        self.matrix.val()
    }

    fn row(&self, i: usize) -> std::ops::Range<usize> {
        let p = self.row_ptr();
        p[i] as usize..p[i + 1] as usize
    }

    pub fn get(&self, i: usize, j: usize) -> f64 {
        let r = self.row(i);
        self.col()[r.clone()]
            .binary_search(&(j as u32))
            .map(|k| self.val()[r.start + k])
            .unwrap_or(0.0)
    }

    pub fn diagonal(&self) -> Vec<f64> {
        (0..self.n())
            .into_par_iter()
            .with_min_len(DOT_CHUNK)
            .map(|i| self.get(i, i))
            .collect()
    }

    /// y = A x, rows in parallel (each row summed in a fixed order).
    pub fn matvec(&self, x: &[f64], y: &mut [f64]) {
        y.par_chunks_mut(DOT_CHUNK)
            .enumerate()
            .for_each(|(c, yc)| self.rows_dot(c * DOT_CHUNK, x, yc));
    }

    /// Rows `first..first + y.len()` of A times x into y, two rows at a time: each row's
    /// sum is [`Csr::row_dot`]'s, added in column order, and the two chains of additions
    /// overlap in the pipeline.
    fn rows_dot(&self, first: usize, x: &[f64], y: &mut [f64]) {
        let (ptr, col, val) = (self.row_ptr(), self.col(), self.val());
        let last_row = first + y.len().max(1) - 1;
        let mut pairs = y.chunks_exact_mut(2);
        for (k, out) in (&mut pairs).enumerate() {
            let i = first + 2 * k;
            let (a, b, c) = (ptr[i] as usize, ptr[i + 1] as usize, ptr[i + 2] as usize);
            let (col_a, val_a) = (&col[a..b], &val[a..b]);
            let (col_b, val_b) = (&col[b..c], &val[b..c]);
            let common = col_a.len().min(col_b.len());
            // -0.0, where f64's Sum starts.
            let (mut sum_a, mut sum_b) = (-0.0, -0.0);
            for t in 0..common {
                sum_a += val_a[t] * x[col_a[t] as usize];
                sum_b += val_b[t] * x[col_b[t] as usize];
            }
            for t in common..col_a.len() {
                sum_a += val_a[t] * x[col_a[t] as usize];
            }
            for t in common..col_b.len() {
                sum_b += val_b[t] * x[col_b[t] as usize];
            }
            out[0] = sum_a;
            out[1] = sum_b;
        }
        if let [last] = pairs.into_remainder() {
            *last = self.row_dot(last_row, x);
        }
    }

    /// Row i's columns and values, in column order.
    pub fn row_entries(&self, i: usize) -> impl Iterator<Item = (u32, f64)> + '_ {
        let r = self.row(i);
        self.col()[r.clone()]
            .iter()
            .copied()
            .zip(self.val()[r].iter().copied())
    }

    /// Row i of A times x.
    #[inline]
    pub fn row_dot(&self, i: usize, x: &[f64]) -> f64 {
        let r = self.row(i);
        self.col()[r.clone()]
            .iter()
            .zip(&self.val()[r])
            .map(|(&j, &v)| v * x[j as usize])
            .sum()
    }

    /// The largest |A_ij - A_ji| relative to the largest |A_ij|.
    pub fn asymmetry(&self) -> f64 {
        let mut worst = 0.0f64;
        let mut largest = 0.0f64;
        for i in 0..self.n() {
            for k in self.row(i) {
                let j = self.col()[k] as usize;
                largest = largest.max(self.val()[k].abs());
                worst = worst.max((self.val()[k] - self.get(j, i)).abs());
            }
        }
        if largest > 0.0 { worst / largest } else { 0.0 }
    }
}

/// The assembled system A p = b.
#[derive(Clone, Debug)]
pub struct PressureSystem {
    pub matrix: Csr,
    pub rhs: Vec<f64>,
    /// Where the system has Dirichlet rows (surface particles, p = 0): each row's sum,
    /// which is the couplings to its Dirichlet neighbours (and a Dirichlet row's own
    /// diagonal); the rows of a system without them sum to zero. The matrix is then
    /// definite, and the multigrid adds these sums to its coarse diagonals.
    pub excess: Option<Vec<f64>>,
}

impl PressureSystem {
    /// Whether the constants span the null space (no Dirichlet row): the mean is then
    /// removed before and after the solve.
    pub fn singular(&self) -> bool {
        self.excess.is_none()
    }
}

/// Rows per work item (of the assembly, and of the two-level's coarse rows).
const CHUNK: usize = 512;

/// Assembles the PPE for divergence `div` of the predicted velocity.
pub fn assemble(
    nb: &Neighbourhood,
    div: &[f64],
    dt: f64,
    rho: f64,
    force: DVec2,
) -> PressureSystem {
    assemble_into(nb, div, dt, rho, force, None, None)
}

/// The source of a further projection (`solver.projections`): the fluid rows' right-hand
/// sides less V_i rho div_i / dt, div that of the velocity the last projection left, the
/// wall rows' as they are. The GPU's twin is the divergence shader's `ACCUMULATE` mode.
pub fn accumulate_divergence(
    system: &mut PressureSystem,
    nb: &Neighbourhood,
    div: &[f64],
    dt: f64,
    rho: f64,
) {
    let p = nb.particles;
    system.rhs[..p.n_fluid]
        .par_iter_mut()
        .zip(&div[..p.n_fluid])
        .enumerate()
        .for_each(|(i, (b, d))| *b -= p.volume(i) * rho * d / dt);
}

/// [`assemble`] in the memory of an earlier system, `spare`, where there is one. Row i
/// holds the diagonal and i's neighbours in column order, so the rows' layout is known
/// from the neighbour lists before any coefficient is computed, and the rows are filled in
/// place, in parallel. Each diagonal is minus its row's couplings, so every row sums to
/// zero: the device applies its rows, and the multigrid sets its coarse diagonals, by that.
///
/// With `dirichlet` (one flag per particle, the surface particles'), a flagged row becomes
/// its diagonal alone with a zero right-hand side (p = 0), and every coupling to a flagged
/// unknown is taken out of the other rows while their diagonals stay as they are: the
/// matrix stays symmetric, its rows no longer sum to zero ([`PressureSystem::excess`]
/// holds each sum), and it is definite where every part of the fluid holds a flagged row.
/// A wall row then couples to fluid neighbours only.
pub fn assemble_into(
    nb: &Neighbourhood,
    div: &[f64],
    dt: f64,
    rho: f64,
    force: DVec2,
    spare: Option<PressureSystem>,
    dirichlet: Option<&[bool]>,
) -> PressureSystem {
    let p = nb.particles;
    let n = p.len();
    let kernel = nb.kernel;
    let terms = nb.terms();
    let (mut row_ptr, mut col, mut val, mut rhs) = match spare {
        Some(system) => {
            let (symbolic, val) = system.matrix.matrix.into_parts();
            let (_, _, row_ptr, _, col) = symbolic.into_parts();
            (row_ptr, col, val, system.rhs)
        }
        None => Default::default(),
    };
    row_ptr.clear();
    row_ptr.push(0u32);
    for i in 0..n {
        row_ptr.push(row_ptr[i] + nb.neighbours.of(i).len() as u32 + 1);
    }
    let nnz = row_ptr[n] as usize;
    // Every entry is written below, row by row: resizing only adds what is missing.
    col.resize(nnz, 0);
    val.resize(nnz, 0.0);
    rhs.resize(n, 0.0);
    // Each work item's rows as disjoint slices of the arrays.
    // Under a free surface a wall row couples to its fluid neighbours only: the couplings
    // between wall particles would carry the submerged wall's pressure up the wall above
    // the waterline, where it pushes the surface particles off the wall.
    let wall_rows_see_fluid_only = dirichlet.is_some();
    let mut excess = vec![0.0; if dirichlet.is_some() { n } else { 0 }];
    let mut items = Vec::with_capacity(n.div_ceil(CHUNK));
    let (mut col_rest, mut val_rest) = (&mut col[..], &mut val[..]);
    let mut excess_rest = &mut excess[..];
    for (c, rhs_rows) in rhs.chunks_mut(CHUNK).enumerate() {
        let rows = c * CHUNK..c * CHUNK + rhs_rows.len();
        let len = (row_ptr[rows.end] - row_ptr[rows.start]) as usize;
        let (cols, col_tail) = col_rest.split_at_mut(len);
        let (vals, val_tail) = val_rest.split_at_mut(len);
        (col_rest, val_rest) = (col_tail, val_tail);
        let take = excess_rest.len().min(rhs_rows.len());
        let (excess_rows, excess_tail) = excess_rest.split_at_mut(take);
        excess_rest = excess_tail;
        items.push((rows, cols, vals, rhs_rows, excess_rows));
    }
    items
        .into_par_iter()
        .for_each(|(rows, cols, vals, rhs_rows, excess_rows)| {
            let base = row_ptr[rows.start] as usize;
            let first = rows.start;
            for (i, b_i) in rows.zip(rhs_rows) {
                let start = row_ptr[i] as usize - base;
                let end = row_ptr[i + 1] as usize - base;
                let (cols, row) = (&mut cols[start..end], &mut vals[start..end]);
                row.fill(0.0);
                let neighbours = nb.neighbours.of(i);
                let diag_at = neighbours.partition_point(|&j| (j as usize) < i);
                cols[..diag_at].copy_from_slice(&neighbours[..diag_at]);
                cols[diag_at] = i as u32;
                cols[diag_at + 1..].copy_from_slice(&neighbours[diag_at..]);
                let vi = p.volume(i);
                let mut diag = 0.0;
                let mut b = 0.0;
                let pairs = neighbours
                    .iter()
                    .zip(terms.laplacian_weight(i))
                    .zip(nb.neighbours.rij_of(i));
                for (k, ((&j, &w), r)) in pairs.enumerate() {
                    if wall_rows_see_fluid_only && !p.is_fluid(i) && !p.is_fluid(j as usize) {
                        continue;
                    }
                    let a = -vi * p.volume(j as usize) * w;
                    let slot = if k < diag_at { k } else { k + 1 };
                    row[slot] -= a;
                    diag += a;
                    if !p.is_fluid(i) && force != DVec2::ZERO {
                        // Wall row: the discrete normal derivative equals rho F . n. Under
                        // a free surface the row sees only fluid, which lies to one side of
                        // it along the wall too where the wall meets the surface: there
                        // each fluid neighbour's pressure is carried to the wall by the
                        // whole hydrostatic difference rho F . r.
                        if wall_rows_see_fluid_only {
                            b += a * rho * force.dot(*r);
                        } else {
                            let n = p.wall_normal[i - p.n_fluid];
                            b += a * rho * force.dot(n) * r.dot(n);
                        }
                    }
                }
                if p.is_fluid(i) {
                    b -= vi * rho * div[i] / dt;
                    for g in nb.ghosts_of(i) {
                        let j = g.mother as usize;
                        let a =
                            -vi * nb.ghost_volume(g) * laplacian_weight(kernel, g.offset.length());
                        b += a * nb.ghost_pressure_offset(g, rho, force);
                        if j == i {
                            // The particle's own mirror: p_i - p_g adds nothing.
                            continue;
                        }
                        let slot = cols
                            .binary_search(&(j as u32))
                            .expect("a ghost's mother is a neighbour");
                        row[slot] -= a;
                        diag += a;
                    }
                }
                row[diag_at] = diag;
                *b_i = b;
                if let Some(flags) = dirichlet {
                    let sum = &mut excess_rows[i - first];
                    if flags[i] {
                        row.fill(0.0);
                        // A particle without neighbours keeps a positive diagonal, of the
                        // scale of the others (V_i times a coupling weight of 1 / V_i).
                        row[diag_at] = if diag > 0.0 { diag } else { 1.0 };
                        *sum = row[diag_at];
                        *b_i = 0.0;
                    } else {
                        for (c, v) in cols.iter().zip(row.iter_mut()) {
                            if flags[*c as usize] {
                                *sum -= *v;
                                *v = 0.0;
                            }
                        }
                    }
                }
            }
        });
    let symbolic = SymbolicSparseColMat::new_checked(n, n, row_ptr, None, col);
    let matrix = Csr {
        matrix: SparseColMat::new(symbolic, val),
    };
    let excess = dirichlet.map(|_| excess);
    PressureSystem {
        matrix,
        rhs,
        excess,
    }
}

/// Near a free surface a particle's support is cut, and the Laplacian's weights have a
/// first moment, sum_j V_j w_ij r_ij, that is zero only inside the fluid: there the
/// Laplacian of a linear pressure is not zero, so the hydrostatic pressure does not solve
/// the rows and the water below the surface is pushed up. This takes that moment times the
/// particle's pressure gradient out of each free fluid row's right-hand side, which makes
/// the rows exact for a linear pressure (the first-order consistent Laplacian of Fatehi &
/// Manzari 2011). The gradient is the renormalised one of the pressure the step starts
/// with, so the matrix stays the symmetric one; in a steady state the lag vanishes.
pub fn correct_first_moment(
    system: &mut PressureSystem,
    nb: &Neighbourhood,
    gradient: &[DVec2],
    dirichlet: &[bool],
) {
    let p = nb.particles;
    let kernel = nb.kernel;
    let terms = nb.terms();
    system.rhs[..p.n_fluid]
        .par_iter_mut()
        .enumerate()
        .filter(|(i, _)| !dirichlet[*i])
        .for_each(|(i, b)| {
            let real = nb
                .neighbours
                .of(i)
                .iter()
                .zip(terms.laplacian_weight(i))
                .zip(nb.neighbours.rij_of(i))
                .map(|((&j, &w), &r)| r * (p.volume(j as usize) * w));
            let ghosts = nb.ghosts_of(i).iter().map(|g| {
                g.offset * (nb.ghost_volume(g) * laplacian_weight(kernel, g.offset.length()))
            });
            let moment = real.chain(ghosts).fold(DVec2::ZERO, |acc, x| acc + x);
            *b -= p.volume(i) * moment.dot(gradient[i]);
        });
}

/// Entries per partial sum of a dot product; partial sums are added in order, so the
/// result is the same for any thread count.
const DOT_CHUNK: usize = 4096;

pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let partial: Vec<f64> = a
        .par_chunks(DOT_CHUNK)
        .zip(b.par_chunks(DOT_CHUNK))
        .map(|(x, y)| x.iter().zip(y).map(|(u, v)| u * v).sum())
        .collect();
    partial.iter().sum()
}

fn mean(x: &[f64]) -> f64 {
    let partial: Vec<f64> = x.par_chunks(DOT_CHUNK).map(|c| c.iter().sum()).collect();
    partial.iter().sum::<f64>() / x.len().max(1) as f64
}

/// Removes the mean: the constants span the null space of the matrix.
pub fn remove_mean(x: &mut [f64]) {
    let m = mean(x);
    x.par_iter_mut().for_each(|v| *v -= m);
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PcgReport {
    pub iterations: u32,
    /// ||b - A x|| / ||b|| at exit.
    pub relative_residual: f64,
    pub converged: bool,
}

impl PcgReport {
    /// A step that solves no pressure equation (WCSPH): no iterations, nothing left over.
    pub const NO_SOLVE: PcgReport = PcgReport {
        iterations: 0,
        relative_residual: 0.0,
        converged: true,
    };
}

/// Jacobi-preconditioned CG on A x = b, starting from `x` (warm start): the twin of the
/// GPU's solve. The mean of `b` is removed first and the mean of `x` after, as the system
/// is singular by constants.
pub fn pcg(a: &Csr, b: &[f64], x: &mut [f64], tolerance: f64, max_iterations: u32) -> PcgReport {
    pcg_with(a, b, x, None, tolerance, max_iterations)
}

/// Aggregates are square cells of this many spacings: at 2 x 2 the coarse system is a
/// quarter of the fine one, small enough to factorise every step and large enough that
/// the conjugate gradient needs some 20 iterations at any resolution.
pub const AGGREGATE_SPACINGS: f64 = 2.0;

/// The coarse level of the two-level preconditioner M^-1 = D^-1 + P A_c^-1 P^T: the
/// unknowns grouped into aggregates (square cells of the domain), P the piecewise-constant
/// prolongation, A_c = P^T A P factorised by faer's sparse Cholesky. The aggregate of
/// unknown 0 and any aggregate without couplings are left out of A_c (the constants are
/// A's null space, so A_c is singular until one aggregate is pinned); their unknowns get
/// the diagonal part only.
pub struct CoarseCorrection {
    /// Per fine unknown: its row in A_c, or `u32::MAX` where left out.
    coarse_of: Vec<u32>,
    /// The fine unknowns of each row of A_c, as compressed rows.
    member_ptr: Vec<usize>,
    members: Vec<u32>,
    llt: faer::sparse::linalg::solvers::Llt<usize, f64>,
}

impl CoarseCorrection {
    /// Groups the unknowns at `position` into cells of side `cell` and factorises the
    /// coarse system, or says why it cannot (then the solve falls back to Jacobi alone).
    pub fn new(a: &Csr, position: &[DVec2], cell: f64) -> Result<CoarseCorrection, String> {
        let n = a.n();
        assert_eq!(position.len(), n, "one position per unknown");
        if n < 2 {
            return Err("fewer than two unknowns".into());
        }
        let lo = position.iter().fold(DVec2::INFINITY, |m, p| m.min(*p));
        let index = |p: DVec2| ((p - lo) / cell).floor().as_uvec2();
        let cells = position
            .iter()
            .fold(glam::UVec2::ZERO, |m, p| m.max(index(*p)))
            + 1;
        let cell_of: Vec<usize> = position
            .iter()
            .map(|p| {
                let c = index(*p);
                c.y as usize * cells.x as usize + c.x as usize
            })
            .collect();
        // Aggregates numbered in cell order; the first (unknown 0's) is pinned.
        let mut aggregate_of_cell = vec![u32::MAX; cells.x as usize * cells.y as usize];
        for &c in &cell_of {
            aggregate_of_cell[c] = 0;
        }
        let mut count = 0u32;
        for a in aggregate_of_cell.iter_mut().filter(|a| **a == 0) {
            *a = count;
            count += 1;
        }
        if count < 2 {
            return Err("one aggregate only: nothing to correct once it is pinned".into());
        }
        let pinned = aggregate_of_cell[cell_of[0]];
        let aggregate: Vec<u32> = cell_of.iter().map(|&c| aggregate_of_cell[c]).collect();
        let coarse_of_aggregate: Vec<u32> = (0..count)
            .map(|g| match g.cmp(&pinned) {
                std::cmp::Ordering::Less => g,
                std::cmp::Ordering::Equal => u32::MAX,
                std::cmp::Ordering::Greater => g - 1,
            })
            .collect();
        let mut coarse_of: Vec<u32> = aggregate
            .iter()
            .map(|&g| coarse_of_aggregate[g as usize])
            .collect();
        let (mut member_ptr, mut members) = group(&coarse_of, count as usize - 1);
        let (mut col_ptr, mut row_idx, mut val) = galerkin(a, &coarse_of, &member_ptr, &members);
        // A row without couplings (an isolated aggregate) would stop the factorisation:
        // such aggregates are left out too, and the rest renumbered.
        let m = member_ptr.len() - 1;
        let keep: Vec<bool> = (0..m)
            .map(|r| {
                row_idx[col_ptr[r]..col_ptr[r + 1]]
                    .binary_search(&r)
                    .is_ok_and(|k| val[col_ptr[r] + k] > 0.0)
            })
            .collect();
        if keep.contains(&false) {
            let mut renumber = vec![u32::MAX; m];
            let mut next = 0u32;
            for (r, _) in keep.iter().enumerate().filter(|(_, k)| **k) {
                renumber[r] = next;
                next += 1;
            }
            if next == 0 {
                return Err("no aggregate has couplings".into());
            }
            for c in coarse_of.iter_mut().filter(|c| **c != u32::MAX) {
                *c = renumber[*c as usize];
            }
            (member_ptr, members) = group(&coarse_of, next as usize);
            (col_ptr, row_idx, val) = galerkin(a, &coarse_of, &member_ptr, &members);
        }
        Self::factorise(coarse_of, member_ptr, members, col_ptr, row_idx, val)
    }

    fn factorise(
        coarse_of: Vec<u32>,
        member_ptr: Vec<usize>,
        members: Vec<u32>,
        col_ptr: Vec<usize>,
        row_idx: Vec<usize>,
        val: Vec<f64>,
    ) -> Result<CoarseCorrection, String> {
        use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
        let m = member_ptr.len() - 1;
        let symbolic = SymbolicSparseColMatRef::new_checked(m, m, &col_ptr, None, &row_idx);
        let llt = SparseColMatRef::new(symbolic, &val)
            .sp_cholesky(faer::Side::Lower)
            .map_err(|e| format!("the coarse system's Cholesky factorisation failed: {e:?}"))?;
        Ok(CoarseCorrection {
            coarse_of,
            member_ptr,
            members,
            llt,
        })
    }

    /// Rows of the coarse system.
    pub fn rows(&self) -> usize {
        self.member_ptr.len() - 1
    }

    /// z += P A_c^-1 P^T r.
    pub fn add_to(&self, r: &[f64], z: &mut [f64]) {
        use faer::linalg::solvers::Solve;
        let m = self.rows();
        let restricted: Vec<f64> = (0..m)
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(|g| {
                self.members[self.member_ptr[g]..self.member_ptr[g + 1]]
                    .iter()
                    .map(|&i| r[i as usize])
                    .sum()
            })
            .collect();
        let mut e = faer::Mat::<f64>::from_fn(m, 1, |g, _| restricted[g]);
        self.llt.solve_in_place(e.as_mut());
        z.par_iter_mut()
            .with_min_len(DOT_CHUNK)
            .zip(&self.coarse_of)
            .for_each(|(zi, &g)| {
                if g != u32::MAX {
                    *zi += e[(g as usize, 0)];
                }
            });
    }
}

/// The fine unknowns of each of `m` coarse rows, in increasing order.
fn group(coarse_of: &[u32], m: usize) -> (Vec<usize>, Vec<u32>) {
    let mut ptr = vec![0usize; m + 1];
    for &g in coarse_of.iter().filter(|&&g| g != u32::MAX) {
        ptr[g as usize + 1] += 1;
    }
    for g in 0..m {
        ptr[g + 1] += ptr[g];
    }
    let mut fill = ptr.clone();
    let mut members = vec![0u32; ptr[m]];
    for (i, &g) in coarse_of.iter().enumerate() {
        if g != u32::MAX {
            members[fill[g as usize]] = i as u32;
            fill[g as usize] += 1;
        }
    }
    (ptr, members)
}

/// P^T A P as compressed columns (symmetric, so also rows), columns sorted in each row.
fn galerkin(
    a: &Csr,
    coarse_of: &[u32],
    member_ptr: &[usize],
    members: &[u32],
) -> (Vec<usize>, Vec<usize>, Vec<f64>) {
    let m = member_ptr.len() - 1;
    let chunks: Vec<(Vec<usize>, Vec<usize>, Vec<f64>)> = (0..m.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let rows = c * CHUNK..((c + 1) * CHUNK).min(m);
            let mut sum = vec![0.0f64; m];
            let mut seen = vec![usize::MAX; m];
            let (mut len, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
            for g in rows {
                let start = cols.len();
                for &i in &members[member_ptr[g]..member_ptr[g + 1]] {
                    for k in a.row(i as usize) {
                        let h = coarse_of[a.col()[k] as usize];
                        if h == u32::MAX {
                            continue;
                        }
                        let h = h as usize;
                        if seen[h] != g {
                            seen[h] = g;
                            sum[h] = 0.0;
                            cols.push(h);
                        }
                        sum[h] += a.val()[k];
                    }
                }
                cols[start..].sort_unstable();
                vals.extend(cols[start..].iter().map(|&h| sum[h]));
                len.push(cols.len() - start);
            }
            (len, cols, vals)
        })
        .collect();
    let mut col_ptr = Vec::with_capacity(m + 1);
    col_ptr.push(0usize);
    let (mut row_idx, mut val) = (Vec::new(), Vec::new());
    for (len, cols, vals) in chunks {
        for l in len {
            col_ptr.push(col_ptr.last().unwrap() + l);
        }
        row_idx.extend(cols);
        val.extend(vals);
    }
    (col_ptr, row_idx, val)
}

/// CG on A x = b preconditioned by the diagonal and, with `coarse`, its coarse
/// correction, starting from `x` (warm start).
pub fn pcg_with(
    a: &Csr,
    b: &[f64],
    x: &mut [f64],
    coarse: Option<&CoarseCorrection>,
    tolerance: f64,
    max_iterations: u32,
) -> PcgReport {
    let preconditioning = match coarse {
        Some(c) => Preconditioning::TwoLevel(c),
        None => Preconditioning::Jacobi,
    };
    pcg_preconditioned(a, b, x, preconditioning, tolerance, max_iterations)
}

/// What `pcg_preconditioned` applies to each residual.
#[derive(Clone, Copy)]
pub enum Preconditioning<'p> {
    /// The diagonal.
    Jacobi,
    /// The diagonal plus the exact coarse correction.
    TwoLevel(&'p CoarseCorrection),
    /// One V-cycle of the multigrid built for this matrix.
    Multigrid(&'p Multigrid),
}

/// CG on A x = b with the given preconditioner, starting from `x` (warm start), A singular
/// by constants (no Dirichlet row): the mean is removed from b first and from x after.
pub fn pcg_preconditioned(
    a: &Csr,
    b: &[f64],
    x: &mut [f64],
    preconditioning: Preconditioning,
    tolerance: f64,
    max_iterations: u32,
) -> PcgReport {
    pcg_solve(a, b, x, preconditioning, tolerance, max_iterations, true)
}

/// CG on A x = b with the given preconditioner, starting from `x` (warm start). With
/// `singular`, the constants span A's null space and the mean is removed from b first and
/// from x after; without, A is definite (Dirichlet rows) and nothing is removed.
pub fn pcg_solve(
    a: &Csr,
    b: &[f64],
    x: &mut [f64],
    preconditioning: Preconditioning,
    tolerance: f64,
    max_iterations: u32,
    singular: bool,
) -> PcgReport {
    let n = a.n();
    let mut b = b.to_vec();
    if singular {
        remove_mean(&mut b);
        remove_mean(x);
    }
    let b_norm = dot(&b, &b).sqrt();
    if b_norm == 0.0 {
        x.iter_mut().for_each(|v| *v = 0.0);
        return PcgReport {
            iterations: 0,
            relative_residual: 0.0,
            converged: true,
        };
    }
    let inv_diag: Vec<f64> = a
        .diagonal()
        .into_iter()
        .map(|d| if d > 0.0 { 1.0 / d } else { 0.0 })
        .collect();
    let mut r = vec![0.0; n];
    a.matvec(x, &mut r);
    r.par_iter_mut().zip(&b).for_each(|(ri, bi)| *ri = bi - *ri);
    let mut z: Vec<f64> = r.par_iter().zip(&inv_diag).map(|(r, d)| r * d).collect();
    match preconditioning {
        Preconditioning::Jacobi => {}
        Preconditioning::TwoLevel(c) => c.add_to(&r, &mut z),
        Preconditioning::Multigrid(m) => m.apply(a, &r, &mut z),
    }
    let mut d = z.clone();
    let mut q = vec![0.0; n];
    let mut rz = dot(&r, &z);
    let mut residual = dot(&r, &r).sqrt() / b_norm;
    let mut iterations = 0;
    // Three fused passes per iteration, each over fixed chunks whose partial sums are
    // added in order: q = A d with d.q; the x, r, z updates with r.z and r.r; d = z + beta d.
    while residual > tolerance && iterations < max_iterations {
        let dq: f64 = q
            .par_chunks_mut(DOT_CHUNK)
            .enumerate()
            .map(|(c, qc)| {
                let base = c * DOT_CHUNK;
                a.rows_dot(base, &d, qc);
                let mut sum = 0.0;
                for (k, qi) in qc.iter().enumerate() {
                    sum += d[base + k] * *qi;
                }
                sum
            })
            .collect::<Vec<f64>>()
            .iter()
            .sum();
        let alpha = rz / dq;
        // A V-cycle sets z afresh, so under multigrid the pass leaves z to it.
        let diagonal_z = !matches!(preconditioning, Preconditioning::Multigrid(_));
        let (rz_new, rr): (f64, f64) = x
            .par_chunks_mut(DOT_CHUNK)
            .zip(r.par_chunks_mut(DOT_CHUNK))
            .zip(z.par_chunks_mut(DOT_CHUNK))
            .enumerate()
            .map(|(c, ((xc, rc), zc))| {
                let base = c * DOT_CHUNK;
                let (mut rz, mut rr) = (0.0, 0.0);
                for k in 0..xc.len() {
                    let i = base + k;
                    xc[k] += alpha * d[i];
                    rc[k] -= alpha * q[i];
                    if diagonal_z {
                        zc[k] = rc[k] * inv_diag[i];
                        rz += rc[k] * zc[k];
                    }
                    rr += rc[k] * rc[k];
                }
                (rz, rr)
            })
            .collect::<Vec<(f64, f64)>>()
            .iter()
            .fold((0.0, 0.0), |acc, v| (acc.0 + v.0, acc.1 + v.1));
        let rz_new = match preconditioning {
            Preconditioning::Jacobi => rz_new,
            Preconditioning::TwoLevel(c) => {
                c.add_to(&r, &mut z);
                dot(&r, &z)
            }
            Preconditioning::Multigrid(m) => {
                m.apply(a, &r, &mut z);
                dot(&r, &z)
            }
        };
        let beta = rz_new / rz;
        rz = rz_new;
        d.par_chunks_mut(DOT_CHUNK)
            .zip(z.par_chunks(DOT_CHUNK))
            .for_each(|(dc, zc)| dc.iter_mut().zip(zc).for_each(|(d, z)| *d = z + beta * *d));
        iterations += 1;
        residual = rr.sqrt() / b_norm;
    }
    if singular {
        remove_mean(x);
    }
    PcgReport {
        iterations,
        relative_residual: residual,
        converged: residual <= tolerance,
    }
}

/// The exact reference for a definite system (Dirichlet rows): faer's sparse Cholesky of
/// the whole matrix, which fails where the matrix is not positive definite.
pub fn cholesky_solve_definite(a: &Csr, b: &[f64]) -> Result<Vec<f64>, String> {
    use faer::linalg::solvers::Solve;
    let llt = a
        .matrix
        .as_ref()
        .sp_cholesky(faer::Side::Lower)
        .map_err(|e| format!("sparse Cholesky failed: {e:?}"))?;
    let mut rhs = faer::Mat::<f64>::from_fn(a.n(), 1, |i, _| b[i]);
    llt.solve_in_place(rhs.as_mut());
    Ok((0..a.n()).map(|i| rhs[(i, 0)]).collect())
}

/// The exact reference: faer's sparse Cholesky with unknown 0 pinned to zero, the mean of
/// the solution removed after.
pub fn cholesky_solve(a: &Csr, b: &[f64]) -> Result<Vec<f64>, String> {
    use faer::linalg::solvers::Solve;
    use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
    let m = a.n() - 1;
    let mut col_ptr = Vec::with_capacity(m + 1);
    let mut row_idx = Vec::new();
    let mut val = Vec::new();
    col_ptr.push(0usize);
    for i in 1..a.n() {
        for k in a.row(i) {
            if a.col()[k] != 0 {
                row_idx.push(a.col()[k] as usize - 1);
                val.push(a.val()[k]);
            }
        }
        col_ptr.push(row_idx.len());
    }
    let symbolic = SymbolicSparseColMatRef::new_checked(m, m, &col_ptr, None, &row_idx);
    let matrix = SparseColMatRef::new(symbolic, &val);
    let llt = matrix
        .sp_cholesky(faer::Side::Lower)
        .map_err(|e| format!("sparse Cholesky failed: {e:?}"))?;
    let mut bb = b.to_vec();
    remove_mean(&mut bb);
    let mut rhs = faer::Mat::<f64>::from_fn(m, 1, |i, _| bb[i + 1]);
    llt.solve_in_place(rhs.as_mut());
    let mut x = vec![0.0; a.n()];
    for i in 0..m {
        x[i + 1] = rhs[(i, 0)];
    }
    remove_mean(&mut x);
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The graph Laplacian of `edges` (unit weights) on `n` unknowns.
    fn laplacian(n: usize, edges: &[(usize, usize)]) -> Csr {
        let mut rows = vec![std::collections::BTreeMap::new(); n];
        for &(i, j) in edges {
            for (a, b) in [(i, j), (j, i)] {
                *rows[a].entry(b).or_insert(0.0) -= 1.0;
                *rows[a].entry(a).or_insert(0.0) += 1.0;
            }
        }
        let (mut ptr, mut col, mut val) = (vec![0u32], Vec::new(), Vec::new());
        for r in &rows {
            for (&j, &v) in r {
                col.push(j as u32);
                val.push(v);
            }
            ptr.push(col.len() as u32);
        }
        let symbolic = SymbolicSparseColMat::new_checked(n, n, ptr, None, col);
        Csr {
            matrix: SparseColMat::new(symbolic, val),
        }
    }

    #[test]
    fn an_aggregate_without_couplings_is_left_out() {
        // A chain of 8 unknowns one spacing apart, and one unknown far away with no
        // couplings at all: its aggregate has an empty row, which would stop the
        // factorisation, so only the chain's three unpinned aggregates remain.
        let chain: Vec<(usize, usize)> = (0..7).map(|i| (i, i + 1)).collect();
        let a = laplacian(9, &chain);
        let mut position: Vec<DVec2> = (0..8).map(|i| DVec2::new(i as f64, 0.0)).collect();
        position.push(DVec2::new(100.0, 0.0));
        let coarse = CoarseCorrection::new(&a, &position, 2.0).unwrap();
        assert_eq!(coarse.rows(), 3);
        // Consistent: no source on the lone unknown, none on average over the chain.
        let chain_mean = (0..8).map(|i| (i as f64).sin()).sum::<f64>() / 8.0;
        let b: Vec<f64> = (0..9)
            .map(|i| {
                if i < 8 {
                    (i as f64).sin() - chain_mean
                } else {
                    0.0
                }
            })
            .collect();
        let (mut with, mut without) = (vec![0.0; 9], vec![0.0; 9]);
        let r = pcg_with(&a, &b, &mut with, Some(&coarse), 1e-12, 100);
        pcg_with(&a, &b, &mut without, None, 1e-12, 100);
        assert!(r.converged, "{r:?}");
        // Two components, so two constants in the null space: compare within the chain.
        for i in 1..8 {
            let (x, y) = (with[i] - with[0], without[i] - without[0]);
            assert!((x - y).abs() < 1e-9, "{with:?} against {without:?}");
        }
    }

    #[test]
    fn no_couplings_at_all_is_an_error() {
        let a = laplacian(3, &[]);
        let position = [DVec2::ZERO, DVec2::new(5.0, 0.0), DVec2::new(10.0, 0.0)];
        assert!(CoarseCorrection::new(&a, &position, 2.0).is_err());
    }
}
