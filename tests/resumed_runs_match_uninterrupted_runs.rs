//! A CPU run stopped (at --max-steps, by a deadline or a stop request, by SIGTERM, or
//! killed with SIGKILL) and resumed from its checkpoint ends in the state of the
//! uninterrupted run, bit for bit, flow drive included, and so does a sweep stopped by a
//! limit and run again with --reuse; checkpoints are whole or absent, and a damaged one is
//! refused by name.

mod common;

use std::path::Path;
use std::process::Command;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use tangent::cpu::StepReport;
use tangent::output::checkpoint::{self, SolverState};
use tangent::run::{Backend, RunLimits, RunOptions, make_backend, run};
use tangent::sweep::{SweepError, SweepOptions, convergence};
use tangent::{Particles, Scene};

fn tangent() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tangent"))
}

fn run_to(
    scene: &Scene,
    out: &Path,
    max_steps: u64,
    resume: bool,
) -> tangent::output::summary::Summary {
    let (start, state) = if resume {
        let c = tangent::run::read_checkpoint(out).expect("the checkpoint reads");
        (Some(c.solver_state(scene).unwrap()), Some(c.run))
    } else {
        (None, None)
    };
    let mut backend = make_backend(
        scene.clone(),
        tangent::run::BackendChoice::Cpu,
        None,
        start,
        &|_| {},
    )
    .unwrap();
    let opts = RunOptions {
        out_dir: out.to_path_buf(),
        max_steps: Some(max_steps),
        progress: false,
        resume: state,
        ..Default::default()
    };
    run(backend.as_mut(), &opts).expect("the run completes")
}

/// A backend that raises `stop` once it has taken `at` steps, as Ctrl-C would mid-run.
fn stop_at(
    inner: Box<dyn Backend>,
    at: u64,
    stop: Arc<AtomicBool>,
) -> common::Tapped<impl FnMut(u64, &mut StepReport)> {
    common::Tapped {
        inner,
        tap: move |steps, _: &mut StepReport| {
            if steps >= at {
                stop.store(true, Ordering::Relaxed);
            }
        },
    }
}

fn cpu(scene: &Scene, start: Option<SolverState>) -> Box<dyn Backend> {
    make_backend(
        scene.clone(),
        tangent::run::BackendChoice::Cpu,
        None,
        start,
        &|_| {},
    )
    .unwrap()
}

/// The state in a checkpoint, as the solver would start from it.
fn state(scene: &Scene, dir: &Path) -> (u64, u64, Particles) {
    let c = tangent::run::read_checkpoint(dir).expect("a checkpoint");
    let s = c.solver_state(scene).unwrap();
    (s.steps, s.time.to_bits(), s.particles)
}

fn assert_bitwise_equal(a: &Particles, b: &Particles) {
    let bits = |v: &[glam::DVec2]| -> Vec<[u64; 2]> {
        v.iter().map(|x| [x.x.to_bits(), x.y.to_bits()]).collect()
    };
    assert!(bits(&a.position) == bits(&b.position), "positions differ");
    assert!(bits(&a.velocity) == bits(&b.velocity), "velocities differ");
    let p = |v: &[f64]| -> Vec<u64> { v.iter().map(|x| x.to_bits()).collect() };
    assert!(p(&a.pressure) == p(&b.pressure), "pressures differ");
    assert!(p(&a.density) == p(&b.density), "densities differ");
}

#[test]
fn wcsph_cavity_resumed_after_max_steps_is_bit_identical() {
    let scene = common::cavity(&[
        "resolution.particles=21",
        "output.interval=10.0",
        "sph.scheme=\"wcsph\"",
    ]);
    let full = common::scratch("resume-wcsph-full");
    let part = common::scratch("resume-wcsph-part");
    let a = run_to(&scene, &full, 90, false);
    run_to(&scene, &part, 37, false);
    let b = run_to(&scene, &part, 90, true);
    assert!(b.resumed);
    assert_eq!(
        (a.steps, a.simulated_time_s.to_bits()),
        (b.steps, b.simulated_time_s.to_bits())
    );
    let (sa, ta, pa) = state(&scene, &full);
    let (sb, tb, pb) = state(&scene, &part);
    assert_eq!((sa, ta), (sb, tb));
    assert!(
        pa.density[..pa.n_fluid]
            .iter()
            .any(|rho| *rho != scene.density),
        "the density moved off rho0"
    );
    assert_bitwise_equal(&pa, &pb);
}

#[test]
fn cavity_resumed_after_max_steps_is_bit_identical() {
    let scene = common::cavity(&["resolution.particles=21", "output.interval=10.0"]);
    let full = common::scratch("resume-cavity-full");
    let part = common::scratch("resume-cavity-part");
    let a = run_to(&scene, &full, 60, false);
    run_to(&scene, &part, 23, false);
    let b = run_to(&scene, &part, 60, true);
    assert!(b.resumed);
    assert_eq!(
        (a.steps, a.simulated_time_s.to_bits()),
        (b.steps, b.simulated_time_s.to_bits())
    );
    assert_eq!(
        a.ppe_iterations_mean.to_bits(),
        b.ppe_iterations_mean.to_bits()
    );
    assert_eq!(a.ppe_iterations_max, b.ppe_iterations_max);
    let (sa, ta, pa) = state(&scene, &full);
    let (sb, tb, pb) = state(&scene, &part);
    assert_eq!((sa, ta), (sb, tb));
    assert_bitwise_equal(&pa, &pb);
    assert!(!part.join(".checkpoint.bin.tmp").exists());
}

