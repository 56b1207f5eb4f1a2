//! Each multigrid level's aggregates partition the unknowns of the level above (leaving
//! out only aggregates without couplings), and its matrix is symmetric to round-off and
//! equals P^T A P computed densely, on a closed cavity and on a doubly periodic box.

mod common;

use tangent::Scene;
use tangent::cpu::CpuSolver;
use tangent::cpu::multigrid::{COARSEST_ROWS, Multigrid};
use tangent::cpu::ppe::{AGGREGATE_SPACINGS, Csr};

fn dense(a: &Csr) -> Vec<Vec<f64>> {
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

fn check(name: &str, solver: &CpuSolver) {
    let sys = common::pressure_system(solver);
    let mg = Multigrid::new(
        &sys.matrix,
        &solver.particles.position,
        AGGREGATE_SPACINGS * solver.scene.dx,
    )
    .unwrap();
    let rows: Vec<usize> = mg.levels().iter().map(|l| l.rows()).collect();
    println!("{name}: {} unknowns, levels {rows:?}", sys.rhs.len());
    assert!(rows.len() >= 2, "{name}: at least two coarse levels");
    assert!(mg.coarsest_rows() <= COARSEST_ROWS);
    let mut fine = &sys.matrix;
    for (l, level) in mg.levels().iter().enumerate() {
        let n = fine.n();
        let m = level.rows();
        assert_eq!(level.aggregate_of.len(), n);
        // A partition: every unknown in exactly the aggregate it names, none empty.
        let mut seen = vec![0usize; n];
        for g in 0..m {
            let members = level.members(g);
            assert!(
                !members.is_empty(),
                "{name}, level {l}: aggregate {g} empty"
            );
            for &i in members {
                assert_eq!(level.aggregate_of[i as usize], g as u32);
                seen[i as usize] += 1;
            }
        }
        for (i, &count) in seen.iter().enumerate() {
            let kept = level.aggregate_of[i] != u32::MAX;
            assert_eq!(count, kept as usize, "{name}, level {l}: unknown {i}");
            if !kept {
                // Left out: no coupling to any kept unknown.
                for (j, v) in fine.row_entries(i) {
                    assert!(
                        level.aggregate_of[j as usize] == u32::MAX || v == 0.0,
                        "{name}, level {l}: left-out {i} couples to {j}"
                    );
                }
            }
        }
        let asymmetry = level.matrix.asymmetry();
        assert!(
            asymmetry < 1e-14,
            "{name}, level {l}: asymmetry {asymmetry:e}"
        );
        // P^T (A P), with dense A and P.
        let a = dense(fine);
        let p: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                let mut row = vec![0.0; m];
                if level.aggregate_of[i] != u32::MAX {
                    row[level.aggregate_of[i] as usize] = 1.0;
                }
                row
            })
            .collect();
        let ap: Vec<Vec<f64>> = a
            .iter()
            .map(|row| {
                let mut out = vec![0.0; m];
                for (k, &v) in row.iter().enumerate().filter(|(_, v)| **v != 0.0) {
                    for (o, pk) in out.iter_mut().zip(&p[k]) {
                        *o += v * pk;
                    }
                }
                out
            })
            .collect();
        let coarse = dense(&level.matrix);
        let largest = coarse.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        for (g, row) in coarse.iter().enumerate() {
            for (h, &got) in row.iter().enumerate() {
                let want: f64 = p.iter().zip(&ap).map(|(pi, api)| pi[g] * api[h]).sum();
                assert!(
                    (got - want).abs() <= 1e-13 * largest,
                    "{name}, level {l}: A_c[{g}][{h}] = {got} but P^T A P gives {want}"
                );
            }
        }
        fine = &level.matrix;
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
