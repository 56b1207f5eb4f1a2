//! tangent as a library: a lid-driven cavity built from TOML text, a few steps on the CPU
//! backend, and what the particles hold afterwards.
//!
//! `cargo run --release --example library`

use tangent::Scene;
use tangent::cpu::CpuSolver;

/// A 0.1 m cavity at Re = 100 (the shipped `cavity-re100` at 21 x 21 particles), lid speed
/// 1 mm/s.
const CASE: &str = r#"
name = "library-cavity"
description = "Lid-driven cavity, Re = 100, coarse"

[fluid]
density = 1000.0
viscosity = 1.0e-3

[domain]
min = [0.0, 0.0]
max = [0.1, 0.1]

[domain.sides]
bottom = { condition = "no-slip" }
right = { condition = "no-slip" }
top = { condition = "no-slip", velocity = [1.0e-3, 0.0] }
left = { condition = "no-slip" }

[resolution]
particles = 21

[time]
end = 4000.0
"#;

const LID_SPEED: f64 = 1.0e-3;
const STEPS: usize = 10;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scene = Scene::from_source("library-cavity (examples/library.rs)", CASE, &[])?;
    println!("{}: {}", scene.name, scene.description);
    print!("{}", tangent::Plan::for_scene(&scene));
    let mut solver = CpuSolver::new(scene);
    for _ in 0..STEPS {
        let r = solver.step()?;
        println!(
            "step {:2}: dt = {:.3e} s, PCG {} iterations",
            solver.steps, r.dt, r.pcg.iterations
        );
    }

    let p = &solver.particles;
    let fluid = 0..p.n_fluid;
    let max_speed = p.velocity[fluid.clone()]
        .iter()
        .map(|v| v.length())
        .fold(0.0, f64::max);
    let mean_pressure = p.pressure[fluid].iter().sum::<f64>() / p.n_fluid as f64;
    println!(
        "after {} steps, t = {:.3e} s: {} fluid and {} wall particles, max |v| = {:.3e} m/s, mean fluid pressure = {:.3e} Pa",
        solver.steps,
        solver.time,
        p.n_fluid,
        p.n_wall(),
        max_speed,
        mean_pressure
    );
    // The lid sets the fluid moving, and no fluid outruns the lid.
    assert!(
        max_speed > 0.0 && max_speed < LID_SPEED,
        "max |v| = {max_speed:e} m/s, outside (0, {LID_SPEED:e})"
    );
    Ok(())
}
