//! Driving a run: steps until the end time, a steady state, `--max-steps`, a deadline or a
//! stop request (Ctrl-C, SIGTERM), with output steps, a progress bar, and the outputs and
//! checkpoint written at the end (also after a failure, from the last good state).

use crate::cpu::{CpuSolver, StepError, StepReport};
use crate::diagnostics::{RunDiagnostics, StateDiagnostics};
use crate::output::checkpoint::{self, SolverState};
use crate::output::{csv, host::HostSummary, plot, summary::Summary, vtk};
use crate::particles::Particles;
use crate::scene::{Reference, Scene};
use crate::validate::exact::{self, ExactErrors, ExactSolution};
use crate::validate::{cavity, cylinder};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::{Deserialize, Serialize};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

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

#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    pub out_dir: PathBuf,
    pub max_steps: Option<u64>,
    /// Show a progress bar (on a terminal) or progress lines (otherwise).
    pub progress: bool,
    /// The driver's state from a checkpoint, for a resumed run (the backend starts from
    /// the checkpoint's solver state).
    pub resume: Option<RunState>,
    pub limits: RunLimits,
}

/// What stops a run early but cleanly, between two steps: the outputs and the checkpoint are
/// written as at a normal end, and `--resume` (or a sweep's `--reuse`) goes on from there.
#[derive(Clone, Debug, Default)]
pub struct RunLimits {
    /// Stop once this instant has passed (status `wall-time`).
    pub deadline: Option<Instant>,
    /// Stop when this is set, from a signal handler or another thread (status
    /// `interrupted`).
    pub stop: Option<Arc<AtomicBool>>,
}

/// The status of a run that a deadline stopped.
pub const WALL_TIME: &str = "wall-time";
/// The status of a run that a stop request stopped.
pub const INTERRUPTED: &str = "interrupted";

impl RunLimits {
    /// The status to stop with, if a limit is reached.
    pub fn reached(&self) -> Option<&'static str> {
        if self
            .stop
            .as_ref()
            .is_some_and(|s| s.load(Ordering::Relaxed))
        {
            Some(INTERRUPTED)
        } else if self.deadline.is_some_and(|d| Instant::now() >= d) {
            Some(WALL_TIME)
        } else {
            None
        }
    }
}

/// Whether a summary's status is that of a run stopped before its end by a limit, which
/// its checkpoint can go on from.
pub fn stopped_early(status: &str) -> bool {
    status == WALL_TIME || status == INTERRUPTED
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Step(#[from] StepError),
    #[error("writing output")]
    Io(#[from] std::io::Error),
}

/// What the driver carries from step to step, all of it in a checkpoint, so that a resumed
/// run writes the outputs and summary the uninterrupted run would.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct RunState {
    pub iterations_total: u64,
    /// PCG iterations and steps since the last history row.
    pub window_iterations: (u64, u64),
    pub next_output: f64,
    pub next_check: f64,
    pub next_history: f64,
    pub next_checkpoint: f64,
    pub last_energy: Option<f64>,
    /// The cylinder's wake length at the last steady-state check, D.
    pub last_wake_length: Option<f64>,
    /// history.csv's rows.
    pub history: Vec<Vec<f64>>,
    /// diagnostics.csv's rows.
    pub diagnostics_rows: Vec<Vec<f64>>,
    /// The ParaView frames written: (time, file name).
    pub frames: Vec<(f64, String)>,
    pub exact_samples: Vec<ExactErrors>,
    pub exact_profiles: Vec<Vec<f64>>,
    pub crossings_reported: u64,
    pub next_crossing_report: f64,
    pub ppe_iterations_max: u32,
    pub ppe_final_residual: f64,
    pub ppe_unconverged_steps: u64,
    /// Steps whose two-level solve fell back to Jacobi alone.
    #[serde(default)]
    pub ppe_coarse_fallback_steps: u64,
    pub wall_crossings: u64,
    pub steady_change: Option<f64>,
    pub steady_wake_change: Option<f64>,
    pub diagnostics: RunDiagnostics,
    /// Wall time of the earlier legs of a resumed run, s.
    pub wall_time_s: f64,
    /// The drag's momentum balance over the current steady-state window (absent from
    /// checkpoints written before it: such a run's first window starts where it resumes).
    #[serde(default)]
    pub drag_window: DragWindow,
}

/// The drag on the obstacles averaged over a steady-state window from the fluid's momentum
/// balance, M dU_b/dt = F_drive + F_fringe - drag: the impulse the drive and the fringe
/// put in over the window, less the change in the fluid's momentum, over the window's
/// length. Exact for any window, where the last step's forcing alone swings with the
/// drive's correction of U_b.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct DragWindow {
    /// The window's start: (time, s; the fluid's x-momentum, kg/s per m).
    pub start: Option<(f64, f64)>,
    /// The forcing's impulse since the start, N s/m.
    pub impulse: f64,
    /// The last complete window: (start, end, s; mean drag, N/m).
    pub last: Option<(f64, f64, f64)>,
}

