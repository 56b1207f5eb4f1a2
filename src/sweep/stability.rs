//! The hard cases (`tangent validate stability`): each case of [`HARD_CASES`] under MBT and
//! each of the seed's rival wall treatments, with the steps it survived, its worst
//! divergence error, its wall crossings and, for the cavities, its error against Ghia.
//!
//! A failed run is a result here, not an error: its summary.json says how far it got.

use super::{BackendFactory, SweepError, SweepOptions, SweepRun, run_or_reuse_as};
use crate::scene::case::WallTreatment;
use serde::Serialize;
use std::path::Path;

/// The hard cases, as `cases/<name>.toml`.
pub const HARD_CASES: [&str; 7] = [
    "cavity-re1000",
    "backward-facing-step",
    "forward-facing-step",
    "cylinder-re50",
    "cavity-perturbed",
    "cavity-long",
    "cavity-cfl-limit",
];

/// MBT first, then the seed's rivals.
pub const TREATMENTS: [WallTreatment; 5] = [
    WallTreatment::Mbt,
    WallTreatment::SingleTangent,
    WallTreatment::LennardJones,
    WallTreatment::Monaghan,
    WallTreatment::Specular,
];

#[derive(Clone, Debug, Serialize)]
pub struct StabilityRow {
    pub case: String,
    pub treatment: String,
    /// `completed`, `steady`, `max-steps` or `failed`.
    pub status: String,
    pub steps: u64,
    pub simulated_time_s: f64,
    pub max_divergence_error: f64,
    pub rms_divergence_error: f64,
    pub wall_crossings: u64,
    pub ppe_unconverged_steps: u64,
    pub min_spacing_over_dx: f64,
    pub min_wall_distance_over_dx: f64,
    pub kinetic_energy_max: f64,
    /// Cavities: L-infinity of u on the vertical centre line against Ghia, over U.
    pub ghia_u_linf: Option<f64>,
    pub wall_time_s: f64,
    /// Why a failed run stopped.
    pub error: Option<String>,
}

impl StabilityRow {
    fn from_summary(case: &str, treatment: WallTreatment, s: &serde_json::Value) -> Self {
        let d = &s["diagnostics"];
        let f = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NAN);
        StabilityRow {
            case: case.to_string(),
            treatment: treatment.name().to_string(),
            status: s["status"].as_str().unwrap_or("?").to_string(),
            steps: s["steps"].as_u64().unwrap_or(0),
            simulated_time_s: f(&s["simulated_time_s"]),
            max_divergence_error: f(&d["max_divergence_error"]),
            rms_divergence_error: f(&d["rms_divergence_error"]),
            wall_crossings: s["wall_crossings"].as_u64().unwrap_or(0),
            ppe_unconverged_steps: s["ppe_unconverged_steps"].as_u64().unwrap_or(0),
            min_spacing_over_dx: f(&d["min_spacing_over_dx"]),
            min_wall_distance_over_dx: f(&d["min_wall_distance_over_dx"]),
            kinetic_energy_max: f(&d["kinetic_energy_max"]),
            ghia_u_linf: s["errors"]["u_centerline_linf"].as_f64(),
            wall_time_s: f(&s["wall_time_s"]),
            error: s["error"].as_str().map(str::to_string),
        }
    }
}

/// Runs (or with `reuse`, reads) every case under every treatment into
/// `out/<case>/<treatment>`, and writes stability.csv.
#[allow(clippy::too_many_arguments)]
pub fn sweep(
    cases_dir: &Path,
    cases: &[String],
    treatments: &[WallTreatment],
    extra: &[String],
    max_steps: Option<u64>,
    out: &Path,
    backend: &mut BackendFactory,
    opts: &SweepOptions,
) -> Result<Vec<StabilityRow>, SweepError> {
    let mut rows = Vec::new();
    for case in cases {
        for &t in treatments {
            let mut overrides = vec![format!("sph.wall_treatment=\"{}\"", t.name())];
            overrides.extend_from_slice(extra);
            let scene = crate::Scene::open(&cases_dir.join(format!("{case}.toml")), &overrides)?;
            let dir = out.join(case).join(t.name());
            let finished = |v: &serde_json::Value| {
                v["status"].as_str().is_some_and(|s| s != "max-steps")
                    || v["steps"].as_u64() == max_steps
            };
            let how = SweepRun {
                max_steps,
                failure_is_a_result: true,
            };
            let summary = run_or_reuse_as(scene, &dir, finished, backend, opts, how)?;
            rows.push(StabilityRow::from_summary(case, t, &summary));
        }
    }
    write_table(out, &folder_rows(out)?)?;
    Ok(rows)
}

/// Every run `out` holds, this sweep's and earlier ones' (hard cases and treatments in
/// their order): a folder's table describes all of it, so sweeps with different limits or
/// resolutions can share one folder.
fn folder_rows(out: &Path) -> Result<Vec<StabilityRow>, SweepError> {
    let mut rows = Vec::new();
    for case in HARD_CASES {
        for t in WallTreatment::ALL {
            let path = out.join(case).join(t.name()).join("summary.json");
            if !path.is_file() {
                continue;
            }
            let summary = std::fs::read_to_string(&path)
                .map_err(|e| e.to_string())
                .and_then(|text| {
                    serde_json::from_str::<serde_json::Value>(&text).map_err(|e| e.to_string())
                })
                .map_err(|message| SweepError::Summary {
                    path: path.clone(),
                    message,
                })?;
            rows.push(StabilityRow::from_summary(case, t, &summary));
        }
    }
    Ok(rows)
}

/// stability.csv.
fn write_table(out: &Path, rows: &[StabilityRow]) -> Result<(), SweepError> {
    let mut text = String::from(
        "# hard cases under MBT and the seed's rival wall treatments\ncase,treatment,status,steps,simulated_time_s,max_divergence_error,rms_divergence_error,wall_crossings,ppe_unconverged_steps,min_spacing_over_dx,min_wall_distance_over_dx,kinetic_energy_max,ghia_u_linf,wall_time_s\n",
    );
    for r in rows {
        text.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            r.case,
            r.treatment,
            r.status,
            r.steps,
            r.simulated_time_s,
            r.max_divergence_error,
            r.rms_divergence_error,
            r.wall_crossings,
            r.ppe_unconverged_steps,
            r.min_spacing_over_dx,
            r.min_wall_distance_over_dx,
            r.kinetic_energy_max,
            r.ghia_u_linf.map_or(String::new(), |g| g.to_string()),
            r.wall_time_s
        ));
    }
    crate::output::write_atomic(&out.join("stability.csv"), text.as_bytes())?;
    Ok(())
}

/// The table `tangent validate stability` prints (Markdown, for the README).
pub fn format_table(rows: &[StabilityRow]) -> String {
    let mut s = String::from(
        "| case | treatment | steps survived | max div error | wall crossings | min spacing / dx | Ghia u L-inf | wall s |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let survived = if r.status == "failed" {
            format!("{} (failed)", r.steps)
        } else {
            r.steps.to_string()
        };
        let ghia = r.ghia_u_linf.map_or("-".to_string(), |g| format!("{g:.3}"));
        s.push_str(&format!(
            "| {} | {} | {} | {:.3} | {} | {:.3} | {} | {:.0} |\n",
            r.case,
            r.treatment,
            survived,
            r.max_divergence_error,
            r.wall_crossings,
            r.min_spacing_over_dx,
            ghia,
            r.wall_time_s
        ));
    }
    s
}
