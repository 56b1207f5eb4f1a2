//! The `tangent` command line.

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};
use tangent::Particles;
use tangent::gpu::AdapterChoice;
use tangent::output::checkpoint::{self, SolverState};
use tangent::plan::Plan;
use tangent::run::{
    BackendChoice, RunLimits, RunOptions, RunState, make_backend, run, stopped_early,
};
use tangent::scene::Scene;
use tangent::scene::case::{Preconditioner, WallTreatment};
use tangent::validate::stability::{self, HARD_CASES, TREATMENTS};
use tangent::validate::{SweepError, SweepOptions, convergence, cylinder};

#[derive(Parser)]
#[command(
    name = "tangent",
    version,
    about = "Incompressible SPH with multiple boundary tangent walls"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a case and write its outputs.
    Run(RunArgs),
    /// Print the stages a case needs, in the order a step runs them.
    Plan(CaseArgs),
    /// List the GPU adapters with their limits and features.
    Info,
    /// Time the cavity step at several particle counts; writes bench.json.
    Bench(BenchArgs),
    /// Run a benchmark at several resolutions and compare it with its reference:
    /// `poiseuille`, `couette`, `taylor-green` (convergence orders), `cylinder`, or
    /// `stability` (the hard cases under MBT and the rival wall treatments).
    Validate(ValidateArgs),
    /// Write the results tables of docs/ from the run folders under results/.
    Report(ReportArgs),
}

#[derive(Args)]
struct ReportArgs {
    /// The run folders the tables are read from.
    #[arg(default_value = "results")]
    results: PathBuf,
    /// The documents the tables are written into (between their markers).
    #[arg(long, value_name = "DOCS", default_value = "docs")]
    out: PathBuf,
    /// Write nothing; fail, naming each table, where the documents differ from results/.
    #[arg(long)]
    check: bool,
}

#[derive(Args)]
struct ValidateArgs {
    /// `poiseuille`, `couette`, `taylor-green`, `cylinder` or `stability`.
    benchmark: String,
    /// The case file (default: cases/<benchmark>.toml; for the cylinder and stability,
    /// the folder of the file given holds their cases).
    #[arg(long)]
    case: Option<PathBuf>,
    /// Cylinder: the Reynolds numbers Re_D of the cases/cylinder-re<N>.toml to run
    /// (default 10,20,30,40,50).
    #[arg(long, value_delimiter = ',')]
    reynolds: Vec<u32>,
    /// Poiseuille, Couette, Taylor-Green: spacings across the reference length,
    /// comma-separated (default 10,20,40).
    #[arg(long, value_delimiter = ',')]
    resolutions: Vec<u32>,
    /// Override any case value in every run (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Read the runs that already finished under the output folder instead of running them.
    #[arg(long)]
    reuse: bool,
    #[arg(long, value_enum, default_value_t = BackendChoice::Cpu)]
    backend: BackendChoice,
    #[arg(long, value_name = "NAME")]
    adapter: Option<String>,
    /// Stability: the hard cases to run (default: all of them).
    #[arg(long, value_delimiter = ',')]
    cases: Vec<String>,
    /// Stability: the wall treatments (default: mbt and the seed's rivals).
    #[arg(long, value_delimiter = ',', value_parser = parse_treatment)]
    treatments: Vec<WallTreatment>,
    /// Stop each run after N steps.
    #[arg(long, value_name = "N")]
    max_steps: Option<u64>,
    /// Stop the sweep cleanly after this many seconds of wall time, with the run in hand
    /// checkpointed: the same command with --reuse goes on from there.
    #[arg(long, value_name = "SECONDS", value_parser = parse_seconds)]
    max_wall_time: Option<f64>,
    /// Output folder (default: out/validate-<benchmark>).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    #[arg(long)]
    quiet: bool,
}

impl ValidateArgs {
    /// The folder of `--case` (default `cases/`): where a sweep over several cases finds them.
    fn cases_dir(&self) -> PathBuf {
        self.case
            .as_ref()
            .map(|c| c.parent().map(|p| p.to_path_buf()).unwrap_or_default())
            .unwrap_or_else(|| PathBuf::from("cases"))
    }
}

fn parse_seconds(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("expected a number of seconds >= 0, found `{s}`")),
    }
}

