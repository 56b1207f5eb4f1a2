//! A two-level solve that cannot build its coarse system says so: the CPU step reports it
//! (and reports nothing when the system builds), and the run counts such steps in
//! summary.json instead of passing them off as two-level solves.

mod common;

use tangent::Scene;
use tangent::run::{Backend, BackendChoice, RunOptions, make_backend, run};

fn cavity_backend(preconditioner: &str) -> (Scene, Box<dyn Backend>) {
    let scene = common::cavity(&[
        "resolution.particles=16",
        &format!("solver.preconditioner=\"{preconditioner}\""),
    ]);
    let backend = make_backend(scene.clone(), BackendChoice::Cpu, None, None, &|_| {}).unwrap();
    (scene, backend)
}

#[test]
fn a_coarse_system_that_builds_is_no_fallback() {
    for preconditioner in ["jacobi", "two-level"] {
        let (_, mut backend) = cavity_backend(preconditioner);
        for _ in 0..3 {
            let report = backend.step().expect("the step runs");
            assert!(report.pcg.converged, "{preconditioner}");
            assert_eq!(report.coarse_fallback, None, "{preconditioner}");
        }
    }
}

#[test]
fn every_fallback_step_is_counted_in_the_summary() {
    let out = common::scratch("two-level-fallbacks");
    let (_, inner) = cavity_backend("two-level");
    // Every third step's coarse system is reported as not built.
    let mut backend = common::Tapped {
        inner,
        tap: |steps, r: &mut tangent::cpu::StepReport| {
            if steps.is_multiple_of(3) {
                r.coarse_fallback = Some("one aggregate only".into());
            }
        },
    };
    let opts = RunOptions {
        out_dir: out.clone(),
        max_steps: Some(10),
        progress: false,
        ..Default::default()
    };
    let summary = run(&mut backend, &opts).expect("the run completes");
    assert_eq!(summary.steps, 10);
    assert_eq!(summary.ppe_coarse_fallback_steps, 3);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["ppe_coarse_fallback_steps"], 3);
}
