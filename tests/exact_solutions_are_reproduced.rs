//! The transient Poiseuille and Couette flows match their series solutions, and the
//! Taylor-Green vortex decays at its exact rate, at coarse resolution on the CPU; the plate
//! flows also on the GPU. Each run crosses no wall and converges its pressure solve in every
//! step.

mod common;

use std::path::Path;
use tangent::Scene;
use tangent::cpu::CpuSolver;
use tangent::run::{Backend, RunOptions, run};
use tangent::sweep::convergence::at_resolution;

fn case(name: &str, spacings: u32) -> Scene {
    let path = common::repo().join(format!("cases/{name}.toml"));
    at_resolution(&path, spacings, &["output.vtk=false".into()]).expect("the case loads")
}

/// Runs to the end and returns summary.json's `errors`.
fn errors(backend: &mut dyn Backend, out: &Path) -> serde_json::Value {
    let opts = RunOptions {
        out_dir: out.to_path_buf(),
        max_steps: None,
        progress: false,
        ..Default::default()
    };
    let s = run(backend, &opts).expect("the run completes");
    assert_eq!(s.status, "completed");
    assert_eq!(s.wall_crossings, 0);
    assert_eq!(s.ppe_unconverged_steps, 0);
    s.errors.expect("errors against the exact solution")
}

fn linf(e: &serde_json::Value) -> f64 {
    e["velocity_linf_rel"].as_f64().unwrap()
}

// Measured at 20 spacings across the channel, t = 0.2 L^2 / nu: Poiseuille 7.1e-4 and
// Couette 7.8e-5 of the largest speed (README); the bounds leave room for round-off.
const POISEUILLE_BOUND: f64 = 2e-3;
const COUETTE_BOUND: f64 = 5e-4;

#[test]
fn plate_flows_match_the_series_on_the_cpu() {
    for (name, bound) in [("poiseuille", POISEUILLE_BOUND), ("couette", COUETTE_BOUND)] {
        let mut solver = CpuSolver::new(case(name, 20));
        let e = errors(&mut solver, &common::scratch(&format!("exact-{name}")));
        eprintln!("{name}: velocity_linf_rel {:.3e}", linf(&e));
        assert!(linf(&e) < bound, "{name}: {e}");
        // Every sample time, not just the end: early on the error is relative to a small
        // speed (Poiseuille at t = 0.02: 3.2e-3 of 0.16 u_max).
        for s in e["samples"].as_array().unwrap() {
            assert!(
                s["velocity_linf_rel"].as_f64().unwrap() < 5e-3,
                "{name}: {s}"
            );
        }
    }
}

#[test]
fn plate_flows_match_the_series_on_the_gpu() {
    let Some(_) = common::gpu("plate_flows_match_the_series_on_the_gpu") else {
        return;
    };
    use tangent::gpu::{AdapterChoice, GpuSolver};
    for (name, bound) in [("poiseuille", POISEUILLE_BOUND), ("couette", COUETTE_BOUND)] {
        let mut solver = GpuSolver::new(case(name, 20), &AdapterChoice::Best).unwrap();
        let e = errors(&mut solver, &common::scratch(&format!("exact-gpu-{name}")));
        eprintln!("{name} (gpu): velocity_linf_rel {:.3e}", linf(&e));
        assert!(linf(&e) < bound, "{name}: {e}");
    }
}

#[test]
fn taylor_green_decays_at_its_rate() {
    let mut solver = CpuSolver::new(case("taylor-green", 40));
    let e = errors(&mut solver, &common::scratch("exact-taylor-green"));
    let rate = e["decay_rate_error_rel"].as_f64().unwrap();
    eprintln!(
        "taylor-green: decay rate error {rate:.4}, velocity_linf_rel {:.3e}",
        linf(&e)
    );
    // Measured at 40 x 40: 2.3 % in the rate, 2.3 % in the velocity at t = 1.
    assert!(rate < 0.035, "{e}");
    assert!(linf(&e) < 0.05, "{e}");
}
