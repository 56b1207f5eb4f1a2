//! The multigrid-preconditioned CG solves the pressure system to the same answer as faer's
//! sparse Cholesky (1e-8 relative at a residual of 1e-12), on a closed cavity and on
//! periodic domains (Taylor-Green: both axes; Poiseuille: one), cold and warm started.

mod common;

use tangent::Scene;
use tangent::cpu::CpuSolver;
use tangent::cpu::multigrid::{AggregateGrid, Multigrid};
use tangent::cpu::ppe::{Preconditioning, cholesky_solve, pcg_preconditioned};

fn shipped(name: &str, steps: usize) -> CpuSolver {
    let case = common::repo().join(format!("cases/{name}.toml"));
    let scene = Scene::load(&case, &["output.vtk=false".to_string()]).expect("the case loads");
    let mut solver = CpuSolver::new(scene);
    for _ in 0..steps {
        solver.step().expect("a step");
    }
    solver
}

#[test]
fn multigrid_cg_equals_cholesky() {
    let cases = [
        (
            "cavity",
            common::cavity_after(10, &["resolution.particles=41"]),
        ),
        ("taylor-green", shipped("taylor-green", 3)),
        ("poiseuille", shipped("poiseuille", 3)),
    ];
    for (name, solver) in &cases {
        let sys = common::pressure_system(solver);
        let exact = cholesky_solve(&sys.matrix, &sys.rhs).unwrap();
        assert!(
            exact.iter().any(|x| *x != 0.0),
            "{name}: a non-trivial pressure"
        );
        let mg = Multigrid::new(
            &sys.matrix,
            &solver.particles.position,
            &AggregateGrid::for_scene(&solver.scene),
        )
        .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(!mg.levels().is_empty(), "{name}: some coarse level");
        for (start, label) in [
            (vec![0.0; exact.len()], "cold"),
            (solver.particles.pressure.clone(), "warm"),
        ] {
            let mut x = start;
            let report = pcg_preconditioned(
                &sys.matrix,
                &sys.rhs,
                &mut x,
                Preconditioning::Multigrid(&mg),
                1e-12,
                1000,
            );
            assert!(report.converged, "{name}, {label}: {report:?}");
            let err = common::relative_difference(&x, &exact);
            println!(
                "{name} ({} unknowns), {label}: {} iterations, relative difference {err:.1e}",
                exact.len(),
                report.iterations
            );
            assert!(err < 1e-8, "{name}, {label}: relative difference {err:e}");
        }
    }
}
