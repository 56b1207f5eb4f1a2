//! The GPU stepper: the plan's stages as compute passes, recorded into a few encoders a
//! step. Host round trips per step: the PCG residual every few iterations and one status
//! read at the end (max |v| for the next dt, wall crossings, the neighbour rows' total,
//! the ghosts' overflow). Rows whose total outgrew their buffer undo the step, which is
//! done again with a larger buffer.

use super::buffers::{self, StepParams};
use super::context::{AdapterChoice, GpuContext, GpuError};
use super::passes::{
    Advection, Continuity, Divergence, EquationOfState, FirstMoment, FreeSurfacePass, FringeForce,
    FringePass, MaxSpeed, MbtGhosts, MeanVelocity, Multigrid, NeighbourSearch, Pcg, PcgBuffers,
    PcgLimits, PpeAssemble, PressureForce, Projection, Reorder, Shifting, ShiftingForce, Viscous,
    WallForcePass, WallMotionPass, WcsphConstants,
};
use super::state::{GpuState, Scales, Snapshot};
use super::timing::{PROFILE_EVERY, StageClock};
use crate::cpu::ghosts::mbt_ghosts;
use crate::cpu::neighbours::NeighbourLists;
use crate::cpu::ppe::PcgReport;
use crate::cpu::stages::ShiftParams;
use crate::cpu::wall_motion::WallMotion;
use crate::cpu::{StepError, StepReport};
use crate::particles::Particles;
use crate::plan::{Plan, Stage};
use crate::scene::case::Preconditioner;
use crate::scene::{FreeSurface, Scene};
use crate::sph::drive::FlowDrive;
use crate::state::SolverState;
use glam::DVec2;

/// The relative residual f32 PCG is asked for at least (DESIGN.md §4: 1e-5 on the GPU).
pub const GPU_TOLERANCE_FLOOR: f64 = 1e-5;
/// PCG iterations between residual read-backs: Jacobi's hundreds of cheap iterations are
/// checked every 10, the multigrid's ten or so dearer ones every 2.
const CHECK_EVERY: u32 = 10;
const MULTIGRID_CHECK_EVERY: u32 = 2;
/// Steps between reorderings of the fluid by cell. Particles move less than a quarter of h
/// a step (the CFL limit), so the order stays close to sorted in between.
pub const REORDER_EVERY: u64 = 8;

/// What the stage clock times, in step order: the dispatches of ISPH or WCSPH between the
/// neighbour search and the next step's time step, with the free surface's after the
/// ghosts where the plan has one ("pressure-solve" includes the host's residual checks,
/// and under a free surface its corrections; the lost particles' count is timed with the
/// advection).
fn clock_stages(wcsph: bool, free_surface: bool) -> Vec<&'static str> {
    let mut stages = vec!["reorder", "neighbours", "mbt-ghosts"];
    if free_surface {
        stages.push("free-surface");
    }
    stages.extend_from_slice(match wcsph {
        true => &[
            "equation-of-state",
            "viscous",
            "pressure-force",
            "continuity",
        ][..],
        false => &[
            "viscous",
            "divergence",
            "ppe-assemble",
            "pressure-solve",
            "projection",
        ][..],
    });
    stages.extend_from_slice(&["shifting", "advection", "time-step"]);
    stages
}

/// The mark before stage `name` of `stages` (the clock's stage k runs from mark k).
fn slot(stages: &[&str], name: &str) -> usize {
    stages
        .iter()
        .position(|s| *s == name)
        .expect("a stage the clock times")
}

pub struct GpuSolver {
    pub scene: Scene,
    pub plan: Plan,
    pub ctx: GpuContext,
    state: GpuState,
    scales: Scales,
    params: StepParams,
    passes: Passes,
    /// The WCSPH constants, where the plan has its stages.
    wcsph: Option<WcsphConstants>,
    /// What the stage clock's marks divide the step into.
    stages: Vec<&'static str>,
    /// The flow drive's state, where the plan has it.
    drive: Option<FlowDrive>,
    /// The fluid's mean velocity after the last step (SI), the drive's input.
    mean_velocity: f64,
    /// The body force of the last step, m/s^2.
    pub force: DVec2,
    fluid_mass: f64,
    /// The x-force the flow drive and the fringe put into the fluid in the last step, N/m,
    /// where the plan has a drive.
    pub forcing: Option<f64>,
    /// The x-force the shifting's velocity correction put into the fluid in the last step,
    /// N/m, where the plan has a drive.
    pub shifting_force: Option<f64>,
    status: wgpu::Buffer,
    /// The state before the current step, restored when the step fails.
    snapshot: Snapshot,
    host: Particles,
    /// The moving walls, where the plan has them: the host's copy of the walls follows
    /// their laws.
    motion: Option<WallMotion>,
    clock: Option<StageClock>,
    /// Steps between timed steps (1: every step).
    profile_every: u64,
    /// Steps between reorderings by cell (0: never).
    reorder_every: u64,
    /// Whether `cell_order` holds the order a reordering step gathers by: not before a
    /// fresh or resumed solver has made a step.
    sorted: bool,
    /// The cell order of the last step before a reordering one (its search's sort), which
    /// the reorder gathers by: it outlives the passes, which rows that outgrow their buffer
    /// make again with an empty sort, so that the step redone gathers as the first try did.
    cell_order: wgpu::Buffer,
    max_speed: f64,
    crossings_seen: u32,
    /// Steps redone because the neighbour rows outgrew their buffer.
    pub rows_regrown: u64,
    pub time: f64,
    pub steps: u64,
}

