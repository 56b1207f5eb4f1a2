//! Exact-solution samples: the fluid's velocities against the exact solution at t = 0, at
//! each of the case's sample times and at the end (exact_errors.csv, exact_profiles.csv,
//! summary.json's `errors`, with Taylor-Green's fitted decay rate).

use super::{Probe, ProbeError, Probing};
use crate::cpu::{StepError, StepReport};
use crate::output::csv;
use crate::output::summary::Summary;
use crate::particles::Particles;
use crate::scene::Scene;
use crate::validate::exact::{self, ExactErrors, ExactSolution};
use serde::{Deserialize, Serialize};
use std::path::Path;

pub struct Exact {
    solution: ExactSolution,
    state: ExactState,
}

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
struct ExactState {
    /// The errors at t = 0 and at every sample time reached.
    #[serde(default)]
    exact_samples: Vec<ExactErrors>,
    /// Per fluid particle at each sample time: t, x, y, u, v, u_exact, v_exact.
    #[serde(default)]
    exact_profiles: Vec<Vec<f64>>,
}

impl Exact {
    pub fn new(solution: ExactSolution) -> Exact {
        Exact {
            solution,
            state: ExactState::default(),
        }
    }
}

impl Probe for Exact {
    fn name(&self) -> &'static str {
        "exact"
    }

    fn begin(&mut self, run: &mut Probing, resumed: bool) -> Result<(), ProbeError> {
        if !resumed {
            let p = run.backend.particles()?;
            self.state
                .exact_samples
                .push(exact::compare(p, &self.solution, 0.0));
        }
        Ok(())
    }

    fn after_step(&mut self, run: &mut Probing, _step: &StepReport) -> Result<(), ProbeError> {
        let t = run.backend.time();
        // The sample at t = 0 comes first; the next is due at the next sample time.
        let next = self.state.exact_samples.len().saturating_sub(1);
        if run
            .scene
            .sample_times
            .get(next)
            .is_some_and(|s| t >= s * (1.0 - 1e-9))
        {
            let p = run.backend.particles()?;
            self.state
                .exact_samples
                .push(exact::compare(p, &self.solution, t));
            self.state
                .exact_profiles
                .extend(profile_rows(p, &self.solution, t));
        }
        Ok(())
    }

    fn finish(
        &mut self,
        run: &mut Probing,
        failure: Option<&StepError>,
        summary: &mut Summary,
    ) -> Result<(), ProbeError> {
        if failure.is_some() {
            return Ok(());
        }
        summary.errors = Some(write_outputs(
            run.out,
            run.scene,
            &self.solution,
            &self.state.exact_samples,
            &self.state.exact_profiles,
        )?);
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
fn write_outputs(
    out: &Path,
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
