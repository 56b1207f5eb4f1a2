//! The steady wake behind the cylinder at D = 4.5 dx (69 particles across H, the fringe
//! region on): the cylinder meets a uniform stream, the run reaches steady state with a
//! settled wake and no wall crossing, and the wake length lies in the band this resolution
//! gives at Re_D = 20 and 40, longer at 40; the drag's momentum balance over the last
//! window agrees with the last step's within the swing of the drive's force, and holds the
//! momentum the shifting takes, which it counts apart. The literature's lengths (0.93
//! and 2.13 to 2.35) need the finer runs in the README: at 4.5 dx per diameter the wake is
//! 1.3 to 2.2 times as long.

mod common;

use tangent::Scene;
use tangent::cpu::CpuSolver;
use tangent::output::summary::Summary;
use tangent::run::{RunOptions, run};

fn steady_wake(re: u32) -> Summary {
    let path = common::repo().join(format!("cases/cylinder-re{re}.toml"));
    let scene = Scene::load(
        &path,
        &[
            "resolution.particles=69".to_string(),
            "output.vtk=false".into(),
            // The bands below are Jacobi's. At 4.5 dx per diameter the steady wake depends
            // on the pattern of the solve's 1e-6 residual: the multigrid, to the same
            // tolerance, settles at 2.11 (Re 20) and 2.48 (Re 40).
            "solver.preconditioner=\"jacobi\"".into(),
        ],
    )
    .expect("the cylinder case loads");
    let mut solver = CpuSolver::new(scene);
    let opts = RunOptions {
        out_dir: common::scratch(&format!("cylinder-wake-re{re}")),
        ..Default::default()
    };
    let s = run(&mut solver, &opts).unwrap_or_else(|e| panic!("Re {re}: {e}"));
    let c = s.cylinder.as_ref().expect("a cylinder result");
    let num = |k: &str| c[k].as_f64().unwrap_or(f64::NAN);
    eprintln!(
        "Re {re}: {} after {} steps, Re_D {:.2}, L/D {:.3}, C_D {:.3} over {} (shifting {:.3}, last step {:.3}, surface {:.3}), u ahead {:.3} U, wake change {:?}",
        s.status,
        s.steps,
        num("re_d"),
        num("wake_length_over_d"),
        num("drag_coefficient"),
        c["drag_window_s"],
        num("drag_coefficient_shifting"),
        num("drag_coefficient_last_step"),
        num("drag_coefficient_surface"),
        num("approach_velocity_over_u"),
        s.steady_wake_change,
    );
    assert_eq!(s.status, "steady", "Re {re}");
    assert_eq!(s.wall_crossings, 0, "Re {re}");
    assert!((num("re_d") / re as f64 - 1.0).abs() < 0.02, "Re {re}");
    // Potential flow gives 0.99 U five diameters ahead; the cylinder's own wake came
    // round at 0.5 U before the fringe.
    assert!(num("approach_velocity_over_u") > 0.93, "Re {re}");
    assert!(num("drag_coefficient") > 0.0, "Re {re}");
    // The shifting's velocity correction takes momentum from the steady flow, which the
    // balance counts apart from the walls' drag: measured 0.330 and 0.441 of C_D.
    assert!(num("drag_coefficient_shifting") > 0.1, "Re {re}");
    // The run stops on a steady-state check, which closes the window just ended.
    let window = c["drag_window_s"].as_array().expect("a drag window");
    assert_eq!(window[1].as_f64(), Some(s.simulated_time_s), "Re {re}");
    // Measured 2.2 % apart at Re 20 (5.3 % one window later) and 0.4 % at Re 40: at this
    // resolution the drive's force swings by some 2 % about its mean at the steady state,
    // and the fluid's mean velocity by 5e-4 of itself, which the window's momentum change
    // counts.
    let step = num("drag_coefficient_last_step");
    assert!(
        (num("drag_coefficient") / step - 1.0).abs() < 0.08,
        "Re {re}: {} against {step}",
        num("drag_coefficient")
    );
    s
}

#[test]
fn the_wake_lengthens_from_re_20_to_re_40() {
    let l20 = steady_wake(20).wake_length_over_d.expect("a wake");
    let l40 = steady_wake(40).wake_length_over_d.expect("a wake");
    // Measured 2.08 and 2.93 at this resolution; the bands allow 10 %.
    assert!((1.87..2.29).contains(&l20), "L/D at Re 20: {l20}");
    assert!((2.63..3.22).contains(&l40), "L/D at Re 40: {l40}");
    assert!(l40 > l20, "{l40} <= {l20}");
}
