//! The stages of one CPU step, each the twin of a GPU pass of the same name
//! (`viscous`, `divergence`, `projection`, `equation_of_state`, `pressure_force`,
//! `continuity`, `shifting`, `advection`).
//!
//! Every sum runs over the real neighbours (fluid and wall particles) and the MBT ghosts
//! of the fluid particle; ghosts take their fields from their mother and wall particle.

use crate::cpu::ghosts::GhostLists;
use crate::cpu::neighbours::{KernelTerms, NeighbourLists};
use crate::particles::Particles;
use crate::sph::domain::Domain;
use crate::sph::fringe::Fringe;
use crate::sph::kernel::Kernel;
use crate::sph::mbt::Ghost;
use crate::sph::operators;
use crate::sph::wall_force::WallForce;
use crate::sph::wcsph::{ContinuityParams, Tait};
use glam::{DMat2, DVec2};
use rayon::prelude::*;

/// What the stages read: the state and this step's neighbours and ghosts.
#[derive(Clone, Copy)]
pub struct Neighbourhood<'a> {
    pub particles: &'a Particles,
    pub neighbours: &'a NeighbourLists,
    pub ghosts: &'a GhostLists,
    pub kernel: &'a Kernel,
    pub domain: &'a Domain,
}

impl<'a> Neighbourhood<'a> {
    /// The neighbourhood of a solver's current state, given its lists.
    pub fn of(
        solver: &'a crate::cpu::CpuSolver,
        neighbours: &'a NeighbourLists,
        ghosts: &'a GhostLists,
    ) -> Self {
        Neighbourhood {
            particles: &solver.particles,
            neighbours,
            ghosts,
            kernel: &solver.scene.kernel,
            domain: &solver.scene.domain,
        }
    }

    /// Real neighbours of i as (j, r_ij, V_j).
    #[inline]
    pub fn real(&self, i: usize) -> impl Iterator<Item = (usize, DVec2, f64)> + '_ {
        let p = self.particles;
        self.neighbours
            .of(i)
            .iter()
            .zip(self.neighbours.rij_of(i))
            .map(move |(&j, &r)| (j as usize, r, p.volume(j as usize)))
    }

    /// The wall particles among i's real neighbours, as (j, r_ij), in index order. They
    /// follow the fluid in the particle order, so they end each row.
    #[inline]
    pub fn wall_neighbours(&self, i: usize) -> impl Iterator<Item = (usize, DVec2)> + '_ {
        let row = self.neighbours.of(i);
        let first_wall = row.partition_point(|&j| (j as usize) < self.particles.n_fluid);
        row[first_wall..]
            .iter()
            .zip(&self.neighbours.rij_of(i)[first_wall..])
            .map(|(&j, &r)| (j as usize, r))
    }

    /// The kernel's values on the pairs of the lists.
    pub fn terms(&self) -> KernelTerms<'a> {
        self.neighbours.kernel_terms(self.kernel)
    }

    /// Ghosts of fluid particle i (none for a wall particle).
    #[inline]
    pub fn ghosts_of(&self, i: usize) -> &'a [Ghost] {
        if self.particles.is_fluid(i) {
            self.ghosts.of(i)
        } else {
            &[]
        }
    }

    #[inline]
    pub fn ghost_volume(&self, g: &Ghost) -> f64 {
        self.particles.volume(g.mother as usize) * g.share
    }

    /// Velocity of a ghost, from its mother's entry in `v` and its wall particle.
    #[inline]
    pub fn ghost_velocity(&self, g: &Ghost, v: &[DVec2]) -> DVec2 {
        let p = self.particles;
        let w = g.wall as usize;
        let k = w - p.n_fluid;
        p.wall_condition[k].ghost_velocity(v[g.mother as usize], p.velocity[w], p.wall_normal[k])
    }

    /// The Shepard sum C_i = sum_j V_j W_ij over fluid particle i itself, its real
    /// neighbours (fluid and wall) and its ghosts: its density over rho0 as the kernel
    /// counts it.
    pub fn shepard(&self, i: usize) -> f64 {
        let own = std::iter::once((DVec2::ZERO, self.particles.volume(i)));
        let real = self.real(i).map(|(_, r, vol)| (r, vol));
        let ghosts = self
            .ghosts_of(i)
            .iter()
            .map(|g| (g.offset, self.ghost_volume(g)));
        operators::shepard(self.kernel, own.chain(real).chain(ghosts))
    }

    /// p_g - p_mother: the hydrostatic difference along the wall normal under a body force.
    #[inline]
    pub fn ghost_pressure_offset(&self, g: &Ghost, rho: f64, force: DVec2) -> f64 {
        if force == DVec2::ZERO {
            return 0.0;
        }
        let p = self.particles;
        let (j, w) = (g.mother as usize, g.wall as usize);
        let n = p.wall_normal[w - p.n_fluid];
        let d = self.domain.min_image(p.position[j] - p.position[w]).dot(n);
        -2.0 * rho * force.dot(n) * d
    }

    /// Velocity of real neighbour j as fluid particle i sees it: its entry in `v`, or for a
    /// wall particle the velocity its condition shows i.
    #[inline]
    pub fn neighbour_velocity(&self, i: usize, j: usize, v: &[DVec2]) -> DVec2 {
        let p = self.particles;
        if p.is_fluid(j) {
            return v[j];
        }
        let k = j - p.n_fluid;
        p.wall_condition[k].wall_velocity_seen(v[i], v[j], p.wall_normal[k])
    }

    /// Samples (grad_i W_ij, V_j, v_j) of a velocity field, ghosts included.
    pub fn velocity_gradients<'b>(
        &'b self,
        i: usize,
        v: &'b [DVec2],
        terms: KernelTerms<'b>,
    ) -> impl Iterator<Item = (DVec2, f64, DVec2)> + 'b {
        let p = self.particles;
        self.neighbours
            .of(i)
            .iter()
            .zip(terms.grad_w(i))
            .map(move |(&j, &g)| {
                let j = j as usize;
                (g, p.volume(j), self.neighbour_velocity(i, j, v))
            })
            .chain(self.ghosts_of(i).iter().map(move |g| {
                (
                    operators::grad_w(self.kernel, g.offset),
                    self.ghost_volume(g),
                    self.ghost_velocity(g, v),
                )
            }))
    }

    /// Samples (Laplacian weight of |r_ij|, V_j, v_j) of a velocity field, ghosts included.
    pub fn velocity_laplacian_weights<'b>(
        &'b self,
        i: usize,
        v: &'b [DVec2],
        terms: KernelTerms<'b>,
    ) -> impl Iterator<Item = (f64, f64, DVec2)> + 'b {
        let p = self.particles;
        self.neighbours
            .of(i)
            .iter()
            .zip(terms.laplacian_weight(i))
            .map(move |(&j, &w)| {
                let j = j as usize;
                (w, p.volume(j), self.neighbour_velocity(i, j, v))
            })
            .chain(self.ghosts_of(i).iter().map(move |g| {
                (
                    operators::laplacian_weight(self.kernel, g.offset.length()),
                    self.ghost_volume(g),
                    self.ghost_velocity(g, v),
                )
            }))
    }
}

