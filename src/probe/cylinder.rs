//! Flow past a cylinder: the wake length at every steady-state check (a cylinder run is
//! steady only when its wake has settled too), the drag's momentum balance and the
//! surface force's mean over each steady-state window, and at the end the analysis of
//! [`crate::validate::cylinder`] (wake_line.csv, velocity.png, pressure.png and
//! summary.json's cylinder keys).

use super::{Probe, ProbeError, Probing};
use crate::cpu::forces::{self, BodyWalls};
use crate::cpu::{StepError, StepReport};
use crate::output::summary::Summary;
use crate::output::{csv, plot};
use crate::particles::Particles;
use crate::scene::Scene;
use crate::validate::cylinder::{self, CylinderResult};
use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub struct Cylinder {
    center: DVec2,
    diameter: f64,
    /// The cylinder's wall particles (none where the scene has no `[[walls]]` circle at
    /// the reference's centre).
    walls: Option<(usize, BodyWalls)>,
    state: CylinderState,
}

/// What the cylinder probe carries from step to step (and in the checkpoint).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct CylinderState {
    /// The wake length at the last steady-state check, D.
    #[serde(default)]
    pub last_wake_length: Option<f64>,
    /// Its change over the last window, D.
    #[serde(default)]
    pub steady_wake_change: Option<f64>,
    /// The drag's momentum balance over the current window (absent from checkpoints
    /// written before it: such a run's first window starts where it resumes).
    #[serde(default)]
    pub drag_window: DragWindow,
    /// The surface force over the same window (absent from checkpoints written before
    /// it, as the drag window).
    #[serde(default)]
    pub surface_window: SurfaceWindow,
}

impl Cylinder {
    pub fn new(scene: &Scene, center: DVec2, diameter: f64) -> Cylinder {
        let walls = cylinder::body(scene, center).map(|w| (w, BodyWalls::of(scene, &[w])));
        Cylinder {
            center,
            diameter,
            walls,
            state: CylinderState::default(),
        }
    }

    /// The x-force of the fluid on the cylinder now, (pressure, viscous), N/m.
    fn surface_force(&self, run: &mut Probing) -> Result<Option<[f64; 2]>, ProbeError> {
        let Some((w, walls)) = &self.walls else {
            return Ok(None);
        };
        let (scene, time) = (run.scene, run.backend.time());
        let references = forces::reference_points(scene, &[*w], time);
        let f = forces::body_forces(run.backend.particles()?, scene, walls, &references, time)?[0];
        Ok(Some([f.pressure.x, f.viscous.x]))
    }
}

impl Probe for Cylinder {
    fn name(&self) -> &'static str {
        "cylinder"
    }

    fn begin(&mut self, run: &mut Probing, _resumed: bool) -> Result<(), ProbeError> {
        if self.state.drag_window.start.is_none() {
            let momentum = run.backend.particles()?.momentum().x;
            self.state.drag_window.start = Some((run.backend.time(), momentum));
            self.state.drag_window.counts_shifting = true;
        }
        Ok(())
    }

    fn after_step(&mut self, run: &mut Probing, step: &StepReport) -> Result<(), ProbeError> {
        if let Some(f) = run.backend.forcing() {
            let shifting = run.backend.shifting_force().unwrap_or(0.0);
            self.state.drag_window.add(f, shifting, step.dt);
        }
        if run.scene.time.steady_tolerance.is_some()
            && run.backend.time() >= self.state.surface_window.next
            && let Some(f) = self.surface_force(run)?
        {
            let spacing = run.scene.time.steady_window / SURFACE_SAMPLES as f64;
            self.state
                .surface_window
                .add(f, run.backend.time() + spacing);
        }
        Ok(())
    }

    fn steady(&mut self, run: &mut Probing) -> Result<bool, ProbeError> {
        let t = run.backend.time();
        let has_forcing = run.backend.forcing().is_some();
        let p = run.backend.particles()?;
        if has_forcing {
            self.state.drag_window.close(t, p.momentum().x);
        }
        self.state.surface_window.close(t);
        // The kinetic energy settles while a wake still meanders.
        let (_, wake) = cylinder::centre_line(p, run.scene, self.center, self.diameter);
        let steady = match self.state.last_wake_length {
            Some(prev) => {
                let change = (wake - prev).abs();
                self.state.steady_wake_change = Some(change);
                change < run.scene.time.steady_wake_tolerance
            }
            None => false,
        };
        self.state.last_wake_length = Some(wake);
        Ok(steady)
    }

    fn finish(
        &mut self,
        run: &mut Probing,
        failure: Option<&StepError>,
        summary: &mut Summary,
    ) -> Result<(), ProbeError> {
        summary.steady_wake_change = self.state.steady_wake_change;
        if failure.is_some() {
            return Ok(());
        }
        let force = run.backend.body_force();
        let p = run.backend.particles()?;
        let c = cylinder::analyse(
            p,
            run.scene,
            self.center,
            self.diameter,
            force,
            cylinder::WindowMeans {
                drag: self.state.drag_window.last,
                shifting: self.state.drag_window.last_shifting,
                surface: self.state.surface_window.last,
            },
        )?;
        write_outputs(run.out, run.scene, p, &c)?;
        summary.re_d = Some(c.re_d);
        summary.wake_length_over_d = Some(c.wake_length_over_d);
        summary.drag_coefficient = Some(c.drag_coefficient);
        summary.cylinder = Some(serde_json::to_value(&c).expect("results serialise"));
        Ok(())
    }

    fn save(&self) -> serde_json::Value {
        super::save(&self.state)
    }

    fn restore(&mut self, state: serde_json::Value) -> Result<(), serde_json::Error> {
        self.state = serde_json::from_value(state)?;
        Ok(())
    }
}

