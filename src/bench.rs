//! `tangent bench`: throughput of the cavity step at several particle counts on the chosen
//! backends and preconditioners: median wall time per step, particle-steps per second and
//! PCG iterations per step, printed as a table and written to bench.json; and how each
//! (backend, preconditioner) series grows with the particle count, as the exponents of
//! fitted power laws (fit.json) and a log-log plot (bench.png).

use crate::cpu::CpuSolver;
use crate::gpu::AdapterChoice;
use crate::gpu::solver::GpuSolver;
use crate::output::host::HostSummary;
use crate::output::plot::ScalingSeries;
use crate::run::Backend;
use crate::scene::Scene;
use crate::scene::case::Preconditioner;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Instant;

#[derive(Clone, Debug, Serialize, Deserialize)]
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
    /// Mean milliseconds per stage, in step order: wall-clock laps on the CPU, device time
    /// from timestamp queries on a GPU that has them.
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
            println!("    time per stage: {}", shares.join(", "));
        }
    }
}

/// The exponent b of the power law y = a x^b closest to `points` (x, y) by least squares on
/// log y against log x; `None` where fewer than two distinct x are given or a value is not
/// positive (its logarithm does not exist).
pub fn power_law_exponent(points: &[(f64, f64)]) -> Option<f64> {
    if points.len() < 2 || points.iter().any(|&(x, y)| !(x > 0.0 && y > 0.0)) {
        return None;
    }
    let logs: Vec<(f64, f64)> = points.iter().map(|&(x, y)| (x.ln(), y.ln())).collect();
    let n = logs.len() as f64;
    let mean_x = logs.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_y = logs.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = logs.iter().map(|p| (p.0 - mean_x).powi(2)).sum();
    let sxy: f64 = logs.iter().map(|p| (p.0 - mean_x) * (p.1 - mean_y)).sum();
    // Equal x (the same count asked for twice) leave the slope undetermined.
    if sxx <= 1e-12 * n {
        return None;
    }
    Some(sxy / sxx)
}

/// How one (backend, preconditioner) series grows with the particle count N: a row of
/// fit.json.
#[derive(Clone, Debug, Serialize)]
pub struct SeriesFit {
    pub backend: String,
    pub preconditioner: Preconditioner,
    /// b in median step time ~ N^b; null where [`power_law_exponent`] has none.
    pub time_exponent: Option<f64>,
    /// b in PCG iterations per step ~ N^b; null where [`power_law_exponent`] has none.
    pub iterations_exponent: Option<f64>,
    /// The rows fitted.
    pub points: usize,
}

/// The rows of each (backend, preconditioner), in the order the series first appear.
fn series(rows: &[BenchRow]) -> Vec<Vec<&BenchRow>> {
    let mut groups: Vec<Vec<&BenchRow>> = Vec::new();
    for r in rows {
        match groups
            .iter_mut()
            .find(|g| g[0].backend == r.backend && g[0].preconditioner == r.preconditioner)
        {
            Some(g) => g.push(r),
            None => groups.push(vec![r]),
        }
    }
    groups
}

fn fit_of(group: &[&BenchRow]) -> SeriesFit {
    let against_n = |y: fn(&BenchRow) -> f64| {
        let points: Vec<(f64, f64)> = group.iter().map(|r| (r.particles as f64, y(r))).collect();
        power_law_exponent(&points)
    };
    SeriesFit {
        backend: group[0].backend.clone(),
        preconditioner: group[0].preconditioner,
        time_exponent: against_n(|r| r.median_step_ms),
        iterations_exponent: against_n(|r| r.pcg_iterations_per_step),
        points: group.len(),
    }
}

/// The fit of every series with two rows or more.
pub fn fit(rows: &[BenchRow]) -> Vec<SeriesFit> {
    series(rows)
        .iter()
        .filter(|g| g.len() >= 2)
        .map(|g| fit_of(g))
        .collect()
}

/// Every series as bench.png draws it, with its exponents where it has them.
pub fn plot_series(rows: &[BenchRow]) -> Vec<ScalingSeries> {
    series(rows)
        .iter()
        .map(|g| {
            let f = fit_of(g);
            ScalingSeries {
                name: format!("{} {}", f.backend, f.preconditioner.name()),
                points: g
                    .iter()
                    .map(|r| {
                        (
                            r.particles as f64,
                            r.median_step_ms,
                            r.pcg_iterations_per_step,
                        )
                    })
                    .collect(),
                time_exponent: f.time_exponent,
                iterations_exponent: f.iterations_exponent,
            }
        })
        .collect()
}

/// `N^b` with two decimals, or `-` where there is no exponent.
pub fn exponent_text(b: Option<f64>) -> String {
    b.map_or("-".into(), |b| format!("N^{b:.2}"))
}

pub fn print_fit(fits: &[SeriesFit]) {
    if fits.is_empty() {
        println!("no series has two particle counts; no exponents fitted");
        return;
    }
    println!("fitted power laws in the particle count N (least squares on the log-log points):");
    println!(
        "{:<48} {:<14} {:>7} {:>12} {:>12}",
        "backend", "preconditioner", "points", "step time", "PCG/step"
    );
    for f in fits {
        println!(
            "{:<48} {:<14} {:>7} {:>12} {:>12}",
            f.backend,
            f.preconditioner.name(),
            f.points,
            exponent_text(f.time_exponent),
            exponent_text(f.iterations_exponent)
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_exact_power_law_gives_its_exponent() {
        let points: Vec<(f64, f64)> = [400.0, 900.0, 1e4, 1e5]
            .iter()
            .map(|&x: &f64| (x, 3.5 * x.powf(1.37)))
            .collect();
        let b = power_law_exponent(&points).unwrap();
        assert!((b - 1.37).abs() < 1e-12, "{b}");
        let flat: Vec<(f64, f64)> = points.iter().map(|p| (p.0, 9.0)).collect();
        assert!(power_law_exponent(&flat).unwrap().abs() < 1e-12);
        // Off a power law, the least-squares slope: log10 points (0, 0), (1, 1), (2, 3).
        let b = power_law_exponent(&[(1.0, 1.0), (10.0, 10.0), (100.0, 1000.0)]).unwrap();
        assert!((b - 1.5).abs() < 1e-12, "{b}");
    }

    #[test]
    fn no_exponent_without_two_distinct_positive_points() {
        assert_eq!(power_law_exponent(&[(1e4, 2.0)]), None);
        assert_eq!(power_law_exponent(&[(1e4, 2.0), (1e4, 3.0)]), None);
        assert_eq!(power_law_exponent(&[(1e4, 2.0), (1e5, 0.0)]), None);
    }
}
