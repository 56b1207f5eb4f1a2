//! `tangent plan CASE`: the stages a case needs, in the order a step runs them.

use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use tangent::Particles;
use tangent::plan::Plan;
use tangent::scene::Scene;

#[derive(Args)]
pub struct CaseArgs {
    /// The case: a TOML file, or a shipped case's name (`tangent cases`).
    pub case: PathBuf,
    /// Override any case value: `--set fluid.viscosity=2e-3` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Particles across the domain's shorter side, wall rows included.
    #[arg(long, value_name = "N")]
    pub resolution: Option<u32>,
}

impl CaseArgs {
    pub fn load(&self) -> Result<Scene> {
        super::load_case(&self.case, &self.set, self.resolution)
    }
}

pub fn main(args: CaseArgs) -> Result<()> {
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
    Ok(())
}