/// The drag on the obstacles averaged over a steady-state window from the fluid's momentum
/// balance, M dU_b/dt = F_drive + F_fringe - drag: the impulse the drive and the fringe
/// put in over the window, less the change in the fluid's momentum, over the window's
/// length. Exact for any window, where the last step's forcing alone swings with the
/// drive's correction of U_b. The drag so balanced holds the momentum the shifting's
/// velocity correction takes besides the walls' force; the window keeps that apart
/// (F_shift, [`crate::cpu::stages::shifting_force`]), so that drag + F_shift is the
/// walls' force alone.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct DragWindow {
    /// The window's start: (time, s; the fluid's x-momentum, kg/s per m).
    pub start: Option<(f64, f64)>,
    /// The forcing's impulse since the start, N s/m.
    pub impulse: f64,
    /// The last complete window: (start, end, s; mean drag, N/m).
    pub last: Option<(f64, f64, f64)>,
    /// The shifting's impulse since the start, N s/m (absent from checkpoints written
    /// before it: such a run's window counts it from where it resumes).
    #[serde(default)]
    pub shifting: f64,
    /// The shifting's mean x-force on the fluid over the last complete window, N/m (absent
    /// where the window started in a run that did not count it).
    #[serde(default)]
    pub last_shifting: Option<f64>,
    /// Whether the shifting has been counted since the window's start.
    #[serde(default)]
    pub counts_shifting: bool,
}

/// How many times the surface force is sampled over a steady-state window: the
/// single-step surface force swings by tens of per cent in a steady flow (its pressure
/// part most), and a hundred samples spread over the window average that out at a
/// fraction of a step's cost each (every step would double a GPU run's transfers).
pub const SURFACE_SAMPLES: u32 = 100;

/// The fluid's x-force on the cylinder (pressure and viscous parts) sampled
/// [`SURFACE_SAMPLES`] times, evenly in time, over each steady-state window: the surface
/// force to set beside the momentum balance's mean over the same window.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct SurfaceWindow {
    /// When the next sample is due, s.
    pub next: f64,
    /// The samples' sums, N/m, and their count.
    pub sum: [f64; 2],
    pub samples: u32,
    /// The last complete window's mean (pressure, viscous), N/m.
    pub last: Option<[f64; 2]>,
}

impl SurfaceWindow {
    fn add(&mut self, f: [f64; 2], next: f64) {
        self.sum[0] += f[0];
        self.sum[1] += f[1];
        self.samples += 1;
        self.next = next;
    }

    /// Closes the window at time `t` and opens the next, whose first sample is due at once.
    fn close(&mut self, t: f64) {
        let n = self.samples as f64;
        *self = SurfaceWindow {
            next: t,
            last: (self.samples > 0).then(|| [self.sum[0] / n, self.sum[1] / n]),
            ..SurfaceWindow::default()
        };
    }
}

