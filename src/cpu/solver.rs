//! The CPU reference stepper (f64, rayon): one ISPH step is the numbered stages of the
//! crate docs, run in the plan's order.

use crate::cpu::ghosts::{GhostLists, ghosts};
use crate::cpu::multigrid::{AggregateGrid, Multigrid};
use crate::cpu::neighbours::{NeighbourLists, NeighbourOverflow};
use crate::cpu::ppe::{self, PcgReport, Preconditioning};
use crate::cpu::stages::{self, Neighbourhood};
use crate::cpu::wall_motion::WallMotion;
use crate::particles::Particles;
use crate::plan::{Plan, Stage};
use crate::scene::Scene;
use crate::scene::case::Preconditioner;
use crate::sph::drive::FlowDrive;
use crate::sph::wall_force::WallForce;
use crate::state::SolverState;
use glam::DVec2;
use rayon::prelude::*;
use std::time::Instant;

/// What one step did.
#[derive(Clone, Debug)]
pub struct StepReport {
    pub dt: f64,
    /// The pressure solve's report; a plan without a solve (WCSPH) reports
    /// [`PcgReport::NO_SOLVE`].
    pub pcg: PcgReport,
    /// Fluid particles the wall-crossing guard put back this step.
    pub wall_crossings: usize,
    /// Why the two-level preconditioner's coarse system or the multigrid's levels could not
    /// be built this step, where the case asks for them: the step's solve was Jacobi alone.
    pub coarse_fallback: Option<String>,
    /// Fluid particles outside the domain after the step (a plan with a free surface).
    pub lost_particles: usize,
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
    #[error(
        "step {step}: {lost} fluid particle(s) left the domain (particle {particle} at {position}), more than solver.max_lost_particles = {limit}"
    )]
    LostParticles {
        step: u64,
        lost: usize,
        particle: usize,
        position: DVec2,
        limit: u32,
    },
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
    /// The x-force the shifting's velocity correction put into the fluid in the last step,
    /// N/m, where the plan has a drive (zero where the plan shifts without the correction,
    /// or does not shift): the drag's momentum balance counts it apart.
    pub shifting_force: Option<f64>,
    /// The fluid's mass, kg/m: constant, as no particle is added or removed once the run
    /// has started.
    fluid_mass: f64,
    /// Per-stage wall-clock times, once `time_every_step` asks for them.
    clock: Option<StageClock>,
    /// The last step's neighbour lists and pressure system, whose memory the next step's
    /// reuse.
    spare_lists: Option<NeighbourLists>,
    spare_system: Option<ppe::PressureSystem>,
    /// The moving walls, where the plan has the wall-motion stage.
    wall_motion: Option<WallMotion>,
}

/// Wall-clock milliseconds per stage, summed over the steps timed.
#[derive(Default)]
struct StageClock {
    /// The stages in the order the steps ran them, with their total milliseconds.
    totals_ms: Vec<(&'static str, f64)>,
    timed: u64,
    mark: Option<Instant>,
}

impl StageClock {
    fn start(&mut self) {
        self.mark = Some(Instant::now());
    }

