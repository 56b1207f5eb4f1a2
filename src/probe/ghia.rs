//! The lid-driven cavity's centre lines against Ghia, Ghia & Shin (1982): u along
//! x = L/2 and v along y = L/2 at the end of the run (u/v_centerline*.csv,
//! centerlines.png, summary.json's `errors`).

use super::{Probe, ProbeError, Probing};
use crate::cpu::StepError;
use crate::output::summary::Summary;
use crate::output::{csv, plot};
use crate::scene::Scene;
use crate::validate::cavity::{self, CavityComparison, CentreLine};
use std::path::Path;

pub struct Ghia {
    /// The table's Reynolds number (100 or 1000).
    pub reynolds: u32,
}

impl Probe for Ghia {
    fn name(&self) -> &'static str {
        "ghia"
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
        let cmp = cavity::compare(run.backend.particles()?, run.scene, Some(self.reynolds));
        write_outputs(run.out, run.scene, &cmp, self.reynolds)?;
        summary.errors = cmp
            .errors
            .map(|e| serde_json::to_value(e).expect("errors serialise"));
        Ok(())
    }

    fn save(&self) -> serde_json::Value {
        serde_json::Value::Null
    }

    fn restore(&mut self, _state: serde_json::Value) -> Result<(), serde_json::Error> {
        Ok(())
    }
}

fn write_outputs(
    out: &Path,
    scene: &Scene,
    cmp: &CavityComparison,
    reynolds: u32,
) -> std::io::Result<()> {
    let dense = |line: &CentreLine| -> Vec<Vec<f64>> {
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
