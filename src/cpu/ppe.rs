//! The pressure Poisson equation as a symmetric system (DESIGN.md §4), its
//! Jacobi-preconditioned conjugate gradient solver, and faer's sparse Cholesky as the
//! exact reference.
//!
//! Unknowns are the pressures of all particles. Row i is the Laplacian (Eq. 8) multiplied
//! by -V_i, so that each coupling is a_ij = V_i V_j k(r_ij) with the positive weight
//! k = -2 W' r / (r^2 + eta^2): the matrix is a weighted graph Laplacian, symmetric
//! positive semi-definite, whose null space is the constants (closed or periodic domains
//! have no Dirichlet condition).
//! A ghost of mother j couples i to j itself, so the sparsity is the neighbour lists'.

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
        (0..self.n()).map(|i| self.get(i, i)).collect()
    }

    /// y = A x, rows in parallel (each row summed in a fixed order).
    pub fn matvec(&self, x: &[f64], y: &mut [f64]) {
        y.par_iter_mut()
            .with_min_len(DOT_CHUNK)
            .enumerate()
            .for_each(|(i, yi)| *yi = self.row_dot(i, x));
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
}

/// Rows per work item; chunks are joined in order, so assembly does not depend on the
/// thread count.
const CHUNK: usize = 512;

/// One chunk of assembled rows: row lengths, columns, values, right-hand sides.
type RowChunk = (Vec<usize>, Vec<u32>, Vec<f64>, Vec<f64>);

/// Assembles the PPE for divergence `div` of the predicted velocity.
pub fn assemble(
    nb: &Neighbourhood,
    div: &[f64],
    dt: f64,
    rho: f64,
    force: DVec2,
) -> PressureSystem {
    let p = nb.particles;
    let n = p.len();
    let kernel = nb.kernel;
    let coupling = |vi: f64, vj: f64, r: DVec2| -vi * vj * laplacian_weight(kernel, r.length());
    let chunks: Vec<RowChunk> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let rows = c * CHUNK..((c + 1) * CHUNK).min(n);
            let mut len = Vec::with_capacity(rows.len());
            let mut cols: Vec<u32> = Vec::new();
            let mut vals = Vec::new();
            let mut rhs = Vec::with_capacity(rows.len());
            for i in rows {
                let start = cols.len();
                let neighbours = nb.neighbours.of(i);
                let diag_at = neighbours.partition_point(|&j| (j as usize) < i);
                for &j in &neighbours[..diag_at] {
                    cols.push(j);
                }
                cols.push(i as u32);
                for &j in &neighbours[diag_at..] {
                    cols.push(j);
                }
                vals.resize(cols.len(), 0.0);
                let row = &mut vals[start..];
                let vi = p.volume(i);
                let mut diag = 0.0;
                let mut b = 0.0;
                for (k, (_, r, vj)) in nb.real(i).enumerate() {
                    let a = coupling(vi, vj, r);
                    let slot = if k < diag_at { k } else { k + 1 };
                    row[slot] -= a;
                    diag += a;
                    if !p.is_fluid(i) && force != DVec2::ZERO {
                        // Wall row: the discrete normal derivative equals rho F . n.
                        let n = p.wall_normal[i - p.n_fluid];
                        b += a * rho * force.dot(n) * r.dot(n);
                    }
                }
                if p.is_fluid(i) {
                    b -= vi * rho * div[i] / dt;
                    for g in nb.ghosts_of(i) {
                        let j = g.mother as usize;
                        let a = coupling(vi, nb.ghost_volume(g), g.offset);
                        b += a * nb.ghost_pressure_offset(g, rho, force);
                        if j == i {
                            // The particle's own mirror: p_i - p_g adds nothing.
                            continue;
                        }
                        let slot = cols[start..]
                            .binary_search(&(j as u32))
                            .expect("a ghost's mother is a neighbour");
                        row[slot] -= a;
                        diag += a;
                    }
                }
                row[diag_at] = diag;
                len.push(cols.len() - start);
                rhs.push(b);
            }
            (len, cols, vals, rhs)
        })
        .collect();
    let mut row_ptr = Vec::with_capacity(n + 1);
    row_ptr.push(0u32);
    let mut col = Vec::new();
    let mut val = Vec::new();
    let mut rhs = Vec::with_capacity(n);
    for (len, cols, vals, b) in chunks {
        for l in len {
            row_ptr.push(row_ptr.last().unwrap() + l as u32);
        }
        col.extend(cols);
        val.extend(vals);
        rhs.extend(b);
    }
    let symbolic = SymbolicSparseColMat::new_checked(n, n, row_ptr, None, col);
    let matrix = Csr {
        matrix: SparseColMat::new(symbolic, val),
    };
    PressureSystem { matrix, rhs }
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

/// Jacobi-preconditioned CG on A x = b, starting from `x` (warm start). The mean of `b`
/// is removed first and the mean of `x` after, as the system is singular by constants.
pub fn pcg(a: &Csr, b: &[f64], x: &mut [f64], tolerance: f64, max_iterations: u32) -> PcgReport {
    let n = a.n();
    let mut b = b.to_vec();
    remove_mean(&mut b);
    remove_mean(x);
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
    let mut z: Vec<f64> = r.iter().zip(&inv_diag).map(|(r, d)| r * d).collect();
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
                let mut sum = 0.0;
                for (k, qi) in qc.iter_mut().enumerate() {
                    let i = base + k;
                    *qi = a.row_dot(i, &d);
                    sum += d[i] * *qi;
                }
                sum
            })
            .collect::<Vec<f64>>()
            .iter()
            .sum();
        let alpha = rz / dq;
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
                    zc[k] = rc[k] * inv_diag[i];
                    rz += rc[k] * zc[k];
                    rr += rc[k] * rc[k];
                }
                (rz, rr)
            })
            .collect::<Vec<(f64, f64)>>()
            .iter()
            .fold((0.0, 0.0), |acc, v| (acc.0 + v.0, acc.1 + v.1));
        let beta = rz_new / rz;
        rz = rz_new;
        d.par_chunks_mut(DOT_CHUNK)
            .zip(z.par_chunks(DOT_CHUNK))
            .for_each(|(dc, zc)| dc.iter_mut().zip(zc).for_each(|(d, z)| *d = z + beta * *d));
        iterations += 1;
        residual = rr.sqrt() / b_norm;
    }
    remove_mean(x);
    PcgReport {
        iterations,
        relative_residual: residual,
        converged: residual <= tolerance,
    }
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