/// The passes of a step: all that binds the neighbour rows, made again when they grow.
struct Passes {
    search: NeighbourSearch,
    reorder: Reorder,
    ghosts: Option<MbtGhosts>,
    /// The rival treatments' wall repulsion, where the plan has it.
    wall_force: Option<WallForcePass>,
    fringe: Option<FringePass>,
    /// The fringe's x-force, where the plan has a drive and a fringe (the drag's momentum
    /// balance).
    fringe_force: Option<FringeForce>,
    viscous: (Viscous, wgpu::BindGroup),
    /// The pressure solve and projection, where the plan has them (ISPH).
    pressure: Option<PressurePasses>,
    /// The equation of state, pressure force and continuity, where the plan has them
    /// (WCSPH).
    wcsph: Option<WcsphPasses>,
    speed_projected: MaxSpeed,
    shifting: Option<Shifting>,
    /// The shifting's velocity correction's x-force, where the plan has a drive and the
    /// correction (the drag's momentum balance).
    shifting_force: Option<ShiftingForce>,
    advection: Advection,
    speed_new: MaxSpeed,
    /// The fluid's mean velocity, the flow drive's input, where the plan has a drive.
    mean: Option<MeanVelocity>,
    /// The moving walls, where the plan has the wall-motion stage.
    wall_motion: Option<WallMotionPass>,
    /// The surface's detection, pinned pressure and lost particles, where the plan has a
    /// free surface.
    free_surface: Option<FreeSurfacePass>,
    /// Device bytes their own buffers hold.
    bytes: u64,
}

impl Passes {
    fn new(
        ctx: &GpuContext,
        scene: &Scene,
        plan: &Plan,
        state: &GpuState,
        cell_order: &wgpu::Buffer,
        scales: Scales,
        wcsph: Option<WcsphConstants>,
    ) -> Result<Passes, GpuError> {
        let before = ctx.allocated();
        let kind = scene.kernel.kind;
        let search = NeighbourSearch::new(ctx, scene, state)?;
        let reorder = Reorder::new(ctx, state, cell_order)?;
        let ghosts = match scene.wall_treatment.ghost_rule() {
            Some(rule) if plan.has_ghosts() => Some(MbtGhosts::new(ctx, kind, state, rule)?),
            _ => None,
        };
        let wall_force = scene
            .wall_force()
            .filter(|_| plan.has_wall_force())
            .map(|f| WallForcePass::new(ctx, kind, state, f, scales));
        let fringe = scene
            .fringe
            .filter(|_| plan.has(Stage::Fringe))
            .map(|f| FringePass::new(ctx, kind, state, f, scales));
        let viscous = Viscous::new(ctx, kind);
        let viscous_bind = viscous.bind(ctx, state);
        let free_surface = scene.free_surface.filter(|_| plan.has_free_surface());
        let pressure = match plan.has_pressure_solve() {
            true => Some(PressurePasses::new(ctx, scene, state, free_surface)?),
            false => None,
        };
        let wcsph = match wcsph.filter(|_| plan.has(Stage::EquationOfState)) {
            Some(c) => Some(WcsphPasses {
                equation_of_state: EquationOfState::new(ctx, scene, state, c),
                pressure_force: PressureForce::new(ctx, scene, state, c),
                continuity: Continuity::new(ctx, scene, state, c)?,
            }),
            None => None,
        };
        let speed_projected = MaxSpeed::new(ctx, &state.v_star, state.n_total)?;
        let shifting = plan.has(Stage::Shifting).then(|| {
            Shifting::new(
                ctx,
                kind,
                state,
                ShiftParams::of(scene),
                scales.length,
                speed_projected.result(),
            )
        });
        let advection = Advection::new(ctx, kind, state);
        let speed_new = MaxSpeed::new(ctx, &state.velocity, state.n_total)?;
        let has_drive = scene.drive.is_some() && plan.has(Stage::FlowDrive);
        let mean = match has_drive {
            true => Some(MeanVelocity::new(ctx, state)?),
            false => None,
        };
        let fringe_force = match scene.fringe.filter(|_| fringe.is_some() && has_drive) {
            Some(f) => Some(FringeForce::new(ctx, state, f, scales)?),
            None => None,
        };
        let shifting_force =
            match has_drive && shifting.is_some() && scene.shifting_velocity_correction {
                true => Some(ShiftingForce::new(ctx, state)?),
                false => None,
            };
        let wall_motion = match WallMotion::for_scene(scene, state.n_fluid as usize)
            .filter(|_| plan.has(Stage::WallMotion))
        {
            Some(m) => Some(WallMotionPass::new(
                ctx,
                kind,
                state,
                &m,
                scales,
                plan.walls_turn(),
            )?),
            None => None,
        };
        let free_surface = free_surface.map(|f| FreeSurfacePass::new(ctx, kind, state, f));
        Ok(Passes {
            search,
            reorder,
            ghosts,
            wall_force,
            fringe,
            fringe_force,
            viscous: (viscous, viscous_bind),
            pressure,
            wcsph,
            speed_projected,
            shifting,
            shifting_force,
            advection,
            speed_new,
            mean,
            wall_motion,
            free_surface,
            bytes: ctx.allocated() - before,
        })
    }
}

