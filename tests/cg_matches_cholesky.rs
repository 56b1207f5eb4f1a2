//! Jacobi-preconditioned CG solves the pressure Poisson system to the same answer as
//! faer's sparse Cholesky (1e-8 relative), from a cold and from a warm start.

mod common;

use tangent::cpu::CpuSolver;
use tangent::cpu::ppe::{assemble, cholesky_solve, pcg};
use tangent::cpu::stages::{Neighbourhood, divergence, viscous};

#[test]
fn cg_equals_cholesky() {
    let solver = common::cavity_after(10, &["resolution.particles=31"]);
    let (nl, gl) = solver.neighbourhood().unwrap();
    let s = &solver.scene;
    let nb = Neighbourhood::of(&solver, &nl, &gl);
    let dt = solver.next_dt();
    let v_star = viscous(&nb, s.nu(), s.body_force, dt);
    let div = divergence(&nb, &v_star);
    let sys = assemble(&nb, &div, dt, s.density, s.body_force);
    let exact = cholesky_solve(&sys.matrix, &sys.rhs).unwrap();
    let norm = exact.iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!(norm > 0.0);
    for (start, label) in [
        (vec![0.0; exact.len()], "cold"),
        (solver.particles.pressure.clone(), "warm"),
    ] {
        let mut x = start;
        let report = pcg(&sys.matrix, &sys.rhs, &mut x, 1e-12, 10_000);
        assert!(report.converged, "{label}: {report:?}");
        let err = x
            .iter()
            .zip(&exact)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt()
            / norm;
        assert!(
            err < 1e-8,
            "{label} start: relative difference {err:e} after {} iterations",
            report.iterations
        );
    }
}

#[test]
fn unconverged_solve_is_reported() {
    let solver = CpuSolver::new(common::cavity(&["resolution.particles=31"]));
    let (nl, gl) = solver.neighbourhood().unwrap();
    let s = &solver.scene;
    let nb = Neighbourhood::of(&solver, &nl, &gl);
    let v_star = viscous(&nb, s.nu(), s.body_force, 1.0);
    let div = divergence(&nb, &v_star);
    let sys = assemble(&nb, &div, 1.0, s.density, s.body_force);
    let mut x = vec![0.0; sys.rhs.len()];
    let report = pcg(&sys.matrix, &sys.rhs, &mut x, 1e-12, 3);
    assert!(!report.converged && report.iterations == 3 && report.relative_residual > 1e-12);
}