impl DragWindow {
    fn add(&mut self, forcing: f64, dt: f64) {
        self.impulse += forcing * dt;
    }

    /// Closes the window at time `t` with the fluid's momentum `momentum` and opens the
    /// next.
    fn close(&mut self, t: f64, momentum: f64) {
        if let Some((t0, m0)) = self.start
            && t > t0
        {
            self.last = Some((t0, t, (self.impulse - (momentum - m0)) / (t - t0)));
        }
        self.start = Some((t, momentum));
        self.impulse = 0.0;
    }
}

impl RunState {
    fn start(scene: &Scene) -> RunState {
        RunState {
            next_output: scene.output_interval,
            next_check: scene.time.steady_window,
            next_history: history_every(scene),
            next_checkpoint: scene.checkpoint_interval,
            ..Default::default()
        }
    }
}

/// One history row per steady-state window (or output interval when no steady criterion
/// is set).
fn history_every(scene: &Scene) -> f64 {
    if scene.time.steady_tolerance.is_some() {
        scene.time.steady_window
    } else {
        scene.output_interval
    }
}

/// Diagnoses the backend's state and appends a diagnostics.csv row (output steps and the
/// end).
fn diagnose(
    backend: &mut dyn Backend,
    st: &mut RunState,
    out: &std::path::Path,
) -> Result<(), RunError> {
    let (t, steps) = (backend.time(), backend.steps());
    let scene = backend.scene().clone();
    let Some(d) = StateDiagnostics::of(&scene, backend.particles()?) else {
        return Ok(());
    };
    st.diagnostics.add(&d);
    let mut row = vec![t, steps as f64];
    row.extend(d.row());
    row.extend([
        st.wall_crossings as f64,
        st.ppe_final_residual,
        st.ppe_unconverged_steps as f64,
    ]);
    st.diagnostics_rows.push(row);
    let mut columns = vec!["time_s", "steps"];
    columns.extend(RunDiagnostics::COLUMNS);
    columns.extend([
        "wall_crossings",
        "pcg_final_residual",
        "ppe_unconverged_steps",
    ]);
    csv::write_table(
        &out.join("diagnostics.csv"),
        &format!(
            "{}: the state's health on output steps (divergence error |div v| h / U, lengths over dx)",
            scene.name
        ),
        &columns,
        &st.diagnostics_rows,
    )?;
    Ok(())
}