/// The ISPH passes between the predictor and the shifting.
struct PressurePasses {
    divergence: (Divergence, wgpu::BindGroup),
    assemble: (PpeAssemble, wgpu::BindGroup),
    pcg: (Pcg, PcgBuffers, wgpu::BindGroup),
    /// The multigrid preconditioner's levels, where the scene asks for it.
    multigrid: Option<Multigrid>,
    projection: (Projection, wgpu::BindGroup),
    /// The first-moment correction of the surface's rows and the number of solves it
    /// repeats, where the plan has a free surface.
    first_moment: Option<(FirstMoment, u32)>,
    /// The further projections, where the scene makes more than one.
    repeats: Option<Repeats>,
}

/// The projections after a step's first (`solver.projections`): each takes the projected
/// velocity's divergence into the right-hand side, solves the same matrix again from the
/// last pressure, and projects v*, which `v_star_kept` holds, with the new pressure.
struct Repeats {
    count: u32,
    accumulate: (Divergence, wgpu::BindGroup),
    v_star_kept: wgpu::Buffer,
}

impl Repeats {
    fn keep(&self, encoder: &mut wgpu::CommandEncoder, st: &GpuState) {
        encoder.copy_buffer_to_buffer(&st.v_star, 0, &self.v_star_kept, 0, self.v_star_kept.size());
    }

    fn restore(&self, encoder: &mut wgpu::CommandEncoder, st: &GpuState) {
        encoder.copy_buffer_to_buffer(&self.v_star_kept, 0, &st.v_star, 0, self.v_star_kept.size());
    }
}

impl PressurePasses {
    fn new(
        ctx: &GpuContext,
        scene: &Scene,
        state: &GpuState,
        free_surface: Option<FreeSurface>,
    ) -> Result<Self, GpuError> {
        let kind = scene.kernel.kind;
        let divergence = Divergence::new(ctx, kind, free_surface, scene.density_relaxation);
        let divergence_bind = divergence.bind(ctx, state);
        let assemble = PpeAssemble::new(ctx, kind, free_surface);
        let assemble_bind = assemble.bind(ctx, state);
        let pcg = Pcg::new(ctx, free_surface.is_some());
        let pcg_buffers = pcg.buffers(ctx, state.n_total)?;
        let pcg_bind = pcg.bind(ctx, state, &pcg_buffers);
        let multigrid = match scene.preconditioner {
            Preconditioner::Multigrid => Some(Multigrid::new(ctx, scene, state, &pcg_buffers)?),
            _ => None,
        };
        let projection = Projection::new(ctx, kind, free_surface);
        let projection_bind = projection.bind(ctx, state);
        let first_moment =
            free_surface.map(|f| (FirstMoment::new(ctx, kind, state, f), f.corrections));
        let repeats = (scene.projections > 1).then(|| {
            let accumulate = Divergence::accumulating(ctx, kind, scene.density_relaxation);
            let bind = accumulate.bind(ctx, state);
            Repeats {
                count: scene.projections,
                accumulate: (accumulate, bind),
                v_star_kept: buffers::plain(
                    ctx,
                    "v_star_kept",
                    state.v_star.size(),
                    wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
                ),
            }
        });
        Ok(PressurePasses {
            divergence: (divergence, divergence_bind),
            assemble: (assemble, assemble_bind),
            pcg: (pcg, pcg_buffers, pcg_bind),
            multigrid,
            projection: (projection, projection_bind),
            first_moment,
            repeats,
        })
    }
}

