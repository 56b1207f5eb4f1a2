//! The numerics, backend-free: kernels, operators, the MBT ghost rule, wall conditions and
//! the time-step rule. Both backends implement their stages on top of these.

pub mod boundary;
pub mod domain;
pub mod drive;
pub mod exact;
pub mod fringe;
pub mod kernel;
pub mod mbt;
pub mod operators;
pub mod timestep;
pub mod wall_force;
pub mod wcsph;
