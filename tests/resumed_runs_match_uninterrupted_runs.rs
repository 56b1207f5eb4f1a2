//! A CPU run stopped (at --max-steps, or killed with SIGKILL) and resumed from its
//! checkpoint ends in the state of the uninterrupted run, bit for bit, flow drive
//! included; checkpoints are whole or absent, and a damaged one is refused by name.

mod common;

use std::path::Path;
use std::process::Command;
use tangent::output::checkpoint;
use tangent::run::{RunOptions, make_backend, run};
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
        let c = checkpoint::read(out).expect("the checkpoint reads");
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
    };
    run(backend.as_mut(), &opts).expect("the run completes")
}

/// The state in a checkpoint, as the solver would start from it.
fn state(scene: &Scene, dir: &Path) -> (u64, u64, Particles) {
    let c = checkpoint::read(dir).expect("a checkpoint");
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
}

#[test]
fn a_killed_run_resumes_to_the_uninterrupted_state() {
    let case = common::repo().join("cases/cavity-re100.toml");
    let args = |out: &Path| -> Vec<String> {
        [
            "run",
            case.to_str().unwrap(),
            "--resolution",
            "31",
            "--max-steps",
            "300",
            "--quiet",
            "--set",
            "output.vtk=false",
            "--set",
            "output.checkpoint_interval=5.0",
            "--out",
            out.to_str().unwrap(),
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    };
    let full = common::scratch("resume-kill-full");
    let killed = common::scratch("resume-kill-killed");
    let ok = tangent().args(args(&full)).output().unwrap();
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );

    let mut child = tangent().args(args(&killed)).spawn().unwrap();
    let ckpt = killed.join(checkpoint::FILE_NAME);
    let started = std::time::Instant::now();
    while !ckpt.exists() && started.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    // Let a few more checkpoints be written over it, then kill mid-run.
    std::thread::sleep(std::time::Duration::from_millis(100));
    assert!(
        child.try_wait().unwrap().is_none(),
        "the run ended before it could be killed: make it longer"
    );
    child.kill().unwrap();
    child.wait().unwrap();
    let scene = common::cavity(&["resolution.particles=31"]);
    let (killed_at, _, _) = state(&scene, &killed);
    eprintln!("killed after the checkpoint of step {killed_at}");
    assert!(killed_at < 300, "the checkpoint is the finished run's");

    let resumed = tangent()
        .args([
            "run",
            "--resume",
            killed.to_str().unwrap(),
            "--max-steps",
            "300",
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    let (sa, ta, pa) = state(&scene, &full);
    let (sb, tb, pb) = state(&scene, &killed);
    assert_eq!((sa, ta), (sb, tb));
    assert_eq!(sa, 300);
    assert_bitwise_equal(&pa, &pb);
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
