//! Flow past a cylinder: the wake length at every steady-state check (a cylinder run is
//! steady only when its wake has settled too), the drag's momentum balance over each
//! steady-state window, and at the end the analysis of [`crate::validate::cylinder`]
//! (wake_line.csv, velocity.png, pressure.png and summary.json's cylinder keys).

use super::{Probe, ProbeError, Probing};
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
}

impl Cylinder {
    pub fn new(center: DVec2, diameter: f64) -> Cylinder {
        Cylinder {
            center,
            diameter,
            state: CylinderState::default(),
        }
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
        }
        Ok(())
    }

    fn after_step(&mut self, run: &mut Probing, step: &StepReport) -> Result<(), ProbeError> {
        if let Some(f) = run.backend.forcing() {
            self.state.drag_window.add(f, step.dt);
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
            self.state.drag_window.last,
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
