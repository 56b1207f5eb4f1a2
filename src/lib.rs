//! tangent: incompressible SPH (ISPH, Chorin projection) in 2D with the multiple boundary
//! tangent (MBT) wall treatment of Yildiz, Rook & Suleman (2009).
//!
//! # One step
//!
//! A scene is turned into a [`plan::Plan`]: the stages below that it needs, and only those.
//! Every backend runs them in this order:
//!
//! 1. **neighbours** — cell sort and neighbour lists (periodic axes wrap).
//! 2. **mbt-ghosts** — for every fluid particle near a wall, the mirror images of its fluid
//!    neighbours about the tangent of each nearby wall particle, with the corner rule and
//!    the over-creation count ([`sph::mbt`]).
//! 3. **time-step** — dt from the advective (seed Eq. 15), viscous and force limits;
//!    **wall-motion** gives the moving walls their velocities at the step's end, which the
//!    no-slip ghosts and the wall conditions carry.
//! 4. **viscous** + **body-force** (with **flow-drive**, **fringe** and the rival
//!    treatments' wall forces where the scene has them) — predictor
//!    v* = v + dt (nu lap v + F + a_fringe + a_wall).
//! 5. **pressure-solve** — the symmetric pressure Poisson equation assembled on the
//!    neighbour lists (ghosts folded into their mothers) and solved by Jacobi-PCG.
//! 6. **projection** — v = v* - dt grad p / rho.
//! 7. **shifting** — Fickian particle shifting (Lind et al. 2012), keeping particles off
//!    the walls.
//! 8. **advection** — r += dt v + dr, with the wall-crossing guard; **periodic-wrap**;
//!    **wall-motion** places the moving walls at the step's end and pushes out the fluid
//!    they swept over.
//!
//! Wall tangents (the wall particles' normals) are set once at start, and again every step
//! (**wall-tangents**) only where a wall rotates.
//!
//! The CPU backend ([`cpu`]) is the f64 reference; the GPU backend ([`gpu`], wgpu compute
//! shaders, f32) runs the same plan with a CPU twin for every shader.
//!
//! # A run
//!
//! [`run::run`] steps a [`backend::Backend`] to the case's end (or a steady state, a step
//! limit, a deadline, a stop request), writes the frames and checkpoints, and knows no
//! case: what a run measures (the diagnostics, the cavity's centre lines against Ghia, the
//! cylinder's wake and drag, exact-solution samples) is a [`probe::Probe`], whose state
//! travels in the checkpoint. [`sweep`] runs a benchmark over resolutions or Reynolds
//! numbers against the published data of [`validate`], [`study`] runs a base case over
//! axes of overrides and weighs each point's error against its wall time, and [`report`]
//! writes the docs' tables from the run folders.
//!
//! # Library use
//!
//! A scene from TOML text (the schema of the files in `cases/`, [`scene::case`]), a few
//! steps on the CPU backend, and the particles read back (fluid first, `0..n_fluid`).
//! The cases shipped with tangent are in [`scene::shipped`]; `examples/library.rs` is the
//! same program with its output printed.
//!
//! ```
//! use tangent::Scene;
//! use tangent::cpu::CpuSolver;
//!
//! let case = r#"
//! name = "cavity"
//! [fluid]
//! density = 1000.0
//! viscosity = 1.0e-3
//! [domain]
//! min = [0.0, 0.0]
//! max = [0.1, 0.1]
//! [domain.sides]
//! bottom = { condition = "no-slip" }
//! right = { condition = "no-slip" }
//! top = { condition = "no-slip", velocity = [1.0e-3, 0.0] }
//! left = { condition = "no-slip" }
//! [resolution]
//! particles = 21
//! [time]
//! end = 4000.0
//! "#;
//! let scene = Scene::from_source("cavity.toml", case, &[])?;
//! let mut solver = CpuSolver::new(scene);
//! for _ in 0..3 {
//!     solver.step()?;
//! }
//! let p = &solver.particles;
//! let max_speed = p.velocity[..p.n_fluid]
//!     .iter()
//!     .map(|v| v.length())
//!     .fold(0.0, f64::max);
//! let mean_pressure = p.pressure[..p.n_fluid].iter().sum::<f64>() / p.n_fluid as f64;
//! // The lid sets the fluid moving, and no fluid outruns the lid.
//! assert!(max_speed > 0.0 && max_speed < 1.0e-3);
//! assert!(mean_pressure.is_finite());
//! assert_eq!(p.n_fluid, 19 * 19);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod backend;
pub mod bench;
pub mod cpu;
pub mod diagnostics;
pub mod gpu;
pub mod output;
pub mod particles;
pub mod plan;
pub mod probe;
pub mod report;
pub mod run;
pub mod scene;
pub mod sph;
pub mod state;
pub mod study;
pub mod sweep;
pub mod validate;

pub use particles::Particles;
pub use plan::{Plan, Stage};
pub use scene::Scene;
