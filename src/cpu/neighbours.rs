//! Cell-list neighbour search: a counting sort of particles by cell, then a 3 x 3 cell
//! scan per particle. Periodic axes wrap the cell index and use minimum-image vectors.

use crate::sph::domain::Domain;
use crate::sph::kernel::Kernel;
use crate::sph::mbt::within;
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
        Self::with_layout(Self::layout(domain, radius), domain.periodic, positions)
    }

    /// Bins `positions` into the cells of a given layout (lower corner, side, cells per
    /// axis), wrapping along the `periodic` axes.
    pub fn with_layout(
        (origin, cell, dims): (DVec2, f64, [usize; 2]),
        periodic: [bool; 2],
        positions: &[DVec2],
    ) -> CellGrid {
        let mut grid = CellGrid {
            origin,
            cell,
            dims,
            periodic,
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

/// Neighbour lists: row i holds the particles j != i with |r_i - r_j| inside the support,
/// sorted by index, each with its minimum-image vector r_ij = r_i - r_j. A row longer than
/// the capacity is an overflow, as on the GPU. The rows are kept in blocks of `ROWS`, each
/// built by one work item; `rebuild` refills them in place, so that a step allocates no
/// memory in proportion to the pairs.
#[derive(Clone, Debug)]
pub struct NeighbourLists {
    pub capacity: usize,
    rows: usize,
    blocks: Vec<Block>,
    /// The kernel whose terms the blocks hold, once they hold them.
    kernel: OnceLock<Kernel>,
    /// Set once every block holds its terms.
    terms_ready: OnceLock<()>,
}

/// `ROWS` consecutive rows (fewer in the last block).
#[derive(Clone, Debug, Default)]
struct Block {
    /// Row r of the block is `start[r]..start[r + 1]` of `index`, `rij` and the terms.
    start: Vec<u32>,
    index: Vec<u32>,
    rij: Vec<DVec2>,
    terms: OnceLock<PairTerms>,
}

/// A kernel's values on a block's pairs, by the functions the operators call.
#[derive(Clone, Debug, Default)]
struct PairTerms {
    grad_w: Vec<DVec2>,
    laplacian_weight: Vec<f64>,
}

impl PairTerms {
    fn fill(&mut self, kernel: &Kernel, rij: &[DVec2]) {
        let mut terms = (
            std::mem::take(&mut self.grad_w),
            std::mem::take(&mut self.laplacian_weight),
        );
        terms.0.clear();
        terms.1.clear();
        terms.extend(rij.iter().map(|r| pair_terms(kernel, *r)));
        (self.grad_w, self.laplacian_weight) = terms;
    }
}

/// [`crate::sph::operators::grad_w`] of r_ij and [`crate::sph::operators::laplacian_weight`] of |r_ij|, with W'
/// evaluated once for both: the same operations as theirs, so the same bits (the test
/// below holds them to it).
#[inline]
fn pair_terms(kernel: &Kernel, rij: DVec2) -> (DVec2, f64) {
    let r = rij.length();
    let dw = kernel.dw(r);
    let grad_w = if r <= 0.0 {
        DVec2::ZERO
    } else {
        rij * (dw / r)
    };
    let eta = kernel.softening * kernel.h;
    (grad_w, 2.0 * dw * r / (r * r + eta * eta))
}

/// A kernel's values on every pair of the lists, computed once a step for every sum that
/// reads them.
#[derive(Clone, Copy, Debug)]
pub struct KernelTerms<'a> {
    lists: &'a NeighbourLists,
}

impl<'a> KernelTerms<'a> {
    /// [`crate::sph::operators::grad_w`] of row i's r_ij.
    #[inline]
    pub fn grad_w(&self, i: usize) -> &'a [DVec2] {
        let (block, pairs) = self.lists.locate(i);
        &Self::terms(block).grad_w[pairs]
    }

    /// [`crate::sph::operators::laplacian_weight`] of row i's |r_ij|.
    #[inline]
    pub fn laplacian_weight(&self, i: usize) -> &'a [f64] {
        let (block, pairs) = self.lists.locate(i);
        &Self::terms(block).laplacian_weight[pairs]
    }

    #[inline]
    fn terms(block: &Block) -> &PairTerms {
        block
            .terms
            .get()
            .expect("KernelTerms exist once every block holds its terms")
    }
}

