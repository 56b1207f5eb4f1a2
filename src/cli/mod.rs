//! The subcommands of the `tangent` command line, one module each, and what they share.

pub mod bench;
pub mod cases;
pub mod info;
pub mod plan;
pub mod report;
pub mod run;
pub mod study;
pub mod validate;

use anyhow::Result;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};
use tangent::output::checkpoint;
use tangent::run::{RunLimits, RunState};
use tangent::scene::Scene;
use tangent::scene::case::{Preconditioner, WallTreatment};
use tangent::state::SolverState;

/// The exit status of a run that a stop request (Ctrl-C, SIGTERM) ended.
pub const INTERRUPTED_EXIT: u8 = 130;

pub fn parse_seconds(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("expected a number of seconds >= 0, found `{s}`")),
    }
}

/// The limits of a run or sweep: `max_wall_time` seconds from now, and the stop request that
/// Ctrl-C and SIGTERM set.
pub fn limits(max_wall_time: Option<f64>, stop: &Arc<AtomicBool>) -> RunLimits {
    RunLimits {
        deadline: max_wall_time.map(|s| Instant::now() + Duration::from_secs_f64(s)),
        stop: Some(stop.clone()),
    }
}

pub fn parse_preconditioner(s: &str) -> Result<Preconditioner, String> {
    Preconditioner::ALL
        .into_iter()
        .find(|p| p.name() == s)
        .ok_or_else(|| {
            let words: Vec<&str> = Preconditioner::ALL.iter().map(|p| p.name()).collect();
            format!(
                "unknown preconditioner `{s}`; expected one of {}",
                words.join(", ")
            )
        })
}

pub fn parse_treatment(s: &str) -> Result<WallTreatment, String> {
    WallTreatment::ALL
        .into_iter()
        .find(|t| t.name() == s)
        .ok_or_else(|| {
            let names: Vec<&str> = WallTreatment::ALL.iter().map(|t| t.name()).collect();
            format!(
                "unknown wall treatment `{s}`; expected one of {}",
                names.join(", ")
            )
        })
}

pub fn load_case(case: &Path, set: &[String], resolution: Option<u32>) -> Result<Scene> {
    let mut overrides = set.to_vec();
    if let Some(n) = resolution {
        overrides.push(format!("resolution={{ particles = {n} }}"));
    }
    Ok(Scene::open(case, &overrides)?)
}

/// The scene, the solver state and the driver state of `dir/checkpoint.bin`.
pub fn load_checkpoint(dir: &Path, set: &[String]) -> Result<(Scene, SolverState, RunState)> {
    let c = tangent::run::read_checkpoint(dir)?;
    let file = format!(
        "{} (the case of {})",
        c.case_file,
        dir.join(checkpoint::FILE_NAME).display()
    );
    let scene = Scene::from_source(&file, &c.case, set)?;
    let state = c
        .solver_state(&scene)
        .map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?;
    Ok((scene, state, c.run))
}
