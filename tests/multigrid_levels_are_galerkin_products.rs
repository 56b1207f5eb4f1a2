//! Each multigrid level's cells partition the unknowns of the level above (level 1 bins
//! the particles, each later level groups 2 x 2 cells), a cell is left out only where
//! nothing couples it, and each level's stencil operator is symmetric to round-off and
//! equals P^T A P computed densely, on a closed cavity and on a doubly periodic box.

mod common;

use tangent::Scene;
use tangent::cpu::CpuSolver;
use tangent::cpu::multigrid::{
    AggregateGrid, COARSEST_ROWS, Level, Multigrid, STENCIL, children, offset, parent,
};
use tangent::cpu::ppe::Csr;

type Dense = Vec<Vec<f64>>;

fn dense_csr(a: &Csr) -> Dense {
    let n = a.n();
    (0..n)
        .map(|i| {
            let mut row = vec![0.0; n];
            for (j, v) in a.row_entries(i) {
                row[j as usize] = v;
            }
            row
        })
        .collect()
}

fn dense_level(level: &Level, periodic: [bool; 2]) -> Dense {
    let n = level.cells();
    let mut d = vec![vec![0.0; n]; n];
    for (c, row) in d.iter_mut().enumerate() {
        for k in 0..STENCIL {
            if let Some(t) = level.neighbour(c, offset(k), periodic) {
                row[t] += level.stencil[c * STENCIL + k];
            }
        }
    }
    d
}

/// P^T A P for the piecewise-constant P of `owner` (the coarse row of each fine unknown,
/// or none).
fn galerkin(a: &Dense, owner: &[Option<usize>], m: usize) -> Dense {
    let mut out = vec![vec![0.0; m]; m];
    for (i, row) in a.iter().enumerate() {
        let Some(g) = owner[i] else { continue };
        for (j, &v) in row.iter().enumerate() {
            if let Some(h) = owner[j] {
                out[g][h] += v;
            }
        }
    }
    out
}

fn compare(name: &str, l: usize, got: &Dense, want: &Dense) {
    let largest = want.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(largest > 0.0, "{name}, level {l}: an operator");
    for (g, row) in got.iter().enumerate() {
        for (h, &v) in row.iter().enumerate() {
            assert!(
                (v - want[g][h]).abs() <= 1e-12 * largest,
                "{name}, level {l}: A_c[{g}][{h}] = {v} but P^T A P gives {}",
                want[g][h]
            );
            assert!(
                (v - got[h][g]).abs() <= 1e-12 * largest,
                "{name}, level {l}: A_c[{g}][{h}] = {v} but A_c[{h}][{g}] = {}",
                got[h][g]
            );
        }
    }
}

fn check(name: &str, solver: &CpuSolver) {
    let sys = common::pressure_system(solver);
    let grid = AggregateGrid::for_scene(&solver.scene);
    let periodic = grid.periodic();
    let mg = Multigrid::new(&sys.matrix, &solver.particles.position, &grid).unwrap();
    let cells: Vec<usize> = mg.levels().iter().map(|l| l.cells()).collect();
    println!("{name}: {} unknowns, level cells {cells:?}", sys.rhs.len());
    assert!(cells.len() >= 2, "{name}: at least two coarse levels");
    assert!(mg.coarsest_rows() <= COARSEST_ROWS);
    // Level 1: each particle in the cell it names, each cell's members in order.
    let first = &mg.levels()[0];
    let mut seen = vec![0usize; sys.rhs.len()];
    for c in 0..first.cells() {
        let members = mg.members(c);
        assert!(members.windows(2).all(|w| w[0] < w[1]), "{name}: cell {c}");
        for &i in members {
            assert_eq!(mg.cell_of()[i as usize] as usize, c);
            seen[i as usize] += 1;
        }
        // Left out only where nothing couples it: an empty cell, or no coupling out.
        if !first.kept(c) {
            for &i in members {
                for (j, v) in sys.matrix.row_entries(i as usize) {
                    let t = mg.cell_of()[j as usize] as usize;
                    assert!(
                        t == c || v == 0.0,
                        "{name}: left-out cell {c} couples to cell {t}"
                    );
                }
            }
        }
    }
    assert!(seen.iter().all(|&s| s == 1), "{name}: a partition");
    let owner: Vec<Option<usize>> = mg
        .cell_of()
        .iter()
        .map(|&c| first.kept(c as usize).then_some(c as usize))
        .collect();
    let want = galerkin(&dense_csr(&sys.matrix), &owner, first.cells());
    compare(name, 1, &dense_level(first, periodic), &want);
    for (l, pair) in mg.levels().windows(2).enumerate() {
        let (fine, coarse) = (&pair[0], &pair[1]);
        for g in 0..coarse.cells() {
            for c in children(g, coarse.dims, fine.dims) {
                assert_eq!(parent(c, fine.dims, coarse.dims), g);
            }
        }
        let owner: Vec<Option<usize>> = (0..fine.cells())
            .map(|c| fine.kept(c).then(|| parent(c, fine.dims, coarse.dims)))
            .collect();
        let want = galerkin(&dense_level(fine, periodic), &owner, coarse.cells());
        compare(name, l + 2, &dense_level(coarse, periodic), &want);
    }
}

#[test]
fn levels_are_partitions_and_galerkin_products() {
    check(
        "cavity",
        &common::cavity_after(3, &["resolution.particles=41"]),
    );
    let case = common::repo().join("cases/taylor-green.toml");
    let scene = Scene::load(&case, &["output.vtk=false".to_string()]).unwrap();
    check("taylor-green", &CpuSolver::new(scene));
}
