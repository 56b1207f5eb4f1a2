//! The CPU reference stepper (f64, rayon): one ISPH step is the numbered stages of the
//! crate docs, run in the plan's order.

use crate::cpu::ghosts::{GhostLists, ghosts};
use crate::cpu::multigrid::{AggregateGrid, Multigrid};
use crate::cpu::neighbours::{NeighbourLists, NeighbourOverflow};
use crate::cpu::ppe::{self, PcgReport, Preconditioning};
use crate::cpu::stages::{self, Neighbourhood};
use crate::particles::Particles;
use crate::plan::{Plan, Stage};
use crate::scene::Scene;
use crate::scene::case::Preconditioner;
use crate::sph::drive::FlowDrive;
use crate::state::SolverState;
use glam::DVec2;

/// What one step did.
#[derive(Clone, Debug)]
pub struct StepReport {
    pub dt: f64,
    pub pcg: PcgReport,
    /// Fluid particles the wall-crossing guard put back this step.
    pub wall_crossings: usize,
    /// Why the two-level preconditioner's coarse system or the multigrid's levels could not
    /// be built this step, where the case asks for them: the step's solve was Jacobi alone.
    pub coarse_fallback: Option<String>,
}

#[derive(Debug, thiserror::Error)]
pub enum StepError {
    #[error("step {step}: neighbour search: {overflow}")]
    NeighbourOverflow {
        step: u64,
        overflow: NeighbourOverflow,
    },
    #[error("step {step}: non-finite value at particle {particle} after the {stage} stage")]
    NonFinite {
        step: u64,
        particle: usize,
        stage: &'static str,
    },
    #[error(
        "step {step}: blow-up: particle {particle} moves at {speed:.3e} m/s after the {stage} stage, beyond the guard's {limit:.3e} m/s (solver.blow_up_factor times scales.speed)"
    )]
    BlowUp {
        step: u64,
        particle: usize,
        stage: &'static str,
        speed: f64,
        limit: f64,
    },
    #[error("step {step}: GPU: {message}")]
    Gpu { step: u64, message: String },
}

pub struct CpuSolver {
    pub scene: Scene,
    pub plan: Plan,
    pub particles: Particles,
    /// Simulated time, s.
    pub time: f64,
    pub steps: u64,
    neighbour_capacity: usize,
    /// The flow drive's state, where the plan has it.
    drive: Option<FlowDrive>,
    /// The body force of the last step, m/s^2.
    pub force: DVec2,
    /// The x-force the flow drive and the fringe put into the fluid in the last step, N/m,
    /// where the plan has a drive: the drag's momentum balance.
    pub forcing: Option<f64>,
    /// The fluid's mass, kg/m: constant, as no particle is added or removed once the run
    /// has started.
    fluid_mass: f64,
}

impl CpuSolver {
    pub fn new(scene: Scene) -> CpuSolver {
        let particles = Particles::for_scene(&scene);
        Self::from_state(scene, particles, 0.0)
    }

    /// Starts from a given state at simulated time `time`.
    pub fn from_state(scene: Scene, particles: Particles, time: f64) -> CpuSolver {
        let plan = Plan::for_scene(&scene);
        let neighbour_capacity = NeighbourLists::capacity_for(scene.kernel.support() / scene.dx);
        let (scene_drive, scene_force) = (scene.drive, scene.body_force);
        let fluid_mass = particles.fluid_mass();
        CpuSolver {
            scene,
            plan,
            particles,
            time,
            steps: 0,
            neighbour_capacity,
            drive: scene_drive,
            force: scene_force,
            forcing: None,
            fluid_mass,
        }
    }

    /// Goes on from a checkpoint's state: the same steps follow as in the run that wrote it.
    pub fn resume(scene: Scene, state: SolverState) -> CpuSolver {
        let mut s = Self::from_state(scene, state.particles, state.time);
        s.steps = state.steps;
        if let (Some(d), Some(i)) = (s.drive.as_mut(), state.drive_integral) {
            d.integral = i;
        }
        s
    }

    /// The flow drive's integral term, where the plan has a drive.
    pub fn drive_integral(&self) -> Option<f64> {
        self.drive.map(|d| d.integral)
    }

    fn max_speed(&self) -> f64 {
        self.particles
            .velocity
            .iter()
            .map(|v| v.length())
            .fold(0.0, f64::max)
    }

    /// The neighbour lists and ghosts of the current state (stages 1-2).
    pub fn neighbourhood(&self) -> Result<(NeighbourLists, GhostLists), StepError> {
        let p = &self.particles;
        let support = self.scene.kernel.support();
        let nl = NeighbourLists::build(
            &self.scene.domain,
            support,
            &p.position,
            self.neighbour_capacity,
        )
        .map_err(|overflow| StepError::NeighbourOverflow {
            step: self.steps + 1,
            overflow,
        })?;
        let gl = match self.scene.wall_treatment.ghost_rule() {
            Some(rule) if self.plan.has_ghosts() => {
                ghosts(p, &nl, &self.scene.domain, support, rule)
            }
            _ => GhostLists::empty(p.n_fluid),
        };
        Ok((nl, gl))
    }

