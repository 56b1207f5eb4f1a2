//! Flow past a cylinder (seed §4): Re_D from the fluid's mean velocity, the wake length
//! along the centre line behind the cylinder, and the drag from the momentum balance (and,
//! as a check, from the pressure and viscous forces that the cylinder's wall particles and
//! their ghosts exert on the fluid).

use crate::cpu::StepError;
use crate::cpu::forces;
use crate::cpu::stages;
use crate::particles::Particles;
use crate::scene::Scene;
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
    /// (the run's [`crate::probe::cylinder::DragWindow`]; the free-slip walls take no force along x),
    /// or over the last step where the run closed no window. It holds, besides the walls'
    /// force, the momentum the shifting's velocity correction takes from the fluid
    /// ([`Self::drag_coefficient_shifting`]).
    pub drag_coefficient: f64,
    /// The window it is averaged over, s (absent: the last step's).
    pub drag_window_s: Option<[f64; 2]>,
    /// The momentum balance of the last step alone: the body force times the fluid mass
    /// plus the fringe region's forcing (exact at a steady state; it swings with the
    /// drive's correction of the mean velocity).
    pub drag_coefficient_last_step: f64,
    /// The fringe region's share of the last step's.
    pub drag_coefficient_fringe: f64,
    /// The share of the window's drag that is the momentum the shifting's velocity
    /// correction takes from the fluid, -F_shift over 0.5 rho U^2 D: no force of the walls,
    /// so that `drag_coefficient - drag_coefficient_shifting` is the walls' drag alone,
    /// which the surface force checks (absent where the run closed no window that
    /// counted it).
    pub drag_coefficient_shifting: Option<f64>,
    /// The same from the fluid's pressure and viscous forces on the cylinder's wall
    /// particles and ghosts ([`crate::cpu::forces`]), and those two parts: their mean over
    /// the window's samples ([`crate::probe::cylinder::SurfaceWindow`]) where the run
    /// closed a window, else the last state's.
    pub drag_coefficient_surface: f64,
    pub drag_coefficient_pressure: f64,
    pub drag_coefficient_viscous: f64,
    /// The surface force of the last state alone.
    pub drag_coefficient_surface_last_step: f64,
    /// The fluid's mean cross-flow v_y over the near wake (up to 5 D behind the rear and
    /// 1 D either side of the centre line), over U: zero while the flow keeps its mirror
    /// symmetry about the centre line (v_y is odd in y), away from zero in a wake turned
    /// to one side or shedding, where the centre line's u alone shows little.
    pub wake_cross_flow_over_u: f64,
    /// The centre line behind the cylinder: (x - x_rear) / D, u / U, p / (rho U^2).
    #[serde(skip)]
    pub wake_line: Vec<[f64; 3]>,
}

/// What a run measured over its last steady-state window, where it closed one.
#[derive(Clone, Copy, Debug, Default)]
pub struct WindowMeans {
    /// The momentum balance's mean drag: (start, end, s; N/m).
    pub drag: Option<(f64, f64, f64)>,
    /// The shifting's mean x-force on the fluid over it, N/m.
    pub shifting: Option<f64>,
    /// The surface force's mean x-force over it (pressure, viscous), N/m.
    pub surface: Option<[f64; 2]>,
}

/// Analyses a state of a cylinder scene under body force `force`, with the means over
/// the run's last window where it has them; fails only where the state's neighbour lists
/// overflow.
pub fn analyse(
    p: &Particles,
    scene: &Scene,
    center: DVec2,
    diameter: f64,
    force: DVec2,
    means: WindowMeans,
) -> Result<CylinderResult, StepError> {
    let WindowMeans {
        drag: window,
        shifting,
        surface: surface_window,
    } = means;
    let rho = scene.density;
    let u = p.mean_velocity().x;
    let nu = scene.nu();
    let q = (0.5 * rho * u * u * diameter).max(f64::MIN_POSITIVE);

    let (wake_line, wake) = centre_line(p, scene, center, diameter);
    let ahead = scene
        .domain
        .wrap(DVec2::new(center.x - 5.0 * diameter, center.y));
    let approach = sample::sample(p, scene, &[ahead])[0].0.x / u;
    let cross_flow = wake_cross_flow(p, scene, center, diameter) / u;

    // The force on the cylinder's wall particles and their ghosts (probe::forces). The
    // scene's walls stand still (reference = "cylinder" refuses motion): any time serves.
    let bodies: Vec<usize> = body(scene, center).into_iter().collect();
    let walls = forces::BodyWalls::of(scene, &bodies);
    let references = forces::reference_points(scene, &bodies, 0.0);
    let on_body = forces::body_forces(p, scene, &walls, &references, 0.0)?;
    let surface = on_body.first().copied().unwrap_or_default();
    let [pressure_force, viscous_force] =
        surface_window.unwrap_or([surface.pressure.x, surface.viscous.x]);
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
        // 0 - f, not -f: a run without the correction reads 0, not -0.
        drag_coefficient_shifting: shifting.filter(|_| window.is_some()).map(|f| 0.0 - f / q),
        drag_coefficient_surface: (pressure_force + viscous_force) / q,
        drag_coefficient_pressure: pressure_force / q,
        drag_coefficient_viscous: viscous_force / q,
        drag_coefficient_surface_last_step: surface.total().x / q,
        wake_cross_flow_over_u: cross_flow,
        wake_line,
    })
}

/// The cylinder as a body: the `[[walls]]` circle centred at `center`, where the scene
/// has one.
pub fn body(scene: &Scene, center: DVec2) -> Option<usize> {
    forces::bodies(scene)
        .into_iter()
        .find(|&w| scene.walls[w].circle().is_some_and(|(c, _)| c == center))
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
