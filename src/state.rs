//! The solver's state as both backends exchange it with the driver: what a checkpoint
//! holds of a backend and what a resumed backend starts from.

use crate::particles::Particles;

/// The solver's state: what a backend starts from when a run resumes.
#[derive(Clone, Debug)]
pub struct SolverState {
    pub particles: Particles,
    pub time: f64,
    pub steps: u64,
    /// The flow drive's integral term, where the case has a drive.
    pub drive_integral: Option<f64>,
}
