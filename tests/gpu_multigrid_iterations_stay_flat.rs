//! The device's multigrid-preconditioned CG needs about as many iterations at any
//! resolution, as its f64 twin does: at most 25 to a relative residual of 1e-5 on cavities
//! of 41, 121 and 316 particles across (100 k unknowns, five coarse levels), where f32 loses the
//! smooth modes unless the rows are applied as couplings times differences.

mod common;

use tangent::gpu::passes::PcgLimits;

#[test]
fn device_iterations_do_not_grow_with_the_resolution() {
    let Some(ctx) = common::gpu("device_iterations_do_not_grow_with_the_resolution") else {
        return;
    };
    let mut counts = Vec::new();
    for across in [41u32, 121, 316] {
        let solver = common::cavity_after(2, &[&format!("resolution.particles={across}")]);
        let d = common::device_system(&ctx, &solver, true);
        let limits = PcgLimits {
            tolerance: 1e-5,
            max_iterations: 200,
            check_every: 1,
        };
        let report = d
            .pcg
            .solve(
                &ctx,
                &d.state,
                &d.buffers,
                &d.bind,
                limits,
                Some(&d.multigrid),
            )
            .unwrap();
        assert!(report.converged, "{across}: {report:?}");
        println!(
            "{across} x {across}: {} unknowns, {} levels, {} iterations",
            solver.particles.len(),
            d.multigrid.read_levels(&ctx).unwrap().len(),
            report.iterations
        );
        counts.push(report.iterations);
    }
    assert!(counts.iter().all(|&c| c <= 25), "iterations {counts:?}");
}
