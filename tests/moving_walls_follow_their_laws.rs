//! Walls with `motion` keys: refused where the law is bad (by file, line and key), in the
//! plan only where a wall moves, and moved by the CPU stepper along their laws, carrying
//! their local velocity, turning their normals, and leaving no fluid behind them.

mod common;

use glam::DVec2;
use tangent::cpu::CpuSolver;
use tangent::scene::{CaseError, Scene};
use tangent::{Plan, Stage};

/// A 1 x 0.5 box of water-like fluid (rho = 1, nu = 1e-3) with one extra wall.
fn boxed(wall: &str) -> String {
    common::box_case(
        "moving",
        [1.0, 0.5],
        "density = 1.0\nviscosity = 1.0e-3",
        None,
        &format!(
            "[resolution]\nparticles = 41\n[time]\nend = 1.0\n[scales]\nlength = 0.1\nspeed = 0.1\n{wall}"
        ),
    )
}

const SQUARE: &str = r#"[[walls]]
shape = "polygon"
condition = "no-slip"
points = [[0.25, 0.2], [0.35, 0.2], [0.35, 0.3], [0.25, 0.3]]
motion.velocity_table = [[0.0, 0.0, 0.0], [0.2, 0.1, 0.0], [5.0, 0.1, 0.0]]
"#;

const WHEEL: &str = r#"[[walls]]
shape = "circle"
condition = "no-slip"
center = [0.5, 0.25]
radius = 0.08
motion.angular_velocity = 2.0
motion.center = [0.5, 0.25]
"#;

fn refuse(text: &str) -> CaseError {
    match Scene::from_source("bad.toml", text, &[]) {
        Ok(_) => panic!("accepted a bad case"),
        Err(e) => e,
    }
}

fn line_containing(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .expect("needle")
        + 1
}

#[test]
fn bad_laws_are_refused_at_their_key() {
    let text = boxed(&SQUARE.replace("[0.2, 0.1, 0.0]", "[0.0, 0.1, 0.0]"));
    let e = refuse(&text);
    assert_eq!(e.key, "walls[0].motion.velocity_table");
    assert_eq!(e.line, Some(line_containing(&text, "velocity_table")));
    assert!(e.message.contains("increasing"), "{e}");

    let text = boxed(&WHEEL.replace("motion.center = [0.5, 0.25]\n", ""));
    let e = refuse(&text);
    assert_eq!(e.key, "walls[0].motion.center");
    assert!(e.message.contains("rotating"), "{e}");

    let text = boxed(&format!("{SQUARE}motion.velocity = [1.0, 0.0]\n"));
    let e = refuse(&text);
    assert!(e.key.starts_with("walls[0].motion.velocity"), "{e}");
    assert!(e.message.contains("found both"), "{e}");

    let text = boxed(SQUARE).replace(
        "top = { condition = \"no-slip\" }",
        "top = { condition = \"no-slip\", motion = { velocity = [0.0, 1.0] } }",
    );
    let e = refuse(&text);
    assert_eq!(e.line, Some(line_containing(&text, "motion = {")));
    assert!(e.key.starts_with("domain.sides.top"), "{e}");
    assert!(e.to_string().contains("motion"), "{e}");

    let text = boxed(&SQUARE.replace(
        "motion.velocity_table",
        "velocity = [0.1, 0.0]\nmotion.velocity_table",
    ));
    let e = refuse(&text);
    assert_eq!(e.key, "walls[0].velocity");

    // Resting on the floor its bottom face would merge with the floor's particles; a
    // wheel crossing the square would share particles with it (dx = 0.0125 m here).
    let text = boxed(&SQUARE.replace("0.2]", "0.0]"));
    let e = refuse(&text);
    assert_eq!(e.key, "walls[0].motion");
    assert!(e.message.contains("domain.sides.bottom"), "{e}");
    assert_eq!(e.line, Some(line_containing(&text, "[[walls]]")));
    let text = boxed(&format!(
        "{SQUARE}{}",
        WHEEL.replace("0.5, 0.25", "0.35, 0.25")
    ));
    let e = refuse(&text);
    assert!(e.message.contains("stand clear"), "{e}");
    let near = |y: f64| {
        boxed(
            &SQUARE
                .replace("0.2]", &format!("{y}]"))
                .replace("0.3]", &format!("{}]", y + 0.1)),
        )
    };
    assert!(refuse(&near(0.005)).message.contains("half a spacing"));
    // The cylinder's validation measures a cylinder in walls that stand still.
    let cylinder = std::fs::read_to_string(common::repo().join("cases/cylinder-re40.toml"))
        .unwrap()
        .replace(
            "radius = 0.02\n",
            "radius = 0.02\nmotion.angular_velocity = 0.1\nmotion.center = [0.3, 0.3]\n",
        );
    let e = refuse(&cylinder);
    assert_eq!(e.key, "walls[0].motion");
    assert!(e.message.contains("stand still"), "{e}");
    // A rotation's table is refused by its columns' names.
    let text = boxed(&WHEEL.replace(
        "motion.angular_velocity = 2.0",
        "motion.angular_velocity_table = [[0.0, 1.0, 2.0]]",
    ));
    let e = refuse(&text);
    assert_eq!(e.key, "walls[0].motion.angular_velocity_table");
    assert!(e.message.contains("[[t, omega], ...]"), "{e}");
    Scene::from_source("near.toml", &near(0.01), &[]).expect("0.8 spacings clear");
}

