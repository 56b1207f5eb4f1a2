//! The GPU `viscous` pass gives the predictor of its CPU twin on the same disordered input
//! (a cavity after 20 CPU steps, ghosts included) to f32 accuracy.

mod common;

use tangent::cpu::CpuSolver;
use tangent::cpu::stages::{Neighbourhood, viscous};
use tangent::gpu::passes::Viscous;
use tangent::gpu::state::{GpuState, Scales};

#[test]
fn viscous_pass_matches_its_twin() {
    let Some(ctx) = common::gpu("viscous_pass_matches_its_twin") else {
        return;
    };
    let mut solver = CpuSolver::new(common::cavity(&[
        "resolution.particles=31",
        "fluid.body_force=[1e-6, -2e-6]",
    ]));
    for _ in 0..20 {
        solver.step().unwrap();
    }
    let (nl, gl) = solver.neighbourhood().unwrap();
    let s = &solver.scene;
    let nb = Neighbourhood::of(&solver, &nl, &gl);
    let dt = solver.next_dt();
    let cpu = viscous(&nb, s.nu(), s.body_force, dt);

    let state = GpuState::upload(&ctx, s, &solver.particles, &nl, &gl, dt).unwrap();
    let pass = Viscous::new(&ctx, s.kernel.kind, state.capacity);
    let bind = pass.bind(&ctx, &state);
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    pass.record(&mut encoder, &bind, state.n_total);
    ctx.queue.submit([encoder.finish()]);
    let gpu = state
        .read_velocity(&ctx, &state.v_star, Scales::of(s))
        .unwrap();

    // Compare the increments dt (nu lap v + F), which is what the pass computes.
    let v = &solver.particles.velocity;
    let largest = cpu
        .iter()
        .zip(v)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    assert!(largest > 0.0);
    let mut worst = 0.0f64;
    for i in 0..cpu.len() {
        let d = ((gpu[i] - v[i]) - (cpu[i] - v[i])).length() / largest;
        worst = worst.max(d);
    }
    eprintln!("viscous: worst increment difference {worst:.2e} of the largest increment");
    assert!(worst < 1e-3, "{worst}");
    for i in solver.particles.n_fluid..cpu.len() {
        assert!(
            (gpu[i] - v[i]).length() < 1e-6 * s.speed_scale,
            "wall particle {i} changed"
        );
    }
}