// The operators' sums over samples whose kernel values come with them (from the lists'
// kernel terms): the same terms added in the same order as in `sph::operators`, so the
// results are the same to the bit (the test below holds them to it).

/// [`operators::vector_laplacian`] over (w, V_j, f_j).
fn vector_laplacian(vi: DVec2, samples: impl Iterator<Item = (f64, f64, DVec2)>) -> DVec2 {
    samples.fold(DVec2::ZERO, |acc, (w, vj, fj)| acc + (vi - fj) * (vj * w))
}

/// [`operators::divergence`] over (grad_i W_ij, V_j, f_j).
fn divergence_of(vi: DVec2, samples: impl Iterator<Item = (DVec2, f64, DVec2)>) -> f64 {
    samples.fold(0.0, |acc, (g, vj, fj)| acc + vj * (fj - vi).dot(g))
}

/// [`operators::gradient`] over (grad_i W_ij, V_j, f_j).
fn gradient(fi: f64, samples: impl Iterator<Item = (DVec2, f64, f64)>) -> DVec2 {
    samples.fold(DVec2::ZERO, |acc, (g, vj, fj)| acc + g * (vj * (fj - fi)))
}

/// [`operators::vector_gradient`] over (grad_i W_ij, V_j, f_j).
fn vector_gradient(vi: DVec2, samples: impl Iterator<Item = (DVec2, f64, DVec2)>) -> DMat2 {
    samples.fold(DMat2::ZERO, |acc, (g, vj, fj)| {
        let g = g * vj;
        let dv = fj - vi;
        acc + DMat2::from_cols(dv * g.x, dv * g.y)
    })
}

/// Predictor: v* = v + dt (nu lap v + F) for fluid particles; wall particles keep their
/// wall velocity. `viscous` and `body force` are separate stages of the plan; a scene
/// without one passes zero and its cost is one multiply-add.
pub fn viscous(nb: &Neighbourhood, nu: f64, force: DVec2, dt: f64) -> Vec<DVec2> {
    let p = nb.particles;
    let v = &p.velocity;
    let terms = nb.terms();
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            if !p.is_fluid(i) {
                return v[i];
            }
            let lap = if nu > 0.0 {
                vector_laplacian(v[i], nb.velocity_laplacian_weights(i, v, terms))
            } else {
                DVec2::ZERO
            };
            v[i] + dt * (nu * lap + force)
        })
        .collect()
}

/// The rival treatments' wall repulsion: the acceleration of every fluid particle from
/// the wall particles among its neighbours (zero at wall particles).
pub fn wall_force(nb: &Neighbourhood, force: WallForce) -> Vec<DVec2> {
    let p = nb.particles;
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            if !p.is_fluid(i) {
                return DVec2::ZERO;
            }
            nb.wall_neighbours(i)
                .map(|(j, r)| force.acceleration(r, p.wall_normal[j - p.n_fluid]))
                .sum()
        })
        .collect()
}

