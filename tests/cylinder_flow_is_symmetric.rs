//! Flow past a cylinder keeps the mirror symmetry of its set-up about y = H/2 (the fluid
//! laid in rings round the cylinder and the lattice are both symmetric), by the run's
//! own measure too (no mean cross-flow in the wake), crosses no wall,
//! and the fluid laid round the cylinder fills the kernel to within 28 %.

mod common;

use glam::DVec2;
use tangent::Scene;
use tangent::cpu::CpuSolver;
use tangent::cpu::stages::Neighbourhood;
use tangent::validate::cylinder::{WindowMeans, analyse};
use tangent::validate::sample::sample_velocity;

/// The cylinder case with `particles` across H (wall rows included).
fn cylinder(particles: u32) -> Scene {
    let path = common::repo().join("cases/cylinder-re20.toml");
    Scene::load(
        &path,
        &[
            format!("resolution.particles={particles}"),
            "output.vtk=false".into(),
            // Jacobi commutes with the mirror, so the solve's residual keeps the symmetry;
            // the multigrid's aggregate grid is not mirror-symmetric, and the 1e-6 residual
            // it leaves adds some 1e-3 U of asymmetry over these steps.
            "solver.preconditioner=\"jacobi\"".into(),
        ],
    )
    .expect("the cylinder case loads")
}

#[test]
fn the_wake_is_symmetric_about_the_centre_line() {
    // 68 spacings across H: D = 4.5 dx.
    let scene = cylinder(69);
    let (center, u) = (DVec2::new(0.3, 0.3), 5e-4);
    let mut solver = CpuSolver::new(scene.clone());
    let mut crossings = 0;
    for _ in 0..60 {
        let r = solver.step().expect("a step");
        assert!(r.pcg.converged);
        crossings += r.wall_crossings;
    }
    assert_eq!(crossings, 0);
    let mean = solver.particles.mean_velocity().x;
    assert!(mean > 0.0, "the drive accelerates the flow: {mean}");
    // Points behind and beside the cylinder and their mirror images.
    let mut points = Vec::new();
    for i in 0..12 {
        for j in 1..6 {
            let d = DVec2::new(0.025 + 0.01 * i as f64, 0.008 * j as f64);
            points.push(center + d);
            points.push(center + DVec2::new(d.x, -d.y));
        }
    }
    let v = sample_velocity(&solver.particles, &scene, &points);
    let mut worst: f64 = 0.0;
    for pair in v.chunks(2) {
        let (a, b) = (pair[0], pair[1]);
        worst = worst.max((a.x - b.x).abs()).max((a.y + b.y).abs());
    }
    eprintln!(
        "mean velocity {mean:.3e} m/s, worst asymmetry {:.2e} U",
        worst / u
    );
    // The pressure solve's residual (1e-6) is not mirror-symmetric: measured 3.0e-4 U.
    assert!(worst < 5e-4 * u, "asymmetry {worst} m/s");
    // The run's own measure of it: the mean cross-flow over the near wake.
    let cross_flow = |p: &tangent::Particles| {
        analyse(
            p,
            &scene,
            center,
            0.04,
            solver.force,
            WindowMeans::default(),
        )
        .unwrap()
        .wake_cross_flow_over_u
    };
    let cross = cross_flow(&solver.particles);
    eprintln!("wake cross-flow {cross:.2e} U");
    assert!(cross.abs() < 2e-4, "{cross}");
    // And it sees a wake pushed to one side: v_y = 1 % of the mean velocity on the
    // fluid above the centre line behind the cylinder.
    let mut pushed = solver.particles.clone();
    for i in 0..pushed.n_fluid {
        let r = pushed.position[i] - center;
        if r.x > 0.0 && r.y > 0.0 && r.length() < 0.2 {
            pushed.velocity[i].y += 0.01 * mean;
        }
    }
    let cross = cross_flow(&pushed);
    eprintln!("pushed: wake cross-flow {cross:.2e} U");
    assert!(cross > 2e-3, "{cross}");
}

#[test]
fn rings_round_the_cylinder_fill_the_kernel() {
    // At the case's resolution, D = 8.9 dx.
    let solver = CpuSolver::new(cylinder(135));
    let (nl, gl) = solver.neighbourhood().unwrap();
    let nb = Neighbourhood::of(&solver, &nl, &gl);
    let p = &solver.particles;
    let k = &solver.scene.kernel;
    let center = DVec2::new(0.3, 0.3);
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for i in 0..p.n_fluid {
        if (p.position[i] - center).length() > 0.02 + k.support() {
            continue;
        }
        let own = p.volume(i) * k.w(0.0);
        let sum: f64 = own
            + nb.real(i).map(|(_, r, v)| v * k.w(r.length())).sum::<f64>()
            + nb.ghosts_of(i)
                .iter()
                .map(|g| nb.ghost_volume(g) * k.w(g.offset.length()))
                .sum::<f64>();
        lo = lo.min(sum);
        hi = hi.max(sum);
    }
    eprintln!("sum V W next to the cylinder: {lo:.4} .. {hi:.4}");
    // Measured 0.936 .. 1.247: the outer ring meets the lattice as close as dx / 2 (1.25),
    // which shifting relaxes in the first steps.
    assert!(lo > 0.9 && hi < 1.28, "{lo} .. {hi}");
}
