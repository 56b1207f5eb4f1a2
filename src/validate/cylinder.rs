//! Flow past a cylinder (seed §4): Re_D from the fluid's mean velocity, the wake length
//! along the centre line behind the cylinder, and the drag from the momentum balance (and,
//! as a check, from the pressure and viscous forces that the cylinder's wall particles and
//! their ghosts exert on the fluid).

use crate::cpu::stages::{self, Neighbourhood};
use crate::cpu::{CpuSolver, StepError};
use crate::particles::Particles;
use crate::scene::Scene;
use crate::sph::operators;
use crate::validate::sample;
use glam::DVec2;
use serde::Serialize;

#[derive(Clone, Debug, Serialize)]
pub struct CylinderResult {
    /// Re_D = U D / nu with U the fluid's mean velocity along x.
    pub re_d: f64,
    /// The seed's Re = U D / (2 nu), on the radius.
    pub re_seed: f64,
    pub mean_velocity: f64,
    /// u / U on the centre line 5 D ahead of the cylinder's centre: about 0.99 in a
    /// uniform stream (potential flow), far less where the cylinder meets its own wake.
    pub approach_velocity_over_u: f64,
    /// From the rear of the cylinder to where u_x on the centre line turns positive again,
    /// over D (0 without a recirculation).
    pub wake_length_over_d: f64,
    /// 2 F_x / (rho U^2 D) from the momentum balance over the last steady-state window
    /// (the run's [`crate::run::DragWindow`]; the free-slip walls take no force along x),
    /// or over the last step where the run closed no window. The drag to trust.
    pub drag_coefficient: f64,
    /// The window it is averaged over, s (absent: the last step's).
    pub drag_window_s: Option<[f64; 2]>,
    /// The momentum balance of the last step alone: the body force times the fluid mass
    /// plus the fringe region's forcing (exact at a steady state; it swings with the
    /// drive's correction of the mean velocity).
    pub drag_coefficient_last_step: f64,
    /// The fringe region's share of the last step's.
    pub drag_coefficient_fringe: f64,
    /// The same from the pressure and viscous forces over the cylinder's particles and
    /// ghosts, and those two parts.
    pub drag_coefficient_surface: f64,
    pub drag_coefficient_pressure: f64,
    pub drag_coefficient_viscous: f64,
    /// The fluid's mean cross-flow v_y over the near wake (up to 5 D behind the rear and
    /// 1 D either side of the centre line), over U: zero while the flow keeps its mirror
    /// symmetry about the centre line (v_y is odd in y), away from zero in a wake turned
    /// to one side or shedding, where the centre line's u alone shows little.
    pub wake_cross_flow_over_u: f64,
    /// The centre line behind the cylinder: (x - x_rear) / D, u / U, p / (rho U^2).
    #[serde(skip)]
    pub wake_line: Vec<[f64; 3]>,
}

