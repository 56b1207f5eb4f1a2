//! Each further projection (`solver.projections`) takes out more of the divergence the
//! approximate projection leaves in a moving body's flow; one projection is the step as it
//! was; the GPU follows the CPU with two.

mod common;

use tangent::cpu::CpuSolver;
use tangent::cpu::ppe::{accumulate_divergence, assemble, pcg};
use tangent::cpu::stages::{Neighbourhood, divergence, projection, viscous};
use tangent::scene::Scene;

/// SPHERIC Test 6 at D = 10 dx, with `set` on top.
fn moving_square(set: &[&str]) -> Scene {
    let mut overrides = vec!["resolution.particles=51".to_string()];
    overrides.extend(set.iter().map(|s| s.to_string()));
    Scene::open(std::path::Path::new("moving-square-re100"), &overrides).unwrap()
}

/// The rms divergence over the fluid.
fn rms(div: &[f64], n_fluid: usize) -> f64 {
    (div[..n_fluid].iter().map(|d| d * d).sum::<f64>() / n_fluid as f64).sqrt()
}

#[test]
fn each_further_projection_leaves_less_divergence() {
    let mut solver = CpuSolver::new(moving_square(&["sph.density_relaxation=0"]));
    while solver.time < 0.5 {
        solver.step().unwrap();
    }
    let (nl, gl) = solver.neighbourhood().unwrap();
    let s = &solver.scene;
    let nb = Neighbourhood::of(&solver, &nl, &gl);
    let n = solver.particles.n_fluid;
    let dt = solver.next_dt();
    let v_star = viscous(&nb, s.nu(), s.body_force, dt);
    let mut div = divergence(&nb, &v_star);
    let mut sys = assemble(&nb, &div, dt, s.density, s.body_force);
    let mut pressure = solver.particles.pressure.clone();
    let mut left = vec![rms(&div, n)];
    for _ in 0..4 {
        assert!(pcg(&sys.matrix, &sys.rhs, &mut pressure, 1e-10, 10_000).converged);
        let v = projection(&nb, &v_star, &pressure, s.density, s.body_force, dt, false);
        div = divergence(&nb, &v);
        left.push(rms(&div, n));
        accumulate_divergence(&mut sys, &nb, &div, dt, s.density);
    }
    eprintln!("rms divergence of v*, then after 1 to 4 projections: {left:?}");
    // The Laplacian the solve inverts barely sees the high wavenumbers of the divergence
    // of the gradient (D G), so one projection takes out only part of the source and
    // each further one a few per cent more of what is left.
    assert!(left.windows(2).all(|w| w[1] < 0.98 * w[0]), "{left:?}");
}

#[test]
fn one_projection_is_the_step_as_it_was() {
    let mut plain = CpuSolver::new(moving_square(&[]));
    let mut one = CpuSolver::new(moving_square(&["solver.projections=1"]));
    let mut two = CpuSolver::new(moving_square(&["solver.projections=2"]));
    for _ in 0..5 {
        let (a, b, c) = (
            plain.step().unwrap(),
            one.step().unwrap(),
            two.step().unwrap(),
        );
        assert_eq!(a.pcg.iterations, b.pcg.iterations);
        assert!(c.pcg.iterations > a.pcg.iterations);
    }
    assert_eq!(plain.particles.velocity, one.particles.velocity);
    assert_eq!(plain.particles.pressure, one.particles.pressure);
    assert_ne!(plain.particles.velocity, two.particles.velocity);
}

#[test]
fn with_two_projections_the_gpu_follows_the_cpu() {
    if common::gpu("with_two_projections_the_gpu_follows_the_cpu").is_none() {
        return;
    }
    // Through the start's acceleration, where the square pushes the fluid hardest.
    let scene = moving_square(&["solver.projections=2"]);
    let (cpu, mut gpu, reports) = common::five_steps_on_both(&scene, 100);
    let (dv, dr) = common::largest_differences(gpu.download().unwrap(), &cpu.particles, &scene);
    let iterations: Vec<u32> = reports.iter().map(|r| r.pcg.iterations).collect();
    eprintln!(
        "two projections, five steps from t = {:.2} s: max |dv| {dv:.1e} U, max |dr| {dr:.1e} dx; GPU PCG iterations {iterations:?}",
        cpu.time
    );
    assert!(dv < 1e-4 && dr < 1e-4, "dv {dv}, dr {dr}");
}
