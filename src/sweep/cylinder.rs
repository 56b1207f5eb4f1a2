//! `tangent validate cylinder`: the cylinder cases at each Re_D, their wake lengths and
//! drag against the literature (cylinder.csv, cylinder.json, wake_length.png).

use crate::scene::Scene;
use crate::validate::cylinder::literature;
use serde::Serialize;

/// One row of `tangent validate cylinder`.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct CylinderRow {
    pub case: String,
    pub re_d: f64,
    pub wake_length_over_d: f64,
    /// The literature's wake lengths at this Re_D (target Re, rounded), "value (source)".
    pub wake_length_literature: Vec<(f64, String)>,
    /// From the momentum balance (over the last window, where the run has one).
    pub drag_coefficient: f64,
    /// From the last step's momentum balance (summaries written before the window
    /// average hold only this, as their drag_coefficient).
    pub drag_coefficient_last_step: f64,
    pub drag_coefficient_surface: f64,
    pub drag_coefficient_literature: Vec<(f64, String)>,
    pub approach_velocity_over_u: f64,
    pub steps: u64,
    pub wall_time_s: f64,
    pub particles: usize,
    pub status: String,
    pub backend: String,
}

impl CylinderRow {
    /// From a cylinder run's summary.json; `target` is the case's Re_D for the literature.
    pub fn from_summary(v: &serde_json::Value, target: f64) -> Option<CylinderRow> {
        let num = |k: &str| v.pointer(k).and_then(|x| x.as_f64());
        let text = |k: &str| {
            v.pointer(k)
                .and_then(|x| x.as_str())
                .unwrap_or("")
                .to_string()
        };
        let lit = |q: &str| -> Vec<(f64, String)> {
            literature()
                .into_iter()
                .filter(|l| l.quantity == q && (l.re_d - target).abs() < 0.5)
                .map(|l| (l.value, l.source))
                .collect()
        };
        let drag = num("/drag_coefficient")?;
        Some(CylinderRow {
            case: text("/case"),
            re_d: num("/re_d")?,
            wake_length_over_d: num("/wake_length_over_d")?,
            wake_length_literature: lit("wake_length_over_d"),
            drag_coefficient: drag,
            drag_coefficient_last_step: num("/cylinder/drag_coefficient_last_step").unwrap_or(drag),
            drag_coefficient_surface: num("/cylinder/drag_coefficient_surface")?,
            drag_coefficient_literature: lit("drag_coefficient"),
            approach_velocity_over_u: num("/cylinder/approach_velocity_over_u")?,
            steps: num("/steps")? as u64,
            wall_time_s: num("/wall_time_s")?,
            particles: num("/particles")? as usize,
            status: text("/status"),
            backend: text("/backend"),
        })
    }
}

/// The table as text.
pub fn format_table(rows: &[CylinderRow]) -> String {
    let lit = |l: &[(f64, String)]| {
        if l.is_empty() {
            "-".to_string()
        } else {
            l.iter()
                .map(|(v, s)| format!("{v} ({s})"))
                .collect::<Vec<_>>()
                .join("; ")
        }
    };
    let mut s = String::from(
        "  Re_D    L/D    C_D  C_D(step)  C_D(surf)  u_ahead/U  steps  wall (s)  status     literature L/D | C_D\n",
    );
    for r in rows {
        s += &format!(
            "{:>6.2} {:>6.3} {:>6.3} {:>10.3} {:>10.3} {:>10.3} {:>6} {:>9.0}  {:<9}  {} | {}\n",
            r.re_d,
            r.wake_length_over_d,
            r.drag_coefficient,
            r.drag_coefficient_last_step,
            r.drag_coefficient_surface,
            r.approach_velocity_over_u,
            r.steps,
            r.wall_time_s,
            r.status,
            lit(&r.wake_length_literature),
            lit(&r.drag_coefficient_literature)
        );
    }
    s
}

/// `tangent validate cylinder`: runs (or, with `reuse`, reads) `cases/cylinder-re<N>.toml`
/// for each N under `out/re<N>/`, then writes `out/cylinder.csv`, `out/cylinder.json` and
/// `out/wake_length.png`.
pub fn sweep(
    cases: &std::path::Path,
    reynolds: &[u32],
    extra: &[String],
    out: &std::path::Path,
    backend: &mut super::BackendFactory,
    opts: &super::SweepOptions,
) -> Result<Vec<CylinderRow>, super::SweepError> {
    let mut rows = Vec::new();
    for &re in reynolds {
        let scene = Scene::open(&cases.join(format!("cylinder-re{re}.toml")), extra)?;
        let dir = out.join(format!("re{re}"));
        let finished = |v: &serde_json::Value| v.pointer("/re_d").is_some_and(|x| x.is_number());
        let summary = super::run_or_reuse(scene, &dir, finished, backend, opts)?;
        rows.push(
            CylinderRow::from_summary(&summary, re as f64).ok_or_else(|| {
                super::SweepError::Summary {
                    path: dir.join("summary.json"),
                    message: "not a finished cylinder run".into(),
                }
            })?,
        );
    }
    std::fs::create_dir_all(out)?;
    let first = |l: &[(f64, String)]| l.first().map(|x| x.0).unwrap_or(f64::NAN);
    let table: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| {
            vec![
                r.re_d,
                r.wake_length_over_d,
                first(&r.wake_length_literature),
                r.drag_coefficient,
                r.drag_coefficient_last_step,
                r.drag_coefficient_surface,
                first(&r.drag_coefficient_literature),
                r.approach_velocity_over_u,
                r.steps as f64,
                r.wall_time_s,
                r.particles as f64,
            ]
        })
        .collect();
    crate::output::csv::write_table(
        &out.join("cylinder.csv"),
        "Flow past a cylinder: wake length and drag (momentum balance over the last steady-state window, and over the last step; surface forces as a check) against Dennis & Chang (1970) (the first literature value at the case's Re_D; all of them in cylinder.json; empty where there is none), and u / U 5 D ahead of the cylinder",
        &[
            "re_d",
            "wake_length_over_d",
            "wake_length_over_d_dennis_chang",
            "drag_coefficient",
            "drag_coefficient_last_step",
            "drag_coefficient_surface",
            "drag_coefficient_dennis_chang",
            "approach_velocity_over_u",
            "steps",
            "wall_time_s",
            "particles",
        ],
        &table,
    )?;
    let json = serde_json::to_string_pretty(&rows).expect("rows serialise");
    crate::output::write_atomic(&out.join("cylinder.json"), json.as_bytes())?;
    let lit: Vec<(f64, f64, String)> = literature()
        .into_iter()
        .filter(|l| l.quantity == "wake_length_over_d")
        .map(|l| (l.re_d, l.value, l.source))
        .collect();
    let runs: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r.re_d, r.wake_length_over_d))
        .collect();
    crate::output::plot::wake_lengths(
        &out.join("wake_length.png"),
        "Wake length behind a cylinder",
        &runs,
        &lit,
    )?;
    Ok(rows)
}