/// Analyses a state of a cylinder scene under body force `force`, with the mean drag over
/// a window (start, end, s; N/m) where the run has one; fails only where the state's
/// neighbour lists overflow.
pub fn analyse(
    p: &Particles,
    scene: &Scene,
    center: DVec2,
    diameter: f64,
    force: DVec2,
    window: Option<(f64, f64, f64)>,
) -> Result<CylinderResult, StepError> {
    let rho = scene.density;
    let radius = 0.5 * diameter;
    let u = p.mean_velocity().x;
    let nu = scene.nu();
    let q = (0.5 * rho * u * u * diameter).max(f64::MIN_POSITIVE);

    let (wake_line, wake) = centre_line(p, scene, center, diameter);
    let ahead = scene
        .domain
        .wrap(DVec2::new(center.x - 5.0 * diameter, center.y));
    let approach = sample::sample(p, scene, &[ahead])[0].0.x / u;
    let cross_flow = wake_cross_flow(p, scene, center, diameter) / u;

    // Forces from the cylinder's wall particles (those on the circle) and their ghosts.
    let on_circle: Vec<bool> = (0..p.len())
        .map(|i| {
            !p.is_fluid(i)
                && (scene.domain.min_image(p.position[i] - center).length() - radius).abs()
                    < 1e-6 * scene.dx
        })
        .collect();
    let solver = CpuSolver::from_state(scene.clone(), p.clone(), 0.0);
    let (nl, gl) = solver.neighbourhood()?;
    let nb = Neighbourhood::of(&solver, &nl, &gl);
    let mut pressure_force = DVec2::ZERO;
    let mut viscous_force = DVec2::ZERO;
    for i in 0..p.n_fluid {
        let real: Vec<_> = nb.real(i).filter(|(j, _, _)| on_circle[*j]).collect();
        let ghosts: Vec<_> = nb
            .ghosts_of(i)
            .iter()
            .filter(|g| on_circle[g.wall as usize])
            .collect();
        // The pressure force in the momentum-exchange form V_i V_j (p_i + p_j) grad W:
        // antisymmetric in i and j, so that it is the force on the wall particles and
        // ghosts standing for the cylinder (Eq. 6's p_j - p_i form is consistent but not a
        // pair force).
        let pairs = real
            .iter()
            .map(|&(j, r, vol)| (r, vol, p.pressure[j]))
            .chain(ghosts.iter().map(|g| {
                (
                    g.offset,
                    nb.ghost_volume(g),
                    p.pressure[g.mother as usize] + nb.ghost_pressure_offset(g, rho, force),
                )
            }));
        let mut grad = DVec2::ZERO;
        for (r, vol, pj) in pairs {
            grad += vol * (p.pressure[i] + pj) * operators::grad_w(&scene.kernel, r);
        }
        let velocities = real
            .iter()
            .map(|&(j, r, vol)| (r, vol, p.velocity[j]))
            .chain(ghosts.iter().map(|g| {
                (
                    g.offset,
                    nb.ghost_volume(g),
                    nb.ghost_velocity(g, &p.velocity),
                )
            }));
        let lap = operators::vector_laplacian(&scene.kernel, p.velocity[i], velocities);
        // m a is the cylinder's force on the fluid; the fluid's on the cylinder is the
        // opposite.
        pressure_force -= p.mass[i] * (-grad / rho);
        viscous_force -= p.mass[i] * (nu * lap);
    }
    let fluid_mass = p.fluid_mass();
    let fringe_force = scene.fringe.map_or(0.0, |f| stages::fringe_force(p, f));
    let last_step = (force.x * fluid_mass + fringe_force) / q;
    Ok(CylinderResult {
        re_d: u * diameter / nu,
        re_seed: u * diameter / (2.0 * nu),
        mean_velocity: u,
        approach_velocity_over_u: approach,
        wake_length_over_d: wake,
        drag_coefficient: window.map_or(last_step, |(_, _, drag)| drag / q),
        drag_window_s: window.map(|(t0, t1, _)| [t0, t1]),
        drag_coefficient_last_step: last_step,
        drag_coefficient_fringe: fringe_force / q,
        drag_coefficient_surface: (pressure_force.x + viscous_force.x) / q,
        drag_coefficient_pressure: pressure_force.x / q,
        drag_coefficient_viscous: viscous_force.x / q,
        wake_cross_flow_over_u: cross_flow,
        wake_line,
    })
}

/// The fluid's volume-weighted mean v_y over the near wake (see
/// [`CylinderResult::wake_cross_flow_over_u`]), m/s.
fn wake_cross_flow(p: &Particles, scene: &Scene, center: DVec2, diameter: f64) -> f64 {
    let (mut flow, mut volume) = (0.0, 0.0);
    for i in 0..p.n_fluid {
        let r = scene.domain.min_image(p.position[i] - center);
        if r.x > 0.5 * diameter && r.x < 5.5 * diameter && r.y.abs() < diameter {
            flow += p.volume(i) * p.velocity[i].y;
            volume += p.volume(i);
        }
    }
    flow / volume.max(f64::MIN_POSITIVE)
}

