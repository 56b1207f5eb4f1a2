//! `tangent study STUDY.toml`: every point of a study run (or read back with --reuse), and
//! the table and plot of its error against its cost.

use super::{INTERRUPTED_EXIT, limits, parse_seconds};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use tangent::run::{BackendChoice, make_backend};
use tangent::scene::Scene;
use tangent::state::SolverState;
use tangent::study::{self, Study};
use tangent::sweep::{SweepError, SweepOptions};

#[derive(Args)]
pub struct StudyArgs {
    /// The study file (docs/studies.md).
    pub study: PathBuf,
    /// Read the points that already finished under the output folder instead of running
    /// them, and go on from its checkpoint with a point that a limit stopped.
    #[arg(long)]
    pub reuse: bool,
    /// Stop the whole study cleanly after this many seconds of wall time: the point in hand
    /// is checkpointed (the same command with --reuse goes on from there), the points after
    /// it are rows `not run`.
    #[arg(long, value_name = "SECONDS", value_parser = parse_seconds)]
    pub max_wall_time: Option<f64>,
    /// Output folder (default: out/study-<name>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    #[arg(long, value_enum, default_value_t = BackendChoice::Cpu)]
    pub backend: BackendChoice,
    #[arg(long, value_name = "NAME")]
    pub adapter: Option<String>,
    #[arg(long)]
    pub quiet: bool,
}

pub fn main(args: StudyArgs, stop: &Arc<AtomicBool>) -> Result<ExitCode> {
    let study = Study::load(&args.study)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(format!("study-{}", study.name)));
    let quiet = args.quiet;
    let opts = SweepOptions {
        reuse: args.reuse,
        progress: !quiet,
        limits: limits(args.max_wall_time, stop),
    };
    let mut backend = |scene: Scene, start: Option<SolverState>| {
        make_backend(
            scene,
            args.backend,
            args.adapter.as_deref(),
            start,
            &|m: &str| eprintln!("{m}"),
        )
        .map_err(|e| SweepError::Run(e.to_string()))
    };
    let shown = args.study.display().to_string();
    let record = study::run(&study, &shown, &out, &mut backend, &opts)?;
    print!("{}", study::markdown_table(&record));
    for f in ["study.csv", "study.json", "study.md", "cost_accuracy.png"] {
        println!("wrote {}", out.join(f).display());
    }
    if stop.load(Ordering::Relaxed) {
        return Ok(ExitCode::from(INTERRUPTED_EXIT));
    }
    Ok(ExitCode::SUCCESS)
}