/// Rows per block: each block is one work item of the search and of the kernel terms.
const ROWS: usize = 1024;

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

    /// Lists of no particles, of rows up to `capacity` long, for `rebuild` to fill.
    pub fn new(capacity: usize) -> NeighbourLists {
        NeighbourLists {
            capacity,
            rows: 0,
            blocks: Vec::new(),
            kernel: OnceLock::new(),
            terms_ready: OnceLock::new(),
        }
    }

    pub fn build(
        domain: &Domain,
        support: f64,
        positions: &[DVec2],
        capacity: usize,
    ) -> Result<NeighbourLists, NeighbourOverflow> {
        let mut lists = NeighbourLists::new(capacity);
        lists.rebuild(domain, support, positions, None)?;
        Ok(lists)
    }

    /// The lists of `positions`, in place of these and in their memory; with `kernel`, its
    /// terms too, each block's computed while its pairs are in cache.
    pub fn rebuild(
        &mut self,
        domain: &Domain,
        support: f64,
        positions: &[DVec2],
        kernel: Option<&Kernel>,
    ) -> Result<(), NeighbourOverflow> {
        let grid = CellGrid::build(domain, support, positions);
        let n = positions.len();
        let capacity = self.capacity;
        self.rows = n;
        self.blocks.resize_with(n.div_ceil(ROWS), Block::default);
        self.kernel = OnceLock::new();
        self.terms_ready = OnceLock::new();
        let overflow = self
            .blocks
            .par_iter_mut()
            .enumerate()
            .filter_map(|(b, block)| {
                let mut terms = block.terms.take().unwrap_or_default();
                block.start.clear();
                block.index.clear();
                block.rij.clear();
                block.start.push(0);
                let mut overflow = None;
                let mut row: Vec<u32> = Vec::with_capacity(capacity);
                // The candidates of the last cell, gathered once for the run of particles
                // in it (neighbours in the index order share cells).
                let mut cell = usize::MAX;
                let mut candidates: Vec<(u32, DVec2)> = Vec::with_capacity(4 * capacity);
                for i in b * ROWS..((b + 1) * ROWS).min(n) {
                    let p = positions[i];
                    if grid.key(p) != cell {
                        cell = grid.key(p);
                        candidates.clear();
                        grid.for_each_candidate(p, |j| candidates.push((j, positions[j as usize])));
                    }
                    row.clear();
                    for &(j, q) in &candidates {
                        if within(domain.min_image(p - q), support) && j as usize != i {
                            row.push(j);
                        }
                    }
                    if row.len() > capacity && overflow.is_none() {
                        overflow = Some(NeighbourOverflow {
                            particle: i,
                            found: row.len(),
                            capacity,
                        });
                    }
                    row.sort_unstable();
                    block.index.extend_from_slice(&row);
                    block.rij.extend(
                        row.iter()
                            .map(|&j| domain.min_image(p - positions[j as usize])),
                    );
                    block.start.push(block.index.len() as u32);
                }
                if let Some(k) = kernel {
                    terms.fill(k, &block.rij);
                    block.terms.get_or_init(|| terms);
                }
                overflow
            })
            .min_by_key(|o| o.particle);
        if let Some(k) = kernel {
            self.kernel.get_or_init(|| *k);
            self.terms_ready.get_or_init(|| ());
        }
        match overflow {
            Some(o) => Err(o),
            None => Ok(()),
        }
    }

    /// Particles the lists have rows for.
    pub fn len(&self) -> usize {
        self.rows
    }

    pub fn is_empty(&self) -> bool {
        self.rows == 0
    }

    /// Row i's block and the range of its pairs there.
    #[inline]
    fn locate(&self, i: usize) -> (&Block, std::ops::Range<usize>) {
        let block = &self.blocks[i / ROWS];
        let r = i % ROWS;
        (block, block.start[r] as usize..block.start[r + 1] as usize)
    }

    #[inline]
    pub fn of(&self, i: usize) -> &[u32] {
        let (block, pairs) = self.locate(i);
        &block.index[pairs]
    }

    /// r_ij of row i's pairs.
    #[inline]
    pub fn rij_of(&self, i: usize) -> &[DVec2] {
        let (block, pairs) = self.locate(i);
        &block.rij[pairs]
    }

    /// The kernel's values on every pair (computed on the first call, unless `rebuild`
    /// computed them). The lists serve one kernel: asking with another is a bug.
    pub fn kernel_terms(&self, kernel: &Kernel) -> KernelTerms<'_> {
        let own = self.kernel.get_or_init(|| *kernel);
        assert_eq!(
            own, kernel,
            "neighbour lists asked for the terms of a second kernel"
        );
        self.terms_ready.get_or_init(|| {
            self.blocks.par_iter().for_each(|block| {
                block.terms.get_or_init(|| {
                    let mut terms = PairTerms::default();
                    terms.fill(kernel, &block.rij);
                    terms
                });
            })
        });
        KernelTerms { lists: self }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::kernel::KernelKind;

    fn bits(v: DVec2) -> [u64; 2] {
        [v.x.to_bits(), v.y.to_bits()]
    }

    #[test]
    fn pair_terms_are_the_operators_values() {
        for kind in KernelKind::ALL {
            for softening in [0.0, 0.01, 0.1] {
                let k = Kernel::new(kind, 0.013).with_softening(softening);
                let s = k.support();
                for r in [
                    DVec2::ZERO,
                    DVec2::new(0.0, -0.3 * s),
                    DVec2::new(1e-9, 2e-9),
                    DVec2::new(0.21 * s, -0.37 * s),
                    DVec2::new(-0.5 * s, 0.5 * s),
                    DVec2::new(0.999 * s, 0.0),
                    DVec2::new(s, 0.0),
                    DVec2::new(-1.3 * s, 0.2 * s),
                ] {
                    let (g, w) = pair_terms(&k, r);
                    assert_eq!(bits(g), bits(crate::sph::operators::grad_w(&k, r)));
                    assert_eq!(
                        w.to_bits(),
                        crate::sph::operators::laplacian_weight(&k, r.length()).to_bits()
                    );
                }
            }
        }
    }

    /// `n` points in the domain from a 64-bit LCG.
    fn points(n: usize, domain: &Domain, seed: u64) -> Vec<DVec2> {
        let mut state = seed;
        let mut uniform = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| domain.min + DVec2::new(uniform(), uniform()) * domain.size())
            .collect()
    }

    #[test]
    fn lists_rebuilt_in_place_equal_fresh_ones() {
        let domain = Domain {
            min: DVec2::new(-0.3, 0.1),
            max: DVec2::new(0.7, 0.6),
            periodic: [true, false],
        };
        let kernel = Kernel::new(KernelKind::QuinticSpline, 0.01);
        let support = kernel.support();
        let mut lists = NeighbourLists::build(&domain, support, &points(3000, &domain, 1), 128)
            .expect("capacity");
        lists.kernel_terms(&kernel);
        // More rows than blocks held, then fewer, with and without the terms.
        for (n, seed, with_terms) in [(5000, 2, true), (1200, 3, false), (2600, 4, true)] {
            let p = points(n, &domain, seed);
            lists
                .rebuild(&domain, support, &p, with_terms.then_some(&kernel))
                .expect("capacity");
            let fresh = NeighbourLists::build(&domain, support, &p, 128).expect("capacity");
            let (a, b) = (lists.kernel_terms(&kernel), fresh.kernel_terms(&kernel));
            assert_eq!(lists.len(), n);
            for i in 0..n {
                assert_eq!(lists.of(i), fresh.of(i), "row {i}");
                let rows = [
                    (lists.rij_of(i), fresh.rij_of(i)),
                    (a.grad_w(i), b.grad_w(i)),
                ];
                for (x, y) in rows {
                    assert!(
                        x.iter().zip(y).all(|(x, y)| bits(*x) == bits(*y)),
                        "row {i}"
                    );
                }
                let (x, y) = (a.laplacian_weight(i), b.laplacian_weight(i));
                assert!(x.iter().zip(y).all(|(x, y)| x.to_bits() == y.to_bits()));
            }
        }
    }

    #[test]
    #[should_panic(expected = "a second kernel")]
    fn lists_serve_one_kernel() {
        let domain = Domain {
            min: DVec2::ZERO,
            max: DVec2::ONE,
            periodic: [false; 2],
        };
        let lists = NeighbourLists::build(&domain, 0.1, &points(50, &domain, 5), 64).unwrap();
        lists.kernel_terms(&Kernel::new(KernelKind::QuinticSpline, 0.033));
        lists.kernel_terms(&Kernel::new(KernelKind::CubicSpline, 0.05));
    }
}
