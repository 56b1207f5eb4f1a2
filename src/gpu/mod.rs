//! The wgpu backend (f32): the device context, buffers, one pass struct per shader.
//! Every pass has a CPU twin of the same name in [`crate::cpu::stages`], and a test runs
//! both on the same seeded input.

pub mod buffers;
pub mod context;
pub mod passes;
pub mod solver;
pub mod state;
pub mod timing;

pub use context::{AdapterChoice, AdapterSummary, GpuContext, GpuError, list_adapters};
pub use solver::GpuSolver;
