//! Cell-list neighbour search: a counting sort of particles by cell, then a 3 x 3 cell
//! scan per particle. Periodic axes wrap the cell index and use minimum-image vectors.

use crate::sph::domain::Domain;
use crate::sph::kernel::Kernel;
use crate::sph::mbt::within;
use crate::sph::operators;
use glam::DVec2;
use rayon::prelude::*;
use std::sync::OnceLock;

/// Particles binned into square cells at least one support radius wide.
#[derive(Clone, Debug)]
pub struct CellGrid {
    origin: DVec2,
    cell: f64,
    dims: [usize; 2],
    periodic: [bool; 2],
    /// `start[c]..start[c + 1]` indexes `order` for cell c.
    start: Vec<u32>,
    order: Vec<u32>,
}

impl CellGrid {
    /// The grid for a domain and radius: lower corner of cell (0, 0), cell side, cells per
    /// axis. Periodic axes hold a whole number of cells; a non-periodic axis has a margin of
    /// more than one cell on each side for particles on or just beyond the box (wall particles, a
    /// particle the guard is about to put back). The GPU search uses the same layout.
    pub fn layout(domain: &Domain, radius: f64) -> (DVec2, f64, [usize; 2]) {
        let size = domain.size();
        let mut dims = [0usize; 2];
        let mut cell = radius;
        for axis in 0..2 {
            if domain.periodic[axis] {
                let n = (size[axis] / radius).floor().max(1.0) as usize;
                cell = cell.max(size[axis] / n as f64);
            }
        }
        // Cell faces sit half a cell off the lattice min + k dx, so that no particle of an
        // initial lattice lies on one (where f32 and f64 could bin it differently).
        let mut origin = domain.min;
        for axis in 0..2 {
            if domain.periodic[axis] {
                origin[axis] -= 0.5 * cell;
                dims[axis] = (size[axis] / cell).round().max(1.0) as usize;
            } else {
                origin[axis] -= 1.5 * cell;
                dims[axis] = (size[axis] / cell).ceil() as usize + 3;
            }
        }
        (origin, cell, dims)
    }

    /// Bins `positions` into cells of side at least `radius`.
    pub fn build(domain: &Domain, radius: f64, positions: &[DVec2]) -> CellGrid {
        let (origin, cell, dims) = Self::layout(domain, radius);
        let mut grid = CellGrid {
            origin,
            cell,
            dims,
            periodic: domain.periodic,
            start: vec![0; dims[0] * dims[1] + 1],
            order: vec![0; positions.len()],
        };
        let keys: Vec<u32> = positions.par_iter().map(|p| grid.key(*p) as u32).collect();
        for k in &keys {
            grid.start[*k as usize + 1] += 1;
        }
        for c in 0..dims[0] * dims[1] {
            grid.start[c + 1] += grid.start[c];
        }
        let mut fill = grid.start.clone();
        for (i, k) in keys.iter().enumerate() {
            grid.order[fill[*k as usize] as usize] = i as u32;
            fill[*k as usize] += 1;
        }
        grid
    }

    /// Lower corner of cell (0, 0) (one cell outside a non-periodic box).
    pub fn origin(&self) -> DVec2 {
        self.origin
    }
    pub fn cell(&self) -> f64 {
        self.cell
    }
    pub fn dims(&self) -> [usize; 2] {
        self.dims
    }
    /// Particles sorted by cell, each cell's in index order.
    pub fn order(&self) -> &[u32] {
        &self.order
    }
    /// The first `n_fluid` particles (the fluid) in cell order: the permutation the GPU's
    /// reorder pass applies, new index k taking particle `fluid_order(n)[k]`.
    pub fn fluid_order(&self, n_fluid: usize) -> Vec<u32> {
        self.order
            .iter()
            .copied()
            .filter(|&i| (i as usize) < n_fluid)
            .collect()
    }
    /// `start()[c]..start()[c + 1]` indexes `order()` for cell c.
    pub fn start(&self) -> &[u32] {
        &self.start
    }

