//! The GPU stepper (f32, every stage on the device) follows the CPU reference (f64): from
//! the same state, five steps agree to f32 round-off, in the cavity, in the driven
//! cylinder flow with its fringe region (the shifting's share of the drag balance too) and in
//! the collapsing dam-break column; a whole coarse cavity run of 300
//! steps from rest gives the same steps and times and errors against Ghia within 0.005 of
//! each other. (Particle by particle the two runs part by about 1 % of the lid speed over
//! 300 steps: f32 round-off breaks the symmetry of the initial lattice sooner than f64
//! does, and the particle disorder that follows is not reproducible to round-off.)

mod common;

use tangent::cpu::CpuSolver;
use tangent::gpu::AdapterChoice;
use tangent::gpu::solver::GpuSolver;
use tangent::run::{Backend, RunOptions, run};

/// max |v_gpu - v_cpu| over the fluid particles, m/s.
fn largest_velocity_difference(gpu: &tangent::Particles, cpu: &tangent::Particles) -> f64 {
    (0..cpu.n_fluid)
        .map(|i| (gpu.velocity[i] - cpu.velocity[i]).length())
        .fold(0.0, f64::max)
}

/// Five steps of `scene` on both backends after `warm_up` CPU steps: the largest velocity
/// difference over U, position difference over dx and pressure difference over the
/// largest |p|, and the GPU's reports.
fn five_steps_apart(
    scene: &tangent::Scene,
    warm_up: usize,
) -> (f64, f64, f64, Vec<tangent::cpu::StepReport>) {
    let (cpu, mut gpu, reports) = common::five_steps_on_both(scene, warm_up);
    let p = gpu.download().unwrap();
    let q = &cpu.particles;
    let (dv, dr) = common::largest_differences(p, q, scene);
    let pmax = q.pressure.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let dp = (0..q.len())
        .map(|i| (p.pressure[i] - q.pressure[i]).abs())
        .fold(0.0, f64::max)
        / pmax;
    eprintln!(
        "{}: five steps: max |dv| {dv:.1e} U, max |dr| {dr:.1e} dx, max |dp| {dp:.1e} of max |p|",
        scene.name
    );
    (dv, dr, dp, reports)
}

#[test]
fn five_steps_from_one_state_agree_to_round_off() {
    if common::gpu("five_steps_from_one_state_agree_to_round_off").is_none() {
        return;
    }
    let scene = common::cavity(&["resolution.particles=31"]);
    let (dv, dr, dp, _) = five_steps_apart(&scene, 20);
    assert!(
        dv < 1e-5 && dr < 1e-4 && dp < 1e-4,
        "dv {dv}, dr {dr}, dp {dp}"
    );
}

#[test]
fn five_dam_break_steps_from_one_state_agree_to_round_off() {
    if common::gpu("five_dam_break_steps_from_one_state_agree_to_round_off").is_none() {
        return;
    }
    let scene = tangent::scene::Scene::open(
        std::path::Path::new("dam-break"),
        &["resolution.spacing=0.005715".to_string()],
    )
    .unwrap();
    let (dv, dr, dp, reports) = five_steps_apart(&scene, 40);
    assert!(
        reports
            .iter()
            .all(|r| r.pcg.converged && r.lost_particles == 0)
    );
    assert!(
        dv < 1e-4 && dr < 1e-4 && dp < 1e-3,
        "dv {dv}, dr {dr}, dp {dp}"
    );
}