    /// The dt the next step takes (stage 3).
    pub fn next_dt(&self) -> f64 {
        self.scene.next_dt(self.time, self.max_speed())
    }

    pub fn step(&mut self) -> Result<StepReport, StepError> {
        let (nl, gl) = self.neighbourhood()?;
        let dt = self.next_dt();
        let s = &self.scene;
        let step = self.steps + 1;
        let rho = s.density;
        let mut force = if self.plan.has(Stage::BodyForce) {
            s.body_force
        } else {
            DVec2::ZERO
        };
        if let Some(d) = self.drive.as_mut() {
            force.x = d.force(self.particles.mean_velocity().x, dt);
        }
        self.force = force;
        let nu = if self.plan.has(Stage::Viscous) {
            s.nu()
        } else {
            0.0
        };
        let nb = Neighbourhood::of(self, &nl, &gl);
        let limit = s.blow_up_speed;
        let finite = |v: &[DVec2], stage: &'static str| match v.iter().position(|x| !x.is_finite())
        {
            Some(particle) => Err(StepError::NonFinite {
                step,
                particle,
                stage,
            }),
            None => Ok(()),
        };
        // Velocities: finite and below the blow-up guard's speed.
        let check = |v: &[DVec2], stage: &'static str| {
            finite(v, stage)?;
            match v.iter().position(|x| x.length() > limit) {
                Some(particle) => Err(StepError::BlowUp {
                    step,
                    particle,
                    stage,
                    speed: v[particle].length(),
                    limit,
                }),
                None => Ok(()),
            }
        };

        let mut v_star = stages::viscous(&nb, nu, force, dt);
        check(&v_star, "viscous")?;
        if let Some(wall) = s.wall_force().filter(|_| self.plan.has_wall_force()) {
            for (v, a) in v_star.iter_mut().zip(stages::wall_force(&nb, wall)) {
                *v += dt * a;
            }
            check(&v_star, wall.name())?;
        }
        let fringe = s.fringe.filter(|_| self.plan.has(Stage::Fringe));
        if let Some(f) = fringe {
            for (v, a) in v_star.iter_mut().zip(stages::fringe(&self.particles, f)) {
                *v += dt * a;
            }
            check(&v_star, "fringe")?;
        }
        let forcing = self.drive.map(|_| {
            force.x * self.fluid_mass
                + fringe.map_or(0.0, |f| stages::fringe_force(&self.particles, f))
        });
        let div = stages::divergence(&nb, &v_star);
        let system = ppe::assemble(&nb, &div, dt, rho, force);
        let mut pressure = self.particles.pressure.clone();
        // Coarse levels that cannot be built leave the solve to Jacobi alone: the same
        // answer, in more iterations; the report says why.
        let cell = ppe::AGGREGATE_SPACINGS * s.dx;
        let position = &self.particles.position;
        let (two_level, multigrid) = match s.preconditioner {
            Preconditioner::Jacobi => (None, None),
            Preconditioner::TwoLevel => (
                Some(ppe::CoarseCorrection::new(&system.matrix, position, cell)),
                None,
            ),
            Preconditioner::Multigrid => {
                let grid = AggregateGrid::for_scene(s);
                (None, Some(Multigrid::new(&system.matrix, position, &grid)))
            }
        };
        let preconditioning = match (&two_level, &multigrid) {
            (Some(Ok(c)), _) => Preconditioning::TwoLevel(c),
            (_, Some(Ok(m))) => Preconditioning::Multigrid(m),
            _ => Preconditioning::Jacobi,
        };
        let coarse_fallback = match (&two_level, &multigrid) {
            (Some(Err(why)), _) | (_, Some(Err(why))) => Some(why.clone()),
            _ => None,
        };
        let pcg = ppe::pcg_preconditioned(
            &system.matrix,
            &system.rhs,
            &mut pressure,
            preconditioning,
            s.tolerance,
            s.max_iterations,
        );
        if let Some(particle) = pressure.iter().position(|x| !x.is_finite()) {
            return Err(StepError::NonFinite {
                step,
                particle,
                stage: "pressure-solve",
            });
        }
        let mut v = stages::projection(&nb, &v_star, &pressure, rho, force, dt);
        check(&v, "projection")?;
        let shift = if self.plan.has(Stage::Shifting) {
            let max_speed = v.iter().map(|x| x.length()).fold(0.0, f64::max);
            stages::shifting(&nb, &mut v, stages::ShiftParams::of(s), max_speed, dt)
        } else {
            Vec::new()
        };
        let (position, crossings) = stages::advection(&nb, &mut v, &shift, dt);
        finite(&position, "advection")?;
        check(&v, "advection")?;

        let p = &mut self.particles;
        p.position = position;
        p.velocity = v;
        p.pressure = pressure;
        self.time += dt;
        self.steps = step;
        self.forcing = forcing;
        Ok(StepReport {
            dt,
            pcg,
            wall_crossings: crossings.len(),
            coarse_fallback,
        })
    }
}