    fn coord(&self, p: DVec2) -> [isize; 2] {
        let mut c = [0isize; 2];
        for axis in 0..2 {
            let v = ((p[axis] - self.origin[axis]) / self.cell).floor() as isize;
            c[axis] = if self.periodic[axis] {
                v.rem_euclid(self.dims[axis] as isize)
            } else {
                v.clamp(0, self.dims[axis] as isize - 1)
            };
        }
        c
    }

    pub fn key(&self, p: DVec2) -> usize {
        let c = self.coord(p);
        c[1] as usize * self.dims[0] + c[0] as usize
    }

    /// Calls `f(j)` for every particle in the 3 x 3 cells around `p` (a superset of the
    /// particles within one cell width), each once, in a fixed order.
    pub fn for_each_candidate(&self, p: DVec2, mut f: impl FnMut(u32)) {
        let c = self.coord(p);
        // Periodic axes are at least three cells long (the scene checks), so the three
        // wrapped cells are distinct.
        let span = |axis: usize| -> ([usize; 3], usize) {
            let n = self.dims[axis] as isize;
            let mut cells = [0usize; 3];
            let mut len = 0;
            for x in c[axis] - 1..=c[axis] + 1 {
                if self.periodic[axis] {
                    cells[len] = x.rem_euclid(n) as usize;
                    len += 1;
                } else if (0..n).contains(&x) {
                    cells[len] = x as usize;
                    len += 1;
                }
            }
            (cells, len)
        };
        let ((xs, nx), (ys, ny)) = (span(0), span(1));
        for y in &ys[..ny] {
            for x in &xs[..nx] {
                let k = y * self.dims[0] + x;
                for &j in &self.order[self.start[k] as usize..self.start[k + 1] as usize] {
                    f(j);
                }
            }
        }
    }
}

/// Neighbour lists as compressed rows: row i holds the particles j != i with
/// |r_i - r_j| inside the support, sorted by index, each with its minimum-image vector
/// r_ij = r_i - r_j. A row longer than the capacity is an overflow, as on the GPU.
#[derive(Clone, Debug)]
pub struct NeighbourLists {
    pub capacity: usize,
    /// Row i's pairs are `start[i]..start[i + 1]` of `index` and `rij`.
    start: Vec<usize>,
    index: Vec<u32>,
    rij: Vec<DVec2>,
    /// The kernel's values on every pair, computed on first use.
    kernel_terms: OnceLock<KernelTerms>,
}

/// A kernel's values on every pair of the lists, in the lists' order: each is computed once
/// a step for every sum that reads it, by the same function the operators call.
#[derive(Clone, Debug)]
pub struct KernelTerms {
    kernel: Kernel,
    /// [`operators::grad_w`] of r_ij.
    pub grad_w: Vec<DVec2>,
    /// [`operators::laplacian_weight`] of |r_ij|.
    pub laplacian_weight: Vec<f64>,
}

/// Rows per work item of the search; the items' rows are joined in order, so the lists do
/// not depend on the thread count.
const ROWS: usize = 1024;

/// Pairs per work item of the kernel terms.
const PAIRS: usize = 16384;

/// A particle had more neighbours than the lists hold.
#[derive(Clone, Debug, PartialEq)]
pub struct NeighbourOverflow {
    pub particle: usize,
    pub found: usize,
    pub capacity: usize,
}

impl std::fmt::Display for NeighbourOverflow {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "particle {} has {} neighbours, more than the capacity {} (particles are clustering)",
            self.particle, self.found, self.capacity
        )
    }
}

impl NeighbourLists {
    /// Neighbour capacity for a support of `support / dx` spacings: twice the lattice count.
    pub fn capacity_for(support_over_dx: f64) -> usize {
        (2.0 * std::f64::consts::PI * support_over_dx * support_over_dx).ceil() as usize + 16
    }