/// Runs to the end and writes every output; the summary is returned and written. A
/// failed step stops the run with the last good state written as the last frame and
/// checkpoint, summary.json saying why, and the error returned.
pub fn run(backend: &mut dyn Backend, opts: &RunOptions) -> Result<Summary, RunError> {
    let scene = backend.scene().clone();
    let plan = crate::plan::Plan::for_scene(&scene);
    let out = &opts.out_dir;
    std::fs::create_dir_all(out)?;
    let started = Instant::now();
    let resumed = opts.resume.is_some();
    let mut st = opts
        .resume
        .clone()
        .unwrap_or_else(|| RunState::start(&scene));
    let write_frame = |p: &Particles, t: f64, st: &mut RunState| -> std::io::Result<()> {
        if !scene.vtk {
            return Ok(());
        }
        let name = format!("frame_{:05}.vtp", st.frames.len());
        vtk::write_vtp(&out.join(&name), p, t)?;
        st.frames.push((t, name));
        vtk::write_pvd(&out.join(format!("{}.pvd", scene.name)), &st.frames)
    };
    let exact_solution = match scene.reference {
        Some(Reference::Exact(e)) => Some(e),
        _ => None,
    };
    if !resumed {
        write_frame(backend.particles()?, 0.0, &mut st)?;
        diagnose(backend, &mut st, out)?;
        if let Some(e) = &exact_solution {
            st.exact_samples
                .push(exact::compare(backend.particles()?, e, 0.0));
        }
    }
    // A run from a checkpoint written before the drag window opens its first window here.
    if matches!(scene.reference, Some(Reference::Cylinder { .. })) && st.drag_window.start.is_none()
    {
        let momentum = backend.particles()?.momentum().x;
        st.drag_window.start = Some((backend.time(), momentum));
    }
    let checkpoint = |backend: &mut dyn Backend, st: &RunState| -> Result<(), RunError> {
        let state = backend.solver_state()?;
        let mut st = st.clone();
        st.wall_time_s += started.elapsed().as_secs_f64();
        checkpoint::write(out, &scene.case, &scene.name, &state, &st)?;
        Ok(())
    };

    let bar = progress_bar(opts.progress);
    let history_every = history_every(&scene);
    let mut status = "completed";
    let mut failure = None;
    let mut last_line = Instant::now();
    let mut sample_times = scene
        .sample_times
        .iter()
        .copied()
        // The samples taken so far, besides the one at t = 0.
        .skip(st.exact_samples.len().saturating_sub(1))
        .peekable();
    let end = scene.time.end * (1.0 - 1e-12);
    while backend.time() < end {
        if opts.max_steps.is_some_and(|m| backend.steps() >= m) {
            status = "max-steps";
            break;
        }
        if let Some(why) = opts.limits.reached() {
            status = why;
            break;
        }
        let report = match backend.step() {
            Ok(r) => r,
            Err(e) => {
                st.diagnostics.nan_detected = matches!(e, StepError::NonFinite { .. });
                st.diagnostics.blow_up_detected = matches!(e, StepError::BlowUp { .. });
                failure = Some(e);
                break;
            }
        };
        st.iterations_total += report.pcg.iterations as u64;
        st.window_iterations.0 += report.pcg.iterations as u64;
        st.window_iterations.1 += 1;
        st.ppe_iterations_max = st.ppe_iterations_max.max(report.pcg.iterations);
        st.ppe_final_residual = report.pcg.relative_residual;
        st.diagnostics.pcg_residual_max = st
            .diagnostics
            .pcg_residual_max
            .max(report.pcg.relative_residual);
        if !report.pcg.converged {
            st.ppe_unconverged_steps += 1;
        }
        if let Some(why) = &report.coarse_fallback {
            // The first is reported at once; the count is in summary.json.
            if st.ppe_coarse_fallback_steps == 0 {
                bar.suspend(|| {
                    eprintln!(
                        "warning: step {}: solver.preconditioner = \"two-level\" fell back to Jacobi alone ({why}); later steps that do are counted in summary.json's ppe_coarse_fallback_steps",
                        backend.steps()
                    )
                });
            }
            st.ppe_coarse_fallback_steps += 1;
        }
        st.wall_crossings += report.wall_crossings as u64;
        if let Some(f) = backend.forcing() {
            st.drag_window.add(f, report.dt);
        }
        // The first crossing is reported at once, later ones once per output interval.
        if report.wall_crossings > 0
            && (st.crossings_reported == 0 || backend.time() >= st.next_crossing_report)
        {
            let since = st.wall_crossings - st.crossings_reported;
            st.crossings_reported = st.wall_crossings;
            st.next_crossing_report = backend.time() + scene.output_interval;
            bar.suspend(|| {
                eprintln!(
                    "warning: step {}: the wall-crossing guard put back {since} particle(s) ({} in all so far)",
                    backend.steps(),
                    st.wall_crossings
                )
            });
        }
        let t = backend.time();
        if let Some(e) = &exact_solution
            && sample_times.next_if(|s| t >= s * (1.0 - 1e-9)).is_some()
        {
            let p = backend.particles()?;
            st.exact_samples.push(exact::compare(p, e, t));
            st.exact_profiles.extend(profile_rows(p, e, t));
        }
        if t >= st.next_output * (1.0 - 1e-9) && t < end {
            write_frame(backend.particles()?, t, &mut st)?;
            diagnose(backend, &mut st, out)?;
            st.next_output += scene.output_interval;
        }
        if t >= st.next_history * (1.0 - 1e-9) {
            st.next_history += history_every;
            let steps = backend.steps() as f64;
            let p = backend.particles()?;
            let vmax = p.velocity[..p.n_fluid]
                .iter()
                .map(|v| v.length())
                .fold(0.0, f64::max);
            st.history.push(vec![
                t,
                steps,
                p.kinetic_energy(),
                vmax / scene.speed_scale,
                st.window_iterations.0 as f64 / st.window_iterations.1.max(1) as f64,
            ]);
            st.window_iterations = (0, 0);
            csv::write_table(
                &out.join("history.csv"),
                &format!(
                    "{}: kinetic energy (J/m) and max |v| / U over time",
                    scene.name
                ),
                &[
                    "time_s",
                    "steps",
                    "kinetic_energy",
                    "max_speed_over_u",
                    "pcg_iterations_mean",
                ],
                &st.history,
            )?;
        }
        let mut steady = false;
        if let Some(tol) = scene.time.steady_tolerance
            && t >= st.next_check * (1.0 - 1e-9)
        {
            st.next_check += scene.time.steady_window;
            let has_forcing = backend.forcing().is_some();
            let p = backend.particles()?;
            let e = p.kinetic_energy();
            if let Some(prev) = st.last_energy {
                let change = (e - prev).abs() / e.max(f64::MIN_POSITIVE);
                st.steady_change = Some(change);
                steady = change < tol;
            }
            st.last_energy = Some(e);
            // The kinetic energy settles while a wake still meanders: a cylinder run
            // also waits for its wake length.
            if let Some(Reference::Cylinder { center, diameter }) = scene.reference {
                if has_forcing {
                    st.drag_window.close(t, p.momentum().x);
                }
                let (_, wake) = cylinder::centre_line(p, &scene, center, diameter);
                match st.last_wake_length {
                    Some(prev) => {
                        let change = (wake - prev).abs();
                        st.steady_wake_change = Some(change);
                        steady &= change < scene.time.steady_wake_tolerance;
                    }
                    None => steady = false,
                }
                st.last_wake_length = Some(wake);
            }
        }
        if steady {
            status = "steady";
            break;
        }
        if t >= st.next_checkpoint * (1.0 - 1e-9) && t < end {
            st.next_checkpoint += scene.checkpoint_interval;
            checkpoint(backend, &st)?;
        }
        let fraction = (t / scene.time.end).min(1.0);
        bar.set_position((fraction * 1000.0) as u64);
        bar.set_message(format!(
            "step {} t = {:.4e} s dt = {:.3e} s PCG {}",
            backend.steps(),
            t,
            report.dt,
            report.pcg.iterations
        ));
        if bar.is_hidden() && opts.progress && last_line.elapsed().as_secs() >= 30 {
            last_line = Instant::now();
            eprintln!(
                "{}: step {} t = {:.4e} s ({:.1}%) PCG {} res {:.1e}",
                scene.name,
                backend.steps(),
                t,
                100.0 * fraction,
                report.pcg.iterations,
                report.pcg.relative_residual
            );
        }
    }
    bar.finish_and_clear();

    // After a failure the backend holds the last good state (the failed step is undone).
    let steps = backend.steps();
    let t = backend.time();
    let p = backend.particles()?.clone();
    if st.frames.last().is_none_or(|f| f.0 < t) {
        write_frame(&p, t, &mut st)?;
    }
    if st.diagnostics_rows.last().is_none_or(|r| r[0] < t) {
        diagnose(backend, &mut st, out)?;
    }
    checkpoint(backend, &st)?;
    let wall_time = st.wall_time_s + started.elapsed().as_secs_f64();
    let mut summary = Summary {
        case: scene.name.clone(),
        backend: backend.name(),
        adapter: backend.adapter(),
        reynolds: scene.reynolds(),
        spacing_m: scene.dx,
        plan: plan
            .stages
            .iter()
            .map(|s| s.stage.name().to_string())
            .collect(),
        ..Default::default()
    };
    summary.host = HostSummary::this_machine();
    summary.status = if failure.is_some() {
        "failed".into()
    } else {
        status.into()
    };
    summary.error = failure.as_ref().map(|e| e.to_string());
    summary.resumed = resumed;
    summary.particles = p.len();
    summary.fluid_particles = p.n_fluid;
    summary.wall_particles = p.n_wall();
    summary.steps = steps;
    summary.simulated_time_s = t;
    summary.wall_time_s = wall_time;
    summary.particle_steps_per_s = if wall_time > 0.0 {
        (p.len() as f64 * steps as f64) / wall_time
    } else {
        0.0
    };
    summary.ppe_iterations_mean = if steps > 0 {
        st.iterations_total as f64 / steps as f64
    } else {
        0.0
    };
    summary.ppe_iterations_max = st.ppe_iterations_max;
    summary.ppe_final_residual = st.ppe_final_residual;
    summary.ppe_unconverged_steps = st.ppe_unconverged_steps;
    summary.ppe_coarse_fallback_steps = st.ppe_coarse_fallback_steps;
    summary.wall_crossings = st.wall_crossings;
    summary.steady_change = st.steady_change;
    summary.steady_wake_change = st.steady_wake_change;
    summary.kinetic_energy_j_per_m = p.kinetic_energy();
    summary.stage_times_ms = backend.stage_times_ms().into_iter().collect();
    let force = backend.body_force();
    summary.body_force = [force.x, force.y];
    let mut diagnostics = st.diagnostics.clone();
    diagnostics.wall_crossings = st.wall_crossings;
    diagnostics.pcg_iterations_mean = summary.ppe_iterations_mean;
    diagnostics.pcg_iterations_max = st.ppe_iterations_max;
    diagnostics.pcg_final_residual = st.ppe_final_residual;
    diagnostics.ppe_unconverged_steps = st.ppe_unconverged_steps;
    summary.diagnostics = diagnostics;

    // A failed run's state is not a result: its profiles are not compared or written.
    if let (Some(Reference::Ghia1982 { reynolds }), None) = (scene.reference, &failure) {
        let cmp = cavity::compare(&p, &scene, Some(reynolds));
        write_cavity_outputs(out, &scene, &cmp, reynolds)?;
        summary.errors = cmp
            .errors
            .map(|e| serde_json::to_value(e).expect("errors serialise"));
    }
    if let (Some(Reference::Cylinder { center, diameter }), None) = (scene.reference, &failure) {
        let c = cylinder::analyse(&p, &scene, center, diameter, force, st.drag_window.last)?;
        write_cylinder_outputs(out, &scene, &p, &c)?;
        summary.re_d = Some(c.re_d);
        summary.wake_length_over_d = Some(c.wake_length_over_d);
        summary.drag_coefficient = Some(c.drag_coefficient);
        summary.cylinder = Some(serde_json::to_value(&c).expect("results serialise"));
    }
    if let (Some(e), None) = (&exact_solution, &failure) {
        summary.errors = Some(write_exact_outputs(
            out,
            &scene,
            e,
            &st.exact_samples,
            &st.exact_profiles,
        )?);
    }
    summary.write(&out.join("summary.json"))?;
    match failure {
        Some(e) => Err(e.into()),
        None => Ok(summary),
    }
}