#[test]
fn five_cylinder_steps_with_drive_and_fringe_agree() {
    if common::gpu("five_cylinder_steps_with_drive_and_fringe_agree").is_none() {
        return;
    }
    let path = common::repo().join("cases/cylinder-re20.toml");
    let scene = tangent::Scene::load(&path, &["resolution.particles=55".to_string()]).unwrap();
    let mut cpu = CpuSolver::new(scene.clone());
    // Resumed where its first step is one that gathers the fluid in cell order, which a
    // resumed solver has no sort for yet.
    let warm_up = tangent::gpu::solver::REORDER_EVERY as usize * 3;
    for _ in 0..warm_up {
        cpu.step().unwrap();
    }
    let state = cpu.solver_state().unwrap();
    assert!(state.drive_integral.is_some());
    let mut gpu = GpuSolver::resume(scene.clone(), state, &AdapterChoice::Best).unwrap();
    // The shifting's x-force on the fluid (the drag balance's share), worst over the
    // steps, relative to the CPU's.
    let mut shifting: f64 = 0.0;
    for _ in 0..5 {
        let (c, g) = (cpu.step().unwrap(), gpu.step().unwrap());
        assert!((c.dt / g.dt - 1.0).abs() < 1e-6, "dt {} vs {}", c.dt, g.dt);
        let (c, g) = (cpu.shifting_force.unwrap(), gpu.shifting_force.unwrap());
        assert!(c != 0.0);
        shifting = shifting.max((g / c - 1.0).abs());
    }
    let p = gpu.download().unwrap();
    let dv = largest_velocity_difference(p, &cpu.particles) / scene.speed_scale;
    let force = (gpu.force.x / cpu.force.x - 1.0).abs();
    eprintln!(
        "five cylinder steps: max |dv| {dv:.1e} U, body force {force:.1e} apart, shifting force {shifting:.1e}"
    );
    assert!(dv < 1e-4 && force < 1e-4, "dv {dv}, force {force}");
    assert!(shifting < 2e-3, "shifting force {shifting}");
}

#[test]
fn gpu_and_cpu_runs_agree() {
    if common::gpu("gpu_and_cpu_runs_agree").is_none() {
        return;
    }
    let scene = common::cavity(&["resolution.particles=31", "output.vtk=false"]);
    let opts = |name: &str| RunOptions {
        out_dir: common::scratch(name),
        max_steps: Some(300),
        progress: false,
        ..Default::default()
    };
    let mut cpu = CpuSolver::new(scene.clone());
    let cpu_summary = run(&mut cpu, &opts("run-cpu")).unwrap();
    let mut gpu = GpuSolver::new(scene.clone(), &AdapterChoice::Best).unwrap();
    let gpu_summary = run(&mut gpu, &opts("run-gpu")).unwrap();
    assert!(
        gpu_summary.backend.starts_with("gpu: "),
        "{}",
        gpu_summary.backend
    );
    assert_eq!(gpu_summary.steps, cpu_summary.steps);
    assert!((gpu_summary.simulated_time_s / cpu_summary.simulated_time_s - 1.0).abs() < 1e-3);
    assert_eq!(gpu_summary.wall_crossings, 0);
    assert_eq!(gpu_summary.ppe_unconverged_steps, 0);

    let vg = gpu.particles().unwrap().velocity.clone();
    let vc = &cpu.particles.velocity;
    let n = cpu.particles.n_fluid;
    let diff: Vec<f64> = vg[..n]
        .iter()
        .zip(&vc[..n])
        .map(|(a, b)| (*a - *b).length() / scene.speed_scale)
        .collect();
    let rms = (diff.iter().map(|d| d * d).sum::<f64>() / n as f64).sqrt();
    let (worst_at, worst) = diff
        .iter()
        .enumerate()
        .fold((0, 0.0f64), |m, (i, d)| if *d > m.1 { (i, *d) } else { m });
    eprintln!(
        "after 300 steps: velocity difference rms {rms:.2e}, worst {worst:.2e} of the lid speed at {}",
        cpu.particles.position[worst_at]
    );
    assert!(rms < 0.03, "{rms}");
    let (eg, ec) = (gpu_summary.errors.unwrap(), cpu_summary.errors.unwrap());
    for key in [
        "u_centerline_linf",
        "v_centerline_linf",
        "u_centerline_l2",
        "v_centerline_l2",
    ] {
        let (g, c) = (eg[key].as_f64().unwrap(), ec[key].as_f64().unwrap());
        eprintln!("{key}: gpu {g:.4}, cpu {c:.4}");
        assert!((g - c).abs() < 0.005, "{key}: gpu {g}, cpu {c}");
    }
}
