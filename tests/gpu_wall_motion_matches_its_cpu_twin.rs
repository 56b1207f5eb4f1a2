//! The wall-motion pass (`shaders/wall_motion.wgsl`) gives a translating and rotating
//! wall its velocities, places it and pushes out the fluid it swept over as its CPU twin
//! does, to f32 accuracy; and
//! a GPU run of a moving body follows the CPU run over its first steps.

mod common;

use glam::DVec2;
use tangent::cpu::CpuSolver;
use tangent::gpu::buffers::{self, GpuWall};
use tangent::gpu::passes::WallMotionPass;
use tangent::gpu::state::{GpuState, Scales};

/// A 1 x 0.5 box with a square that translates along +x and turns about its centre.
fn case(extra: &str) -> String {
    format!(
        r#"name = "turning-square"
[fluid]
density = 1.0
viscosity = 1.0e-3
[domain]
min = [0.0, 0.0]
max = [1.0, 0.5]
[domain.sides]
bottom = {{ condition = "no-slip" }}
right = {{ condition = "no-slip" }}
top = {{ condition = "no-slip" }}
left = {{ condition = "no-slip" }}
[[walls]]
shape = "polygon"
condition = "no-slip"
points = [[0.25, 0.2], [0.35, 0.2], [0.35, 0.3], [0.25, 0.3]]
motion.velocity_table = [[0.0, 0.0, 0.0], [0.2, 0.1, 0.02]]
motion.angular_velocity_table = [[0.0, 0.5], [1.0, 1.0]]
motion.center = [0.3, 0.25]
[resolution]
particles = 41
[time]
end = 1.0
[scales]
length = 0.1
speed = 0.1
{extra}
"#
    )
}

#[test]
fn the_pass_places_turns_and_pushes_out_as_its_twin() {
    let Some(ctx) = common::gpu("the_pass_places_turns_and_pushes_out_as_its_twin") else {
        return;
    };
    let scene = common::scene(&case(""));
    let mut solver = CpuSolver::new(scene.clone());
    for _ in 0..5 {
        solver.step().unwrap();
    }
    let (nl, gl) = solver.neighbourhood().unwrap();
    let motion = solver.wall_motion().unwrap().clone();
    // Far enough on that the square's faces pass over the fluid next to them.
    let t = solver.time + 0.25;
    let mut cpu = solver.particles.clone();
    motion.place(&mut cpu, t, &scene.domain, true);
    let pushed = motion.push_out(&mut cpu, &nl, &scene.domain);
    assert!(pushed > 0, "the test moves the square over fluid");

    let state = GpuState::upload(&ctx, &scene, &solver.particles, &nl, &gl, 0.0).unwrap();
    let scales = Scales::of(&scene);
    let pass = WallMotionPass::new(&ctx, scene.kernel.kind, &state, &motion, scales, true).unwrap();
    pass.write_states(&ctx, t);
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    pass.record_lead(&mut encoder);
    ctx.queue.submit([encoder.finish()]);
    let mut led = solver.particles.clone();
    motion.lead(&mut led, t);
    let velocity = state.read_velocity(&ctx, &state.velocity, scales).unwrap();
    let dv = (0..led.len())
        .map(|i| (velocity[i] - led.velocity[i]).length())
        .fold(0.0, f64::max)
        / scene.speed_scale;
    eprintln!("wall_motion lead: velocities {dv:.2e} U");
    assert!(dv < 1e-4, "{dv}");
    assert!(
        (0..led.n_fluid).all(|i| led.velocity[i] == solver.particles.velocity[i]),
        "the lead sets only the walls' velocities"
    );
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    pass.record(&mut encoder);
    ctx.queue.submit([encoder.finish()]);

    let n = cpu.len();
    let raw: Vec<[f32; 2]> = buffers::read(&ctx, &state.position, n).unwrap();
    let position: Vec<DVec2> = raw
        .iter()
        .map(|p| scales.origin + DVec2::new(p[0] as f64, p[1] as f64) * scales.length)
        .collect();
    let velocity = state.read_velocity(&ctx, &state.velocity, scales).unwrap();
    let walls: Vec<GpuWall> = buffers::read(&ctx, &state.walls, cpu.n_wall()).unwrap();
    let crossings: Vec<u32> = buffers::read(&ctx, &state.crossings, 1).unwrap();
    assert_eq!(
        crossings[0] as usize, pushed,
        "the pass counts what its twin pushes"
    );
    let dp = (0..n)
        .map(|i| (position[i] - cpu.position[i]).length())
        .fold(0.0, f64::max)
        / scene.dx;
    let dv = (0..n)
        .map(|i| (velocity[i] - cpu.velocity[i]).length())
        .fold(0.0, f64::max)
        / scene.speed_scale;
    let dn = (0..cpu.n_wall())
        .map(|k| {
            let g = DVec2::new(walls[k].normal[0] as f64, walls[k].normal[1] as f64);
            (g - cpu.wall_normal[k]).length()
        })
        .fold(0.0, f64::max);
    eprintln!("wall_motion: positions {dp:.2e} dx, velocities {dv:.2e} U, normals {dn:.2e}");
    assert!(dp < 1e-4 && dv < 1e-4 && dn < 1e-5, "{dp} {dv} {dn}");
}

#[test]
fn a_gpu_run_of_a_moving_body_follows_the_cpu_run() {
    if common::gpu("a_gpu_run_of_a_moving_body_follows_the_cpu_run").is_none() {
        return;
    }
    let scene = common::scene(&case(""));
    let (cpu, mut gpu, reports) = common::five_steps_on_both(&scene, 3);
    let p = gpu.download().unwrap().clone();
    let (dv, dp) = common::largest_differences(&p, &cpu.particles, &scene);
    eprintln!("moving square, 5 steps: velocity {dv:.2e} U, position {dp:.2e} dx");
    assert!(dv < 1e-3 && dp < 1e-4, "{dv} {dp}");
    assert!(reports.iter().all(|r| r.pcg.converged));
    let motion = cpu.wall_motion().unwrap();
    for m in &motion.particles {
        let i = m.index as usize;
        assert!((p.position[i] - cpu.particles.position[i]).length() < 1e-12);
        assert!(
            (p.wall_normal[i - p.n_fluid] - cpu.particles.wall_normal[i - p.n_fluid]).length()
                < 1e-12
        );
    }
}
