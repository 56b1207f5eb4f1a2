//! The backends as the driver sees them: the [`Backend`] trait over the CPU reference and
//! the GPU solver, and the choice between them.

use crate::cpu::{CpuSolver, StepError, StepReport};
use crate::particles::Particles;
use crate::scene::Scene;
use crate::state::SolverState;

/// A backend as the driver sees it.
pub trait Backend {
    /// For summary.json (`cpu`, or the GPU adapter).
    fn name(&self) -> String;
    /// The GPU adapter, for summary.json.
    fn adapter(&self) -> Option<crate::gpu::AdapterSummary> {
        None
    }
    /// Mean device milliseconds per stage of a step, where the backend measures them.
    fn stage_times_ms(&self) -> Vec<(String, f64)> {
        Vec::new()
    }
    /// Measure the stage times of every step from now on (benchmarks).
    fn time_every_step(&mut self) {}
    /// Device memory the backend's buffers hold, in bytes (a GPU backend).
    fn device_bytes(&self) -> Option<u64> {
        None
    }
    fn scene(&self) -> &Scene;
    /// The body force of the last step (the flow drive changes it), m/s^2.
    fn body_force(&self) -> glam::DVec2 {
        self.scene().body_force
    }
    fn step(&mut self) -> Result<StepReport, StepError>;
    fn time(&self) -> f64;
    fn steps(&self) -> u64;
    /// The current state (a GPU backend downloads it).
    fn particles(&mut self) -> Result<&Particles, StepError>;
    /// The flow drive's integral term, where the plan has a drive.
    fn drive_integral(&self) -> Option<f64>;
    /// The x-force the flow drive and the fringe put into the fluid in the last step, N/m,
    /// where the plan has a drive.
    fn forcing(&self) -> Option<f64>;
    /// The x-force the shifting's velocity correction put into the fluid in the last step,
    /// N/m, where the plan has a drive.
    fn shifting_force(&self) -> Option<f64>;
    /// What a checkpoint holds of the backend.
    fn solver_state(&mut self) -> Result<SolverState, StepError> {
        Ok(SolverState {
            particles: self.particles()?.clone(),
            time: self.time(),
            steps: self.steps(),
            drive_integral: self.drive_integral(),
        })
    }
}

impl Backend for CpuSolver {
    fn name(&self) -> String {
        "cpu".into()
    }
    fn body_force(&self) -> glam::DVec2 {
        self.force
    }
    fn scene(&self) -> &Scene {
        &self.scene
    }
    fn step(&mut self) -> Result<StepReport, StepError> {
        CpuSolver::step(self)
    }
    fn stage_times_ms(&self) -> Vec<(String, f64)> {
        CpuSolver::stage_times_ms(self)
    }
    fn time_every_step(&mut self) {
        CpuSolver::time_every_step(self)
    }
    fn time(&self) -> f64 {
        self.time
    }
    fn steps(&self) -> u64 {
        self.steps
    }
    fn particles(&mut self) -> Result<&Particles, StepError> {
        Ok(&self.particles)
    }
    fn drive_integral(&self) -> Option<f64> {
        CpuSolver::drive_integral(self)
    }
    fn forcing(&self) -> Option<f64> {
        self.forcing
    }
    fn shifting_force(&self) -> Option<f64> {
        self.shifting_force
    }
}

impl Backend for crate::gpu::solver::GpuSolver {
    fn name(&self) -> String {
        self.adapter_name()
    }
    fn adapter(&self) -> Option<crate::gpu::AdapterSummary> {
        Some(self.ctx.adapter.clone())
    }
    fn body_force(&self) -> glam::DVec2 {
        self.force
    }
    fn stage_times_ms(&self) -> Vec<(String, f64)> {
        crate::gpu::solver::GpuSolver::stage_times_ms(self)
    }
    fn time_every_step(&mut self) {
        crate::gpu::solver::GpuSolver::time_every_step(self)
    }
    fn device_bytes(&self) -> Option<u64> {
        Some(crate::gpu::solver::GpuSolver::device_bytes(self))
    }
    fn scene(&self) -> &Scene {
        &self.scene
    }
    fn step(&mut self) -> Result<StepReport, StepError> {
        crate::gpu::solver::GpuSolver::step(self)
    }
    fn time(&self) -> f64 {
        self.time
    }
    fn steps(&self) -> u64 {
        self.steps
    }
    fn particles(&mut self) -> Result<&Particles, StepError> {
        let step = self.steps;
        self.download().map_err(|e| StepError::Gpu {
            step,
            message: e.to_string(),
        })
    }
    fn drive_integral(&self) -> Option<f64> {
        crate::gpu::solver::GpuSolver::drive_integral(self)
    }
    fn forcing(&self) -> Option<f64> {
        self.forcing
    }
    fn shifting_force(&self) -> Option<f64> {
        self.shifting_force
    }
}

/// Which backend a run asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendChoice {
    /// The f64 reference.
    Cpu,
    /// The best GPU adapter, software ones included.
    Gpu,
    /// A hardware GPU if there is one, else the CPU.
    Auto,
}

/// The backend for a scene, from its initial state or from `start` (a checkpoint's):
/// `adapter` (a name fragment) picks a GPU adapter whatever the choice. With `auto` and no
/// hardware GPU the CPU runs, and `note` hears why.
pub fn make_backend(
    scene: Scene,
    choice: BackendChoice,
    adapter: Option<&str>,
    start: Option<SolverState>,
    note: &dyn Fn(&str),
) -> Result<Box<dyn Backend>, crate::gpu::GpuError> {
    use crate::gpu::{AdapterChoice, solver::GpuSolver};
    let pick = match (adapter, choice) {
        (Some(name), _) => AdapterChoice::Named(name.to_string()),
        (None, BackendChoice::Auto) => AdapterChoice::Hardware,
        (None, _) => AdapterChoice::Best,
    };
    let cpu = |scene: Scene, start: Option<SolverState>| -> Box<dyn Backend> {
        match start {
            Some(s) => Box::new(CpuSolver::resume(scene, s)),
            None => Box::new(CpuSolver::new(scene)),
        }
    };
    let gpu = |scene: Scene, start: Option<SolverState>| match start {
        Some(s) => GpuSolver::resume(scene, s, &pick),
        None => GpuSolver::new(scene, &pick),
    };
    Ok(match choice {
        BackendChoice::Cpu if adapter.is_none() => cpu(scene, start),
        BackendChoice::Auto => match gpu(scene.clone(), start.clone()) {
            Ok(g) => Box::new(g),
            Err(e) => {
                note(&format!("auto: {e}; running on the CPU"));
                cpu(scene, start)
            }
        },
        _ => Box::new(gpu(scene, start)?),
    })
}
