//! The fluid's force and torque on a body, from its wall particles and their ghosts.
//!
//! - Pressure: the wall particles' pressure (the pressure solve's unknowns on the wall)
//!   over the wall each stands for: -sum_b p_b l_b n_b, l_b n_b half of each wall spacing
//!   either side along that side's normal, summed. Round a closed body these sum to
//!   zero, so a uniform pressure exerts no force. (The momentum-exchange pairs
//!   V_i V_j (p_i + p_j) grad_i W_ij of the fluid with the wall particles and ghosts do
//!   not close round a body: they give a net force under a uniform pressure.)
//! - Viscous: the reaction to the viscous term's pairs m_i nu V_j (v_i - v_j) w(r_ij) of
//!   the Laplacian (Eq. 8) between the fluid and the body's wall particles and ghosts,
//!   with the velocity the wall condition shows the fluid: the pairs among the fluid
//!   cancel, so these are the whole of the body's viscous force on the fluid. They are
//!   the flux of the Laplacian form mu (n . grad) v, which on a wall that turns at omega
//!   falls short of the traction mu (grad v + grad v^T) n by the rigid rotation's part,
//!   mu d(v . n)/ds = -mu omega along the tangent z x n (a uniform rotation is no shear):
//!   each wall particle of a turning body adds -mu omega l_b (z x n_b), which sums to no
//!   force round a closed body and to the torque -2 mu omega A (A its area).

use crate::cpu::stages::Neighbourhood;
use crate::cpu::{CpuSolver, StepError};
use crate::particles::Particles;
use crate::scene::Scene;
use crate::scene::motion;
use crate::sph::operators;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// The fluid's force on one body, N/m, and its torque about the body's reference point
/// (counter-clockwise positive), N m/m.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BodyForce {
    pub pressure: DVec2,
    pub viscous: DVec2,
    pub torque: f64,
}

impl BodyForce {
    pub fn total(&self) -> DVec2 {
        self.pressure + self.viscous
    }
}

/// The bodies of a scene: its `[[walls]]` entries, as indices into `scene.walls`.
pub fn bodies(scene: &Scene) -> Vec<usize> {
    (0..scene.walls.len())
        .filter(|&k| scene.walls[k].label.starts_with("walls["))
        .collect()
}

/// The bodies' wall particles (index `i - n_fluid`).
#[derive(Clone, Debug, Default)]
pub struct BodyWalls {
    /// The bodies, as indices into `scene.walls`.
    pub bodies: Vec<usize>,
    /// The body each wall particle belongs to (an index into the bodies), none for the
    /// walls that are not bodies (the domain's sides).
    pub owner: Vec<Option<usize>>,
    /// The wall each stands for, m, as (along its normal, along the normal turned a
    /// quarter counter-clockwise): `Scene::wall_particles`' `surface`.
    pub surface: Vec<DVec2>,
}

impl BodyWalls {
    /// The wall particles of `bodies` (indices into `scene.walls`).
    pub fn of(scene: &Scene, bodies: &[usize]) -> BodyWalls {
        let walls = scene.wall_particles();
        BodyWalls {
            bodies: bodies.to_vec(),
            owner: walls
                .body
                .iter()
                .map(|w| bodies.iter().position(|b| b == w))
                .collect(),
            surface: walls.surface.clone(),
        }
    }
}

/// Where each body's torque is taken about at `time`: a moving body's centre of rotation,
/// else its shape's centre.
pub fn reference_points(scene: &Scene, bodies: &[usize], time: f64) -> Vec<DVec2> {
    bodies
        .iter()
        .map(|&w| match scene.motions.iter().find(|m| m.wall == w) {
            Some(m) => m.state(time).center,
            None => motion::centroid(&scene.walls[w].shape),
        })
        .collect()
}

/// The force on every body of `walls` in state `p` at `time`, with torques about
/// `references`; fails only where the state's neighbour lists overflow.
pub fn body_forces(
    p: &Particles,
    scene: &Scene,
    walls: &BodyWalls,
    references: &[DVec2],
    time: f64,
) -> Result<Vec<BodyForce>, StepError> {
    let nu = scene.nu();
    let turning: Vec<f64> = walls
        .bodies
        .iter()
        .map(|&w| {
            scene
                .motions
                .iter()
                .find(|m| m.wall == w)
                .map_or(0.0, |m| m.state(time).angular_velocity)
        })
        .collect();
    let solver = CpuSolver::from_state(scene.clone(), p.clone(), time);
    let (nl, gl) = solver.neighbourhood()?;
    let nb = Neighbourhood::of(&solver, &nl, &gl);
    let p = &solver.particles;
    let body = |w: usize| walls.owner[w - p.n_fluid];
    let mut out = vec![BodyForce::default(); references.len()];
    let lever = |w: usize, b: usize| scene.domain.min_image(p.position[w] - references[b]);
    for k in 0..p.n_wall() {
        let w = p.n_fluid + k;
        if let Some(b) = walls.owner[k] {
            let (n, s) = (p.wall_normal[k], walls.surface[k]);
            // The wall the particle stands for, turned with its normal.
            let area = s.x * n + s.y * n.perp();
            let f = -p.pressure[w] * area;
            out[b].pressure += f;
            out[b].torque += lever(w, b).perp_dot(f);
            if turning[b] != 0.0 {
                let f = -scene.viscosity * turning[b] * area.perp();
                out[b].viscous += f;
                out[b].torque += lever(w, b).perp_dot(f);
            }
        }
    }
    for i in 0..p.n_fluid {
        // (body, wall particle, r_ij, V_j, the velocity i sees at j)
        let real = nb.real(i).filter_map(|(j, r, vol)| {
            let b = (!p.is_fluid(j)).then(|| body(j)).flatten()?;
            Some((b, j, r, vol, nb.neighbour_velocity(i, j, &p.velocity)))
        });
        let ghosts = nb.ghosts_of(i).iter().filter_map(|g| {
            let w = g.wall as usize;
            let b = body(w)?;
            Some((
                b,
                w,
                g.offset,
                nb.ghost_volume(g),
                nb.ghost_velocity(g, &p.velocity),
            ))
        });
        for (b, w, r, vol, vj) in real.chain(ghosts) {
            // m nu lap v is the body's force on the fluid; the fluid's on the body is the
            // opposite.
            let f = -p.mass[i]
                * nu
                * vol
                * operators::laplacian_weight(&scene.kernel, r.length())
                * (p.velocity[i] - vj);
            out[b].viscous += f;
            out[b].torque += lever(w, b).perp_dot(f);
        }
    }
    Ok(out)
}