/// The fringe region's forcing at every fluid particle, from the velocity at the step's
/// start (zero at wall particles).
pub fn fringe(p: &Particles, fringe: Fringe) -> Vec<DVec2> {
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            if p.is_fluid(i) {
                fringe.acceleration(p.position[i], p.velocity[i])
            } else {
                DVec2::ZERO
            }
        })
        .collect()
}

/// The fringe's x-force on the fluid, sum m lambda (U_x - v_x), N/m: the drag's momentum
/// balance counts it. CPU twin of `shaders/fringe_force.wgsl`.
pub fn fringe_force(p: &Particles, fringe: Fringe) -> f64 {
    (0..p.n_fluid)
        .map(|i| p.mass[i] * fringe.acceleration(p.position[i], p.velocity[i]).x)
        .sum()
}

/// The fluid's x-momentum under velocities `v`, sum m v_x, N s/m.
pub fn momentum_x(p: &Particles, v: &[DVec2]) -> f64 {
    (0..p.n_fluid).map(|i| p.mass[i] * v[i].x).sum()
}

/// The x-force the shifting's velocity correction puts into the fluid, the x-momentum it
/// changes over the step, sum m (v_after - v_before)_x / dt, N/m, from the momentum before
/// it (`momentum_x`) and the velocities after: v += (grad v) dr carries each particle's
/// velocity to where it is shifted, which conserves no momentum, and the drag's momentum
/// balance counts what it adds or takes (it is no force of the walls). In f64 the
/// difference of the two momenta keeps the correction's share to round-off of the
/// momentum, far below the shader's f32 sum. CPU twin of `shaders/shifting_force.wgsl`.
pub fn shifting_force(p: &Particles, before: f64, after: &[DVec2], dt: f64) -> f64 {
    (momentum_x(p, after) - before) / dt
}

/// div v at every fluid particle (zero at wall particles).
pub fn divergence(nb: &Neighbourhood, v: &[DVec2]) -> Vec<f64> {
    let p = nb.particles;
    let terms = nb.terms();
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            if p.is_fluid(i) {
                divergence_of(v[i], nb.velocity_gradients(i, v, terms))
            } else {
                0.0
            }
        })
        .collect()
}

/// The relaxed density-invariance source (Asai et al. 2012): `div` less
/// alpha (C_i - 1) / dt at every fluid particle, C_i its Shepard sum. Projected onto that
/// divergence, the neighbours of a particle compressed by C_i - 1 move apart: the source
/// asks for the share alpha of the error in one step, and the pairs' projection meets
/// about half of it. The divergence-free source alone leaves the density error
/// that first-order advection accumulates (ahead of a moving body, where the fluid is
/// pushed aside step after step) to the shifting. CPU twin of the divergence shader's
/// `DENSITY_RELAXATION` term.
pub fn density_relaxation(nb: &Neighbourhood, div: &mut [f64], alpha: f64, dt: f64) {
    less_relaxation(div, &relaxation_rate(nb, alpha, dt));
}

/// alpha (C_i - 1) / dt at every fluid particle: what [`density_relaxation`] takes off
/// the divergence. It depends on the positions alone, so a step's further projections
/// take the first one's.
pub fn relaxation_rate(nb: &Neighbourhood, alpha: f64, dt: f64) -> Vec<f64> {
    (0..nb.particles.n_fluid)
        .into_par_iter()
        .map(|i| alpha * (nb.shepard(i) - 1.0) / dt)
        .collect()
}

/// `div` less `rate` (one entry per fluid particle).
pub fn less_relaxation(div: &mut [f64], rate: &[f64]) {
    div[..rate.len()]
        .par_iter_mut()
        .zip(rate)
        .for_each(|(d, r)| *d -= r);
}

/// v* less the body force's part, dt F, at the fluid particles: the PPE's source under a
/// free surface. The walls' Neumann condition dp/dn = rho F . n (the ghosts' and wall
/// rows' hydrostatic terms) already holds the fluid against the body force; the ghosts of
/// dt F, reflected as velocities, would count the same wall flux a second time as a
/// divergence in the rows next to a wall normal to F (the still tank's pressure would then
/// grow faster than rho g with depth).
pub fn without_body_force(
    nb: &Neighbourhood,
    v_star: &[DVec2],
    force: DVec2,
    dt: f64,
) -> Vec<DVec2> {
    let n_fluid = nb.particles.n_fluid;
    v_star
        .par_iter()
        .enumerate()
        .map(|(i, &v)| if i < n_fluid { v - dt * force } else { v })
        .collect()
}

/// grad p at fluid particle i (Eq. 6), ghosts carrying their mother's pressure plus the
/// hydrostatic offset.
fn pressure_gradient(
    nb: &Neighbourhood,
    terms: KernelTerms,
    i: usize,
    pressure: &[f64],
    rho: f64,
    force: DVec2,
) -> DVec2 {
    let p = nb.particles;
    let real = nb
        .neighbours
        .of(i)
        .iter()
        .zip(terms.grad_w(i))
        .map(|(&j, &g)| {
            let j = j as usize;
            (g, p.volume(j), pressure[j])
        });
    let ghosts = nb.ghosts_of(i).iter().map(|g| {
        (
            operators::grad_w(nb.kernel, g.offset),
            nb.ghost_volume(g),
            pressure[g.mother as usize] + nb.ghost_pressure_offset(g, rho, force),
        )
    });
    gradient(pressure[i], real.chain(ghosts))
}