/// wake_line.csv and the velocity and pressure maps of a cylinder run.
fn write_cylinder_outputs(
    out: &std::path::Path,
    scene: &Scene,
    p: &Particles,
    c: &cylinder::CylinderResult,
) -> std::io::Result<()> {
    let rows: Vec<Vec<f64>> = c.wake_line.iter().map(|r| r.to_vec()).collect();
    csv::write_table(
        &out.join("wake_line.csv"),
        &format!(
            "{}: the centre line behind the cylinder (SPH interpolation with MBT ghosts), Re_D = {:.2}",
            scene.name, c.re_d
        ),
        &["x_from_rear_over_d", "u_over_u", "p_over_rho_u2"],
        &rows,
    )?;
    let u = c.mean_velocity;
    let speed: Vec<f64> = p.velocity.iter().map(|v| v.length() / u).collect();
    plot::particle_map(
        &out.join("velocity.png"),
        &format!("{}: |v| / U, Re_D = {:.1}", scene.name, c.re_d),
        p,
        &speed,
        scene,
    )?;
    let rho = scene.density;
    let pressure: Vec<f64> = p.pressure.iter().map(|x| x / (rho * u * u)).collect();
    plot::particle_map(
        &out.join("pressure.png"),
        &format!("{}: p / (rho U^2), Re_D = {:.1}", scene.name, c.re_d),
        p,
        &pressure,
        scene,
    )
}

