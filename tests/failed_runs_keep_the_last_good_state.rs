//! A step that blows up or meets a NaN stops the run with an error naming the step, the
//! particle and the stage; the backend keeps the state before that step, the last frame
//! and checkpoint on disk are that finite state, summary.json says why, and the command
//! line exits non-zero. On both backends.

mod common;

use glam::DVec2;
use std::process::Command;
use tangent::Particles;
use tangent::cpu::{CpuSolver, StepError};
use tangent::run::{Backend, RunOptions, run};

/// A step of 50 s where the CFL limit allows 1.25 s: the lid's shear blows up at once.
const UNSTABLE: [&str; 3] = [
    "resolution.particles=21",
    "time.fixed_dt=50.0",
    "output.interval=1000.0",
];

fn finite(p: &Particles) -> bool {
    p.position.iter().chain(&p.velocity).all(|v| v.is_finite())
        && p.pressure.iter().all(|x| x.is_finite())
}

fn blows_up_and_keeps_the_state_before(backend: &mut dyn Backend, name: &str) {
    let out = common::scratch(name);
    let opts = RunOptions {
        out_dir: out.clone(),
        max_steps: Some(50),
        ..Default::default()
    };
    let err = run(backend, &opts).expect_err("the run blows up");
    let message = err.to_string();
    eprintln!("{name}: {message}");
    let tangent::run::RunError::Step(StepError::BlowUp {
        step,
        particle,
        stage,
        speed,
        limit,
    }) = err
    else {
        panic!("expected a blow-up, got {message}");
    };
    let n = backend.particles().unwrap().len();
    assert!(speed > limit && particle < n);
    assert!(message.contains(&format!("step {step}")) && message.contains(stage));
    assert_eq!(backend.steps(), step - 1, "the failed step is not counted");
    let before = backend.particles().unwrap().clone();
    assert!(finite(&before));

    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"], "failed");
    assert!(s["error"].as_str().unwrap().contains("blow-up"));
    assert_eq!(s["diagnostics"]["blow_up_detected"], true);
    assert_eq!(s["diagnostics"]["nan_detected"], false);
    let c = tangent::run::read_checkpoint(&out).unwrap();
    assert_eq!(c.steps, step - 1);
    assert!(c.position.iter().chain(&c.velocity).all(|v| v.is_finite()));
    let (_, last) = common::binary_frame(&out.join("frame_00001.vtp"));
    assert!(last.iter().all(|a| a.values.iter().all(|v| v.is_finite())));
    let points = last.iter().find(|a| a.name.is_empty()).expect("the points");
    let kept: Vec<f64> = before
        .position
        .iter()
        .flat_map(|x| [x.x, x.y, 0.0])
        .collect();
    assert_eq!(
        points.values, kept,
        "the last frame holds the state before the failure"
    );
}

#[test]
fn cpu_blow_up_stops_with_the_last_good_state() {
    let mut solver = CpuSolver::new(common::cavity(&UNSTABLE));
    blows_up_and_keeps_the_state_before(&mut solver, "failed-cpu");
}

#[test]
fn gpu_blow_up_stops_with_the_last_good_state() {
    let Some(_) = common::gpu("gpu_blow_up_stops_with_the_last_good_state") else {
        return;
    };
    use tangent::gpu::{AdapterChoice, GpuSolver};
    let mut solver = GpuSolver::new(common::cavity(&UNSTABLE), &AdapterChoice::Best).unwrap();
    blows_up_and_keeps_the_state_before(&mut solver, "failed-gpu");
}

#[test]
fn a_nan_is_caught_at_its_stage_on_the_cpu() {
    let scene = common::cavity(&["resolution.particles=21"]);
    let mut p = Particles::for_scene(&scene);
    p.velocity[100] = DVec2::new(f64::NAN, 0.0);
    let mut solver = CpuSolver::from_state(scene, p.clone(), 0.0);
    match solver.step() {
        Err(StepError::NonFinite { step, stage, .. }) => {
            assert_eq!((step, stage), (1, "viscous"));
        }
        other => panic!("expected a non-finite error, got {other:?}"),
    }
    assert_eq!(solver.steps, 0);
    assert_eq!(solver.particles.position, p.position);
}

#[test]
fn a_nan_is_caught_on_the_gpu_and_the_step_undone() {
    let Some(_) = common::gpu("a_nan_is_caught_on_the_gpu_and_the_step_undone") else {
        return;
    };
    use tangent::gpu::{AdapterChoice, GpuSolver};
    let scene = common::cavity(&["resolution.particles=21"]);
    let mut p = Particles::for_scene(&scene);
    p.velocity[100] = DVec2::new(f64::NAN, 0.0);
    let mut solver = GpuSolver::from_state(scene, p.clone(), 0.0, &AdapterChoice::Best).unwrap();
    match solver.step() {
        Err(StepError::NonFinite { step: 1, .. }) => {}
        other => panic!("expected a non-finite error at step 1, got {other:?}"),
    }
    assert_eq!(solver.steps, 0);
    // The positions before the step are back (f32 on the device).
    let after = solver.download().unwrap();
    let moved = after
        .position
        .iter()
        .zip(&p.position)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    assert!(moved < 1e-6 * 0.1, "positions moved by {moved}");
}

#[test]
fn the_command_line_exits_non_zero_naming_step_particle_and_stage() {
    let case = common::repo().join("cases/cavity-re100.toml");
    let out = common::scratch("failed-cli");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_tangent"));
    cmd.args([
        "run",
        case.to_str().unwrap(),
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    for s in UNSTABLE {
        cmd.args(["--set", s]);
    }
    let o = cmd.output().unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("step 2") && err.contains("particle") && err.contains("advection stage"),
        "{err}"
    );
}