/// The kernel's moment matrix at fluid particle i, M_i = -sum_j V_j r_ij (x) grad_i W_ij
/// over real neighbours and ghosts: the identity inside the fluid, short of it along the
/// normal where the support is cut by the free surface. Its inverse renormalises the
/// gradient (Randles & Libersky 1996), so that the gradient of a linear field is exact
/// there too (the sum of Eq. 6 gives M^T grad f for a linear f, so this returns M^-T).
/// Returns None where M is near singular (a particle almost alone).
fn moment_inverse(nb: &Neighbourhood, terms: KernelTerms, i: usize) -> Option<DMat2> {
    let p = nb.particles;
    let outer = |r: DVec2, g: DVec2, v: f64| DMat2::from_cols(r * (g.x * v), r * (g.y * v));
    let real = nb
        .neighbours
        .of(i)
        .iter()
        .zip(terms.grad_w(i))
        .zip(nb.neighbours.rij_of(i))
        .map(|((&j, &g), &r)| outer(r, g, p.volume(j as usize)));
    let ghosts = nb.ghosts_of(i).iter().map(|g| {
        outer(
            g.offset,
            operators::grad_w(nb.kernel, g.offset),
            nb.ghost_volume(g),
        )
    });
    let m = -real.chain(ghosts).fold(DMat2::ZERO, |acc, x| acc + x);
    (m.determinant() > MOMENT_DETERMINANT).then(|| m.transpose().inverse())
}

/// Below this determinant of the moment matrix (1 inside the fluid) the gradient is left
/// as it is: a particle with hardly any neighbours.
pub const MOMENT_DETERMINANT: f64 = 0.1;

/// Projection: v = v* - dt grad p / rho at fluid particles (wall particles keep their
/// velocity).
///
/// With `renormalise` (a free surface) the gradient is renormalised by the kernel's
/// moment matrix: at the surface half the support is empty, and the plain gradient of the
/// hydrostatic pressure there is about half of rho g, which lets the surface fall.
pub fn projection(
    nb: &Neighbourhood,
    v_star: &[DVec2],
    pressure: &[f64],
    rho: f64,
    force: DVec2,
    dt: f64,
    renormalise: bool,
) -> Vec<DVec2> {
    let terms = nb.terms();
    let n_fluid = nb.particles.n_fluid;
    v_star
        .par_iter()
        .enumerate()
        .map(|(i, &v)| {
            if i < n_fluid {
                v - dt / rho * projection_gradient(nb, terms, i, pressure, rho, force, renormalise)
            } else {
                v
            }
        })
        .collect()
}

/// The pressure gradient the projection applies at fluid particle i: Eq. 6, renormalised
/// by the moment matrix where `renormalise` asks for it and the matrix is invertible.
fn projection_gradient(
    nb: &Neighbourhood,
    terms: KernelTerms,
    i: usize,
    pressure: &[f64],
    rho: f64,
    force: DVec2,
    renormalise: bool,
) -> DVec2 {
    let grad = pressure_gradient(nb, terms, i, pressure, rho, force);
    // The moment matrix is built only where it is applied: a scene without a free
    // surface pays nothing for it.
    match renormalise.then(|| moment_inverse(nb, terms, i)).flatten() {
        Some(m) => m * grad,
        None => grad,
    }
}

/// The renormalised pressure gradient at every fluid particle, as a free-surface
/// projection applies it: exact for a linear pressure, on a cut support too.
pub fn renormalised_gradient(
    nb: &Neighbourhood,
    pressure: &[f64],
    rho: f64,
    force: DVec2,
) -> Vec<DVec2> {
    let terms = nb.terms();
    (0..nb.particles.n_fluid)
        .into_par_iter()
        .map(|i| projection_gradient(nb, terms, i, pressure, rho, force, true))
        .collect()
}

/// Equation of state (WCSPH): the Tait pressure of every fluid particle from its density,
/// and for every wall particle the Shepard average over its fluid neighbours of their
/// pressure carried to it hydrostatically, p_j + rho0 F . (r_w - r_j), with the density
/// the equation gives that pressure. Returns (pressure, density) of every particle.
pub fn equation_of_state(
    p: &Particles,
    neighbours: &NeighbourLists,
    kernel: &Kernel,
    tait: Tait,
    force: DVec2,
) -> (Vec<f64>, Vec<f64>) {
    let fluid: Vec<f64> = (0..p.n_fluid)
        .into_par_iter()
        .map(|i| tait.pressure(p.density[i] / tait.rho0 - 1.0))
        .collect();
    let walls: Vec<(f64, f64)> = (p.n_fluid..p.len())
        .into_par_iter()
        .map(|w| {
            let row = neighbours.of(w);
            let fluid_end = row.partition_point(|&j| (j as usize) < p.n_fluid);
            let (sum, weight) = row[..fluid_end].iter().zip(neighbours.rij_of(w)).fold(
                (0.0, 0.0),
                |(sum, weight), (&j, &r)| {
                    let wk = kernel.w(r.length());
                    let pj = fluid[j as usize] + tait.rho0 * force.dot(r);
                    (sum + wk * pj, weight + wk)
                },
            );
            let pw = if weight > 0.0 { sum / weight } else { 0.0 };
            (pw, tait.rho0 * (1.0 + tait.excess(pw)))
        })
        .collect();
    let mut pressure = fluid;
    let mut density = p.density[..p.n_fluid].to_vec();
    for (pw, rho) in walls {
        pressure.push(pw);
        density.push(rho);
    }
    (pressure, density)
}

