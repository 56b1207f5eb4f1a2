//! The hard cases, scaled down to CI size, stay numerically stable under MBT: no NaN or
//! blow-up, zero wall crossings, kinetic energy below that of the whole fluid moving at
//! twice the reference speed, the divergence error |div v| h / U bounded, and a converged
//! pressure solve in every step. The full-size cases are in cases/ and their table (with
//! the seed's rival treatments) in the README (`tangent validate stability`).

mod common;

use tangent::Scene;
use tangent::cpu::CpuSolver;
use tangent::output::summary::Summary;
use tangent::run::{RunOptions, run};

/// Largest rms over the fluid of |div v| h / U on any output step: MBT stays below 0.035
/// on every case here; a blow-up reaches 0.3 and more before the guard stops it.
const RMS_DIVERGENCE_BOUND: f64 = 0.05;

fn hard_case(name: &str, overrides: &[&str], steps: u64) -> (Scene, Summary) {
    let mut o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    o.push("output.vtk=false".into());
    let scene = Scene::load(&common::repo().join(format!("cases/{name}.toml")), &o)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut solver = CpuSolver::new(scene.clone());
    let opts = RunOptions {
        out_dir: common::scratch(&format!("stability-{name}")),
        max_steps: Some(steps),
        ..Default::default()
    };
    let summary = run(&mut solver, &opts).unwrap_or_else(|e| panic!("{name}: {e}"));
    (scene, summary)
}

/// `max_divergence` bounds the largest |div v| h / U on any output step: set at about
/// 1.5 times what each case measures (its worst particle sits at a corner or on the
/// cylinder, where the velocity gradient is singular); a blow-up exceeds 4.
fn assert_stable(name: &str, overrides: &[&str], steps: u64, max_divergence: f64) -> Summary {
    let (scene, s) = hard_case(name, overrides, steps);
    let d = &s.diagnostics;
    eprintln!(
        "{name}: {} steps, max div error {:.3}, rms {:.4}, crossings {}, KE max {:.3e}, min spacing {:.3} dx, min wall distance {:?} dx, PCG {:.0} mean",
        s.steps,
        d.max_divergence_error,
        d.rms_divergence_error,
        d.wall_crossings,
        d.kinetic_energy_max,
        d.min_spacing_over_dx.unwrap_or(f64::NAN),
        d.min_wall_distance_over_dx,
        d.pcg_iterations_mean
    );
    assert!(
        s.status != "failed" && !d.nan_detected && !d.blow_up_detected,
        "{name}: {s:?}"
    );
    assert_eq!(d.wall_crossings, 0, "{name}: wall crossings");
    assert_eq!(
        d.ppe_unconverged_steps, 0,
        "{name}: unconverged pressure solves"
    );
    let p = tangent::Particles::for_scene(&scene);
    let fluid_mass: f64 = p.mass[..p.n_fluid].iter().sum();
    let u = scene.speed_scale;
    let bound = 0.5 * fluid_mass * (2.0 * u) * (2.0 * u);
    assert!(
        d.kinetic_energy_max < bound,
        "{name}: KE {} >= {bound}",
        d.kinetic_energy_max
    );
    assert!(
        d.max_divergence_error < max_divergence,
        "{name}: {}",
        d.max_divergence_error
    );
    assert!(
        d.rms_divergence_error < RMS_DIVERGENCE_BOUND,
        "{name}: {}",
        d.rms_divergence_error
    );
    assert!(
        d.min_wall_distance_over_dx.is_none_or(|w| w > 0.0),
        "{name}"
    );
    s
}

#[test]
fn cavity_at_reynolds_number_1000() {
    // 41 x 41, 1500 steps to t = 937.5 s (9.4 L / U): the corner flows under the lid are
    // set up by then.
    assert_stable("cavity-re1000", &["resolution.particles=41"], 1500, 0.1);
}

#[test]
fn backward_facing_step() {
    assert_stable(
        "backward-facing-step",
        &["resolution.particles=21"],
        300,
        0.75,
    );
}

#[test]
fn forward_facing_step() {
    assert_stable(
        "forward-facing-step",
        &["resolution.particles=21"],
        300,
        1.3,
    );
}

#[test]
fn cylinder_at_its_highest_reynolds_number() {
    assert_stable("cylinder-re50", &["resolution.particles=55"], 200, 0.5);
}

#[test]
fn cavity_from_a_randomly_perturbed_lattice() {
    assert_stable("cavity-perturbed", &["resolution.particles=31"], 300, 0.25);
}

#[test]
fn cavity_for_twenty_thousand_steps() {
    // 21 x 21 particles, dt = 1.25 s: 20,000 steps to t = 25,000 s (250 L / U).
    let s = assert_stable(
        "cavity-long",
        &[
            "resolution.particles=21",
            "time.end=25000.0",
            "output.interval=2500.0",
        ],
        20_000,
        0.27,
    );
    assert_eq!(s.steps, 20_000);
}

#[test]
fn cavity_at_the_cfl_limit() {
    assert_stable("cavity-cfl-limit", &[], 1000, 0.32);
}
