//! The GPU runs SPHERIC Test 6's start (the square at D = 10 dx, Re = 100, to t = 0.8 s,
//! through the pressure peak of its acceleration) and the drag on the square follows the
//! CPU's within 0.1 % of the peak at all but a few steps, and within 2 % at every step:
//! each backend's force is measured after every step and the GPU's is read at the CPU's
//! times. (At this coarse spacing the two part at isolated steps, by about 1 % of the
//! peak, and meet again within a few steps.)

mod common;

use tangent::backend::Backend;
use tangent::cpu::CpuSolver;
use tangent::cpu::forces::{BodyWalls, bodies, body_forces, reference_points};
use tangent::scene::Scene;
use tangent::validate::dam_break::interpolate;

/// (t, drag coefficient) after every step of `solver` up to `until`.
fn drag(solver: &mut dyn Backend, until: f64) -> Vec<(f64, f64)> {
    let scene = solver.scene().clone();
    let bodies = bodies(&scene);
    let walls = BodyWalls::of(&scene, &bodies);
    let q = 0.5 * scene.density * scene.speed_scale.powi(2) * scene.length_scale;
    let mut drag = Vec::new();
    loop {
        let t = solver.time();
        let references = reference_points(&scene, &bodies, t);
        let p = solver.particles().unwrap();
        let f = body_forces(p, &scene, &walls, &references, t).unwrap()[0];
        drag.push((t, -f.total().x / q));
        if t >= until {
            return drag;
        }
        assert_eq!(solver.step().unwrap().wall_crossings, 0);
    }
}

#[test]
fn the_gpu_drag_follows_the_cpu_drag_through_the_start() {
    if common::gpu("the_gpu_drag_follows_the_cpu_drag_through_the_start").is_none() {
        return;
    }
    let scene = Scene::open(
        std::path::Path::new("moving-square-re100"),
        &["resolution.particles=51".to_string()],
    )
    .unwrap();
    let cpu = drag(&mut CpuSolver::new(scene.clone()), 0.8);
    let mut gpu = tangent::gpu::solver::GpuSolver::new(scene, &Default::default()).unwrap();
    let gpu = drag(&mut gpu, 0.82);
    let peak = cpu.iter().map(|d| d.1).fold(0.0, f64::max);
    let differences: Vec<f64> = cpu
        .iter()
        .map(|&(t, c)| (interpolate(&gpu, t).unwrap() - c).abs())
        .collect();
    let worst = differences.iter().copied().fold(0.0, f64::max);
    let apart = differences.iter().filter(|&&d| d > 1e-3 * peak).count();
    eprintln!(
        "{} CPU and {} GPU steps to t = 0.8 s: peak C_D {peak:.3}, the backends differ by \
         {worst:.2e} at most and by more than 0.1 % of the peak at {apart} steps",
        cpu.len(),
        gpu.len()
    );
    assert!(peak > 5.0, "the start's peak: {peak}");
    assert!(worst < 2e-2 * peak, "{worst} against the peak {peak}");
    assert!(
        apart * 20 <= differences.len(),
        "{apart} of {} steps differ by more than 0.1 % of the peak",
        differences.len()
    );
}
