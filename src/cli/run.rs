//! `tangent run CASE` and `tangent run --resume DIR`.

use super::{INTERRUPTED_EXIT, limits, load_case, load_checkpoint, parse_seconds};
use anyhow::{Context, Result, bail};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use tangent::Particles;
use tangent::output::checkpoint;
use tangent::run::{BackendChoice, RunOptions, make_backend, run, stopped_early};

#[derive(Args)]
pub struct RunArgs {
    /// The case: a TOML file, or a shipped case's name (`tangent cases`).
    #[arg(required_unless_present = "resume")]
    pub case: Option<PathBuf>,
    /// Override any case value: `--set fluid.viscosity=2e-3` (repeatable). With --resume,
    /// applied to the checkpoint's case (the resumed run then differs from an
    /// uninterrupted one).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Particles across the domain's shorter side, wall rows included.
    #[arg(long, value_name = "N", conflicts_with = "resume")]
    pub resolution: Option<u32>,
    /// Go on from DIR/checkpoint.bin (written on checkpoint steps and when a run stops) to
    /// the case's end, writing into DIR. A CPU run resumed without --set reproduces the
    /// uninterrupted run bit for bit.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["case", "out"])]
    pub resume: Option<PathBuf>,
    /// Stop after N steps and write the outputs as at a normal end.
    #[arg(long, value_name = "N")]
    pub max_steps: Option<u64>,
    /// Stop after this many seconds of wall time and write the outputs and the checkpoint
    /// as at a normal end (status `wall-time`); --resume goes on from there.
    #[arg(long, value_name = "SECONDS", value_parser = parse_seconds)]
    pub max_wall_time: Option<f64>,
    /// Output folder (default: out/<case name>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// No progress bar or progress lines.
    #[arg(long)]
    pub quiet: bool,
    /// `cpu` (the f64 reference), `gpu` (the best adapter, software ones included) or
    /// `auto` (a hardware GPU if there is one, else the CPU).
    #[arg(long, value_enum, default_value_t = BackendChoice::Cpu)]
    pub backend: BackendChoice,
    /// Take the GPU adapter whose name contains this text (see `tangent info`).
    #[arg(long, value_name = "NAME")]
    pub adapter: Option<String>,
}

pub fn main(args: RunArgs, stop: &Arc<AtomicBool>) -> Result<ExitCode> {
    let mut code = ExitCode::SUCCESS;
    let (scene, start, resume) = match (&args.resume, &args.case) {
        (Some(dir), _) => {
            let (scene, state, run) = load_checkpoint(dir, &args.set)?;
            (scene, Some(state), Some(run))
        }
        (None, Some(case)) => (load_case(case, &args.set, args.resolution)?, None, None),
        (None, None) => bail!("run: expected a case file or --resume DIR"),
    };
    let out = match (&args.resume, &args.out) {
        (Some(dir), _) | (None, Some(dir)) => dir.clone(),
        (None, None) => PathBuf::from("out").join(&scene.name),
    };
    let quiet = args.quiet;
    if let (Some(s), false) = (&start, quiet) {
        eprintln!(
            "resuming {} from {} at step {}, t = {:.6e} s",
            scene.name,
            out.join(checkpoint::FILE_NAME).display(),
            s.steps,
            s.time
        );
    }
    let mut backend = make_backend(
        scene,
        args.backend,
        args.adapter.as_deref(),
        start,
        &|m: &str| {
            if !quiet {
                eprintln!("{m}");
            }
        },
    )?;
    if !args.quiet {
        let n = Particles::for_scene(backend.scene());
        eprintln!(
            "{}: {} particles ({} fluid, {} wall) on {} ({} CPU threads); writing to {}",
            backend.scene().name,
            n.len(),
            n.n_fluid,
            n.n_wall(),
            backend.name(),
            rayon::current_num_threads(),
            out.display()
        );
    }
    let opts = RunOptions {
        out_dir: out.clone(),
        max_steps: args.max_steps,
        progress: !args.quiet,
        resume,
        limits: limits(args.max_wall_time, stop),
    };
    let summary = run(backend.as_mut(), &opts).with_context(|| {
        format!(
            "the run stopped; the outputs so far are in {}",
            out.display()
        )
    })?;
    let pressure = match summary.density_error_max {
        Some(d) => format!("largest |rho / rho0 - 1| {d:.2e}"),
        None => format!(
            "PCG {:.1} mean / {} max",
            summary.ppe_iterations_mean, summary.ppe_iterations_max
        ),
    };
    println!(
        "{}: {} after {} steps, t = {:.6e} s, {:.1} s wall, {:.3e} particle-steps/s, {pressure}, {} wall crossings",
        summary.case,
        summary.status,
        summary.steps,
        summary.simulated_time_s,
        summary.wall_time_s,
        summary.particle_steps_per_s,
        summary.wall_crossings
    );
    if let Some(e) = &summary.errors {
        // The per-sample list stays in summary.json.
        let mut brief = e.clone();
        if let Some(o) = brief.as_object_mut() {
            o.remove("samples");
        }
        println!("errors against the reference: {brief}");
    }
    if stopped_early(&summary.status) {
        eprintln!(
            "{}: stopped early ({}); `tangent run --resume {}` goes on from its checkpoint",
            summary.case,
            summary.status,
            out.display()
        );
        if summary.status == tangent::run::INTERRUPTED {
            code = ExitCode::from(INTERRUPTED_EXIT);
        }
    }
    if summary.ppe_unconverged_steps > 0 {
        bail!(
            "{} steps ended with an unconverged pressure solve (see summary.json)",
            summary.ppe_unconverged_steps
        );
    }
    Ok(code)
}
