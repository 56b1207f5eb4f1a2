//! The fluid's force on a body, from its wall particles and their ghosts, meets loads
//! known in closed form: a cylinder held in still fluid under gravity feels its buoyancy,
//! a cylinder turning inside a still ring feels circular Couette flow's torque, and a
//! uniform pressure pushes and turns no body.

mod common;

use tangent::cpu::CpuSolver;
use tangent::cpu::forces::{BodyWalls, bodies, body_forces, reference_points};
use tangent::scene::geometry::Shape;

#[test]
fn a_submerged_cylinder_feels_its_buoyancy() {
    let text = r#"name = "buoyancy"
[fluid]
density = 1.0
viscosity = 1.0e-2
body_force = [0.0, -1.0]
[domain]
min = [0.0, 0.0]
max = [1.0, 1.0]
[domain.sides]
bottom = { condition = "no-slip" }
right = { condition = "no-slip" }
top = { condition = "no-slip" }
left = { condition = "no-slip" }
[[walls]]
shape = "circle"
condition = "no-slip"
center = [0.5, 0.5]
radius = 0.15
[resolution]
particles = 41
[time]
end = 1.0
fixed_dt = 1.0e-3
[scales]
speed = 0.1
"#;
    let scene = common::scene(text);
    let mut solver = CpuSolver::new(scene.clone());
    // The pressure settles to the hydrostatic over the first tens of steps.
    for _ in 0..60 {
        solver.step().unwrap();
    }
    let bodies = bodies(&scene);
    assert_eq!(bodies.len(), 1);
    let walls = BodyWalls::of(&scene, &bodies);
    let references = reference_points(&scene, &bodies, solver.time);
    let f = body_forces(&solver.particles, &scene, &walls, &references, solver.time).unwrap()[0];
    // Archimedes: rho g A upwards, A = pi r^2; no net side force or torque.
    let buoyancy = 1.0 * 1.0 * std::f64::consts::PI * 0.15 * 0.15;
    let total = f.total();
    eprintln!(
        "buoyancy: {:.5} against rho g pi r^2 = {buoyancy:.5} ({:+.2} %)",
        total.y,
        100.0 * (total.y / buoyancy - 1.0)
    );
    assert!(
        (total.y - buoyancy).abs() < 0.05 * buoyancy,
        "F = {total} against buoyancy {buoyancy}"
    );
    assert!(total.x.abs() < 0.01 * buoyancy, "side force {}", total.x);
    assert!(
        f.torque.abs() < 0.01 * buoyancy * 0.15,
        "torque {}",
        f.torque
    );
    // The fluid settles with small currents left, whose shear is a few per cent.
    assert!(
        f.viscous.length() < 0.03 * buoyancy,
        "fluid at rest: {}",
        f.viscous
    );
}

#[test]
fn a_turning_cylinder_feels_the_couette_torque() {
    // Circular Couette flow: a cylinder of radius R1 turning at omega inside a still ring
    // of radius R2 (a 48-sided container, inscribed radius R2 cos(pi / 48)), nu = 0.01,
    // 8 spacings across the gap, to 1.5 s (the slowest mode has decayed by e^-15). The
    // torque per unit depth is 4 pi mu omega R1^2 R2^2 / (R2^2 - R1^2) on each, against
    // the turning; the Laplacian form's flux alone gives (R1^2 + R2^2) / (2 R2^2) of it
    // on the turning one. The domain's sides touch the ring.
    let (omega, r1, mu) = (1.0, 0.1, 1.0e-2);
    let r2 = 0.2 * (std::f64::consts::PI / 48.0).cos();
    let text = common::circular_couette(0.4, 1.5);
    let scene = common::scene(&text);
    let mut solver = CpuSolver::new(scene.clone());
    while solver.time < scene.time.end - 1e-9 {
        solver.step().unwrap();
    }
    let bodies = bodies(&scene);
    let walls = BodyWalls::of(&scene, &bodies);
    let references = reference_points(&scene, &bodies, solver.time);
    let f = body_forces(&solver.particles, &scene, &walls, &references, solver.time).unwrap();
    let exact = 4.0 * std::f64::consts::PI * mu * omega * r1 * r1 * r2 * r2 / (r2 * r2 - r1 * r1);
    let (ring, cylinder) = (f[0].torque, f[1].torque);
    eprintln!(
        "circular Couette: torque on the cylinder {:+.4e}, on the ring {:+.4e}, exact {exact:.4e} ({:+.1} %, {:+.1} %)",
        cylinder,
        ring,
        100.0 * (-cylinder / exact - 1.0),
        100.0 * (ring / exact - 1.0)
    );
    assert!(
        (-cylinder - exact).abs() < 0.08 * exact,
        "cylinder {cylinder} against {exact}"
    );
    assert!(
        (ring - exact).abs() < 0.2 * exact,
        "ring {ring} against {exact}"
    );
    // The turning adds no force round a closed body: the viscous part's net force is
    // the flow's (zero by symmetry) to within the discretisation.
    assert!(
        f[1].viscous.length() < 0.02 * exact / r1,
        "viscous force on the cylinder {}",
        f[1].viscous
    );
}

#[test]
fn a_uniform_pressure_pushes_no_body_however_its_sides_are_spaced() {
    // A turning triangle whose sides hold 17, 18 and 17 spacings of three lengths: where
    // two sides meet, the corner's wall leans off the bisector of their normals.
    let text = common::box_case(
        "uniform-pressure",
        [1.0, 1.0],
        "density = 1.0\nviscosity = 1.0e-2",
        None,
        r#"[[walls]]
shape = "polygon"
condition = "no-slip"
points = [[0.3, 0.3], [0.72, 0.35], [0.45, 0.7]]
motion.angular_velocity = 1.0
motion.center = [0.49, 0.45]
[resolution]
particles = 41
[time]
end = 1.0
fixed_dt = 1.0e-2
[scales]
speed = 0.1"#,
    );
    let scene = common::scene(&text);
    let mut solver = CpuSolver::new(scene.clone());
    for _ in 0..5 {
        solver.step().unwrap();
    }
    let bodies = bodies(&scene);
    let walls = BodyWalls::of(&scene, &bodies);
    let references = reference_points(&scene, &bodies, solver.time);
    let under = |pressure: f64| {
        let mut state = solver.particles.clone();
        state.pressure.iter_mut().for_each(|p| *p = pressure);
        body_forces(&state, &scene, &walls, &references, solver.time).unwrap()[0]
    };
    let (f, none) = (under(1.0), under(0.0));
    // The torque less the viscous one, which the turning wall's fluid exerts either way.
    let torque = f.torque - none.torque;
    let Shape::Polygon { points, .. } = &scene.walls[bodies[0]].shape else {
        panic!("the body is the triangle");
    };
    let perimeter: f64 = (0..3)
        .map(|i| (points[(i + 1) % 3] - points[i]).length())
        .sum();
    eprintln!(
        "uniform pressure: force {}, torque {torque:.1e}",
        f.pressure
    );
    assert!(f.pressure.length() < 1e-12 * perimeter, "{}", f.pressure);
    assert!(torque.abs() < 1e-12 * perimeter, "{torque}");
}