/// The limits of a run or sweep: `max_wall_time` seconds from now, and the stop request that
/// Ctrl-C and SIGTERM set.
fn limits(max_wall_time: Option<f64>, stop: &Arc<AtomicBool>) -> RunLimits {
    RunLimits {
        deadline: max_wall_time.map(|s| Instant::now() + Duration::from_secs_f64(s)),
        stop: Some(stop.clone()),
    }
}

fn parse_preconditioner(s: &str) -> Result<Preconditioner, String> {
    Preconditioner::ALL
        .into_iter()
        .find(|p| p.name() == s)
        .ok_or_else(|| format!("unknown preconditioner `{s}`; expected jacobi or two-level"))
}

fn parse_treatment(s: &str) -> Result<WallTreatment, String> {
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

#[derive(Args)]
struct BenchArgs {
    /// The case to scale (default: the cavity).
    #[arg(long, default_value = "cases/cavity-re100.toml")]
    case: PathBuf,
    /// Particle counts, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "10000,100000")]
    particles: Vec<usize>,
    /// `cpu`, `gpu` or both (`cpu,gpu`).
    #[arg(long, value_delimiter = ',', default_value = "cpu,gpu")]
    backends: Vec<String>,
    /// The pressure solve's preconditioners, each timed on every backend that runs it:
    /// `jacobi`, `two-level` (CPU only) or both.
    #[arg(long, value_delimiter = ',', default_value = "jacobi", value_parser = parse_preconditioner)]
    preconditioners: Vec<Preconditioner>,
    /// Untimed steps first, then timed ones.
    #[arg(long, default_value_t = 5)]
    warmup: usize,
    #[arg(long, default_value_t = 10)]
    steps: usize,
    /// Take the GPU adapter whose name contains this text.
    #[arg(long, value_name = "NAME")]
    adapter: Option<String>,
    /// Where bench.json goes.
    #[arg(long, default_value = "out/bench")]
    out: PathBuf,
}

#[derive(Args)]
struct CaseArgs {
    /// The case file (TOML).
    case: PathBuf,
    /// Override any case value: `--set fluid.viscosity=2e-3` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Particles across the domain's shorter side, wall rows included.
    #[arg(long, value_name = "N")]
    resolution: Option<u32>,
}

#[derive(Args)]
struct RunArgs {
    /// The case file (TOML).
    #[arg(required_unless_present = "resume")]
    case: Option<PathBuf>,
    /// Override any case value: `--set fluid.viscosity=2e-3` (repeatable). With --resume,
    /// applied to the checkpoint's case (the resumed run then differs from an
    /// uninterrupted one).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Particles across the domain's shorter side, wall rows included.
    #[arg(long, value_name = "N", conflicts_with = "resume")]
    resolution: Option<u32>,
    /// Go on from DIR/checkpoint.bin (written on checkpoint steps and when a run stops) to
    /// the case's end, writing into DIR. A CPU run resumed without --set reproduces the
    /// uninterrupted run bit for bit.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["case", "out"])]
    resume: Option<PathBuf>,
    /// Stop after N steps and write the outputs as at a normal end.
    #[arg(long, value_name = "N")]
    max_steps: Option<u64>,
    /// Stop after this many seconds of wall time and write the outputs and the checkpoint
    /// as at a normal end (status `wall-time`); --resume goes on from there.
    #[arg(long, value_name = "SECONDS", value_parser = parse_seconds)]
    max_wall_time: Option<f64>,
    /// Output folder (default: out/<case name>).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// No progress bar or progress lines.
    #[arg(long)]
    quiet: bool,
    /// `cpu` (the f64 reference), `gpu` (the best adapter, software ones included) or
    /// `auto` (a hardware GPU if there is one, else the CPU).
    #[arg(long, value_enum, default_value_t = BackendChoice::Cpu)]
    backend: BackendChoice,
    /// Take the GPU adapter whose name contains this text (see `tangent info`).
    #[arg(long, value_name = "NAME")]
    adapter: Option<String>,
}

impl CaseArgs {
    fn load(&self) -> Result<Scene> {
        load_case(&self.case, &self.set, self.resolution)
    }
}

fn load_case(case: &std::path::Path, set: &[String], resolution: Option<u32>) -> Result<Scene> {
    let mut overrides = set.to_vec();
    if let Some(n) = resolution {
        overrides.push(format!("resolution={{ particles = {n} }}"));
    }
    Ok(Scene::load(case, &overrides)?)
}

/// The scene, the solver state and the driver state of `dir/checkpoint.bin`.
fn load_checkpoint(
    dir: &std::path::Path,
    set: &[String],
) -> Result<(Scene, SolverState, RunState)> {
    let c = checkpoint::read(dir)?;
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

fn main() -> ExitCode {
    match real_main() {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            match e.downcast_ref::<SweepError>() {
                Some(SweepError::Stopped { status, .. }) if status == tangent::run::INTERRUPTED => {
                    ExitCode::from(INTERRUPTED_EXIT)
                }
                _ => ExitCode::FAILURE,
            }
        }
    }
}

/// The exit status of a run that a stop request (Ctrl-C, SIGTERM) ended.
const INTERRUPTED_EXIT: u8 = 130;

fn real_main() -> Result<ExitCode> {
    let cli = Cli::parse();
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        ctrlc::set_handler(move || {
            if stop.swap(true, Ordering::Relaxed) {
                // A second request: stop at once, as without the handler.
                std::process::exit(INTERRUPTED_EXIT.into());
            }
            eprintln!(
                "stopping after this step, with the outputs and the checkpoint written (again to stop at once)"
            );
        })?;
    }
    let mut code = ExitCode::SUCCESS;
    match cli.command {
        Command::Report(args) => {
            let paths = tangent::report::Paths {
                results: args.results,
                docs: args.out,
                ..Default::default()
            };
            if args.check {
                let drift = tangent::report::check(&paths)?;
                if !drift.is_empty() {
                    let lines: Vec<String> = drift.iter().map(|d| d.to_string()).collect();
                    bail!(
                        "{}\nrun `tangent report {} --out {}` to write them",
                        lines.join("\n"),
                        paths.results.display(),
                        paths.docs.display()
                    );
                }
                println!(
                    "{}: every table matches {}",
                    paths.docs.display(),
                    paths.results.display()
                );
            } else {
                for path in tangent::report::write(&paths)? {
                    println!("wrote {}", path.display());
                }
            }
        }
        Command::Plan(args) => {
            let scene = args.load()?;
            let particles = Particles::for_scene(&scene);
            println!(
                "{}: {} fluid + {} wall particles, dx = {} m, Re = {:.4}",
                scene.name,
                particles.n_fluid,
                particles.n_wall(),
                scene.dx,
                scene.reynolds()
            );
            print!("{}", Plan::for_scene(&scene));
        }
        Command::Bench(args) => {
            let choice = match &args.adapter {
                Some(name) => AdapterChoice::Named(name.clone()),
                None => AdapterChoice::Best,
            };
            let mut rows = Vec::new();
            let mut failed: Vec<String> = Vec::new();
            for backend in &args.backends {
                let gpu = match backend.as_str() {
                    "cpu" => None,
                    "gpu" => Some(&choice),
                    other => bail!("--backends: expected cpu or gpu, found {other}"),
                };
                for &pc in &args.preconditioners {
                    if gpu.is_some() && pc != Preconditioner::Jacobi {
                        eprintln!(
                            "bench: the GPU runs the jacobi preconditioner only; no {} row",
                            pc.name()
                        );
                        continue;
                    }
                    for &n in &args.particles {
                        eprintln!("bench: {backend}, {}, about {n} particles ...", pc.name());
                        // A row that fails (an N beyond the device's buffer limits) is
                        // reported and the others are still measured and written.
                        match tangent::bench::bench_one(
                            &args.case,
                            n,
                            gpu,
                            pc,
                            args.warmup,
                            args.steps,
                        ) {
                            Ok(row) => rows.push(row),
                            Err(e) => failed.push(format!(
                                "{backend}, {}, about {n} particles: {e:#}",
                                pc.name()
                            )),
                        }
                    }
                }
            }
            tangent::bench::print_table(&rows);
            std::fs::create_dir_all(&args.out)?;
            let path = args.out.join("bench.json");
            tangent::output::write_atomic(&path, serde_json::to_string_pretty(&rows)?.as_bytes())?;
            println!("wrote {}", path.display());
            if !failed.is_empty() {
                bail!(
                    "{} row(s) not measured:\n  {}",
                    failed.len(),
                    failed.join("\n  ")
                );
            }
        }
        Command::Validate(args) => {
            let out = args.out.clone().unwrap_or_else(|| {
                PathBuf::from("out").join(format!("validate-{}", args.benchmark))
            });
            let quiet = args.quiet;
            let sweep = SweepOptions {
                reuse: args.reuse,
                progress: !quiet,
                limits: limits(args.max_wall_time, &stop),
            };
            let mut backend = |scene: Scene, start: Option<SolverState>| {
                if !quiet {
                    eprintln!("validate: {} at dx = {:e} m", scene.name, scene.dx);
                }
                make_backend(
                    scene,
                    args.backend,
                    args.adapter.as_deref(),
                    start,
                    &|m: &str| eprintln!("{m}"),
                )
                .map_err(|e| SweepError::Run(e.to_string()))
            };
            match args.benchmark.as_str() {
                "poiseuille" | "couette" | "taylor-green" => {
                    let case = args
                        .case
                        .clone()
                        .unwrap_or_else(|| PathBuf::from(format!("cases/{}.toml", args.benchmark)));
                    let rows = convergence::sweep(
                        &case,
                        &if args.resolutions.is_empty() {
                            vec![10, 20, 40]
                        } else {
                            args.resolutions.clone()
                        },
                        &args.set,
                        &out,
                        &mut backend,
                        &sweep,
                    )?;
                    print!("{}", convergence::format_table(&rows));
                    println!("wrote {}", out.join("convergence.csv").display());
                }
                "cylinder" | "stability" if !args.resolutions.is_empty() => bail!(
                    "validate {}: --resolutions applies to poiseuille, couette and taylor-green; set one resolution for every run with --set resolution.particles=N",
                    args.benchmark
                ),
                "cylinder" => {
                    let cases = args.cases_dir();
                    let reynolds: Vec<u32> = if args.reynolds.is_empty() {
                        vec![10, 20, 30, 40, 50]
                    } else {
                        args.reynolds.clone()
                    };
                    let rows =
                        cylinder::sweep(&cases, &reynolds, &args.set, &out, &mut backend, &sweep)?;
                    print!("{}", cylinder::format_table(&rows));
                    println!("wrote {}", out.join("cylinder.csv").display());
                }
                "stability" => {
                    let cases: Vec<String> = if args.cases.is_empty() {
                        HARD_CASES.iter().map(|c| c.to_string()).collect()
                    } else {
                        args.cases.clone()
                    };
                    let treatments = if args.treatments.is_empty() {
                        TREATMENTS.to_vec()
                    } else {
                        args.treatments.clone()
                    };
                    let dir = args.cases_dir();
                    let rows = stability::sweep(
                        &dir,
                        &cases,
                        &treatments,
                        &args.set,
                        args.max_steps,
                        &out,
                        &mut backend,
                        &sweep,
                    )?;
                    print!("{}", stability::format_table(&rows));
                    println!("wrote {}", out.join("stability.csv").display());
                }
                other => bail!(
                    "validate: unknown benchmark `{other}`; expected poiseuille, couette, taylor-green, cylinder or stability"
                ),
            }
        }
        Command::Info => {
            println!("CPU backend: {} threads", rayon::current_num_threads());
            let adapters = tangent::gpu::list_adapters();
            if adapters.is_empty() {
                println!(
                    "GPU adapters: none (on Linux without a GPU: apt-get install mesa-vulkan-drivers)"
                );
            }
            for (k, a) in adapters.iter().enumerate() {
                println!(
                    "GPU adapter {k}: {} ({}, {}), driver {} {}",
                    a.name, a.backend, a.device_type, a.driver, a.driver_info
                );
                println!(
                    "  max storage binding {} MiB, max buffer {} MiB, {} storage buffers per stage, workgroup x <= {}, {} invocations, timestamp queries: {}",
                    a.max_storage_buffer_binding_size >> 20,
                    a.max_buffer_size >> 20,
                    a.max_storage_buffers_per_shader_stage,
                    a.max_compute_workgroup_size_x,
                    a.max_compute_invocations_per_workgroup,
                    if a.timestamp_query { "yes" } else { "no" }
                );
            }
        }
        Command::Run(args) => {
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
                limits: limits(args.max_wall_time, &stop),
            };
            let summary = run(backend.as_mut(), &opts).with_context(|| {
                format!(
                    "the run stopped; the outputs so far are in {}",
                    out.display()
                )
            })?;
            println!(
                "{}: {} after {} steps, t = {:.6e} s, {:.1} s wall, {:.3e} particle-steps/s, PCG {:.1} mean / {} max, {} wall crossings",
                summary.case,
                summary.status,
                summary.steps,
                summary.simulated_time_s,
                summary.wall_time_s,
                summary.particle_steps_per_s,
                summary.ppe_iterations_mean,
                summary.ppe_iterations_max,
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
        }
    }
    Ok(code)
}
