//! Particle state, backend-free (struct of arrays, f64, SI units).
//!
//! Fluid particles come first, `0..n_fluid`; wall particles follow, `n_fluid..len()`. A GPU
//! run downloads into the same struct for output and diagnostics.

use crate::scene::Scene;
use crate::scene::geometry::{fluid_lattice, wall_particles};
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
}

impl Particles {
    /// The initial state of a scene: fluid lattice at rest, wall particles at the spacing,
    /// every particle carrying rho dx^2.
    pub fn for_scene(scene: &Scene) -> Particles {
        let fluid = fluid_lattice(&scene.domain, &scene.walls, scene.dx);
        let walls = wall_particles(&scene.walls, scene.dx, &scene.domain);
        let n_fluid = fluid.len();
        let n = n_fluid + walls.len();
        let mass = scene.density * scene.dx * scene.dx;
        let mut velocity = vec![DVec2::ZERO; n_fluid];
        velocity.extend_from_slice(&walls.velocity);
        let mut position = fluid;
        position.extend_from_slice(&walls.position);
        Particles {
            n_fluid,
            position,
            velocity,
            pressure: vec![0.0; n],
            mass: vec![mass; n],
            density: vec![scene.density; n],
            wall_normal: walls.normal,
            wall_condition: walls.condition,
        }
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