    /// Charges the time since the last mark to `stage`.
    fn lap(&mut self, stage: &'static str) {
        let now = Instant::now();
        let ms = self.mark.map_or(0.0, |m| (now - m).as_secs_f64() * 1e3);
        match self.totals_ms.iter_mut().find(|(name, _)| *name == stage) {
            Some((_, total)) => *total += ms,
            None => self.totals_ms.push((stage, ms)),
        }
        self.mark = Some(now);
    }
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
        let wall_motion = WallMotion::for_scene(&scene, particles.n_fluid)
            .filter(|_| plan.has(Stage::WallMotion));
        let mut particles = particles;
        if let Some(m) = &wall_motion {
            m.place(&mut particles, time, &scene.domain, plan.walls_turn());
        }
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
            shifting_force: None,
            fluid_mass,
            clock: None,
            spare_lists: None,
            spare_system: None,
            wall_motion,
        }
    }

    /// The moving walls, where the plan has them.
    pub fn wall_motion(&self) -> Option<&WallMotion> {
        self.wall_motion.as_ref()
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

    /// Whether the solver holds a pressure system (kept from step to step for its memory):
    /// only a plan with a pressure solve makes one.
    pub fn holds_pressure_system(&self) -> bool {
        self.spare_system.is_some()
    }

    /// The flow drive's integral term, where the plan has a drive.
    pub fn drive_integral(&self) -> Option<f64> {
        self.drive.map(|d| d.integral)
    }

    fn max_speed(&self) -> f64 {
        max_speed(&self.particles.velocity)
    }

    /// The neighbour lists and ghosts of the current state (stages 1-2).
    pub fn neighbourhood(&self) -> Result<(NeighbourLists, GhostLists), StepError> {
        let nl = self.neighbour_lists()?;
        let gl = self.ghost_lists(&nl);
        Ok((nl, gl))
    }

    /// The neighbour lists with the kernel's values on their pairs.
    fn neighbour_lists(&self) -> Result<NeighbourLists, StepError> {
        let mut nl = NeighbourLists::new(self.neighbour_capacity);
        self.rebuild_lists(&mut nl)?;
        Ok(nl)
    }

    fn rebuild_lists(&self, nl: &mut NeighbourLists) -> Result<(), StepError> {
        nl.rebuild(
            &self.scene.domain,
            self.scene.kernel.support(),
            &self.particles.position,
            Some(&self.scene.kernel),
        )
        .map_err(|overflow| StepError::NeighbourOverflow {
            step: self.steps + 1,
            overflow,
        })
    }

    fn ghost_lists(&self, nl: &NeighbourLists) -> GhostLists {
        let p = &self.particles;
        match self.scene.wall_treatment.ghost_rule() {
            Some(rule) if self.plan.has_ghosts() => {
                ghosts(p, nl, &self.scene.domain, self.scene.kernel.support(), rule)
            }
            _ => GhostLists::empty(p.n_fluid),
        }
    }

    /// The ghost stage the plan has, if any.
    fn ghost_stage(&self) -> Option<Stage> {
        [Stage::MbtGhosts, Stage::SingleTangentGhosts]
            .into_iter()
            .find(|s| self.plan.has(*s))
    }

    /// Times every step from now on, forgetting the steps timed so far (for benchmarks).
    pub fn time_every_step(&mut self) {
        self.clock = Some(StageClock::default());
    }

    /// Mean wall-clock milliseconds per stage over the timed steps, in step order (empty
    /// until `time_every_step`).
    pub fn stage_times_ms(&self) -> Vec<(String, f64)> {
        self.clock.as_ref().map_or_else(Vec::new, |c| {
            let n = c.timed.max(1) as f64;
            c.totals_ms
                .iter()
                .map(|(name, ms)| (name.to_string(), ms / n))
                .collect()
        })
    }

    /// The dt the next step takes (stage 3).
    pub fn next_dt(&self) -> f64 {
        self.scene.next_dt(self.time, self.max_speed())
    }

    pub fn step(&mut self) -> Result<StepReport, StepError> {
        let mut clock = self.clock.take();
        let report = self.timed_step(&mut clock);
        if let Some(c) = clock.as_mut().filter(|_| report.is_ok()) {
            c.timed += 1;
        }
        self.clock = clock;
        report
    }

    /// One step, each stage charged to `clock` where there is one.
    fn timed_step(&mut self, clock: &mut Option<StageClock>) -> Result<StepReport, StepError> {
        if let Some(c) = clock.as_mut() {
            c.start();
        }
        let mut lap = |stage: &'static str| {
            if let Some(c) = clock.as_mut() {
                c.lap(stage);
            }
        };
        let mut nl = self
            .spare_lists
            .take()
            .unwrap_or_else(|| NeighbourLists::new(self.neighbour_capacity));
        self.rebuild_lists(&mut nl)?;
        let spare_system = self.spare_system.take();
        lap(Stage::Neighbours.name());
        let gl = self.ghost_lists(&nl);
        if let Some(stage) = self.ghost_stage() {
            lap(stage.name());
        }
        let dt = self.next_dt();
        lap(Stage::TimeStep.name());
        if let Some(m) = &self.wall_motion {
            m.lead(&mut self.particles, self.time + dt);
            lap(Stage::WallMotion.name());
        }
        let s = &self.scene;
        let step = self.steps + 1;
        let mut force = if self.plan.has(Stage::BodyForce) {
            s.body_force
        } else {
            DVec2::ZERO
        };
        if let Some(d) = self.drive.as_mut() {
            force.x = d.force(self.particles.mean_velocity().x, dt);
            lap(Stage::FlowDrive.name());
        }
        self.force = force;
        let nu = if self.plan.has(Stage::Viscous) {
            s.nu()
        } else {
            0.0
        };
        if self.plan.has(Stage::EquationOfState) {
            let (pressure, density) =
                stages::equation_of_state(&self.particles, &nl, &s.kernel, s.tait(), force);
            self.particles.pressure = pressure;
            self.particles.density = density;
            lap(Stage::EquationOfState.name());
        }
        let s = &self.scene;
        let nb = Neighbourhood::of(self, &nl, &gl);
        let surface = if self.plan.has_free_surface() {
            let surface = stages::free_surface(&nb);
            lap(Stage::FreeSurface.name());
            surface
        } else {
            Vec::new()
        };
        let limit = s.blow_up_speed;
        let finite = |v: &[DVec2], stage: &'static str| match v
            .par_iter()
            .position_first(|x| !x.is_finite())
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
            match v.par_iter().position_first(|x| x.length() > limit) {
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
        lap(Stage::Viscous.name());
        if let Some(wall) = s.wall_force().filter(|_| self.plan.has_wall_force()) {
            for (v, a) in v_star.iter_mut().zip(stages::wall_force(&nb, wall)) {
                *v += dt * a;
            }
            check(&v_star, wall.name())?;
            lap(match wall {
                WallForce::LennardJones { .. } => Stage::LennardJonesForce.name(),
                WallForce::Monaghan { .. } => Stage::MonaghanForce.name(),
            });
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
        if fringe.is_some() {
            lap(Stage::Fringe.name());
        }
        let (mut v, pressure, density, pcg, coarse_fallback, system) =
            if self.plan.has_pressure_solve() {
                let (v, pressure, pcg, coarse_fallback, system) = pressure_solve(
                    s,
                    &nb,
                    &v_star,
                    &surface,
                    dt,
                    force,
                    spare_system,
                    &mut lap,
                    step,
                )?;
                (v, pressure, None, pcg, coarse_fallback, Some(system))
            } else {
                let tait = s.tait();
                let v = stages::pressure_force(&nb, &v_star, tait, force, dt);
                lap(Stage::PressureForce.name());
                let density = stages::continuity(&nb, &v, s.continuity(), tait, force, dt);
                if let Some(particle) = density
                    .par_iter()
                    .position_first(|x| !(x.is_finite() && *x > 0.0))
                {
                    return Err(StepError::NonFinite {
                        step,
                        particle,
                        stage: Stage::Continuity.name(),
                    });
                }
                lap(Stage::Continuity.name());
                (
                    v,
                    self.particles.pressure.clone(),
                    Some(density),
                    PcgReport::NO_SOLVE,
                    None,
                    None,
                )
            };
        check(
            &v,
            if system.is_some() {
                "projection"
            } else {
                "pressure-force"
            },
        )?;
        let mut shifting_force = self.drive.map(|_| 0.0);
        let shift = if self.plan.has(Stage::Shifting) {
            let max_speed = max_speed(&v);
            // The momentum before the correction, only where the balance needs it.
            let before = shifting_force
                .filter(|_| s.shifting_velocity_correction)
                .map(|_| stages::momentum_x(&self.particles, &v));
            let shift = stages::shifting(
                &nb,
                &mut v,
                &surface,
                stages::ShiftParams::of(s),
                max_speed,
                dt,
            );
            if let Some(before) = before {
                shifting_force = Some(stages::shifting_force(&self.particles, before, &v, dt));
            }
            lap(Stage::Shifting.name());
            shift
        } else {
            Vec::new()
        };
        let (position, crossings) = stages::advection(&nb, &mut v, &shift, dt);
        finite(&position, "advection")?;
        check(&v, "advection")?;
        let lost = if self.plan.has(Stage::LostParticles) {
            let lost = stages::lost_particles(&position[..self.particles.n_fluid], &s.domain);
            if lost.len() > s.max_lost_particles as usize {
                return Err(StepError::LostParticles {
                    step,
                    lost: lost.len(),
                    particle: lost[0],
                    position: position[lost[0]],
                    limit: s.max_lost_particles,
                });
            }
            lost.len()
        } else {
            0
        };

        let p = &mut self.particles;
        p.position = position;
        p.velocity = v;
        p.pressure = pressure;
        if let Some(density) = density {
            p.density = density;
        }
        self.time += dt;
        self.steps = step;
        self.forcing = forcing;
        self.shifting_force = shifting_force;
        lap(Stage::Advection.name());
        let swept = match &self.wall_motion {
            Some(m) => {
                m.place(p, self.time, &self.scene.domain, self.plan.walls_turn());
                let swept = m.push_out(p, &nl, &self.scene.domain);
                lap(Stage::WallMotion.name());
                swept
            }
            None => 0,
        };
        self.spare_lists = Some(nl);
        self.spare_system = system;
        Ok(StepReport {
            dt,
            pcg,
            wall_crossings: crossings.len() + swept,
            coarse_fallback,
            lost_particles: lost,
        })
    }
}

/// What the ISPH pressure solve gives a step: the velocity, the pressure, the solve's
/// report, why coarse levels fell back to Jacobi (where they did), and the system for the
/// next step to reuse.
type Projected = (
    Vec<DVec2>,
    Vec<f64>,
    PcgReport,
    Option<String>,
    ppe::PressureSystem,
);

/// The pressure solve and the projection (ISPH): the PPE assembled from div v*, solved,
/// and v = v* - dt grad p / rho.
#[allow(clippy::too_many_arguments)]
fn pressure_solve(
    s: &Scene,
    nb: &Neighbourhood,
    v_star: &[DVec2],
    surface: &[f64],
    dt: f64,
    force: DVec2,
    spare_system: Option<ppe::PressureSystem>,
    lap: &mut impl FnMut(&'static str),
    step: u64,
) -> Result<Projected, StepError> {
    let rho = s.density;
    let dirichlet: Option<Vec<bool>> = s
        .free_surface
        .filter(|_| !surface.is_empty())
        .map(|f| surface.iter().map(|d| f.is_surface(*d)).collect());
    // The source of every projection of the step: the velocity's divergence, less the
    // density relaxation's rate, which the positions alone set.
    let relaxation =
        (s.density_relaxation > 0.0).then(|| stages::relaxation_rate(nb, s.density_relaxation, dt));
    let source = |v: &[DVec2]| {
        let mut div = stages::divergence(nb, v);
        if let Some(rate) = &relaxation {
            stages::less_relaxation(&mut div, rate);
        }
        div
    };
    let div = match &dirichlet {
        Some(_) if force != DVec2::ZERO => {
            source(&stages::without_body_force(nb, v_star, force, dt))
        }
        _ => source(v_star),
    };
    lap("divergence");
    let mut system =
        ppe::assemble_into(nb, &div, dt, rho, force, spare_system, dirichlet.as_deref());
    // Under a free surface the rows the surface cuts carry the pressure gradient on their
    // right-hand side: first the one of the pressure the step starts with.
    let uncorrected = dirichlet.as_ref().map(|flags| {
        let rhs = system.rhs.clone();
        let gradient = stages::renormalised_gradient(nb, &nb.particles.pressure, rho, force);
        ppe::correct_first_moment(&mut system, nb, &gradient, flags);
        rhs
    });
    lap("ppe-assemble");
    let mut pressure = nb.particles.pressure.clone();
    if let Some(flags) = &dirichlet {
        for (p, _) in pressure.iter_mut().zip(flags).filter(|(_, f)| **f) {
            *p = 0.0;
        }
    }
    // Coarse levels that cannot be built leave the solve to Jacobi alone: the same
    // answer, in more iterations; the report says why.
    let cell = ppe::AGGREGATE_SPACINGS * s.dx;
    let position = &nb.particles.position;
    let (two_level, multigrid) = match s.preconditioner {
        Preconditioner::Jacobi => (None, None),
        Preconditioner::TwoLevel => (
            Some(ppe::CoarseCorrection::new(&system.matrix, position, cell)),
            None,
        ),
        Preconditioner::Multigrid => {
            let grid = AggregateGrid::for_scene(s);
            (
                None,
                Some(Multigrid::with_excess(
                    &system.matrix,
                    position,
                    &grid,
                    system.excess.as_deref(),
                )),
            )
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
    match s.preconditioner {
        Preconditioner::Jacobi => {}
        Preconditioner::TwoLevel => lap("two-level-setup"),
        Preconditioner::Multigrid => lap("multigrid-setup"),
    }
    let pcg = ppe::pcg_solve(
        &system.matrix,
        &system.rhs,
        &mut pressure,
        preconditioning,
        s.tolerance,
        s.max_iterations,
        system.singular(),
    );
    // The system solved again from the pressure so far, its iterations the step's too.
    let solve_again = |system: &ppe::PressureSystem, pressure: &mut [f64], pcg: &mut PcgReport| {
        let again = ppe::pcg_solve(
            &system.matrix,
            &system.rhs,
            pressure,
            preconditioning,
            s.tolerance,
            s.max_iterations,
            system.singular(),
        );
        *pcg = PcgReport {
            iterations: pcg.iterations + again.iterations,
            ..again
        };
    };
    let finite = |pressure: &[f64]| match pressure.par_iter().position_first(|x| !x.is_finite()) {
        Some(particle) => Err(StepError::NonFinite {
            step,
            particle,
            stage: "pressure-solve",
        }),
        None => Ok(()),
    };
    // Then the solve again with the gradient of its own answer, which takes the lag out:
    // a lagged gradient feeds surface waves, step after step.
    let mut pcg = pcg;
    if let (Some(flags), Some(rhs), Some(f)) = (&dirichlet, &uncorrected, s.free_surface) {
        for _ in 0..f.corrections {
            system.rhs.copy_from_slice(rhs);
            let gradient = stages::renormalised_gradient(nb, &pressure, rho, force);
            ppe::correct_first_moment(&mut system, nb, &gradient, flags);
            solve_again(&system, &mut pressure, &mut pcg);
        }
    }
    finite(&pressure)?;
    lap(Stage::PressureSolve.name());
    let mut v = stages::projection(nb, v_star, &pressure, rho, force, dt, dirichlet.is_some());
    lap(Stage::Projection.name());
    // Further projections (closed and periodic domains): the Laplacian the solve inverts is
    // not the divergence of the gradient the projection applies, so v keeps a divergence
    // of order dt. The increment that takes it out solves the same matrix with v's
    // source; summed, the pressure solves the first source plus every projected
    // velocity's, and v* is projected with that sum.
    for _ in 1..s.projections {
        ppe::accumulate_divergence(&mut system, nb, &source(&v), dt, rho);
        lap("divergence");
        solve_again(&system, &mut pressure, &mut pcg);
        finite(&pressure)?;
        lap(Stage::PressureSolve.name());
        v = stages::projection(nb, v_star, &pressure, rho, force, dt, false);
        lap(Stage::Projection.name());
    }
    Ok((v, pressure, pcg, coarse_fallback, system))
}

/// The largest |v|: a maximum, so the same whatever order the threads take.
fn max_speed(v: &[DVec2]) -> f64 {
    v.par_iter().map(|x| x.length()).reduce(|| 0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stage_times_are_kept_only_when_asked_for_in_step_order() {
        let overrides = [
            "resolution.particles=21".to_string(),
            "solver.preconditioner=\"multigrid\"".to_string(),
        ];
        let scene = Scene::open(std::path::Path::new("cavity-re100"), &overrides).unwrap();
        let mut solver = CpuSolver::new(scene);
        solver.step().unwrap();
        assert!(solver.stage_times_ms().is_empty());
        solver.time_every_step();
        solver.step().unwrap();
        solver.step().unwrap();
        let times = solver.stage_times_ms();
        let names: Vec<&str> = times.iter().map(|(name, _)| name.as_str()).collect();
        assert_eq!(
            names,
            [
                "neighbours",
                "mbt-ghosts",
                "time-step",
                "viscous",
                "divergence",
                "ppe-assemble",
                "multigrid-setup",
                "pressure-solve",
                "projection",
                "shifting",
                "advection"
            ]
        );
        assert!(times.iter().all(|(_, ms)| ms.is_finite() && *ms >= 0.0));
    }
}
