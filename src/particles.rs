//! Particle state, backend-free (struct of arrays, f64, SI units).
//!
//! Fluid particles come first, `0..n_fluid`; wall particles follow, `n_fluid..len()`. A GPU
//! run downloads into the same struct for output and diagnostics.

use crate::scene::geometry::fluid_mass;
use crate::scene::{Reference, Scene};
use crate::sph::boundary::WallCondition;
use glam::DVec2;

#[derive(Clone, Debug)]
pub struct Particles {
    pub n_fluid: usize,
    pub position: Vec<DVec2>,
    pub velocity: Vec<DVec2>,
    pub pressure: Vec<f64>,
    pub mass: Vec<f64>,
    pub density: Vec<f64>,
    /// Per wall particle (index `i - n_fluid`): unit normal into the fluid.
    pub wall_normal: Vec<DVec2>,
    pub wall_condition: Vec<WallCondition>,
    /// Per wall particle: a corner, where walls meet (see `WallParticles::corner`).
    pub wall_corner: Vec<bool>,
}

/// Moves each point by a uniform offset in [-a, a] on each axis, from a 64-bit LCG
/// seeded by `seed`: the same start on every machine.
fn perturb(points: &mut [DVec2], a: f64, seed: u64) {
    let mut state = seed ^ 0x9e37_79b9_7f4a_7c15;
    let mut uniform = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for p in points {
        let dx = (2.0 * uniform() - 1.0) * a;
        let dy = (2.0 * uniform() - 1.0) * a;
        *p += DVec2::new(dx, dy);
    }
}

impl Particles {
    /// The initial state of a scene: fluid lattice at rest (or in the exact solution's
    /// initial flow), rings of fluid around circles, wall particles at the spacing. Wall
    /// particles carry rho dx^2; the fluid shares the fluid's mass evenly
    /// ([`fluid_mass`]: rho dx^2 unless an obstacle took lattice points; in fluid regions
    /// rho dx^2).
    pub fn for_scene(scene: &Scene) -> Particles {
        let fluid = scene.fluid_positions();
        let walls = scene.wall_particles();
        let n_fluid = fluid.len();
        let n = n_fluid + walls.len();
        let wall_mass = scene.density * scene.dx * scene.dx;
        // A region's lattice points each own a square of the spacing, edges included.
        let mass = if scene.fluid_regions.is_empty() {
            fluid_mass(
                &scene.domain,
                &scene.walls,
                scene.dx,
                scene.density,
                n_fluid,
            )
        } else {
            wall_mass
        };
        let mut masses = vec![mass; n_fluid];
        masses.resize(n, wall_mass);
        let mut velocity = vec![DVec2::ZERO; n_fluid];
        velocity.extend_from_slice(&walls.velocity);
        let mut position = fluid.to_vec();
        let r = &scene.case.resolution;
        if r.perturbation > 0.0 {
            perturb(
                &mut position,
                r.perturbation * scene.dx,
                r.perturbation_seed,
            );
            for x in &mut position {
                *x = scene.domain.wrap(*x);
            }
        }
        position.extend_from_slice(&walls.position);
        let mut p = Particles {
            n_fluid,
            position,
            velocity,
            pressure: vec![0.0; n],
            mass: masses,
            density: vec![scene.density; n],
            wall_normal: walls.normal.clone(),
            wall_condition: walls.condition.clone(),
            wall_corner: walls.corner.clone(),
        };
        // A run against a flow that is not at rest at t = 0 starts from it.
        if let Some(Reference::Exact(exact)) = scene.reference {
            // The pressure starts at zero: the projection's pressure comes from the
            // divergence that advection creates, and the first v* is already
            // divergence-free, so a warm start from the exact pressure would ask PCG to
            // reduce a residual far larger than the right-hand side.
            for i in 0..p.n_fluid {
                p.velocity[i] = exact.velocity(p.position[i], 0.0);
            }
            // WCSPH has no projection to find the pressure that holds the flow together:
            // its density starts at what the equation of state gives the exact pressure,
            // or the start's imbalance sends sound waves through the flow.
            if scene.scheme == crate::scene::case::Scheme::Wcsph {
                let tait = scene.tait();
                for i in 0..p.n_fluid {
                    if let Some(pk) = exact.kinematic_pressure(p.position[i], 0.0) {
                        p.density[i] = scene.density * (1.0 + tait.excess(scene.density * pk));
                    }
                }
            }
        }
        p
    }

    pub fn len(&self) -> usize {
        self.position.len()
    }

    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    pub fn n_wall(&self) -> usize {
        self.len() - self.n_fluid
    }

    #[inline]
    pub fn is_fluid(&self, i: usize) -> bool {
        i < self.n_fluid
    }

    #[inline]
    pub fn volume(&self, i: usize) -> f64 {
        self.mass[i] / self.density[i]
    }

    /// The fluid's mean velocity, weighted by volume (the flow drive's input). CPU twin of
    /// `shaders/mean_velocity.wgsl`.
    pub fn mean_velocity(&self) -> DVec2 {
        let (mut sum, mut volume) = (DVec2::ZERO, 0.0);
        for i in 0..self.n_fluid {
            let v = self.volume(i);
            sum += self.velocity[i] * v;
            volume += v;
        }
        if volume > 0.0 {
            sum / volume
        } else {
            DVec2::ZERO
        }
    }

    /// Mass of the fluid, kg per metre of depth.
    pub fn fluid_mass(&self) -> f64 {
        self.mass[..self.n_fluid].iter().sum()
    }

    /// Momentum of the fluid, kg m/s per metre of depth.
    pub fn momentum(&self) -> DVec2 {
        (0..self.n_fluid)
            .map(|i| self.mass[i] * self.velocity[i])
            .sum()
    }

    /// Kinetic energy of the fluid, J per metre of depth.
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.n_fluid)
            .map(|i| 0.5 * self.mass[i] * self.velocity[i].length_squared())
            .sum()
    }

    /// The first particle (fluid or wall) with a non-finite position, velocity or pressure.
    pub fn first_non_finite(&self) -> Option<usize> {
        (0..self.len()).find(|&i| {
            !(self.position[i].is_finite()
                && self.velocity[i].is_finite()
                && self.pressure[i].is_finite())
        })
    }
}