/// A ghost's pressure and density (WCSPH): its mother's, the pressure plus the hydrostatic
/// offset under a body force and the density the equation of state gives it.
#[inline]
fn ghost_state(nb: &Neighbourhood, g: &Ghost, tait: Tait, force: DVec2) -> (f64, f64) {
    let p = nb.particles;
    let j = g.mother as usize;
    if force == DVec2::ZERO {
        return (p.pressure[j], p.density[j]);
    }
    let pg = p.pressure[j] + nb.ghost_pressure_offset(g, tait.rho0, force);
    (pg, tait.rho0 * (1.0 + tait.excess(pg)))
}

/// The pressure force (WCSPH): v = v* - dt sum_j m_j (p_i / rho_i^2 + p_j / rho_j^2)
/// grad_i W_ij over real neighbours and ghosts, from the pressure and density of the
/// state (the equation of state's), at fluid particles; wall particles keep their velocity.
pub fn pressure_force(
    nb: &Neighbourhood,
    v_star: &[DVec2],
    tait: Tait,
    force: DVec2,
    dt: f64,
) -> Vec<DVec2> {
    let p = nb.particles;
    let terms = nb.terms();
    v_star
        .par_iter()
        .enumerate()
        .map(|(i, &v)| {
            if !p.is_fluid(i) {
                return v;
            }
            let own = p.pressure[i] / (p.density[i] * p.density[i]);
            let real = nb
                .neighbours
                .of(i)
                .iter()
                .zip(terms.grad_w(i))
                .map(|(&j, &g)| {
                    let j = j as usize;
                    (g, p.mass[j], p.pressure[j], p.density[j])
                });
            let ghosts = nb.ghosts_of(i).iter().map(|g| {
                let (pg, rho_g) = ghost_state(nb, g, tait, force);
                (
                    operators::grad_w(nb.kernel, g.offset),
                    p.mass[g.mother as usize] * g.share,
                    pg,
                    rho_g,
                )
            });
            let a = real
                .chain(ghosts)
                .fold(DVec2::ZERO, |acc, (g, m, pj, rho_j)| {
                    acc - g * (m * (own + pj / (rho_j * rho_j)))
                });
            v + dt * a
        })
        .collect()
}

/// Continuity with delta-SPH density diffusion (WCSPH; Antuono et al. 2010, Marrone et
/// al. 2011): rho += dt (-rho_i sum_j V_j (v_j - v_i) . grad_i W_ij + delta h c0 sum_j V_j
/// psi_ij . grad_i W_ij), psi_ij = 2 (rho_j - rho_i) r_ji / |r_ij|^2, from the velocity `v`
/// of the step's end. psi_ij . grad_i W_ij is the Laplacian's weight (rho_i - rho_j) times
/// the pair's, with the same softening; the hydrostatic part of rho_j - rho_i is left out
/// of it (see [`ContinuityParams::hydrostatic_excess`]). The increments' mean over the
/// fluid is then removed (see [`remove_mean_increment`]). Returns the density of every particle
/// (wall particles keep theirs).
pub fn continuity(
    nb: &Neighbourhood,
    v: &[DVec2],
    params: ContinuityParams,
    tait: Tait,
    force: DVec2,
    dt: f64,
) -> Vec<f64> {
    let p = nb.particles;
    let terms = nb.terms();
    let diffusion = params.delta * params.h * params.c0;
    let mut density: Vec<f64> = (0..p.len())
        .into_par_iter()
        .map(|i| {
            let rho_i = p.density[i];
            if !p.is_fluid(i) {
                return rho_i;
            }
            let div = divergence_of(v[i], nb.velocity_gradients(i, v, terms));
            let d_i = rho_i / tait.rho0 - 1.0;
            let excess = |rho: f64| rho / tait.rho0 - 1.0;
            let real = nb
                .neighbours
                .of(i)
                .iter()
                .zip(terms.laplacian_weight(i))
                .zip(nb.neighbours.rij_of(i))
                .map(|((&j, &w), &r)| {
                    let j = j as usize;
                    (w, p.volume(j), excess(p.density[j]), r)
                });
            let ghosts = nb.ghosts_of(i).iter().map(|g| {
                let (_, rho_g) = ghost_state(nb, g, tait, force);
                (
                    operators::laplacian_weight(nb.kernel, g.offset.length()),
                    nb.ghost_volume(g),
                    excess(rho_g),
                    g.offset,
                )
            });
            let lap = real.chain(ghosts).fold(0.0, |acc, (w, vj, d_j, r)| {
                let dd = d_i - d_j + params.hydrostatic_excess(force, r);
                acc + vj * w * dd
            });
            rho_i + dt * (-rho_i * div + diffusion * tait.rho0 * lap)
        })
        .collect();
    remove_mean_increment(&mut density, &p.density, p.n_fluid);
    density
}

