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
//! 3. **time-step** — dt from the advective (seed Eq. 15), viscous and force limits.
//! 4. **viscous** + **body-force** (with **flow-drive**, **fringe** and the rival
//!    treatments' wall forces where the scene has them) — predictor
//!    v* = v + dt (nu lap v + F + a_fringe + a_wall).
//! 5. **pressure-solve** — the symmetric pressure Poisson equation assembled on the
//!    neighbour lists (ghosts folded into their mothers) and solved by Jacobi-PCG.
//! 6. **projection** — v = v* - dt grad p / rho.
//! 7. **shifting** — Fickian particle shifting (Lind et al. 2012), keeping particles off
//!    the walls.
//! 8. **advection** — r += dt v + dr, with the wall-crossing guard; **periodic-wrap**.
//!
//! Wall tangents (the wall particles' normals) are set once at start: walls are static.
//!
//! The CPU backend ([`cpu`]) is the f64 reference; the GPU backend ([`gpu`], wgpu compute
//! shaders, f32) runs the same plan with a CPU twin for every shader.

pub mod bench;
pub mod cpu;
pub mod diagnostics;
pub mod gpu;
pub mod output;
pub mod particles;
pub mod plan;
pub mod report;
pub mod run;
pub mod scene;
pub mod sph;
pub mod validate;

pub use particles::Particles;
pub use plan::{Plan, Stage};
pub use scene::Scene;