/// Per fluid particle at a sample time: t, x, y, u, v, u_exact, v_exact.
fn profile_rows(p: &Particles, e: &ExactSolution, t: f64) -> Vec<Vec<f64>> {
    (0..p.n_fluid)
        .map(|i| {
            let (x, v) = (p.position[i], p.velocity[i]);
            let ve = e.velocity(x, t);
            vec![t, x.x, x.y, v.x, v.y, ve.x, ve.y]
        })
        .collect()
}

/// exact_errors.csv and exact_profiles.csv; returns summary.json's `errors`: the end
/// time's `velocity_linf_rel` and `velocity_l2_rel`, every sample, and for Taylor-Green the
/// fitted kinetic-energy decay rate against the exact one.
fn write_exact_outputs(
    out: &std::path::Path,
    scene: &Scene,
    e: &ExactSolution,
    samples: &[ExactErrors],
    profiles: &[Vec<f64>],
) -> std::io::Result<serde_json::Value> {
    // Kinetic energies are compared only where the solution fixes them (Taylor-Green).
    let tg = e.is_taylor_green();
    let rows: Vec<Vec<f64>> = samples
        .iter()
        .map(|s| {
            let mut row = vec![s.time_s, s.velocity_linf_rel, s.velocity_l2_rel];
            if let Some(k) = s.exact_mean_kinetic_energy.filter(|_| tg) {
                row.extend([s.mean_kinetic_energy, k]);
            }
            row
        })
        .collect();
    let mut columns = vec!["time_s", "velocity_linf_rel", "velocity_l2_rel"];
    if tg {
        columns.extend(["mean_kinetic_energy", "exact_mean_kinetic_energy"]);
    }
    csv::write_table(
        &out.join("exact_errors.csv"),
        &format!(
            "{}: velocity errors against the exact {} solution, relative to its max speed",
            scene.name,
            e.name()
        ),
        &columns,
        &rows,
    )?;
    csv::write_table(
        &out.join("exact_profiles.csv"),
        &format!(
            "{}: fluid particle velocities and the exact {} solution at the sample times",
            scene.name,
            e.name()
        ),
        &["time_s", "x_m", "y_m", "u", "v", "u_exact", "v_exact"],
        profiles,
    )?;
    let last = samples.last().expect("the start is always sampled");
    let mut errors = serde_json::json!({
        "reference": e.name(),
        "time_s": last.time_s,
        "velocity_linf_rel": last.velocity_linf_rel,
        "velocity_l2_rel": last.velocity_l2_rel,
        "samples": samples,
    });
    if e.is_taylor_green() {
        let energy: Vec<(f64, f64)> = samples
            .iter()
            .map(|s| (s.time_s, s.mean_kinetic_energy))
            .collect();
        if let Some(b) = exact::fitted_decay_rate(&energy) {
            errors["decay_rate"] = b.into();
            errors["exact_decay_rate"] = e.decay_rate().into();
            errors["decay_rate_error_rel"] = ((b - e.decay_rate()) / e.decay_rate()).abs().into();
        }
    }
    Ok(errors)
}

