//! The wall-motion stage (plan stage `wall-motion`): before the viscous stage every moving
//! wall particle takes its velocity at the step's end (the no-slip and wall conditions the
//! step imposes are the ones its end state must meet); after the advection the particles
//! are placed where the law puts them, with the wall's local velocity (translation plus
//! omega x r) and, for a rotating wall, its normals turned (the every-step
//! `wall-tangents` stage); then every fluid particle a wall swept over is pushed back in
//! front of it. [`wall_motion`] is the CPU twin of `shaders/wall_motion.wgsl`.

use crate::cpu::neighbours::NeighbourLists;
use crate::particles::Particles;
use crate::scene::Scene;
use crate::scene::motion::{BodyState, Motion};
use crate::sph::domain::Domain;
use glam::DVec2;
use rayon::prelude::*;

/// A particle of a moving wall as it stood at t = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MovingParticle {
    /// Its index among all particles.
    pub index: u32,
    /// Its body: an index into [`WallMotion::motions`].
    pub body: u32,
    pub position: DVec2,
    pub normal: DVec2,
}

/// Where [`wall_motion`] puts one moving particle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placed {
    pub position: DVec2,
    pub velocity: DVec2,
    pub normal: DVec2,
}

/// The moving walls of a scene and their particles at t = 0.
#[derive(Clone, Debug)]
pub struct WallMotion {
    pub motions: Vec<Motion>,
    pub particles: Vec<MovingParticle>,
    /// Per wall particle (index `i - n_fluid`): whether it belongs to a moving wall.
    pub moving: Vec<bool>,
}

impl WallMotion {
    /// None where no wall of the scene moves. `n_fluid` is the fluid count of the state
    /// the walls belong to (wall particles follow the fluid in the scene's order).
    pub fn for_scene(scene: &Scene, n_fluid: usize) -> Option<WallMotion> {
        if scene.motions.is_empty() {
            return None;
        }
        let walls = scene.wall_particles();
        let mut particles = Vec::new();
        let mut moving = vec![false; walls.len()];
        for (k, moves) in moving.iter_mut().enumerate() {
            if let Some(body) = scene.motions.iter().position(|m| m.wall == walls.body[k]) {
                *moves = true;
                particles.push(MovingParticle {
                    index: (n_fluid + k) as u32,
                    body: body as u32,
                    position: walls.position[k],
                    normal: walls.normal[k],
                });
            }
        }
        Some(WallMotion {
            motions: scene.motions.clone(),
            particles,
            moving,
        })
    }

    /// Every body's state at time `t`.
    pub fn states(&self, t: f64) -> Vec<BodyState> {
        self.motions.iter().map(|m| m.state(t)).collect()
    }

    /// The centres of rotation at t = 0, per body.
    pub fn centers(&self) -> Vec<DVec2> {
        self.motions.iter().map(|m| m.center).collect()
    }

    /// Whether any body rotates, so that normals turn every step.
    pub fn rotates(&self) -> bool {
        self.motions.iter().any(Motion::rotates)
    }

    /// Gives the moving walls their velocities at time `t`, at the places the laws give
    /// them then (omega x r with r turned to t): a step to
    /// `t` imposes the wall velocity its end state must meet, not the one it starts from
    /// (which would lag the fluid a step behind an accelerating body).
    pub fn lead(&self, p: &mut Particles, t: f64) {
        let placed = wall_motion(&self.particles, &self.centers(), &self.states(t));
        for (m, q) in self.particles.iter().zip(placed) {
            p.velocity[m.index as usize] = q.velocity;
        }
    }

    /// Puts the moving walls where they are at time `t` (normals turned where `turn`).
    pub fn place(&self, p: &mut Particles, t: f64, domain: &Domain, turn: bool) {
        let placed = wall_motion(&self.particles, &self.centers(), &self.states(t));
        for (m, q) in self.particles.iter().zip(placed) {
            let i = m.index as usize;
            p.position[i] = domain.wrap(q.position);
            p.velocity[i] = q.velocity;
            if turn {
                p.wall_normal[i - p.n_fluid] = q.normal;
            }
        }
    }

    /// Pushes every fluid particle that lies behind the moving wall particle nearest it
    /// (faces before corners, as the advection's guard judges) back in front, mirrored
    /// about that particle's tangent, with its normal velocity relative to the wall
    /// reversed where it points into the wall. `nl` is this step's neighbour lists: a
    /// wall moves less than a kernel support in a step, so they still hold every wall
    /// particle near a fluid particle. Returns how many were pushed.
    pub fn push_out(&self, p: &mut Particles, nl: &NeighbourLists, domain: &Domain) -> usize {
        let n_fluid = p.n_fluid;
        let state: &Particles = p;
        let pushed: Vec<(usize, DVec2, DVec2)> = (0..n_fluid)
            .into_par_iter()
            .filter_map(|i| {
                let row = nl.of(i);
                let first_wall = row.partition_point(|&j| (j as usize) < n_fluid);
                let r = state.position[i];
                let (w, d) = row[first_wall..]
                    .iter()
                    .map(|&j| j as usize)
                    .filter(|&w| self.moving[w - n_fluid])
                    .map(|w| (w, domain.min_image(r - state.position[w])))
                    .min_by(|a, b| {
                        let corner = |w: usize| state.wall_corner[w - n_fluid];
                        corner(a.0)
                            .cmp(&corner(b.0))
                            .then(a.1.length_squared().total_cmp(&b.1.length_squared()))
                            .then(a.0.cmp(&b.0))
                    })?;
                let n = state.wall_normal[w - n_fluid];
                let s = d.dot(n);
                if s >= 0.0 {
                    return None;
                }
                let mut v = state.velocity[i];
                let rel = v - state.velocity[w];
                v -= 2.0 * rel.dot(n).min(0.0) * n;
                Some((i, domain.wrap(r - 2.0 * s * n), v))
            })
            .collect();
        for &(i, r, v) in &pushed {
            p.position[i] = r;
            p.velocity[i] = v;
        }
        pushed.len()
    }
}

/// Where each moving particle is, how fast it moves and where its normal points, from
/// its place at t = 0, its body's centre of rotation then (`centers`) and its body's
/// state now.
pub fn wall_motion(
    particles: &[MovingParticle],
    centers: &[DVec2],
    states: &[BodyState],
) -> Vec<Placed> {
    particles
        .iter()
        .map(|m| {
            let b = m.body as usize;
            let (position, velocity) = states[b].place(m.position, centers[b]);
            Placed {
                position,
                velocity,
                normal: states[b].turn(m.normal),
            }
        })
        .collect()
}
