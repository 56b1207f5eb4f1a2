//! A container polygon clear of the domain's sides: the sides' wall particles, which no
//! fluid reaches, are left out of the scene, and a cylinder turning inside the container
//! runs on both backends (kept, they would be a pressure system of their own, which
//! blows the solve up within a few steps).

mod common;

use glam::DVec2;
use tangent::cpu::CpuSolver;

/// The circular Couette flow of `common::circular_couette` with the box's sides 4 spacings
/// clear of the 48-gon.
fn scene() -> tangent::scene::Scene {
    common::scene(&common::circular_couette(0.5, 1.0))
}

#[test]
fn the_domain_sides_no_fluid_reaches_are_left_out() {
    let scene = scene();
    let all = tangent::scene::geometry::wall_particles(&scene.walls, scene.dx, &scene.domain);
    let kept = scene.wall_particles();
    let on_a_side = |p: DVec2| p.x.min(p.y).min(0.5 - p.x).min(0.5 - p.y) < 1e-9;
    let sides = all.position.iter().filter(|p| on_a_side(**p)).count();
    assert!(sides > 0);
    assert_eq!(kept.len(), all.len() - sides, "only the sides are left out");
    assert!(kept.position.iter().all(|p| !on_a_side(*p)));
    let p = tangent::Particles::for_scene(&scene);
    assert_eq!(p.n_wall(), kept.len());
}

#[test]
fn a_cylinder_turning_inside_the_container_stays_bounded() {
    let mut solver = CpuSolver::new(scene());
    for _ in 0..40 {
        let report = solver.step().unwrap();
        assert!(
            report.pcg.converged,
            "step {}: {:?}",
            solver.steps, report.pcg
        );
    }
    let p = &solver.particles;
    let fastest = (0..p.n_fluid)
        .map(|i| p.velocity[i].length())
        .fold(0.0, f64::max);
    eprintln!(
        "t = {:.3}: fastest fluid particle {fastest:.4} m/s",
        solver.time
    );
    // The cylinder's surface moves at omega R1 = 0.1 m/s; the fluid is dragged slower.
    assert!(fastest > 0.02 && fastest < 0.11, "{fastest}");
}

#[test]
fn the_gpu_follows_the_cpu_inside_the_container() {
    if common::gpu("the_gpu_follows_the_cpu_inside_the_container").is_none() {
        return;
    }
    let scene = scene();
    let (cpu, mut gpu, reports) = common::five_steps_on_both(&scene, 3);
    let p = gpu.download().unwrap().clone();
    let (dv, dp) = common::largest_differences(&p, &cpu.particles, &scene);
    eprintln!("contained Couette, 5 steps: velocity {dv:.2e} U, position {dp:.2e} dx");
    assert!(dv < 1e-3 && dp < 1e-4, "{dv} {dp}");
    assert!(reports.iter().all(|r| r.pcg.converged));
}
