//! The drag's momentum balance closes step by step on the cylinder: the fluid's momentum
//! changes by what the drive and the fringe put in (the solver's `forcing`), what the
//! shifting's velocity correction puts in (`shifting_force`, counted apart: it is no force
//! of the walls), and the momentum the pressure gradient and the viscous term give it, to
//! round-off; and the shifting's share is far beyond round-off, so that a balance without
//! it would not close.

mod common;

use glam::DVec2;
use tangent::Scene;
use tangent::cpu::CpuSolver;
use tangent::cpu::stages::{Neighbourhood, projection, viscous};

/// The x-force the pressure gradient and the viscous term put into the fluid in the step
/// that starts from `before` and solves for `pressure` under body force `force`, N/m.
fn pair_forces(scene: &Scene, before: &CpuSolver, pressure: &[f64], force: DVec2) -> [f64; 2] {
    let (nl, gl) = before.neighbourhood().expect("lists");
    let nb = Neighbourhood::of(before, &nl, &gl);
    let p = &before.particles;
    let zeros = vec![DVec2::ZERO; p.len()];
    // The projection's -grad p / rho over a unit step, and nu lap v over a unit step.
    let gradient = projection(&nb, &zeros, pressure, scene.density, force, 1.0, false);
    let lap = viscous(&nb, scene.nu(), DVec2::ZERO, 1.0);
    let sum = |a: &dyn Fn(usize) -> f64| (0..p.n_fluid).map(|i| p.mass[i] * a(i)).sum::<f64>();
    [
        sum(&|i| gradient[i].x),
        sum(&|i| (lap[i] - p.velocity[i]).x),
    ]
}

#[test]
fn the_fluid_momentum_changes_by_the_counted_forces_alone() {
    // D = 4.5 dx at Re_D = 40; the flow from rest, driven and sheared round the cylinder.
    let scene = Scene::load(
        &common::repo().join("cases/cylinder-re40.toml"),
        &["resolution.particles=69".into(), "output.vtk=false".into()],
    )
    .expect("the cylinder case loads");
    assert!(scene.shifting_velocity_correction);
    let mut solver = CpuSolver::new(scene.clone());
    for _ in 0..40 {
        solver.step().expect("a step");
    }
    let mut worst: f64 = 0.0;
    let mut least_shifting = f64::INFINITY;
    for _ in 0..5 {
        let before = CpuSolver::from_state(scene.clone(), solver.particles.clone(), solver.time);
        let m0 = solver.particles.momentum().x;
        let r = solver.step().expect("a step");
        assert_eq!(r.wall_crossings, 0);
        let dt = r.dt;
        let change = (solver.particles.momentum().x - m0) / dt;
        let forcing = solver.forcing.expect("the cylinder has a drive");
        let shifting = solver.shifting_force.expect("the cylinder has a drive");
        let [pressure, shear] =
            pair_forces(&scene, &before, &solver.particles.pressure, solver.force);
        let scale = forcing.abs() + shifting.abs() + pressure.abs() + shear.abs();
        let miss = (change - (forcing + shifting + pressure + shear)).abs() / scale;
        eprintln!(
            "momentum change {change:.4e} N/m: forcing {forcing:.4e}, shifting {shifting:.4e}, pressure {pressure:.4e}, viscous {shear:.4e}; unbalanced {miss:.1e}"
        );
        worst = worst.max(miss);
        least_shifting = least_shifting.min(shifting.abs() / scale);
    }
    assert!(worst < 1e-9, "the balance misses {worst} of its terms");
    assert!(
        least_shifting > 1e-4,
        "the shifting's share {least_shifting}"
    );
}