/// The WCSPH passes.
struct WcsphPasses {
    equation_of_state: EquationOfState,
    pressure_force: PressureForce,
    continuity: Continuity,
}

fn gpu_error(step: u64, e: GpuError) -> StepError {
    StepError::Gpu {
        step,
        message: e.to_string(),
    }
}

impl GpuSolver {
    pub fn new(scene: Scene, choice: &AdapterChoice) -> Result<GpuSolver, GpuError> {
        let host = Particles::for_scene(&scene);
        Self::from_state(scene, host, 0.0, choice)
    }

    /// Starts from a given state at simulated time `time` (for comparisons with the CPU).
    pub fn from_state(
        scene: Scene,
        host: Particles,
        time: f64,
        choice: &AdapterChoice,
    ) -> Result<GpuSolver, GpuError> {
        if scene.preconditioner == Preconditioner::TwoLevel {
            return Err(GpuError::NotOnGpu(format!(
                "solver.preconditioner = \"{}\" (CPU only; the GPU's are \"jacobi\" and \"multigrid\")",
                scene.preconditioner.name()
            )));
        }
        let ctx = GpuContext::new(choice)?;
        let plan = Plan::for_scene(&scene);
        // The walls start where their laws put them at `time`, as on the CPU.
        let motion =
            WallMotion::for_scene(&scene, host.n_fluid).filter(|_| plan.has(Stage::WallMotion));
        let mut host = host;
        if let Some(m) = &motion {
            m.place(&mut host, time, &scene.domain, plan.walls_turn());
        }
        let support = scene.kernel.support();
        let capacity = NeighbourLists::capacity_for(support / scene.dx);
        // The first lists and ghosts size the device buffers; the device rebuilds both
        // every step.
        let nl = NeighbourLists::build(&scene.domain, support, &host.position, capacity)
            .map_err(|o| GpuError::Lost(o.to_string()))?;
        let gl = mbt_ghosts(&host, &nl, &scene.domain, support);
        let state = GpuState::upload(&ctx, &scene, &host, &nl, &gl, 0.0)?;
        let scales = Scales::of(&scene);
        let wcsph = match plan.has(Stage::EquationOfState) {
            true => Some(WcsphConstants::of(&scene, &host, scales)?),
            false => None,
        };
        let cell_order = buffers::zeroed(&ctx, "cell order", 4 * state.n_total as u64)?;
        let passes = Passes::new(&ctx, &scene, &plan, &state, &cell_order, scales, wcsph)?;
        let stages = clock_stages(wcsph.is_some(), plan.has_free_surface());
        let status = buffers::storage(&ctx, "status", &[0u32; 9], wgpu::BufferUsages::empty())?;
        let snapshot = Snapshot::new(&ctx, &state);
        let drive = scene.drive.filter(|_| plan.has(Stage::FlowDrive));
        let fluid_mass = host.fluid_mass();
        let mean_velocity = host.mean_velocity().x;
        let force = scene.body_force;
        let clock = StageClock::new(&ctx, stages.clone());
        let max_speed = host.velocity.iter().map(|v| v.length()).fold(0.0, f64::max);
        let params = state.step;
        Ok(GpuSolver {
            scene,
            plan,
            ctx,
            state,
            scales,
            params,
            passes,
            wcsph,
            stages,
            drive,
            mean_velocity,
            force,
            fluid_mass,
            forcing: None,
            shifting_force: None,
            status,
            snapshot,
            host,
            motion,
            clock,
            profile_every: PROFILE_EVERY,
            reorder_every: REORDER_EVERY,
            sorted: false,
            cell_order,
            max_speed,
            crossings_seen: 0,
            rows_regrown: 0,
            time,
            steps: 0,
        })
    }

    /// Whether the solver holds a pressure solve's passes or per-particle storage: only a
    /// plan with a pressure solve makes them.
    pub fn holds_pressure_solve(&self) -> bool {
        self.passes.pressure.is_some() || self.state.pressure_solve_bytes() > 8
    }

    /// Device memory the solver's buffers hold, in bytes.
    pub fn device_bytes(&self) -> u64 {
        self.ctx.allocated()
    }

    /// Makes the neighbour rows' buffers as small as they may be, so that the next step
    /// outgrows them and grows them again: for tests of the growth.
    pub fn shrink_rows(&mut self) -> Result<(), GpuError> {
        self.regrow(0)
    }