fn write_cavity_outputs(
    out: &std::path::Path,
    scene: &Scene,
    cmp: &cavity::CavityComparison,
    reynolds: u32,
) -> std::io::Result<()> {
    let dense = |line: &cavity::CentreLine| -> Vec<Vec<f64>> {
        line.coordinate
            .iter()
            .zip(&line.value)
            .map(|(c, v)| vec![*c, *v])
            .collect()
    };
    let at_ghia = |t: &[(f64, f64, f64)]| -> Vec<Vec<f64>> {
        t.iter().map(|r| vec![r.0, r.1, r.2]).collect()
    };
    csv::write_table(
        &out.join("u_centerline.csv"),
        &format!(
            "{}: u / U along x = L/2 (SPH interpolation with MBT ghosts)",
            scene.name
        ),
        &["y_over_l", "u_over_u"],
        &dense(&cmp.u),
    )?;
    csv::write_table(
        &out.join("v_centerline.csv"),
        &format!(
            "{}: v / U along y = L/2 (SPH interpolation with MBT ghosts)",
            scene.name
        ),
        &["x_over_l", "v_over_u"],
        &dense(&cmp.v),
    )?;
    csv::write_table(
        &out.join("u_centerline_ghia.csv"),
        &format!(
            "{}: u / U on x = L/2 at the points of Ghia et al. (1982), Re = {reynolds}",
            scene.name
        ),
        &["y_over_l", "u_ghia", "u_sph"],
        &at_ghia(&cmp.ghia_u),
    )?;
    csv::write_table(
        &out.join("v_centerline_ghia.csv"),
        &format!(
            "{}: v / U on y = L/2 at the points of Ghia et al. (1982), Re = {reynolds}",
            scene.name
        ),
        &["x_over_l", "v_ghia", "v_sph"],
        &at_ghia(&cmp.ghia_v),
    )?;
    plot::cavity_profiles(
        &out.join("centerlines.png"),
        &format!(
            "{} (Re = {reynolds}), {:.0} x {:.0} particles",
            scene.name,
            (scene.domain.size().x / scene.dx).round() + 1.0,
            (scene.domain.size().y / scene.dx).round() + 1.0
        ),
        cmp,
    )
}

