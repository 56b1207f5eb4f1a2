//! The `tangent` command line.

mod cli;

use anyhow::Result;
use clap::{Parser, Subcommand};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use tangent::sweep::SweepError;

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
    Run(cli::run::RunArgs),
    /// Print the stages a case needs, in the order a step runs them.
    Plan(cli::plan::CaseArgs),
    /// List the shipped cases: their names stand for a case file wherever one is asked for.
    Cases,
    /// List the GPU adapters with their limits and features.
    Info,
    /// Time the cavity step at several particle counts; writes bench.json.
    Bench(cli::bench::BenchArgs),
    /// Run a benchmark at several resolutions and compare it with its reference:
    /// `poiseuille`, `couette`, `taylor-green` (convergence orders), `cylinder`, or
    /// `stability` (the hard cases under MBT and the rival wall treatments).
    Validate(cli::validate::ValidateArgs),
    /// Write the results tables of docs/ from the run folders under results/.
    Report(cli::report::ReportArgs),
    /// Run every point of a study (a base case and the overrides that vary it) and tabulate
    /// each point's error against its wall time, with the Pareto front.
    Study(cli::study::StudyArgs),
}

fn main() -> ExitCode {
    match real_main() {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            match e.downcast_ref::<SweepError>() {
                Some(SweepError::Stopped { status, .. }) if status == tangent::run::INTERRUPTED => {
                    ExitCode::from(cli::INTERRUPTED_EXIT)
                }
                _ => ExitCode::FAILURE,
            }
        }
    }
}

fn real_main() -> Result<ExitCode> {
    let cli = Cli::parse();
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        ctrlc::set_handler(move || {
            if stop.swap(true, Ordering::Relaxed) {
                // A second request: stop at once, as without the handler.
                std::process::exit(cli::INTERRUPTED_EXIT.into());
            }
            eprintln!(
                "stopping after this step, with the outputs and the checkpoint written (again to stop at once)"
            );
        })?;
    }
    match cli.command {
        Command::Run(args) => return cli::run::main(args, &stop),
        Command::Plan(args) => cli::plan::main(args)?,
        Command::Cases => cli::cases::main()?,
        Command::Info => cli::info::main(),
        Command::Bench(args) => cli::bench::main(args)?,
        Command::Validate(args) => cli::validate::main(args, &stop)?,
        Command::Report(args) => cli::report::main(args)?,
        Command::Study(args) => return cli::study::main(args, &stop),
    }
    Ok(ExitCode::SUCCESS)
}
