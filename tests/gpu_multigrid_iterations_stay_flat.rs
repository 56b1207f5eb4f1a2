//! The device's multigrid-preconditioned CG needs about as many iterations at any
//! resolution, as its f64 twin does: at most 25 to a relative residual of 1e-5 on cavities
//! of 41, 121 and 316 particles across (100 k unknowns, five coarse levels), where f32 loses the
//! smooth modes unless the rows are applied as couplings times differences.

mod common;

use tangent::cpu::stages::{Neighbourhood, divergence, viscous};
use tangent::gpu::passes::{Multigrid, Pcg, PcgLimits, PpeAssemble};
use tangent::gpu::state::{GpuState, Scales};

#[test]
fn device_iterations_do_not_grow_with_the_resolution() {
    let Some(ctx) = common::gpu("device_iterations_do_not_grow_with_the_resolution") else {
        return;
    };
    let mut counts = Vec::new();
    for across in [41u32, 121, 316] {
        let solver = common::cavity_after(2, &[&format!("resolution.particles={across}")]);
        let (nl, gl) = solver.neighbourhood().unwrap();
        let s = &solver.scene;
        let nb = Neighbourhood::of(&solver, &nl, &gl);
        let dt = solver.next_dt();
        let div = divergence(&nb, &viscous(&nb, s.nu(), s.body_force, dt));
        let scales = Scales::of(s);
        let state = GpuState::upload(&ctx, s, &solver.particles, &nl, &gl, dt).unwrap();
        state.write_scalar(&ctx, &state.divergence, &div, scales.speed / scales.length);
        // A cold start: the solve from zero, not from the last step's pressure.
        state.write_scalar(&ctx, &state.pressure, &vec![0.0; div.len()], 1.0);
        let assembly = PpeAssemble::new(&ctx, s.kernel.kind);
        let bind = assembly.bind(&ctx, &state);
        let pcg = Pcg::new(&ctx);
        let bufs = pcg.buffers(&ctx, state.n_total).unwrap();
        let pcg_bind = pcg.bind(&ctx, &state, &bufs);
        let mg = Multigrid::new(&ctx, s, &state, &bufs).unwrap();
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        assembly.record(&mut encoder, &bind, &state);
        mg.record_levels(&mut encoder);
        ctx.queue.submit([encoder.finish()]);
        let limits = PcgLimits {
            tolerance: 1e-5,
            max_iterations: 200,
            check_every: 1,
        };
        let report = pcg
            .solve(&ctx, &state, &bufs, &pcg_bind, limits, Some(&mg))
            .unwrap();
        assert!(report.converged, "{across}: {report:?}");
        println!(
            "{across} x {across}: {} unknowns, {} levels, {} iterations",
            div.len(),
            mg.read_levels(&ctx).unwrap().len(),
            report.iterations
        );
        counts.push(report.iterations);
    }
    assert!(counts.iter().all(|&c| c <= 25), "iterations {counts:?}");
}
