//! The multigrid-preconditioned CG needs about as many iterations at any resolution: at
//! most 25 to a relative residual of 1e-6 on cavities of 41, 81 and 121 particles across.

mod common;

use tangent::cpu::multigrid::{AggregateGrid, Multigrid};
use tangent::cpu::ppe::{Preconditioning, pcg_preconditioned};

#[test]
fn iterations_do_not_grow_with_the_resolution() {
    let mut counts = Vec::new();
    for across in [41u32, 81, 121] {
        let solver = common::cavity_after(3, &[&format!("resolution.particles={across}")]);
        let sys = common::pressure_system(&solver);
        let mg = Multigrid::new(
            &sys.matrix,
            &solver.particles.position,
            &AggregateGrid::for_scene(&solver.scene),
        )
        .expect("the cavity's levels");
        let levels: Vec<usize> = mg.levels().iter().map(|l| l.cells()).collect();
        let mut x = vec![0.0; sys.rhs.len()];
        let report = pcg_preconditioned(
            &sys.matrix,
            &sys.rhs,
            &mut x,
            Preconditioning::Multigrid(&mg),
            1e-6,
            1000,
        );
        assert!(report.converged, "{across}: {report:?}");
        println!(
            "{across} x {across}: {} unknowns, levels {levels:?}, {} iterations",
            sys.rhs.len(),
            report.iterations
        );
        counts.push(report.iterations);
    }
    assert!(counts.iter().all(|&c| c <= 25), "iterations {counts:?}");
}
