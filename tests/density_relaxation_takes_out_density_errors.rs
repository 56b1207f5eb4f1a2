//! The density relaxation (`sph.density_relaxation`) takes the density error of a
//! disordered fluid at rest out step by step, where the divergence-free source alone leaves
//! it as it is; the GPU follows the CPU.

mod common;

use glam::DVec2;
use tangent::Particles;
use tangent::cpu::CpuSolver;
use tangent::probe::quality::shepard_sums;
use tangent::scene::Scene;

/// A closed box of still fluid on a lattice perturbed by a quarter of a spacing, with no
/// shifting: nothing but the pressure solve moves it.
fn still_disordered(alpha: f64) -> Scene {
    common::cavity(&[
        "resolution.particles=31",
        "resolution.perturbation=0.25",
        "resolution.perturbation_seed=1",
        "domain.sides.top={ condition = \"no-slip\" }",
        "sph.shifting=0",
        "scales.speed=1e-3",
        &format!("sph.density_relaxation={alpha}"),
    ])
}

/// The rms of the fluid particles' Shepard sums less one.
fn density_error(scene: &Scene, p: &Particles) -> f64 {
    let (shepard, _) = shepard_sums(scene, p, DVec2::ZERO).unwrap();
    (shepard.iter().map(|c| (c - 1.0).powi(2)).sum::<f64>() / shepard.len() as f64).sqrt()
}

/// The density error at the start and after each of `steps` steps.
fn errors(scene: &Scene, steps: usize) -> Vec<f64> {
    let mut solver = CpuSolver::new(scene.clone());
    let mut out = vec![density_error(scene, &solver.particles)];
    for _ in 0..steps {
        assert!(solver.step().unwrap().pcg.converged);
        out.push(density_error(scene, &solver.particles));
    }
    out
}

#[test]
fn without_it_the_error_stays() {
    let e = errors(&still_disordered(0.0), 5);
    eprintln!("density error, divergence-free source: {e:?}");
    assert!(
        e[0] > 1e-3,
        "the perturbed lattice has a density error: {}",
        e[0]
    );
    assert!(e.iter().all(|x| *x == e[0]), "{e:?}");
}

#[test]
fn with_it_the_error_falls_every_step() {
    let e = errors(&still_disordered(0.1), 20);
    eprintln!("density error, relaxation 0.1: {e:?}");
    assert!(e.windows(2).all(|w| w[1] < w[0]), "{e:?}");
    // Each step takes out about half the share asked for: the projection meets the
    // source's divergence on the pairs, not the Shepard sum itself.
    assert!(e[20] < 0.5 * e[0], "{e:?}");
}

#[test]
fn the_gpu_follows_the_cpu() {
    if common::gpu("the_gpu_follows_the_cpu").is_none() {
        return;
    }
    let scene = still_disordered(0.1);
    let (cpu, mut gpu, reports) = common::five_steps_on_both(&scene, 0);
    let p = gpu.download().unwrap().clone();
    let (_, dp) = common::largest_differences(&p, &cpu.particles, &scene);
    let (ec, eg) = (
        density_error(&scene, &cpu.particles),
        density_error(&scene, &p),
    );
    eprintln!("relaxation, 5 steps: position {dp:.2e} dx, density error CPU {ec:.4e} GPU {eg:.4e}");
    assert!(dp < 1e-4, "{dp}");
    assert!((eg / ec - 1.0).abs() < 1e-3, "{eg} {ec}");
    assert!(reports.iter().all(|r| r.pcg.converged));
}