#[test]
fn a_run_stopped_by_a_limit_writes_its_outputs_and_resumes_bit_identical() {
    let scene = common::cavity(&["resolution.particles=21", "output.vtk=false"]);
    let full = common::scratch("resume-limit-full");
    let part = common::scratch("resume-limit-part");
    let a = run_to(&scene, &full, 40, false);

    let stop = Arc::new(AtomicBool::new(false));
    let mut backend = stop_at(cpu(&scene, None), 17, stop.clone());
    let opts = RunOptions {
        out_dir: part.clone(),
        limits: RunLimits {
            stop: Some(stop),
            ..Default::default()
        },
        ..Default::default()
    };
    let stopped = run(&mut backend, &opts).expect("a stopped run is not a failure");
    assert_eq!(
        (stopped.status.as_str(), stopped.steps),
        ("interrupted", 17)
    );
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(part.join("summary.json")).unwrap()).unwrap();
    assert_eq!(written["status"], "interrupted");
    assert!(
        written["errors"]["u_centerline_linf"].is_number(),
        "{written}"
    );
    assert_eq!(state(&scene, &part).0, 17);

    // A deadline already past stops the resumed run before its first step.
    let c = tangent::run::read_checkpoint(&part).unwrap();
    let mut backend = cpu(&scene, Some(c.solver_state(&scene).unwrap()));
    let opts = RunOptions {
        out_dir: part.clone(),
        resume: Some(c.run),
        limits: RunLimits {
            deadline: Some(std::time::Instant::now()),
            ..Default::default()
        },
        ..Default::default()
    };
    let late = run(backend.as_mut(), &opts).unwrap();
    assert_eq!((late.status.as_str(), late.steps), ("wall-time", 17));

    let b = run_to(&scene, &part, 40, true);
    assert_eq!(a.simulated_time_s.to_bits(), b.simulated_time_s.to_bits());
    let (_, _, pa) = state(&scene, &full);
    let (_, _, pb) = state(&scene, &part);
    assert_bitwise_equal(&pa, &pb);
}

#[test]
fn a_sweep_stopped_by_a_limit_goes_on_with_reuse() {
    let case = common::repo().join("cases/poiseuille.toml");
    let extra = ["output.vtk=false".to_string()];
    let whole = common::scratch("resume-sweep-whole");
    let parts = common::scratch("resume-sweep-parts");
    let mut plain = |scene: Scene, start: Option<SolverState>| Ok(cpu(&scene, start));
    let reference = convergence::sweep(
        &case,
        &[10],
        &extra,
        &whole,
        &mut plain,
        &SweepOptions::default(),
    )
    .unwrap();

    let stop = Arc::new(AtomicBool::new(false));
    let opts = SweepOptions {
        reuse: true,
        progress: false,
        limits: RunLimits {
            stop: Some(stop.clone()),
            ..Default::default()
        },
    };
    let mut starts = Vec::new();
    let mut stopping = |scene: Scene, start: Option<SolverState>| {
        starts.push(start.as_ref().map(|s| s.steps));
        let b: Box<dyn Backend> = Box::new(stop_at(cpu(&scene, start), 50, stop.clone()));
        Ok(b)
    };
    match convergence::sweep(&case, &[10], &extra, &parts, &mut stopping, &opts) {
        Err(SweepError::Stopped { steps, status, .. }) => {
            assert_eq!((steps, status.as_str()), (50, "interrupted"))
        }
        other => panic!("expected the sweep to stop, got {other:?}"),
    }
    stop.store(false, Ordering::Relaxed);
    let mut going_on = |scene: Scene, start: Option<SolverState>| {
        starts.push(start.as_ref().map(|s| s.steps));
        Ok(cpu(&scene, start))
    };
    let rows = convergence::sweep(&case, &[10], &extra, &parts, &mut going_on, &opts).unwrap();
    assert_eq!(
        starts,
        [None, Some(50)],
        "the second sweep went on from step 50"
    );
    assert_eq!(rows[0].steps, reference[0].steps);
    assert!(reference[0].steps > 50);
    assert_eq!(
        rows[0].velocity_linf_rel.to_bits(),
        reference[0].velocity_linf_rel.to_bits()
    );
    // Finished now: a third sweep reads it without running anything.
    let mut never = |_: Scene, _: Option<SolverState>| -> Result<Box<dyn Backend>, SweepError> {
        panic!("a finished run is read, not run")
    };
    convergence::sweep(&case, &[10], &extra, &parts, &mut never, &opts).unwrap();
}

