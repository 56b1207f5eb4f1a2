//! The drag's momentum balance closes step by step on the cylinder: the fluid's momentum
//! changes by what the drive and the fringe put in (the solver's `forcing`), what the
//! shifting's velocity correction puts in (`shifting_force`, counted apart: it is no force
//! of the walls), and the momentum the pressure gradient and the viscous term give it, to
//! round-off; and the shifting's share is far beyond round-off, so that a balance without
//! it would not close. The pressure gradient's part is the fluid's exchange with the wall
//! particles and ghosts plus a share of the gradient's own, -2 sum V_i p_i grad C_i, which
//! no wall exerts and which is far beyond round-off where the particles are not a lattice.

mod common;

use glam::DVec2;
use tangent::Scene;
use tangent::cpu::CpuSolver;
use tangent::cpu::stages::{Neighbourhood, projection, viscous};
use tangent::sph::operators::grad_w;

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

/// The x-parts of sum_i V_i grad p_i of Eq. 6 over the step that starts from `before`,
/// N/m: the pairs with wall particles and ghosts, sum V_i V_j (p_i + p_j) grad W, and the
/// rest, -2 sum_i V_i p_i grad C_i with grad C_i = sum_j V_j grad W over every partner.
/// The pairs among the fluid give only the rest: their p_i + p_j parts cancel.
fn gradient_shares(before: &CpuSolver, pressure: &[f64], force: DVec2) -> [f64; 2] {
    let (nl, gl) = before.neighbourhood().expect("lists");
    let nb = Neighbourhood::of(before, &nl, &gl);
    let p = &before.particles;
    let rho = before.scene.density;
    let kernel = &before.scene.kernel;
    let (mut exchange, mut own) = (0.0, 0.0);
    for i in 0..p.n_fluid {
        let (vi, pi) = (p.volume(i), pressure[i]);
        let mut grad_c = 0.0;
        for (j, r, vj) in nb.real(i) {
            let gw = grad_w(kernel, r).x;
            grad_c += vj * gw;
            if !p.is_fluid(j) {
                exchange += vi * vj * (pi + pressure[j]) * gw;
            }
        }
        for g in nb.ghosts_of(i) {
            let (vg, gw) = (nb.ghost_volume(g), grad_w(kernel, g.offset).x);
            let pg = pressure[g.mother as usize] + nb.ghost_pressure_offset(g, rho, force);
            grad_c += vg * gw;
            exchange += vi * vg * (pi + pg) * gw;
        }
        own -= 2.0 * vi * pi * grad_c;
    }
    [exchange, own]
}

/// The cylinder at D = 4.5 dx and Re_D = 40, 40 steps from rest: driven and sheared round
/// the cylinder, the particles off their lattice.
fn driven_cylinder() -> CpuSolver {
    let scene = Scene::load(
        &common::repo().join("cases/cylinder-re40.toml"),
        &["resolution.particles=69".into(), "output.vtk=false".into()],
    )
    .expect("the cylinder case loads");
    assert!(scene.shifting_velocity_correction);
    let mut solver = CpuSolver::new(scene);
    for _ in 0..40 {
        solver.step().expect("a step");
    }
    solver
}

#[test]
fn the_pressure_gradient_gives_the_walls_exchange_and_a_share_of_its_own() {
    let mut solver = driven_cylinder();
    let scene = solver.scene.clone();
    for _ in 0..5 {
        let before = CpuSolver::from_state(scene.clone(), solver.particles.clone(), solver.time);
        solver.step().expect("a step");
        let (pressure, force) = (&solver.particles.pressure, solver.force);
        // The projection's force on the fluid is -sum V_i grad p_i.
        let whole = -pair_forces(&scene, &before, pressure, force)[0];
        let [exchange, own] = gradient_shares(&before, pressure, force);
        eprintln!("sum V grad p {whole:.4e} N/m: walls' exchange {exchange:.4e}, own {own:.4e}");
        let miss = (whole - exchange - own).abs() / (exchange.abs() + own.abs());
        assert!(miss < 1e-9, "the split misses {miss} of its parts");
        assert!(
            own.abs() > 1e-3 * exchange.abs(),
            "the gradient's own share {own} against the exchange {exchange}"
        );
    }
}

#[test]
fn the_fluid_momentum_changes_by_the_counted_forces_alone() {
    let mut solver = driven_cylinder();
    let scene = solver.scene.clone();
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