/// The fluid's mean density stays what it was: the mean of the continuity's increments
/// over the fluid is taken out of each. The fluid fills its domain (walls and periodic
/// sides), so its volume, and with it its mean density, cannot change. The continuity's
/// discrete divergence, though, does not sum to zero over a strained particle
/// distribution: its mean follows the summation density's, which rises as the particles
/// are strained, and the Tait pressure would carry that drift as a background pressure of
/// many rho U^2, which the symmetric pressure force turns into dissipation. The sum runs
/// in index order, so the result does not depend on the thread count. GPU twin:
/// `shaders/density_mean.wgsl` and `shaders/density_reference.wgsl`.
pub fn remove_mean_increment(density: &mut [f64], before: &[f64], n_fluid: usize) {
    if n_fluid == 0 {
        return;
    }
    let mean = density[..n_fluid]
        .iter()
        .zip(before)
        .map(|(new, old)| new - old)
        .sum::<f64>()
        / n_fluid as f64;
    for rho in &mut density[..n_fluid] {
        *rho -= mean;
    }
}

/// The value `free_surface` gives a wall particle with fluid neighbours: the interior's,
/// so that its row keeps its Neumann condition.
pub const WET_WALL: f64 = 2.0;

/// The position divergence div r_i = -sum_j V_j r_ij . grad_i W_ij over real neighbours
/// and ghosts at every fluid particle (2 in the interior in 2D, about 1 on a flat surface,
/// less at a corner or on a lone particle), the free surface's indicator. A wall particle
/// gets [`WET_WALL`] where it has a fluid neighbour and 0 where it has none: a dry wall
/// particle is coupled to no fluid, and taking it as a surface particle (pressure 0) keeps
/// the pressure system definite.
pub fn free_surface(nb: &Neighbourhood) -> Vec<f64> {
    let p = nb.particles;
    let terms = nb.terms();
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            if !p.is_fluid(i) {
                let wet = nb
                    .neighbours
                    .of(i)
                    .first()
                    .is_some_and(|&j| p.is_fluid(j as usize));
                return if wet { WET_WALL } else { 0.0 };
            }
            let real = nb
                .neighbours
                .of(i)
                .iter()
                .zip(terms.grad_w(i))
                .zip(nb.neighbours.rij_of(i))
                .map(|((&j, &g), &r)| p.volume(j as usize) * r.dot(g));
            let ghosts = nb
                .ghosts_of(i)
                .iter()
                .map(|g| nb.ghost_volume(g) * g.offset.dot(operators::grad_w(nb.kernel, g.offset)));
            -real.chain(ghosts).fold(0.0, |acc, x| acc + x)
        })
        .collect()
}

/// The fluid particles at `position` (fluid first) outside the domain along its
/// non-periodic axes, in index order.
pub fn lost_particles(position: &[DVec2], domain: &Domain) -> Vec<usize> {
    position
        .iter()
        .enumerate()
        .filter(|(_, p)| {
            (0..2).any(|a| !domain.periodic[a] && !(domain.min[a]..=domain.max[a]).contains(&p[a]))
        })
        .map(|(i, _)| i)
        .collect()
}

/// The shifting stage's settings (the shader's uniform of the same name).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShiftParams {
    /// A.
    pub coefficient: f64,
    /// The free surface, where the scene has one: there the shift keeps only its part
    /// along the surface.
    pub free_surface: Option<crate::scene::FreeSurface>,
    /// The least distance from a wall tangent a shift leaves a particle at, m.
    pub wall_distance: f64,
    /// The particle spacing, m.
    pub spacing: f64,
    pub velocity_correction: bool,
    /// R of the tensile correction, 1 + R (W_ij / W(dx))^4; 0 for the plain sum.
    pub tensile_correction: f64,
}

impl ShiftParams {
    pub fn of(scene: &crate::scene::Scene) -> ShiftParams {
        ShiftParams {
            coefficient: scene.shifting,
            free_surface: scene.free_surface,
            wall_distance: scene.shifting_wall_distance,
            spacing: scene.dx,
            velocity_correction: scene.shifting_velocity_correction,
            tensile_correction: scene.shifting_tensile_correction,
        }
    }
}

