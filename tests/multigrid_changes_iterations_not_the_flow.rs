//! Twenty cavity steps with the multigrid preconditioner give the Jacobi run's velocities
//! (the criterion for making it the default: within 1e-7 U), in fewer iterations.

mod common;

#[test]
fn multigrid_changes_iterations_not_the_flow() {
    let run = |preconditioner: &str| {
        let mut solver = tangent::cpu::CpuSolver::new(common::cavity(&[
            "resolution.particles=41",
            &format!("solver.preconditioner=\"{preconditioner}\""),
        ]));
        let mut iterations = 0;
        for _ in 0..20 {
            let report = solver.step().expect("a cavity step");
            assert!(report.coarse_fallback.is_none(), "{report:?}");
            iterations += report.pcg.iterations;
        }
        (solver, iterations)
    };
    let (jacobi, jacobi_iterations) = run("jacobi");
    let (multigrid, multigrid_iterations) = run("multigrid");
    let u = jacobi.scene.speed_scale;
    let worst = jacobi
        .particles
        .velocity
        .iter()
        .zip(&multigrid.particles.velocity)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    println!(
        "PCG iterations over 20 steps: jacobi {jacobi_iterations}, multigrid {multigrid_iterations}; \
         largest velocity difference {:.2e} U",
        worst / u
    );
    assert!(worst < 1e-7 * u, "velocities differ by {:e} U", worst / u);
    assert!(multigrid_iterations * 4 < jacobi_iterations);
}