    /// New row buffers for rows of `total` entries, and the passes that bind them.
    fn regrow(&mut self, total: u32) -> Result<(), GpuError> {
        self.state.grow_rows(&self.ctx, total)?;
        self.ctx.release(self.passes.bytes);
        self.passes = Passes::new(
            &self.ctx,
            &self.scene,
            &self.plan,
            &self.state,
            &self.cell_order,
            self.scales,
            self.wcsph,
        )?;
        Ok(())
    }

    pub fn adapter_name(&self) -> String {
        format!(
            "gpu: {} ({}, {})",
            self.ctx.adapter.name, self.ctx.adapter.backend, self.ctx.adapter.driver
        )
    }

    fn next_dt(&self) -> f64 {
        self.scene.next_dt(self.time, self.max_speed)
    }

    /// Whether step `step` gathers the fluid in cell order before its search.
    fn reorders(&self, step: u64) -> bool {
        step > 1 && self.reorder_every > 0 && (step - 1).is_multiple_of(self.reorder_every)
    }

    pub fn step(&mut self) -> Result<StepReport, StepError> {
        let drive = self.drive;
        loop {
            if let Some(report) = self.attempt()? {
                return Ok(report);
            }
            // The rows outgrew their buffer: the state is restored and the buffer grown,
            // and the step starts again from the same drive.
            self.drive = drive;
            self.rows_regrown += 1;
        }
    }