#[test]
fn velocity_files_sit_beside_the_case() {
    let dir = common::scratch("motion-file");
    std::fs::write(dir.join("law.csv"), "t,u,v\n0,0,0\n0.2,0.1,0\n").unwrap();
    let text = boxed(&SQUARE.replace(
        "motion.velocity_table = [[0.0, 0.0, 0.0], [0.2, 0.1, 0.0], [5.0, 0.1, 0.0]]",
        "motion.velocity_file = \"law.csv\"",
    ));
    let case = dir.join("case.toml");
    std::fs::write(&case, &text).unwrap();
    let scene = Scene::load(&case, &[]).unwrap();
    let s = scene.motions[0].state(1.0);
    assert!((s.velocity - DVec2::new(0.1, 0.0)).length() < 1e-15);
    std::fs::write(dir.join("law.csv"), "t,u,v\n0,0,0\n0.2,0.1\n").unwrap();
    let e = Scene::load(&case, &[]).unwrap_err();
    assert_eq!(e.key, "walls[0].motion.velocity_file");
    assert!(e.message.contains("law.csv:3"), "{e}");
    // A time that does not increase is named by its file's line; one header only.
    std::fs::write(dir.join("law.csv"), "t,u,v\n# ramp\n0,0,0\n\n0,0.1,0\n").unwrap();
    let e = Scene::load(&case, &[]).unwrap_err();
    assert!(e.message.contains("law.csv:5"), "{e}");
    std::fs::write(dir.join("law.csv"), "t,u,v\ntime,speed,speed\n0,0,0\n").unwrap();
    let e = Scene::load(&case, &[]).unwrap_err();
    assert!(e.message.contains("law.csv:2"), "{e}");
}

#[test]
fn only_moving_walls_bring_the_stage_and_only_rotation_turns_normals_every_step() {
    let cavity = Plan::for_scene(&common::cavity(&[]));
    assert!(!cavity.has(Stage::WallMotion) && !cavity.walls_turn());
    let square = Plan::for_scene(&common::scene(&boxed(SQUARE)));
    assert!(square.has(Stage::WallMotion) && !square.walls_turn());
    let wheel = Plan::for_scene(&common::scene(&boxed(WHEEL)));
    assert!(wheel.has(Stage::WallMotion) && wheel.walls_turn());
}

#[test]
fn a_translating_square_moves_along_its_law_and_leaves_no_fluid_inside() {
    let scene = common::scene(&boxed(SQUARE));
    let mut solver = CpuSolver::new(scene);
    let start: Vec<DVec2> = solver.particles.position.clone();
    let motion = solver.wall_motion().unwrap().clone();
    let mut crossings = 0;
    for _ in 0..60 {
        crossings += solver.step().unwrap().wall_crossings;
    }
    let t = solver.time;
    assert!(t > 0.2, "the square has accelerated to its speed: t = {t}");
    let shift = motion.motions[0].state(t).center - motion.motions[0].center;
    // Displacement of the tabled law: a ramp to 0.1 m/s over 0.2 s, then constant.
    let exact = 0.1 * (t - 0.1);
    assert!((shift.x - exact).abs() < 1e-12 && shift.y == 0.0, "{shift}");
    let p = &solver.particles;
    for m in &motion.particles {
        let i = m.index as usize;
        assert!((p.position[i] - (start[i] + shift)).length() < 1e-12);
        assert_eq!(p.velocity[i], DVec2::new(0.1, 0.0));
    }
    let (lo, hi) = (DVec2::new(0.25, 0.2) + shift, DVec2::new(0.35, 0.3) + shift);
    let inside = (0..p.n_fluid)
        .filter(|&i| {
            let r = p.position[i];
            r.x > lo.x && r.x < hi.x && r.y > lo.y && r.y < hi.y
        })
        .count();
    assert_eq!(inside, 0, "fluid particles left inside the moving square");
    assert_eq!(
        crossings, 0,
        "the pressure keeps the fluid ahead of the square"
    );
    assert!(p.first_non_finite().is_none());
}

