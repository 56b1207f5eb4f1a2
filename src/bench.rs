//! `tangent bench`: throughput of the cavity step at several particle counts on the chosen
//! backends and preconditioners: median wall time per step, particle-steps per second and
//! PCG iterations per step, printed as a table and written to bench.json.

use crate::cpu::CpuSolver;
use crate::gpu::AdapterChoice;
use crate::gpu::solver::GpuSolver;
use crate::output::host::HostSummary;
use crate::run::Backend;
use crate::scene::Scene;
use crate::scene::case::Preconditioner;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

#[derive(Clone, Debug, Serialize)]
pub struct BenchRow {
    pub backend: String,
    pub preconditioner: Preconditioner,
    pub particles: usize,
    /// Untimed steps before the timed ones.
    pub warmup: usize,
    pub steps: usize,
    pub median_step_ms: f64,
    pub particle_steps_per_s: f64,
    pub pcg_iterations_per_step: f64,
    /// Device memory of the solver's buffers over the particle count, after the timed
    /// steps (GPU rows; null on the CPU).
    pub gpu_bytes_per_particle: Option<f64>,
    /// Mean device milliseconds per stage (GPU with timestamp queries), in step order.
    pub stage_ms: Vec<(String, f64)>,
    /// The machine it ran on (a GPU row's device is its backend).
    pub host: HostSummary,
}

/// Times `steps` steps (after `warmup` untimed ones, so that the start-up transient and
/// pipeline creation are left out) of the cavity case with about `particles` particles.
pub fn bench_one(
    case: &Path,
    particles: usize,
    gpu: Option<&AdapterChoice>,
    preconditioner: Preconditioner,
    warmup: usize,
    steps: usize,
) -> anyhow::Result<BenchRow> {
    let across = (particles as f64).sqrt().round().max(11.0) as u32;
    let mut scene = Scene::open(
        case,
        &[
            format!("resolution={{ particles = {across} }}"),
            "output.vtk=false".into(),
        ],
    )?;
    scene.preconditioner = preconditioner;
    let mut backend: Box<dyn Backend> = match gpu {
        Some(choice) => Box::new(GpuSolver::new(scene, choice)?),
        None => Box::new(CpuSolver::new(scene)),
    };
    let n = backend.particles()?.len();
    for _ in 0..warmup {
        backend.step()?;
    }
    backend.time_every_step();
    let mut times = Vec::with_capacity(steps);
    let mut iterations = 0u64;
    for _ in 0..steps {
        let t = Instant::now();
        let r = backend.step()?;
        times.push(t.elapsed().as_secs_f64());
        iterations += r.pcg.iterations as u64;
    }
    times.sort_by(f64::total_cmp);
    let median = times[times.len() / 2];
    Ok(BenchRow {
        backend: backend.name(),
        preconditioner,
        particles: n,
        warmup,
        steps,
        median_step_ms: median * 1e3,
        particle_steps_per_s: n as f64 / median,
        pcg_iterations_per_step: iterations as f64 / steps as f64,
        gpu_bytes_per_particle: backend.device_bytes().map(|b| b as f64 / n as f64),
        stage_ms: backend.stage_times_ms(),
        host: HostSummary::this_machine(),
    })
}

pub fn print_table(rows: &[BenchRow]) {
    println!(
        "{:<48} {:<14} {:>10} {:>6} {:>12} {:>16} {:>10}",
        "backend",
        "preconditioner",
        "particles",
        "steps",
        "step (ms)",
        "particle-steps/s",
        "PCG/step"
    );
    for r in rows {
        println!(
            "{:<48} {:<14} {:>10} {:>6} {:>12.2} {:>16.3e} {:>10.1}",
            r.backend,
            r.preconditioner.name(),
            r.particles,
            r.steps,
            r.median_step_ms,
            r.particle_steps_per_s,
            r.pcg_iterations_per_step
        );
        if !r.stage_ms.is_empty() {
            let total: f64 = r.stage_ms.iter().map(|s| s.1).sum();
            let shares: Vec<String> = r
                .stage_ms
                .iter()
                .map(|(name, ms)| {
                    format!("{name} {ms:.2} ms ({:.0} %)", 100.0 * ms / total.max(1e-12))
                })
                .collect();
            println!("    GPU time per stage: {}", shares.join(", "));
        }
    }
}