    /// One step, or None where the neighbour rows outgrew their buffer (the state is then
    /// restored and the buffer grown).
    fn attempt(&mut self) -> Result<Option<StepReport>, StepError> {
        let step = self.steps + 1;
        let dt = self.next_dt();
        let s = &self.scene;
        self.params.dt = (dt / self.scales.time()) as f32;
        self.params.nu = if self.plan.has(Stage::Viscous) {
            (s.nu() / (self.scales.speed * self.scales.length)) as f32
        } else {
            0.0
        };
        let mut force = if self.plan.has(Stage::BodyForce) {
            s.body_force
        } else {
            DVec2::ZERO
        };
        if let Some(d) = self.drive.as_mut() {
            force.x = d.force(self.mean_velocity, dt);
        }
        self.force = force;
        let f = force * (self.scales.length / (self.scales.speed * self.scales.speed));
        self.params.force = [f.x as f32, f.y as f32];
        self.ctx
            .queue
            .write_buffer(&self.state.params, 0, bytemuck::bytes_of(&self.params));
        let st = &self.state;
        let ps = &self.passes;
        let clock = self
            .clock
            .as_ref()
            .filter(|_| step % self.profile_every == 1 % self.profile_every);
        let stages = &self.stages;
        let mark = |encoder: &mut wgpu::CommandEncoder, stage: &str| {
            if let Some(c) = clock {
                c.mark(encoder, slot(stages, stage));
            }
        };
        let mut encoder = self.ctx.device.create_command_encoder(&Default::default());
        self.snapshot.save(&mut encoder, st);
        mark(&mut encoder, "reorder");
        // By the sort of the step before (a fresh or resumed solver has none yet).
        if self.sorted && self.reorders(step) {
            ps.reorder.record(&mut encoder, st);
        }
        mark(&mut encoder, "neighbours");
        ps.search.record(&mut encoder);
        mark(&mut encoder, "mbt-ghosts");
        if let Some(g) = &ps.ghosts {
            g.record(&mut encoder);
        }
        if let Some(f) = &ps.free_surface {
            mark(&mut encoder, "free-surface");
            f.record(&mut encoder, st);
        }
        if let Some(w) = &ps.wcsph {
            mark(&mut encoder, "equation-of-state");
            w.equation_of_state.record(&mut encoder, st);
        }
        // Timed with the viscous stage: the walls' velocities at the step's end, which
        // the no-slip ghosts and the wall conditions carry.
        mark(&mut encoder, "viscous");
        if let Some(m) = &ps.wall_motion {
            m.write_states(&self.ctx, self.time + dt);
            m.record_lead(&mut encoder);
        }
        ps.viscous.0.record(&mut encoder, &ps.viscous.1, st);
        // Timed with the viscous stage: all of them make v*.
        if let Some(w) = &ps.wall_force {
            w.record(&mut encoder);
        }
        if let Some(f) = &ps.fringe {
            f.record(&mut encoder);
        }
        // From the velocities the fringe has just read, before the projection replaces them.
        if let Some(f) = &ps.fringe_force {
            f.record(&mut encoder);
        }
        if let Some(pp) = &ps.pressure {
            mark(&mut encoder, "divergence");
            pp.divergence.0.record(&mut encoder, &pp.divergence.1, st);
            mark(&mut encoder, "ppe-assemble");
            pp.assemble.0.record(&mut encoder, &pp.assemble.1, st);
            // The rows the surface cuts carry the pressure gradient on their right-hand
            // side: first the one of the pressure the step starts with; then the surface
            // particles' pressure is pinned at 0.
            if let (Some((first_moment, _)), Some(f)) = (&pp.first_moment, &ps.free_surface) {
                first_moment.record_keep(&mut encoder, st);
                let (projection, bind) = &pp.projection;
                projection.record_gradient(&mut encoder, bind, st);
                first_moment.record(&mut encoder, st);
                f.record_pin(&mut encoder, st);
            }
            mark(&mut encoder, "pressure-solve");
            if let Some(mg) = &pp.multigrid {
                mg.record_levels(&mut encoder);
            }
        }
        self.ctx.queue.submit([encoder.finish()]);
        // Rows that outgrew their buffer were not written, and a solve on them means
        // nothing: the step is undone and made again with room, before the solve.
        let overflow = ps
            .search
            .overflow(&self.ctx)
            .map_err(|e| gpu_error(step, e))?;
        if overflow > 0 {
            let mut encoder = self.ctx.device.create_command_encoder(&Default::default());
            self.snapshot.restore(&mut encoder, st);
            self.ctx.queue.submit([encoder.finish()]);
            self.regrow(overflow).map_err(|e| gpu_error(step, e))?;
            return Ok(None);
        }
        let tolerance = s.tolerance.max(GPU_TOLERANCE_FLOOR);
        let pcg = match &ps.pressure {
            Some(pp) => {
                let solve = || {
                    pp.pcg
                        .0
                        .solve(
                            &self.ctx,
                            st,
                            &pp.pcg.1,
                            &pp.pcg.2,
                            PcgLimits {
                                tolerance,
                                max_iterations: s.max_iterations,
                                check_every: match pp.multigrid {
                                    Some(_) => MULTIGRID_CHECK_EVERY,
                                    None => CHECK_EVERY,
                                },
                            },
                            pp.multigrid.as_ref(),
                        )
                        .map_err(|e| gpu_error(step, e))
                };
                let mut pcg = solve()?;
                // Then the solve again with the gradient of its own answer, which takes
                // the lag out of the surface's rows.
                if let Some((first_moment, corrections)) = &pp.first_moment {
                    for _ in 0..*corrections {
                        let mut encoder =
                            self.ctx.device.create_command_encoder(&Default::default());
                        let (projection, bind) = &pp.projection;
                        projection.record_gradient(&mut encoder, bind, st);
                        first_moment.record(&mut encoder, st);
                        self.ctx.queue.submit([encoder.finish()]);
                        let again = solve()?;
                        pcg = PcgReport {
                            iterations: pcg.iterations + again.iterations,
                            ..again
                        };
                    }
                }
                // The further projections, timed with the solve: each projects v* with
                // the pressure of the source summed so far, then adds that velocity's.
                if let Some(r) = &pp.repeats {
                    let (projection, bind) = &pp.projection;
                    let (accumulate, accumulate_bind) = &r.accumulate;
                    let mut encoder = self.ctx.device.create_command_encoder(&Default::default());
                    r.keep(&mut encoder, st);
                    projection.record(&mut encoder, bind, st);
                    accumulate.record(&mut encoder, accumulate_bind, st);
                    self.ctx.queue.submit([encoder.finish()]);
                    for k in 1..r.count {
                        let again = solve()?;
                        pcg = PcgReport {
                            iterations: pcg.iterations + again.iterations,
                            ..again
                        };
                        let mut encoder =
                            self.ctx.device.create_command_encoder(&Default::default());
                        r.restore(&mut encoder, st);
                        projection.record(&mut encoder, bind, st);
                        if k + 1 < r.count {
                            accumulate.record(&mut encoder, accumulate_bind, st);
                        }
                        self.ctx.queue.submit([encoder.finish()]);
                    }
                }
                pcg
            }
            None => PcgReport::NO_SOLVE,
        };

        let mut encoder = self.ctx.device.create_command_encoder(&Default::default());
        if let Some(pp) = &ps.pressure {
            mark(&mut encoder, "projection");
            // Where there are further projections, the last has been made.
            if pp.repeats.is_none() {
                pp.projection.0.record(&mut encoder, &pp.projection.1, st);
            }
        }
        if let Some(w) = &ps.wcsph {
            mark(&mut encoder, "pressure-force");
            w.pressure_force.record(&mut encoder, st);
            mark(&mut encoder, "continuity");
            w.continuity.record(&mut encoder, st);
        }
        mark(&mut encoder, "shifting");
        match &ps.shifting {
            Some(shifting) => {
                ps.speed_projected.record(&mut encoder);
                shifting.record(&mut encoder, st);
                if let Some(f) = &ps.shifting_force {
                    f.record(&mut encoder);
                }
            }
            None => {
                encoder.copy_buffer_to_buffer(
                    &st.v_star,
                    0,
                    &st.velocity,
                    0,
                    st.n_total as u64 * 8,
                );
                encoder.clear_buffer(&st.shift, 0, None);
            }
        }
        mark(&mut encoder, "advection");
        ps.advection.record(&mut encoder, st);
        // Timed with the advection: the walls move to the step's end, and the fluid that
        // left the domain is counted.
        if let Some(m) = &ps.wall_motion {
            m.record(&mut encoder);
        }
        if let Some(f) = &ps.free_surface {
            f.record_lost(&mut encoder, st);
            encoder.copy_buffer_to_buffer(&st.lost, 0, &self.status, 8, 4);
        }
        mark(&mut encoder, "time-step");
        ps.speed_new.record(&mut encoder);
        if let Some(c) = clock {
            c.mark(&mut encoder, stages.len());
        }
        encoder.copy_buffer_to_buffer(ps.speed_new.result(), 0, &self.status, 0, 4);
        encoder.copy_buffer_to_buffer(&st.crossings, 0, &self.status, 4, 4);
        if let Some(g) = &ps.ghosts {
            encoder.copy_buffer_to_buffer(&g.overflow, 0, &self.status, 12, 4);
        }
        if let Some(mean) = &ps.mean {
            mean.record(&mut encoder);
            encoder.copy_buffer_to_buffer(mean.result(), 0, &self.status, 16, 12);
        }
        if let Some(f) = &ps.fringe_force {
            encoder.copy_buffer_to_buffer(f.result(), 0, &self.status, 28, 4);
        }
        if let Some(f) = &ps.shifting_force {
            encoder.copy_buffer_to_buffer(f.result(), 0, &self.status, 32, 4);
        }
        if self.reorders(step + 1) {
            encoder.copy_buffer_to_buffer(
                &ps.search.sort.order,
                0,
                &self.cell_order,
                0,
                self.cell_order.size(),
            );
        }
        self.ctx.queue.submit([encoder.finish()]);
        let status: Vec<u32> =
            buffers::read(&self.ctx, &self.status, 9).map_err(|e| gpu_error(step, e))?;
        if self.drive.is_some() {
            let sum = |k: usize| f32::from_bits(status[k]) as f64;
            self.mean_velocity = sum(4) / sum(6).max(f64::MIN_POSITIVE) * self.scales.speed;
        }
        let timed = clock.is_some();
        if timed && let Some(c) = self.clock.as_mut() {
            c.collect(&self.ctx).map_err(|e| gpu_error(step, e))?;
        }
        let max_speed = f32::from_bits(status[0]) as f64 * self.scales.speed;
        let failure = if status[3] > 0 {
            Some(StepError::Gpu {
                step,
                message: format!(
                    "MBT ghosts: {} needed, more than the ghost buffer holds",
                    status[3]
                ),
            })
        } else if max_speed.is_nan() || max_speed >= f32::MAX as f64 * 0.5 * self.scales.speed {
            Some(self.locate(
                step,
                |v| !v.is_finite(),
                |particle, _| StepError::NonFinite {
                    step,
                    particle,
                    stage: "advection",
                },
            )?)
        } else if max_speed > s.blow_up_speed {
            let limit = s.blow_up_speed;
            Some(self.locate(
                step,
                |v| v.length() > limit,
                |particle, speed| StepError::BlowUp {
                    step,
                    particle,
                    stage: "advection",
                    speed,
                    limit,
                },
            )?)
        } else if status[2] > s.max_lost_particles {
            Some(self.lost(step, status[2] as usize)?)
        } else {
            None
        };
        if let Some(e) = failure {
            let mut encoder = self.ctx.device.create_command_encoder(&Default::default());
            self.snapshot.restore(&mut encoder, &self.state);
            self.ctx.queue.submit([encoder.finish()]);
            return Err(e);
        }
        self.max_speed = max_speed;
        self.forcing = self.drive.as_ref().map(|_| {
            let fringe = self.passes.fringe_force.as_ref().map_or(0.0, |_| {
                FringeForce::si(f32::from_bits(status[7]), self.scene.density, self.scales)
            });
            force.x * self.fluid_mass + fringe
        });
        self.shifting_force = self.drive.as_ref().map(|_| {
            self.passes.shifting_force.as_ref().map_or(0.0, |_| {
                ShiftingForce::si(
                    f32::from_bits(status[8]),
                    self.scene.density,
                    self.scales,
                    dt,
                )
            })
        });
        let crossings = status[1] - self.crossings_seen;
        self.crossings_seen = status[1];
        self.time += dt;
        self.steps = step;
        self.sorted = true;
        Ok(Some(StepReport {
            dt,
            pcg,
            wall_crossings: crossings as usize,
            coarse_fallback: None,
            lost_particles: status[2] as usize,
        }))
    }