/// Fickian particle shifting (Lind et al. 2012): dr = -A h |v|max dt grad C with
/// grad C = sum V_j grad W_ij over real neighbours and ghosts, each pair weighed by
/// 1 + R (W_ij / W(dx))^4 under a `tensile_correction` R (their Eq. 23): a kernel whose
/// gradient fades as a pair closes (the cubic spline over a long h) otherwise lets
/// particles pair off and sit on one another. The shift never leaves a
/// particle closer than `wall_distance` to the tangent of a wall particle it stands over
/// (in front of it, within a `spacing` along the tangent): the kernel's gradient vanishes as a particle meets its own mirror image, so near
/// a wall neither the pressure nor grad C would push it back out (particles were drawn
/// onto the Re = 1000 cavity's left wall under the lid that way). With
/// `velocity_correction` the velocity is carried to the shifted position to first order,
/// v += (grad v) dr. Returns dr per fluid particle.
pub fn shifting(
    nb: &Neighbourhood,
    v: &mut [DVec2],
    surface: &[f64],
    params: ShiftParams,
    max_speed: f64,
    dt: f64,
) -> Vec<DVec2> {
    let p = nb.particles;
    let ShiftParams {
        coefficient,
        free_surface,
        wall_distance,
        spacing,
        velocity_correction,
        tensile_correction,
    } = params;
    let scale = -coefficient * nb.kernel.h * max_speed * dt;
    let w_spacing = nb.kernel.w(spacing);
    let tensile = |r: DVec2| {
        if tensile_correction == 0.0 {
            1.0
        } else {
            1.0 + tensile_correction * (nb.kernel.w(r.length()) / w_spacing).powi(4)
        }
    };
    let terms = nb.terms();
    let shifted: Vec<(DVec2, DVec2)> = (0..p.n_fluid)
        .into_par_iter()
        .map(|i| {
            let real = nb
                .neighbours
                .of(i)
                .iter()
                .zip(terms.grad_w(i))
                .zip(nb.neighbours.rij_of(i))
                .map(|((&j, &g), &r)| g * (p.volume(j as usize) * tensile(r)));
            let ghosts = nb.ghosts_of(i).iter().map(|g| {
                operators::grad_w(nb.kernel, g.offset) * (nb.ghost_volume(g) * tensile(g.offset))
            });
            let grad_c: DVec2 = real.chain(ghosts).sum();
            let mut dr = grad_c * scale;
            // At the surface grad C points into the fluid, and a Fickian shift along it
            // would carry particles off the surface: only its part along the surface is
            // kept there (Lind et al. 2012), fading in across the band.
            let weight = free_surface.map_or(0.0, |f| f.weight(surface[i]));
            let length = grad_c.length();
            if weight > 0.0 && length > 0.0 {
                let n = grad_c / length;
                dr -= weight * dr.dot(n) * n;
            }
            // The wall particles i stands over (in front of the tangent, its foot within a
            // spacing), faces before corners and nearest first, as the wall-crossing guard
            // judges: that one's tangent, then, in a corner, the first facing another way
            // (over 60 degrees apart). Round a convex wall the nearest tangent is the one
            // that matters; the others cut in towards i.
            // (r, n) of the first wall particle i stands over, among those `facing` admits.
            let first_over = |facing: &dyn Fn(DVec2) -> bool| {
                nb.wall_neighbours(i)
                    .filter_map(|(j, r)| {
                        let n = p.wall_normal[j - p.n_fluid];
                        let along = r.dot(n);
                        (along > 0.0 && (r - along * n).length() < spacing && facing(n))
                            .then_some((p.wall_corner[j - p.n_fluid], r.length_squared(), j, r, n))
                    })
                    .min_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2)))
                    .map(|(_, _, _, r, n)| (r, n))
            };
            if let Some((r, n)) = first_over(&|_| true) {
                dr += (wall_distance - (r + dr).dot(n)).max(0.0) * n;
                if let Some((r2, n2)) = first_over(&|m: DVec2| m.dot(n) < 0.5) {
                    dr += (wall_distance - (r2 + dr).dot(n2)).max(0.0) * n2;
                }
            }
            if !velocity_correction {
                return (dr, v[i]);
            }
            // The velocity gradient of a cut support is not the flow's: at the surface it
            // is carried to the shifted position only as far as the particle is inside.
            let grad_v = vector_gradient(v[i], nb.velocity_gradients(i, v, terms));
            (dr, v[i] + (1.0 - weight) * (grad_v * dr))
        })
        .collect();
    v[..p.n_fluid]
        .par_iter_mut()
        .zip(&shifted)
        .for_each(|(vi, s)| *vi = s.1);
    shifted.par_iter().map(|s| s.0).collect()
}

