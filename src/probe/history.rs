//! history.csv: the fluid's kinetic energy, max |v| / U and the mean PCG iterations, one
//! row per steady-state window (or per output interval where the case sets no steady
//! criterion).

use super::{Probe, ProbeError, Probing};
use crate::cpu::StepReport;
use crate::output::csv;
use crate::scene::Scene;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct History {
    /// history.csv's rows.
    #[serde(default, rename = "history")]
    rows: Vec<Vec<f64>>,
    /// PCG iterations and steps since the last row.
    #[serde(default)]
    window_iterations: (u64, u64),
    next_history: f64,
    /// Simulated time between rows, s.
    #[serde(skip)]
    every: f64,
}

impl History {
    pub fn new(scene: &Scene) -> History {
        let every = if scene.time.steady_tolerance.is_some() {
            scene.time.steady_window
        } else {
            scene.output_interval
        };
        History {
            rows: Vec::new(),
            window_iterations: (0, 0),
            next_history: every,
            every,
        }
    }
}

impl Probe for History {
    fn name(&self) -> &'static str {
        "history"
    }

    fn after_step(&mut self, run: &mut Probing, step: &StepReport) -> Result<(), ProbeError> {
        self.window_iterations.0 += step.pcg.iterations as u64;
        self.window_iterations.1 += 1;
        let t = run.backend.time();
        if t < self.next_history * (1.0 - 1e-9) {
            return Ok(());
        }
        self.next_history += self.every;
        let steps = run.backend.steps() as f64;
        let p = run.backend.particles()?;
        let vmax = p.velocity[..p.n_fluid]
            .iter()
            .map(|v| v.length())
            .fold(0.0, f64::max);
        let (iterations, count) = self.window_iterations;
        self.rows.push(vec![
            t,
            steps,
            p.kinetic_energy(),
            vmax / run.scene.speed_scale,
            iterations as f64 / count.max(1) as f64,
        ]);
        self.window_iterations = (0, 0);
        csv::write_table(
            &run.out.join("history.csv"),
            &format!(
                "{}: kinetic energy (J/m) and max |v| / U over time",
                run.scene.name
            ),
            &[
                "time_s",
                "steps",
                "kinetic_energy",
                "max_speed_over_u",
                "pcg_iterations_mean",
            ],
            &self.rows,
        )?;
        Ok(())
    }

    fn save(&self) -> serde_json::Value {
        super::save(self)
    }

    fn restore(&mut self, state: serde_json::Value) -> Result<(), serde_json::Error> {
        let every = self.every;
        *self = serde_json::from_value(state)?;
        self.every = every;
        Ok(())
    }
}