#[test]
fn flow_drive_resumes_bit_identical() {
    let path = common::repo().join("cases/cylinder-re20.toml");
    let scene = Scene::load(
        &path,
        &["resolution.particles=41".into(), "output.vtk=false".into()],
    )
    .expect("the cylinder case loads");
    let full = common::scratch("resume-drive-full");
    let part = common::scratch("resume-drive-part");
    let a = run_to(&scene, &full, 30, false);
    run_to(&scene, &part, 13, false);
    let b = run_to(&scene, &part, 30, true);
    assert_eq!(a.body_force[0].to_bits(), b.body_force[0].to_bits());
    assert_ne!(a.body_force[0], 0.0, "the drive acted");
    let (_, _, pa) = state(&scene, &full);
    let (_, _, pb) = state(&scene, &part);
    assert_bitwise_equal(&pa, &pb);
    // The drag's window goes on across the checkpoint: the same start and impulse.
    let window = |dir: &Path| {
        let c = tangent::run::read_checkpoint(dir).expect("a checkpoint");
        c.run
            .probe::<tangent::probe::cylinder::CylinderState>("cylinder")
            .expect("the cylinder probe's state")
            .drag_window
    };
    let (wa, wb) = (window(&full), window(&part));
    assert_eq!(wa.start, Some((0.0, 0.0)), "the window opens at the start");
    assert_eq!(wa.start, wb.start);
    assert_eq!(wa.impulse.to_bits(), wb.impulse.to_bits());
    assert!(wa.impulse > 0.0, "the drive's impulse is counted");
}

/// `tangent run` of the 31-across cavity to step 300, checkpointing every 5 s, into `out`.
fn cli_run(out: &Path) -> Command {
    let case = common::repo().join("cases/cavity-re100.toml");
    let mut c = tangent();
    c.args(["run", case.to_str().unwrap(), "--resolution", "31"])
        .args(["--max-steps", "300", "--quiet", "--set", "output.vtk=false"])
        .args(["--set", "output.checkpoint_interval=5.0", "--out"])
        .arg(out);
    c
}

/// Waits for the first checkpoint in `dir` (two minutes at most).
fn wait_for_checkpoint(dir: &Path) {
    let started = std::time::Instant::now();
    while !dir.join(checkpoint::FILE_NAME).exists() && started.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

/// Resumes the run in `stopped` with `tangent run --resume` to step 300 and checks that it
/// ends in the state of the uninterrupted run in `full`.
fn resume_matches(full: &Path, stopped: &Path) {
    let resumed = tangent()
        .args(["run", "--resume", stopped.to_str().unwrap()])
        .args(["--max-steps", "300", "--quiet"])
        .output()
        .unwrap();
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    let scene = common::cavity(&["resolution.particles=31"]);
    let (sa, ta, pa) = state(&scene, full);
    let (sb, tb, pb) = state(&scene, stopped);
    assert_eq!((sa, ta), (sb, tb));
    assert_eq!(sa, 300);
    assert_bitwise_equal(&pa, &pb);
}

/// The uninterrupted CLI run.
fn cli_full(name: &str) -> std::path::PathBuf {
    let full = common::scratch(name);
    let ok = cli_run(&full).output().unwrap();
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    full
}

/// The step of the checkpoint in `dir`.
fn checkpoint_step(dir: &Path) -> u64 {
    state(&common::cavity(&["resolution.particles=31"]), dir).0
}

#[test]
fn a_killed_run_resumes_to_the_uninterrupted_state() {
    let full = cli_full("resume-kill-full");
    let killed = common::scratch("resume-kill-killed");
    let mut child = cli_run(&killed).spawn().unwrap();
    wait_for_checkpoint(&killed);
    // Let a few more checkpoints be written over it, then kill mid-run.
    std::thread::sleep(std::time::Duration::from_millis(100));
    assert!(
        child.try_wait().unwrap().is_none(),
        "the run ended before it could be killed: make it longer"
    );
    child.kill().unwrap();
    child.wait().unwrap();
    let killed_at = checkpoint_step(&killed);
    eprintln!("killed after the checkpoint of step {killed_at}");
    assert!(killed_at < 300, "the checkpoint is the finished run's");
    resume_matches(&full, &killed);
}

#[test]
fn sigterm_stops_a_run_cleanly_and_it_resumes_bit_identical() {
    let full = cli_full("resume-term-full");
    let termed = common::scratch("resume-term-termed");
    let child = cli_run(&termed)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    wait_for_checkpoint(&termed);
    let sent = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(err.contains("--resume"), "{err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(termed.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["status"], "interrupted");
    let at = checkpoint_step(&termed);
    assert!(at < 300, "the run ended before SIGTERM: make it longer");
    assert_eq!(
        summary["steps"].as_u64(),
        Some(at),
        "the checkpoint is the last step's"
    );
    resume_matches(&full, &termed);
}

#[test]
fn a_damaged_checkpoint_is_refused_by_name() {
    let scene = common::cavity(&["resolution.particles=21", "output.vtk=false"]);
    let dir = common::scratch("resume-damaged");
    run_to(&scene, &dir, 3, false);
    let path = dir.join(checkpoint::FILE_NAME);
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() - 100]).unwrap();
    let out = tangent()
        .args(["run", "--resume", dir.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("checkpoint.bin") && err.contains("damaged"),
        "{err}"
    );
}
