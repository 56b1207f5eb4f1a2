//! `tangent validate poiseuille|couette|taylor-green`: one exact-solution case run at
//! several resolutions, its errors at the end time, and the observed convergence order
//! between successive resolutions.

use super::{BackendFactory, SweepError, SweepOptions, run_or_reuse};
use crate::output::{csv, write_atomic};
use crate::scene::{Reference, Scene};
use serde::Serialize;
use std::path::Path;

#[derive(Clone, Debug, Serialize)]
pub struct ConvergenceRow {
    /// Spacings across the reference length (the channel width, the box side).
    pub spacings: u32,
    pub spacing_m: f64,
    pub particles: usize,
    pub steps: u64,
    pub wall_time_s: f64,
    pub velocity_linf_rel: f64,
    pub velocity_l2_rel: f64,
    /// log(e_prev / e) / log(N / N_prev) against the row before, for L-infinity and L2.
    pub order_linf: Option<f64>,
    pub order_l2: Option<f64>,
    /// Taylor-Green: |fitted kinetic-energy decay rate / exact - 1|.
    pub decay_rate_error_rel: Option<f64>,
    pub backend: String,
}

/// The scene at N spacings across its reference length.
pub fn at_resolution(case: &Path, spacings: u32, extra: &[String]) -> Result<Scene, SweepError> {
    let base = Scene::open(case, extra)?;
    if !matches!(base.reference, Some(Reference::Exact(_))) {
        return Err(SweepError::Run(format!(
            "{}: validation.reference is not an exact solution (poiseuille, couette, taylor-green)",
            case.display()
        )));
    }
    let mut overrides = extra.to_vec();
    overrides.push(format!(
        "resolution={{ spacing = {:e} }}",
        base.length_scale / spacings as f64
    ));
    Ok(Scene::open(case, &overrides)?)
}

/// Runs (or, with `reuse`, reads the finished summary.json of) each resolution under
/// `out/n<N>/`, then writes `out/convergence.csv` and `out/convergence.json`.
pub fn sweep(
    case: &Path,
    resolutions: &[u32],
    extra: &[String],
    out: &Path,
    backend: &mut BackendFactory,
    opts: &SweepOptions,
) -> Result<Vec<ConvergenceRow>, SweepError> {
    let mut rows: Vec<ConvergenceRow> = Vec::new();
    for &n in resolutions {
        let scene = at_resolution(case, n, extra)?;
        let dir = out.join(format!("n{n}"));
        let summary_path = dir.join("summary.json");
        let finished = |v: &serde_json::Value| {
            v.pointer("/status").and_then(|s| s.as_str()) == Some("completed")
                && v.pointer("/errors/velocity_linf_rel").is_some()
        };
        let spacing = scene.dx;
        let summary = run_or_reuse(scene, &dir, finished, backend, opts)?;
        let get = |key: &str| -> Result<f64, SweepError> {
            summary
                .pointer(key)
                .and_then(|v| v.as_f64())
                .ok_or_else(|| SweepError::Summary {
                    path: summary_path.clone(),
                    message: format!("no number at {key}"),
                })
        };
        let linf = get("/errors/velocity_linf_rel")?;
        let l2 = get("/errors/velocity_l2_rel")?;
        let order = |prev: f64, now: f64, prev_n: u32| {
            (prev > 0.0 && now > 0.0).then(|| (prev / now).ln() / (n as f64 / prev_n as f64).ln())
        };
        let (order_linf, order_l2) = match rows.last() {
            Some(p) => (
                order(p.velocity_linf_rel, linf, p.spacings),
                order(p.velocity_l2_rel, l2, p.spacings),
            ),
            None => (None, None),
        };
        rows.push(ConvergenceRow {
            spacings: n,
            spacing_m: spacing,
            particles: get("/particles")? as usize,
            steps: get("/steps")? as u64,
            wall_time_s: get("/wall_time_s")?,
            velocity_linf_rel: linf,
            velocity_l2_rel: l2,
            order_linf,
            order_l2,
            decay_rate_error_rel: summary
                .pointer("/errors/decay_rate_error_rel")
                .and_then(|v| v.as_f64()),
            backend: summary
                .pointer("/backend")
                .and_then(|v| v.as_str())
                .unwrap_or("")
                .to_string(),
        });
    }
    std::fs::create_dir_all(out)?;
    let blank = f64::NAN;
    let table: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| {
            vec![
                r.spacings as f64,
                r.spacing_m,
                r.particles as f64,
                r.steps as f64,
                r.wall_time_s,
                r.velocity_linf_rel,
                r.velocity_l2_rel,
                r.order_linf.unwrap_or(blank),
                r.order_l2.unwrap_or(blank),
                r.decay_rate_error_rel.unwrap_or(blank),
            ]
        })
        .collect();
    csv::write_table(
        &out.join("convergence.csv"),
        &format!(
            "{}: errors at the end time against the exact solution, relative to its max speed; \
             order = log(e_prev / e) / log(N / N_prev); empty where it does not apply",
            case.display()
        ),
        &[
            "spacings",
            "spacing_m",
            "particles",
            "steps",
            "wall_time_s",
            "velocity_linf_rel",
            "velocity_l2_rel",
            "order_linf",
            "order_l2",
            "decay_rate_error_rel",
        ],
        &table,
    )?;
    let json = serde_json::to_string_pretty(&rows).expect("rows serialise");
    write_atomic(&out.join("convergence.json"), json.as_bytes())?;
    Ok(rows)
}

/// The table as text, one row per resolution.
pub fn format_table(rows: &[ConvergenceRow]) -> String {
    let opt = |v: Option<f64>, digits: usize| match v {
        Some(x) => format!("{x:.digits$}"),
        None => "-".into(),
    };
    let mut s = String::from(
        "    N   particles   steps   wall (s)   L-inf rel   order      L2 rel   order   decay err\n",
    );
    for r in rows {
        s += &format!(
            "{:>5} {:>11} {:>7} {:>10.1} {:>11.3e} {:>7} {:>11.3e} {:>7} {:>11}\n",
            r.spacings,
            r.particles,
            r.steps,
            r.wall_time_s,
            r.velocity_linf_rel,
            opt(r.order_linf, 2),
            r.velocity_l2_rel,
            opt(r.order_l2, 2),
            opt(r.decay_rate_error_rel, 4),
        );
    }
    s
}
