//! The preconditioned CG solves the pressure Poisson system to the same answer as faer's
//! sparse Cholesky (1e-8 relative), from a cold and from a warm start, with either
//! preconditioner; the two-level one changes the iterations, not the flow.

mod common;

use tangent::cpu::CpuSolver;
use tangent::cpu::ppe::{
    AGGREGATE_SPACINGS, CoarseCorrection, assemble, cholesky_solve, pcg, pcg_with,
};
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
    assert!(exact.iter().any(|x| *x != 0.0));
    let coarse = CoarseCorrection::new(
        &sys.matrix,
        &solver.particles.position,
        AGGREGATE_SPACINGS * s.dx,
    )
    .expect("the cavity's coarse system factorises");
    // 2 x 2 aggregates: about a quarter of the unknowns (fewer where walls thin them).
    let ratio = sys.rhs.len() as f64 / coarse.rows() as f64;
    assert!((3.0..6.0).contains(&ratio), "fine / coarse {ratio}");
    let mut iterations = Vec::new();
    for (with, name) in [(None, "jacobi"), (Some(&coarse), "two-level")] {
        for (start, label) in [
            (vec![0.0; exact.len()], "cold"),
            (solver.particles.pressure.clone(), "warm"),
        ] {
            let mut x = start;
            let report = pcg_with(&sys.matrix, &sys.rhs, &mut x, with, 1e-12, 10_000);
            assert!(report.converged, "{name}, {label}: {report:?}");
            let err = common::relative_difference(&x, &exact);
            assert!(
                err < 1e-8,
                "{name}, {label} start: relative difference {err:e} after {} iterations",
                report.iterations
            );
            iterations.push((name, label, report.iterations));
        }
    }
    println!("iterations to 1e-12: {iterations:?}");
    // The coarse solve removes the smooth error that Jacobi takes ~N iterations for.
    assert!(
        iterations[2].2 * 2 < iterations[0].2,
        "two-level barely helps: {iterations:?}"
    );
    let mut plain = vec![0.0; exact.len()];
    let mut jacobi = plain.clone();
    pcg(&sys.matrix, &sys.rhs, &mut plain, 1e-12, 10_000);
    pcg_with(&sys.matrix, &sys.rhs, &mut jacobi, None, 1e-12, 10_000);
    assert_eq!(plain, jacobi, "pcg is pcg_with without a coarse level");
}

#[test]
fn two_level_preconditioner_changes_iterations_not_the_flow() {
    let run = |preconditioner: &str| {
        let mut solver = tangent::cpu::CpuSolver::new(common::cavity(&[
            "resolution.particles=41",
            &format!("solver.preconditioner=\"{preconditioner}\""),
        ]));
        let mut iterations = 0;
        for _ in 0..20 {
            iterations += solver.step().expect("a cavity step").pcg.iterations;
        }
        (solver.particles, iterations)
    };
    let (jacobi, jacobi_iterations) = run("jacobi");
    let (two_level, two_level_iterations) = run("two-level");
    let top = jacobi
        .velocity
        .iter()
        .map(|v| v.length())
        .fold(0.0, f64::max);
    let worst = jacobi
        .velocity
        .iter()
        .zip(&two_level.velocity)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    println!(
        "PCG iterations over 20 steps: jacobi {jacobi_iterations}, two-level {two_level_iterations}; \
         largest velocity difference {:.2e} of the top speed",
        worst / top
    );
    // Both solve to the case's 1e-6 residual, so the flows agree to about that.
    assert!(
        worst < 1e-5 * top,
        "velocities differ by {worst:e} (top speed {top:e})"
    );
    assert!(two_level_iterations * 2 < jacobi_iterations);
}

#[test]
fn the_gpu_refuses_the_cpu_only_preconditioner() {
    {
        let preconditioner = "two-level";
        let scene = common::cavity(&[
            "resolution.particles=21",
            &format!("solver.preconditioner=\"{preconditioner}\""),
        ]);
        let err = tangent::run::make_backend(
            scene.clone(),
            tangent::run::BackendChoice::Gpu,
            None,
            None,
            &|_| {},
        )
        .err()
        .expect("the GPU backend refuses it");
        let message = err.to_string();
        assert!(
            message.contains("solver.preconditioner") && message.contains(preconditioner),
            "{message}"
        );
        // `auto` says why and runs on the CPU.
        let notes = std::cell::RefCell::new(Vec::new());
        let backend = tangent::run::make_backend(
            scene,
            tangent::run::BackendChoice::Auto,
            None,
            None,
            &|n| notes.borrow_mut().push(n.to_string()),
        )
        .expect("auto falls back to the CPU");
        assert_eq!(backend.name(), "cpu");
        assert!(
            notes.borrow()[0].contains("solver.preconditioner"),
            "{:?}",
            notes.borrow()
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