/// Fluid particles inside the square whose lower left corner is at `lo`.
fn inside_square(p: &tangent::Particles, lo: DVec2) -> usize {
    (0..p.n_fluid)
        .filter(|&i| {
            let r = p.position[i] - lo;
            r.x > 0.0 && r.x < 0.1 && r.y > 0.0 && r.y < 0.1
        })
        .count()
}

#[test]
fn fluid_a_wall_sweeps_over_is_pushed_out_in_front() {
    let scene = common::scene(&boxed(SQUARE));
    let dx = scene.dx;
    let solver = CpuSolver::new(scene);
    let (nl, _) = solver.neighbourhood().unwrap();
    let motion = solver.wall_motion().unwrap();
    let mut p = solver.particles.clone();
    // One and a half spacings forward: the front face passes over the column of fluid one
    // spacing before it.
    let t = 0.1 + 1.5 * dx / 0.1;
    motion.place(&mut p, t, &solver.scene.domain, false);
    let lo = DVec2::new(0.25 + 1.5 * dx, 0.2);
    let caught = inside_square(&p, lo);
    assert!(caught > 0, "the moved square holds fluid particles");
    let pushed = motion.push_out(&mut p, &nl, &solver.scene.domain);
    assert_eq!(
        pushed, caught,
        "every particle swept over is pushed, and counted"
    );
    assert_eq!(inside_square(&p, lo), 0);
    let front = 0.35 + 1.5 * dx;
    for i in 0..p.n_fluid {
        let r = p.position[i];
        if r.y > 0.2 && r.y < 0.3 && (r.x - front).abs() < dx {
            assert!(r.x > front, "a particle stays behind the front at {r}");
        }
    }
}

#[test]
fn a_rotating_circle_turns_its_normals_and_carries_omega_cross_r() {
    let scene = common::scene(&boxed(WHEEL));
    let mut solver = CpuSolver::new(scene);
    for _ in 0..10 {
        solver.step().unwrap();
    }
    let motion = solver.wall_motion().unwrap().clone();
    let p = &solver.particles;
    let center = DVec2::new(0.5, 0.25);
    let angle = 2.0 * solver.time;
    for m in &motion.particles {
        let i = m.index as usize;
        let r = p.position[i] - center;
        assert!((r.length() - 0.08).abs() < 1e-12);
        let turned = DVec2::from_angle(angle).rotate(m.position - center);
        assert!((r - turned).length() < 1e-12);
        assert!((p.velocity[i] - 2.0 * r.perp()).length() < 1e-12);
        let n = p.wall_normal[i - p.n_fluid];
        assert!((n - r.normalize()).length() < 1e-9, "{n} against {r}");
    }
}

/// The fluid's x-momentum over rho: in a closed box whose walls stand still, a
/// divergence-free flow past a body moving at U holds -U A (A the body's area), whatever
/// the flow's shape.
fn fluid_flux(p: &tangent::Particles) -> f64 {
    (0..p.n_fluid).map(|i| p.volume(i) * p.velocity[i].x).sum()
}

#[test]
fn each_step_meets_the_walls_velocity_at_its_end() {
    // The square starts from rest: a step that imposed the walls' velocity at its start
    // would leave the fluid at rest after the first step. D = 16 dx.
    let scene = common::scene(&boxed(SQUARE).replace("particles = 41", "particles = 161"));
    let mut solver = CpuSolver::new(scene);
    let area = 0.1 * 0.1;
    for step in 1..=30 {
        solver.step().unwrap();
        let u = solver.wall_motion().unwrap().motions[0]
            .state(solver.time)
            .velocity
            .x;
        let share = -fluid_flux(&solver.particles) / (u * area);
        eprintln!("step {step}: the fluid's flux {share:.3} of -U A");
        let least = if step == 1 { 0.5 } else { 0.9 };
        if step == 1 || step >= 10 {
            assert!(
                share > least && share < 1.05,
                "step {step}: the fluid's flux {share} of the square's -U A"
            );
        }
    }
}