/// The centre line behind the cylinder from its rear to the end of the period, at D / 40
/// ((x - x_rear) / D, u / U, p / (rho U^2), U the mean velocity), and the wake length
/// along it, over D.
pub fn centre_line(
    p: &Particles,
    scene: &Scene,
    center: DVec2,
    diameter: f64,
) -> (Vec<[f64; 3]>, f64) {
    let rho = scene.density;
    let u = p.mean_velocity().x;
    let rear = center.x + 0.5 * diameter;
    let length = scene.domain.size().x - diameter;
    let step = diameter / 40.0;
    let count = (length / step) as usize;
    let points: Vec<DVec2> = (1..=count)
        .map(|k| {
            scene
                .domain
                .wrap(DVec2::new(rear + k as f64 * step, center.y))
        })
        .collect();
    let line: Vec<[f64; 3]> = sample::sample(p, scene, &points)
        .iter()
        .enumerate()
        .map(|(k, (v, pr))| {
            [
                (k + 1) as f64 * step / diameter,
                v.x / u,
                pr / (rho * u * u),
            ]
        })
        .collect();
    let wake = wake_end(&line, scene.dx / diameter, 0.5 * length / diameter);
    (line, wake)
}

/// Where the recirculation on a centre line [(x - x_rear) / D, u / U, ..] ends: the first
/// point where u turns positive again after turning negative, by linear interpolation,
/// searched over `from..=to` (in D). The samples closer to the rear than one spacing are
/// mostly ghosts and wall particles, and beyond halfway to the next cylinder of the
/// periodic row lies the front stagnation region, so both are left out. 0 without a
/// recirculation; `to` where it does not end inside the search (a lower bound).
pub fn wake_end(line: &[[f64; 3]], from: f64, to: f64) -> f64 {
    let searched: Vec<&[f64; 3]> = line.iter().filter(|r| r[0] >= from && r[0] <= to).collect();
    let Some(first) = searched.iter().position(|r| r[1] < 0.0) else {
        return 0.0;
    };
    match (first + 1..searched.len()).find(|k| searched[*k][1] >= 0.0) {
        Some(k) => {
            let (x0, u0) = (searched[k - 1][0], searched[k - 1][1]);
            let (x1, u1) = (searched[k][0], searched[k][1]);
            x0 + (x1 - x0) * (-u0) / (u1 - u0)
        }
        None => to,
    }
}

/// One literature value of ../shared/reference/cylinder_steady_wake.csv (shipped in
/// data/reference/).
#[derive(Clone, Debug, Serialize)]
pub struct Literature {
    pub re_d: f64,
    pub quantity: String,
    pub value: f64,
    pub source: String,
}

/// The literature table.
pub fn literature() -> Vec<Literature> {
    include_str!("../../data/reference/cylinder_steady_wake.csv")
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("re_d"))
        .filter_map(|l| {
            let f: Vec<&str> = l.splitn(4, ',').collect();
            Some(Literature {
                re_d: f.first()?.trim().parse().ok()?,
                quantity: f.get(1)?.trim().to_string(),
                value: f.get(2)?.trim().parse().ok()?,
                source: f.get(3)?.trim().to_string(),
            })
        })
        .collect()
}

/// One row of `tangent validate cylinder`.
#[derive(Clone, Debug, Serialize)]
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wake_ends_where_u_turns_positive_past_the_surface_noise() {
        // Noise at the rear (x < 0.2), a recirculation to x = 0.9, a negative sample at
        // the front stagnation point (x = 5.9) beyond the search.
        let line: Vec<[f64; 3]> = (1..=59)
            .map(|k| {
                let x = 0.1 * k as f64;
                let u = match k {
                    1 => 0.01,
                    59 => -0.02,
                    _ => x - 0.9,
                };
                [x, u, 0.0]
            })
            .collect();
        assert!((wake_end(&line, 0.15, 3.0) - 0.9).abs() < 1e-9);
        assert_eq!(wake_end(&line, 1.0, 3.0), 0.0, "no reversal in the window");
        assert_eq!(wake_end(&line, 0.15, 0.5), 0.5, "no end in the window");
    }
}