    /// Goes on from a checkpoint's state (f32 on the device: not bit for bit).
    pub fn resume(
        scene: Scene,
        state: SolverState,
        choice: &AdapterChoice,
    ) -> Result<GpuSolver, GpuError> {
        let mut s = Self::from_state(scene, state.particles, state.time, choice)?;
        s.steps = state.steps;
        if let (Some(d), Some(i)) = (s.drive.as_mut(), state.drive_integral) {
            d.integral = i;
        }
        Ok(s)
    }

    /// The flow drive's integral term, where the plan has a drive.
    pub fn drive_integral(&self) -> Option<f64> {
        self.drive.as_ref().map(|d| d.integral)
    }

    /// The error of a failed step, naming the first particle (host index) whose velocity
    /// fails `bad`; the velocities are downloaded to find it.
    fn locate(
        &mut self,
        step: u64,
        bad: impl Fn(DVec2) -> bool,
        error: impl Fn(usize, f64) -> StepError,
    ) -> Result<StepError, StepError> {
        let p = self.download().map_err(|e| gpu_error(step, e))?;
        let particle = p.velocity.iter().position(|v| bad(*v)).unwrap_or(0);
        Ok(error(particle, p.velocity[particle].length()))
    }

    /// The error of a step after which more fluid particles than the case allows are
    /// outside the domain, naming the first (host index) and where it is.
    fn lost(&mut self, step: u64, lost: usize) -> Result<StepError, StepError> {
        let limit = self.scene.max_lost_particles;
        let domain = self.scene.domain;
        let p = self.download().map_err(|e| gpu_error(step, e))?;
        let outside = crate::cpu::stages::lost_particles(&p.position[..p.n_fluid], &domain);
        let particle = outside.first().copied().unwrap_or(0);
        Ok(StepError::LostParticles {
            step,
            lost,
            particle,
            position: p.position[particle],
            limit,
        })
    }

