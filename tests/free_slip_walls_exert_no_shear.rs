//! A plug flow between two free-slip walls (periodic along the flow) stays a plug flow:
//! the walls exert no shear (seed Eq. 21, du/dy = 0 at a symmetry wall) and hold v_y = 0,
//! on both backends. Seen at their own (zero) velocity, the wall particles would brake
//! the fluid next to them.

mod common;

use glam::DVec2;
use tangent::Particles;
use tangent::Scene;
use tangent::cpu::CpuSolver;
use tangent::run::Backend;

const U: f64 = 1.0e-3;
const STEPS: usize = 40;

fn channel() -> Scene {
    common::scene(
        r#"
name = "plug"
[fluid]
density = 1000.0
viscosity = 1.0e-3
[domain]
min = [0.0, 0.0]
max = [1.0e-2, 1.0e-2]
[domain.sides]
bottom = { condition = "free-slip" }
top = { condition = "free-slip" }
left = { condition = "periodic" }
right = { condition = "periodic" }
[resolution]
particles = 20
[time]
end = 1.0
[scales]
speed = 1.0e-3
"#,
    )
}

fn plug(scene: &Scene) -> Particles {
    let mut p = Particles::for_scene(scene);
    for v in &mut p.velocity[..p.n_fluid] {
        *v = DVec2::new(U, 0.0);
    }
    p
}

/// Largest |v - (U, 0)| / U over the fluid after STEPS steps.
fn deviation(backend: &mut dyn Backend) -> f64 {
    for _ in 0..STEPS {
        let r = backend.step().expect("a step");
        assert_eq!(r.wall_crossings, 0);
    }
    let p = backend.particles().expect("the state");
    p.velocity[..p.n_fluid]
        .iter()
        .map(|v| (*v - DVec2::new(U, 0.0)).length() / U)
        .fold(0.0, f64::max)
}

#[test]
fn plug_flow_between_free_slip_walls_is_kept_on_the_cpu() {
    let scene = channel();
    let p = plug(&scene);
    let mut solver = CpuSolver::from_state(scene, p, 0.0);
    let d = deviation(&mut solver);
    eprintln!("cpu: max |v - U| / U = {d:.3e} after {STEPS} steps");
    assert!(
        d < 1e-9,
        "the free-slip walls changed the plug flow by {d:.3e} U"
    );
}

#[test]
fn plug_flow_between_free_slip_walls_is_kept_on_the_gpu() {
    let Some(_) = common::gpu("plug_flow_between_free_slip_walls_is_kept_on_the_gpu") else {
        return;
    };
    use tangent::gpu::{AdapterChoice, GpuSolver};
    let scene = channel();
    let p = plug(&scene);
    let mut solver = GpuSolver::from_state(scene, p, 0.0, &AdapterChoice::Best).unwrap();
    let d = deviation(&mut solver);
    eprintln!("gpu: max |v - U| / U = {d:.3e} after {STEPS} steps");
    // f32 round-off only.
    assert!(
        d < 1e-4,
        "the free-slip walls changed the plug flow by {d:.3e} U"
    );
}