impl DragWindow {
    fn add(&mut self, forcing: f64, shifting: f64, dt: f64) {
        self.impulse += forcing * dt;
        self.shifting += shifting * dt;
    }

    /// Closes the window at time `t` with the fluid's momentum `momentum` and opens the
    /// next.
    fn close(&mut self, t: f64, momentum: f64) {
        if let Some((t0, m0)) = self.start
            && t > t0
        {
            self.last = Some((t0, t, (self.impulse - (momentum - m0)) / (t - t0)));
            self.last_shifting = self.counts_shifting.then(|| self.shifting / (t - t0));
        }
        self.start = Some((t, momentum));
        self.impulse = 0.0;
        self.shifting = 0.0;
        self.counts_shifting = true;
    }
}

/// wake_line.csv and the velocity and pressure maps of a cylinder run.
fn write_outputs(
    out: &Path,
    scene: &Scene,
    p: &Particles,
    c: &CylinderResult,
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

#[cfg(test)]
mod tests {
    use super::{DragWindow, SurfaceWindow};

    #[test]
    fn the_surface_window_means_its_samples_and_starts_afresh() {
        let mut w = SurfaceWindow::default();
        w.close(0.0);
        assert_eq!(w.last, None);
        for k in 0..4 {
            w.add([k as f64, 1.0], 0.5 * (k + 1) as f64);
        }
        assert_eq!(w.next, 2.0);
        w.close(2.0);
        assert_eq!(w.last, Some([1.5, 1.0]));
        assert_eq!((w.samples, w.sum, w.next), (0, [0.0; 2], 2.0));
        // A window with no sample has no mean (the last state's force stands in).
        w.close(3.0);
        assert_eq!(w.last, None);
    }

    #[test]
    fn the_drag_window_closes_the_momentum_balance_under_a_swinging_forcing() {
        // M dU/dt = F(t) - D + S(t) with F swinging by 50 % about D and the shifting's S
        // taking a swinging tenth of it: the window's mean is D - mean S whatever the
        // window, where any one step's F is off by up to half of it, and the window keeps
        // mean S apart, so that the walls' D is the two together.
        let (mass, drag, dt) = (3.0, 2.0, 1e-3);
        let forcing = |t: f64| drag * (1.0 + 0.5 * (7.0 * t).sin());
        let shifting = |t: f64| -0.1 * drag * (1.0 + 0.5 * (3.0 * t).cos());
        let (mut t, mut u) = (0.0, 0.4);
        let mut w = DragWindow::default();
        w.close(t, mass * u);
        let mut impulse = 0.0;
        for _ in 0..2345 {
            let (f, s) = (forcing(t), shifting(t));
            w.add(f, s, dt);
            impulse += s * dt;
            u += dt * (f - drag + s) / mass;
            t += dt;
        }
        w.close(t, mass * u);
        let (t0, t1, mean) = w.last.expect("a closed window");
        assert_eq!((t0, t1), (0.0, t));
        let mean_shifting = w.last_shifting.expect("counted from the start");
        assert!((mean_shifting - impulse / t).abs() < 1e-12 * drag);
        assert!((mean + mean_shifting - drag).abs() < 1e-12 * drag, "{mean}");
        assert!(mean_shifting < -0.1 * drag, "{mean_shifting}");
        assert!((forcing(t) - drag).abs() > 0.1 * drag);
        // The next window starts where this one ended, with nothing carried over.
        assert_eq!(w.start, Some((t, mass * u)));
        assert_eq!((w.impulse, w.shifting), (0.0, 0.0));
    }

    #[test]
    fn a_window_resumed_from_before_the_shifting_was_counted_has_no_shifting_share() {
        // As a checkpoint written before the window counted the shifting restores it.
        let mut w = DragWindow {
            start: Some((0.0, 1.0)),
            ..DragWindow::default()
        };
        w.add(2.0, -0.5, 1.0);
        w.close(1.0, 1.5);
        assert_eq!(w.last, Some((0.0, 1.0, 1.5)));
        assert_eq!(w.last_shifting, None);
        w.add(2.0, -0.5, 1.0);
        w.close(2.0, 2.0);
        assert_eq!(w.last_shifting, Some(-0.5));
    }
}