    pub fn build(
        domain: &Domain,
        support: f64,
        positions: &[DVec2],
        capacity: usize,
    ) -> Result<NeighbourLists, NeighbourOverflow> {
        let grid = CellGrid::build(domain, support, positions);
        let n = positions.len();
        let chunks: Vec<RowChunk> = (0..n.div_ceil(ROWS))
            .into_par_iter()
            .map(|c| {
                let rows = c * ROWS..((c + 1) * ROWS).min(n);
                let mut chunk = RowChunk {
                    len: Vec::with_capacity(rows.len()),
                    index: Vec::with_capacity(rows.len() * capacity / 2),
                    rij: Vec::with_capacity(rows.len() * capacity / 2),
                    overflow: None,
                };
                let mut row: Vec<(u32, DVec2)> = Vec::with_capacity(capacity);
                for i in rows {
                    let p = positions[i];
                    row.clear();
                    grid.for_each_candidate(p, |j| {
                        let d = domain.min_image(p - positions[j as usize]);
                        if j as usize != i && within(d, support) {
                            row.push((j, d));
                        }
                    });
                    if row.len() > capacity && chunk.overflow.is_none() {
                        chunk.overflow = Some(NeighbourOverflow {
                            particle: i,
                            found: row.len(),
                            capacity,
                        });
                    }
                    row.sort_unstable_by_key(|&(j, _)| j);
                    chunk.len.push(row.len());
                    chunk.index.extend(row.iter().map(|&(j, _)| j));
                    chunk.rij.extend(row.iter().map(|&(_, d)| d));
                }
                chunk
            })
            .collect();
        if let Some(o) = chunks.iter().find_map(|c| c.overflow.clone()) {
            return Err(o);
        }
        let mut start = Vec::with_capacity(n + 1);
        start.push(0);
        for l in chunks.iter().flat_map(|c| &c.len) {
            start.push(start.last().unwrap() + l);
        }
        Ok(NeighbourLists {
            capacity,
            index: join(chunks.iter().map(|c| &c.index[..]), 0),
            rij: join(chunks.iter().map(|c| &c.rij[..]), DVec2::ZERO),
            start,
            kernel_terms: OnceLock::new(),
        })
    }

    /// Particles the lists have rows for.
    pub fn len(&self) -> usize {
        self.start.len() - 1
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Row i's pairs, as a range of the lists' arrays (`rij`, the kernel terms).
    #[inline]
    pub fn pairs(&self, i: usize) -> std::ops::Range<usize> {
        self.start[i]..self.start[i + 1]
    }

    #[inline]
    pub fn of(&self, i: usize) -> &[u32] {
        &self.index[self.pairs(i)]
    }

    /// r_ij of every pair, row after row.
    pub fn rij(&self) -> &[DVec2] {
        &self.rij
    }

    /// The kernel's values on every pair (computed on the first call). The lists serve
    /// one kernel: asking with another is a bug.
    pub fn kernel_terms(&self, kernel: &Kernel) -> &KernelTerms {
        let terms = self.kernel_terms.get_or_init(|| {
            let grad_w = self
                .rij
                .par_iter()
                .with_min_len(PAIRS)
                .map(|r| operators::grad_w(kernel, *r))
                .collect();
            let laplacian_weight = self
                .rij
                .par_iter()
                .with_min_len(PAIRS)
                .map(|r| operators::laplacian_weight(kernel, r.length()))
                .collect();
            KernelTerms {
                kernel: *kernel,
                grad_w,
                laplacian_weight,
            }
        });
        assert_eq!(
            terms.kernel, *kernel,
            "neighbour lists asked for the terms of a second kernel"
        );
        terms
    }
}

/// One work item's rows: their lengths, pairs, and the first overflow among them.
struct RowChunk {
    len: Vec<usize>,
    index: Vec<u32>,
    rij: Vec<DVec2>,
    overflow: Option<NeighbourOverflow>,
}

/// The parts one after the other, copied in parallel.
fn join<'a, T: Copy + Send + Sync + 'a>(
    parts: impl Iterator<Item = &'a [T]>,
    fill: T,
) -> Vec<T> {
    let parts: Vec<&[T]> = parts.collect();
    let mut out = vec![fill; parts.iter().map(|p| p.len()).sum()];
    let mut rest = &mut out[..];
    let mut slices = Vec::with_capacity(parts.len());
    for part in &parts {
        let (slice, tail) = rest.split_at_mut(part.len());
        slices.push(slice);
        rest = tail;
    }
    slices
        .into_par_iter()
        .zip(parts)
        .for_each(|(slice, part)| slice.copy_from_slice(part));
    out
}
