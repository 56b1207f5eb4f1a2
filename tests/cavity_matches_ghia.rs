//! The lid-driven cavity at Re = 100 on a coarse 41 x 41 lattice reaches Ghia et al.
//! (1982) within 0.03 of the lid speed on both centre lines, with no wall crossing and a
//! converged pressure solve in every step; with the ghosts and shifting's wall distance
//! turned off, particles cross the walls.

mod common;

use tangent::cpu::CpuSolver;
use tangent::run::{RunOptions, run};

/// Errors against Ghia, in units of the lid speed, that a working wall treatment meets at
/// 41 x 41 (measured with the case's shifting A = 4: u 0.017, v 0.010 at steady state).
const BOUND: f64 = 0.03;

fn options(name: &str, max_steps: Option<u64>) -> RunOptions {
    RunOptions {
        out_dir: common::scratch(name),
        max_steps,
        progress: false,
        ..Default::default()
    }
}

#[test]
fn mbt_cavity_is_within_the_bound() {
    let scene = common::cavity(&["resolution.particles=41", "output.vtk=false"]);
    let mut solver = CpuSolver::new(scene);
    let summary = run(&mut solver, &options("cavity41-mbt", None)).expect("the run completes");
    assert_eq!(summary.status, "steady", "{summary:?}");
    assert_eq!(summary.wall_crossings, 0);
    assert_eq!(summary.ppe_unconverged_steps, 0);
    let e = summary.errors.expect("errors against Ghia");
    let (u, v) = (
        e["u_centerline_linf"].as_f64().unwrap(),
        e["v_centerline_linf"].as_f64().unwrap(),
    );
    eprintln!(
        "41 x 41: u_linf {u:.4}, v_linf {v:.4} after {} steps",
        summary.steps
    );
    assert!(u < BOUND && v < BOUND, "u {u}, v {v}");
    assert!(e["u_centerline_l2"].as_f64().unwrap() < 0.5 * BOUND);
    assert!(e["v_centerline_l2"].as_f64().unwrap() < 0.5 * BOUND);
}

#[test]
fn without_ghosts_particles_cross_the_walls() {
    // The truncated kernel lets the lid drag particles through it within a few hundred
    // steps (measured: 11 442 crossings in 300 steps); MBT has none in the whole run
    // above. Shifting's wall distance alone keeps them off the walls (measured: the
    // truncated kernel then reaches steady state 0.022 U from Ghia in u and 0.013 in v,
    // MBT 0.018 and 0.009), so it is off here to show what the ghosts hold.
    let scene = common::cavity(&[
        "resolution.particles=41",
        "output.vtk=false",
        "sph.wall_treatment=none",
        "sph.shifting_wall_distance=0",
    ]);
    let mut solver = CpuSolver::new(scene);
    let opts = options("cavity41-none", Some(300));
    // The run may also end in a blow-up (at step 167 when measured): the guard's reflections
    // cannot hold a lid that drags particles through it.
    let outcome = run(&mut solver, &opts);
    let text = std::fs::read_to_string(opts.out_dir.join("summary.json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(
        summary["wall_crossings"].as_u64().unwrap() > 0,
        "{summary} ({:?})",
        outcome.err()
    );
}
