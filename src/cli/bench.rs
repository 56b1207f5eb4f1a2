//! `tangent bench`: the cavity step timed at several particle counts on each backend and
//! preconditioner; writes bench.json, the fitted exponents in N (fit.json) and their
//! log-log plot (bench.png).

use super::parse_preconditioner;
use anyhow::{Context, Result, bail};
use clap::Args;
use std::path::PathBuf;
use tangent::gpu::AdapterChoice;
use tangent::scene::case::Preconditioner;

#[derive(Args)]
pub struct BenchArgs {
    /// The case to scale: a file or a shipped case's name.
    #[arg(long, default_value = "cavity-re100")]
    pub case: PathBuf,
    /// Particle counts, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "10000,100000")]
    pub particles: Vec<usize>,
    /// `cpu`, `gpu` or both (`cpu,gpu`).
    #[arg(long, value_delimiter = ',', default_value = "cpu,gpu")]
    pub backends: Vec<String>,
    /// The pressure solve's preconditioners, each tried on every backend (one that a backend
    /// does not run is a failed row): `jacobi`, `two-level`, `multigrid`, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "multigrid", value_parser = parse_preconditioner)]
    pub preconditioners: Vec<Preconditioner>,
    /// Untimed steps first, then timed ones.
    #[arg(long, default_value_t = 5)]
    pub warmup: usize,
    #[arg(long, default_value_t = 10)]
    pub steps: usize,
    /// Take the GPU adapter whose name contains this text.
    #[arg(long, value_name = "NAME")]
    pub adapter: Option<String>,
    /// Where bench.json, fit.json and bench.png go.
    #[arg(long, default_value = "out/bench")]
    pub out: PathBuf,
    /// Measure nothing: read `--out`'s bench.json (rows of several runs merged, for
    /// example) and write its table, fit.json and bench.png again.
    #[arg(long)]
    pub replot: bool,
}

pub fn main(args: BenchArgs) -> Result<()> {
    if args.replot {
        let path = args.out.join("bench.json");
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("--replot: reading {}", path.display()))?;
        let rows: Vec<tangent::bench::BenchRow> =
            serde_json::from_str(&text).with_context(|| {
                format!(
                    "--replot: {}: expected the rows tangent bench writes",
                    path.display()
                )
            })?;
        return write_outputs(&args, &rows);
    }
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
            for &n in &args.particles {
                eprintln!("bench: {backend}, {}, about {n} particles ...", pc.name());
                // A row that fails (an N beyond the device's buffer limits, a
                // preconditioner the backend does not run) is reported at the end, and
                // the others are still measured and written.
                match tangent::bench::bench_one(&args.case, n, gpu, pc, args.warmup, args.steps) {
                    Ok(row) => rows.push(row),
                    Err(e) => failed.push(format!(
                        "{backend}, {}, about {n} particles: {e:#}",
                        pc.name()
                    )),
                }
            }
        }
    }
    std::fs::create_dir_all(&args.out)?;
    let path = args.out.join("bench.json");
    tangent::output::write_atomic(&path, serde_json::to_string_pretty(&rows)?.as_bytes())?;
    println!("wrote {}", path.display());
    write_outputs(&args, &rows)?;
    if !failed.is_empty() {
        bail!(
            "{} row(s) not measured:\n  {}",
            failed.len(),
            failed.join("\n  ")
        );
    }
    Ok(())
}

/// The table and exponents printed, fit.json and bench.png beside bench.json.
fn write_outputs(args: &BenchArgs, rows: &[tangent::bench::BenchRow]) -> Result<()> {
    tangent::bench::print_table(rows);
    let fits = tangent::bench::fit(rows);
    tangent::bench::print_fit(&fits);
    let path = args.out.join("fit.json");
    tangent::output::write_atomic(&path, serde_json::to_string_pretty(&fits)?.as_bytes())?;
    println!("wrote {}", path.display());
    // Written even with no row, so that no earlier run's plot is left beside this bench.json.
    let path = args.out.join("bench.png");
    tangent::output::plot::bench_scaling(
        &path,
        &format!("tangent bench: {}", args.case.display()),
        &tangent::bench::plot_series(rows),
    )
    .with_context(|| format!("writing {}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}