    /// Reorders the fluid by cell every `steps` steps (0: never), in place of
    /// [`REORDER_EVERY`]; for measuring what memory locality is worth.
    pub fn set_reorder_every(&mut self, steps: u64) {
        self.reorder_every = steps;
    }

    /// Times every step from now on, forgetting the steps timed so far (for benchmarks).
    pub fn time_every_step(&mut self) {
        self.profile_every = 1;
        if let Some(c) = self.clock.as_mut() {
            c.reset();
        }
    }

    /// Mean GPU milliseconds per stage over the timed steps (empty without timestamps).
    pub fn stage_times_ms(&self) -> Vec<(String, f64)> {
        self.clock.as_ref().map(|c| c.mean_ms()).unwrap_or_default()
    }

    /// The current state, downloaded into SI units.
    pub fn download(&mut self) -> Result<&Particles, GpuError> {
        let st = &self.state;
        let n = st.n_total as usize;
        let id: Vec<u32> = buffers::read(&self.ctx, &st.id, n)?;
        let pos: Vec<[f32; 2]> = buffers::read(&self.ctx, &st.position, n)?;
        let vel = st.read_velocity(&self.ctx, &st.velocity, self.scales)?;
        let pressure = st.read_scalar(
            &self.ctx,
            &st.pressure,
            self.scene.density * self.scales.speed * self.scales.speed,
        )?;
        let rho0 = self.scene.density;
        let density = match self.wcsph {
            Some(_) => Some(st.read_scalar(&self.ctx, &st.density, rho0)?),
            None => None,
        };
        // Back into the host's order, undoing the reorder pass.
        let h = &mut self.host;
        for (k, &i) in id.iter().enumerate() {
            let (i, p) = (i as usize, pos[k]);
            h.position[i] =
                self.scales.origin + DVec2::new(p[0] as f64, p[1] as f64) * self.scales.length;
            h.velocity[i] = vel[k];
            h.pressure[i] = pressure[k];
            if let Some(d) = &density {
                h.density[i] = rho0 + d[k];
            }
        }
        // The device keeps no normals the host reads back: the law turns the host's.
        if let Some(m) = &self.motion {
            m.place(h, self.time, &self.scene.domain, self.plan.walls_turn());
        }
        Ok(&self.host)
    }
}