/// Advection r += dt v + dr with the wall-crossing guard: a fluid particle that ends up
/// behind the tangent of its nearest wall particle (a face's rather than a corner's, whose
/// bisector tangent would let a particle slip past a corner) is reflected back in front of
/// it, its normal velocity relative to the wall reversed, and counted; if the reflection
/// lands behind another wall, the particle stays where it was. Returns the crossings.
pub fn advection(
    nb: &Neighbourhood,
    v: &mut [DVec2],
    shift: &[DVec2],
    dt: f64,
) -> (Vec<DVec2>, Vec<usize>) {
    let p = nb.particles;
    // The wall particle among i's neighbours that `r` is judged against, and r - r_w.
    let nearest = |i: usize, r: DVec2| {
        nb.wall_neighbours(i)
            .map(|(w, _)| (w, nb.domain.min_image(r - p.position[w])))
            .min_by(|a, b| {
                let corner = |w: usize| p.wall_corner[w - p.n_fluid];
                corner(a.0)
                    .cmp(&corner(b.0))
                    .then(a.1.length_squared().total_cmp(&b.1.length_squared()))
                    .then(a.0.cmp(&b.0))
            })
    };
    let behind = |w: usize, d: DVec2| d.dot(p.wall_normal[w - p.n_fluid]);
    let mut position = p.position.clone();
    let crossings = position[..p.n_fluid]
        .par_iter_mut()
        .zip(&mut v[..p.n_fluid])
        .enumerate()
        .filter_map(|(i, (r_out, v_out))| {
            let mut r = p.position[i] + dt * *v_out + shift.get(i).copied().unwrap_or(DVec2::ZERO);
            let mut vi = *v_out;
            let mut crossed = false;
            if let Some((w, d)) = nearest(i, r) {
                let s = behind(w, d);
                if s < 0.0 {
                    let n = p.wall_normal[w - p.n_fluid];
                    r -= 2.0 * s * n;
                    let rel = vi - p.velocity[w];
                    vi -= 2.0 * rel.dot(n).min(0.0) * n;
                    crossed = true;
                    if nearest(i, r).is_some_and(|(w, d)| behind(w, d) < 0.0) {
                        r = p.position[i];
                    }
                }
            }
            *r_out = nb.domain.wrap(r);
            *v_out = vi;
            crossed.then_some(i)
        })
        .collect();
    (position, crossings)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cpu::CpuSolver;
    use crate::scene::Scene;

    /// The cavity after a few steps, under a body force: particles off the lattice, ghosts
    /// of every kind, a hydrostatic ghost pressure.
    fn seeded() -> CpuSolver {
        let overrides = [
            "resolution.particles=25".to_string(),
            "fluid.body_force=[1e-6, -2e-6]".to_string(),
        ];
        let scene = Scene::open(std::path::Path::new("cavity-re100"), &overrides).unwrap();
        let mut solver = CpuSolver::new(scene);
        for _ in 0..5 {
            solver.step().unwrap();
        }
        solver
    }

    fn bits(v: DVec2) -> [u64; 2] {
        [v.x.to_bits(), v.y.to_bits()]
    }

    #[test]
    fn sums_over_kernel_terms_equal_the_operators_to_the_bit() {
        let solver = seeded();
        let (nl, gl) = solver.neighbourhood().unwrap();
        let nb = Neighbourhood::of(&solver, &nl, &gl);
        let (p, k, terms) = (nb.particles, nb.kernel, nb.terms());
        let (v, pressure) = (&p.velocity, &p.pressure);
        // The operators' own samples: r_ij, from which they evaluate the kernel.
        let samples = |i: usize| {
            nb.real(i)
                .map(move |(j, r, vol)| (r, vol, nb.neighbour_velocity(i, j, v)))
                .chain(
                    nb.ghosts_of(i)
                        .iter()
                        .map(move |g| (g.offset, nb.ghost_volume(g), nb.ghost_velocity(g, v))),
                )
        };
        let mut ghosts = 0;
        for i in 0..p.n_fluid {
            ghosts += nb.ghosts_of(i).len();
            let lap = vector_laplacian(v[i], nb.velocity_laplacian_weights(i, v, terms));
            assert_eq!(
                bits(lap),
                bits(operators::vector_laplacian(k, v[i], samples(i)))
            );
            let div = divergence_of(v[i], nb.velocity_gradients(i, v, terms));
            assert_eq!(
                div.to_bits(),
                operators::divergence(k, v[i], samples(i)).to_bits()
            );
            let grad_v = vector_gradient(v[i], nb.velocity_gradients(i, v, terms));
            let want = operators::vector_gradient(k, v[i], samples(i));
            assert_eq!(bits(grad_v.x_axis), bits(want.x_axis));
            assert_eq!(bits(grad_v.y_axis), bits(want.y_axis));
            let ghost_pressure = |g: &Ghost| {
                pressure[g.mother as usize] + nb.ghost_pressure_offset(g, 1000.0, solver.force)
            };
            let real = nb.real(i).map(|(j, r, vol)| (r, vol, pressure[j]));
            let mirrored = nb
                .ghosts_of(i)
                .iter()
                .map(|g| (g.offset, nb.ghost_volume(g), ghost_pressure(g)));
            let want = operators::gradient(k, pressure[i], real.chain(mirrored));
            let real = nb
                .neighbours
                .of(i)
                .iter()
                .zip(terms.grad_w(i))
                .map(|(&j, &g)| (g, p.volume(j as usize), pressure[j as usize]));
            let mirrored = nb.ghosts_of(i).iter().map(|g| {
                (
                    operators::grad_w(k, g.offset),
                    nb.ghost_volume(g),
                    ghost_pressure(g),
                )
            });
            assert_eq!(
                bits(gradient(pressure[i], real.chain(mirrored))),
                bits(want)
            );
        }
        assert!(ghosts > 0, "the seeded state has ghosts");
    }
}
