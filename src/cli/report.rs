//! `tangent report [RESULTS] [--out DOCS] [--check]`: the results tables of docs/, written
//! from the run folders under results/.

use anyhow::{Result, bail};
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct ReportArgs {
    /// The run folders the tables are read from.
    #[arg(default_value = "results")]
    pub results: PathBuf,
    /// The documents the tables are written into (between their markers).
    #[arg(long, value_name = "DOCS", default_value = "docs")]
    pub out: PathBuf,
    /// Write nothing; fail, naming each table, where the documents differ from results/.
    #[arg(long)]
    pub check: bool,
}

pub fn main(args: ReportArgs) -> Result<()> {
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
    Ok(())
}