fn progress_bar(show: bool) -> ProgressBar {
    if !show || !std::io::stderr().is_terminal() {
        return ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::hidden());
    }
    let bar = ProgressBar::new(1000);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:30.cyan/blue} {percent:>3}% of end time  {msg}  ETA {eta}",
        )
        .expect("valid template"),
    );
    bar
}

#[cfg(test)]
mod tests {
    use super::DragWindow;

    #[test]
    fn the_drag_window_closes_the_momentum_balance_under_a_swinging_forcing() {
        // M dU/dt = F(t) - D with F swinging by 50 % about D: the window's mean is D
        // whatever the window, where any one step's F is off by up to half of it.
        let (mass, drag, dt) = (3.0, 2.0, 1e-3);
        let forcing = |t: f64| drag * (1.0 + 0.5 * (7.0 * t).sin());
        let (mut t, mut u) = (0.0, 0.4);
        let mut w = DragWindow::default();
        w.close(t, mass * u);
        for _ in 0..2345 {
            let f = forcing(t);
            w.add(f, dt);
            u += dt * (f - drag) / mass;
            t += dt;
        }
        w.close(t, mass * u);
        let (t0, t1, mean) = w.last.expect("a closed window");
        assert_eq!((t0, t1), (0.0, t));
        assert!((mean - drag).abs() < 1e-12 * drag, "{mean}");
        assert!((forcing(t) - drag).abs() > 0.1 * drag);
        // The next window starts where this one ended, with nothing carried over.
        assert_eq!(w.start, Some((t, mass * u)));
        assert_eq!(w.impulse, 0.0);
    }
}
