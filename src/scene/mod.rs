//! What the user describes: the case file, checked and resolved into a [`Scene`].
//!
//! Loading goes: bytes -> UTF-8 text -> [`case::CaseFile`] (types, words and unknown keys
//! refused in the words of the [`keys`] registry) -> `--set` overrides ->
//! [`Scene::from_case`] (ranges and meaning checked). Every refusal names the file, the
//! line and the dotted key.

pub mod case;
pub mod error;
pub mod geometry;
pub mod keys;
pub mod motion;
mod parse;
pub mod shipped;

use crate::sph::boundary::WallCondition;
use crate::sph::domain::Domain;
use crate::sph::drive::FlowDrive;
use crate::sph::exact::ExactSolution;
use crate::sph::fringe::Fringe;
use crate::sph::kernel::Kernel;
use case::{CaseFile, ReferenceData, RegionShape, ShapeKind, SideCondition, WallTreatment};
pub use error::CaseError;
use geometry::{FluidRegion, Shape, Wall};
use glam::DVec2;
pub use parse::canonical_key;
use std::path::Path;
use std::sync::Arc;

/// The most projections a step may make (`solver.projections`).
pub const MAX_PROJECTIONS: u32 = 8;

/// The most particles a scene's starting lattice may hold: beyond it the memory for one
/// step alone runs to tens of gigabytes.
pub const MAX_PARTICLES: f64 = 5e7;

/// The free surface of a scene whose fluid fills part of its domain (DESIGN.md §8.5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FreeSurface {
    /// A fluid particle whose position divergence is below this is a surface particle.
    pub threshold: f64,
    /// How many times a step's pressure solve is repeated with the gradient of its own
    /// answer in the first-moment correction (`solver.surface_corrections`).
    pub corrections: u32,
}

impl FreeSurface {
    /// The width of the transition band above the threshold, in div r: the shifting's
    /// normal part fades out across it.
    pub const BAND: f64 = 0.3;

    /// How much of a surface particle's character a particle of position divergence
    /// `div_r` has: 1 at and below the threshold, 0 beyond the band, linear in between.
    pub fn weight(&self, div_r: f64) -> f64 {
        ((self.threshold + Self::BAND - div_r) / Self::BAND).clamp(0.0, 1.0)
    }

    pub fn is_surface(&self, div_r: f64) -> bool {
        div_r < self.threshold
    }
}

/// sqrt(2 g / a): Martin & Moyce's time for the dam break's front is T = t sqrt(2 g / a),
/// for gravity `g` and column width `a`.
pub fn dam_break_time_scale(g: f64, a: f64) -> f64 {
    (2.0 * g / a).sqrt()
}

/// The times, in T, at which a dam break keeps a snapshot of its particles.
pub const DAM_BREAK_SNAPSHOTS: [f64; 3] = [1.0, 2.0, 3.0];

/// Published data a run is compared with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reference {
    /// Ghia, Ghia & Shin (1982) at this Reynolds number (100 or 1000).
    Ghia1982 { reynolds: u32 },
    /// Flow past the scene's one circle: wake length and drag coefficient at Re_D.
    Cylinder { center: DVec2, diameter: f64 },
    /// An exact solution, compared at `Scene::sample_times` and at the end.
    Exact(ExactSolution),
    /// The collapse of a water column of `width` and `height` standing on the domain's
    /// floor against its left side: the front and the residual height against Martin &
    /// Moyce (1952), snapshots at `Scene::sample_times`.
    DamBreak { width: f64, height: f64 },
}

#[derive(Clone, Debug, PartialEq)]
pub struct TimeSpec {
    pub end: f64,
    pub steady_tolerance: Option<f64>,
    pub steady_window: f64,
    /// In diameters per window (cylinder runs).
    pub steady_wake_tolerance: f64,
    pub cfl: f64,
    pub dt_max: f64,
    pub fixed_dt: Option<f64>,
}

/// A checked scene in SI units, ready for a plan and a backend.
#[derive(Clone, Debug)]
pub struct Scene {
    pub name: String,
    pub description: String,
    pub density: f64,
    /// Dynamic viscosity mu, Pa s.
    pub viscosity: f64,
    pub body_force: DVec2,
    /// The flow drive: target mean velocity along x and response time, where the case has
    /// `[drive]`; the body force's x component is then the controller's starting value.
    pub drive: Option<FlowDrive>,
    /// The fringe region that restores the drive's stream, where the case has
    /// `[drive.fringe]`.
    pub fringe: Option<Fringe>,
    pub domain: Domain,
    /// The domain's sides and the extra walls, as shapes with their conditions.
    pub walls: Vec<Wall>,
    /// Where the fluid starts; empty where it fills the domain.
    pub fluid_regions: Vec<FluidRegion>,
    /// The walls that move through the fluid, with their laws (empty: every wall stands
    /// still or slides along itself).
    pub motions: Vec<motion::Motion>,
    pub dx: f64,
    pub kernel: Kernel,
    pub scheme: case::Scheme,
    /// delta of the delta-SPH density diffusion (WCSPH).
    pub density_diffusion: f64,
    /// The speed of sound c0 of the Tait equation of state (WCSPH), m/s.
    pub sound_speed: f64,
    /// The pressure the Tait equation adds to its own (WCSPH), Pa.
    pub background_pressure: f64,
    pub wall_treatment: WallTreatment,
    pub shifting: f64,
    /// The least distance from a wall tangent a shift leaves a particle at, m.
    pub shifting_wall_distance: f64,
    pub shifting_velocity_correction: bool,
    /// R of the shift's tensile correction, 1 + R (W_ij / W(dx))^4; 0 where grad C is the
    /// plain sum.
    pub shifting_tensile_correction: f64,
    /// ISPH: the share of each fluid particle's density error (its Shepard sum less one)
    /// the pressure solve takes out per step; 0 where the source is div v* alone.
    pub density_relaxation: f64,
    pub time: TimeSpec,
    pub tolerance: f64,
    pub max_iterations: u32,
    /// The projections a step makes (`solver.projections`).
    pub projections: u32,
    pub preconditioner: case::Preconditioner,
    /// The blow-up guard's speed, m/s: `solver.blow_up_factor` times the reference speed.
    pub blow_up_speed: f64,
    /// The free surface, where fluid regions leave part of the domain empty.
    pub free_surface: Option<FreeSurface>,
    /// Fluid particles that may leave the domain before the run stops.
    pub max_lost_particles: u32,
    pub output_interval: f64,
    /// Simulated time between checkpoints (`tangent run --resume`), s.
    pub checkpoint_interval: f64,
    pub vtk: bool,
    pub vtk_format: case::VtkFormat,
    pub length_scale: f64,
    pub speed_scale: f64,
    pub reference: Option<Reference>,
    /// Times at which the run compares itself with an exact solution, ascending, the end
    /// time last.
    pub sample_times: Vec<f64>,
    /// The case as resolved (overrides applied), echoed into summary.json.
    pub case: CaseFile,
    /// Shared: a scene is cloned wherever a solver is built from it (also for every
    /// body-force sample), and the particles it placed need not be copied with it.
    placement: Arc<Placement>,
}

/// [`Scene::fluid_positions`] and [`Scene::wall_particles`], placed once when the scene
/// is built: the particles, the wall-motion map and every body's force map read the same
/// set, and no field that shapes it changes after.
#[derive(Clone, Debug)]
struct Placement {
    fluid: Vec<DVec2>,
    walls: geometry::WallParticles,
}

impl Placement {
    fn of(
        domain: &Domain,
        walls: &[Wall],
        fluid_regions: &[FluidRegion],
        dx: f64,
        kernel: &Kernel,
        free_surface: bool,
    ) -> Placement {
        let fluid = geometry::fluid_particles_in(
            domain,
            walls,
            fluid_regions,
            dx,
            circle_rings(kernel, dx),
        );
        let mut walls = geometry::wall_particles(walls, dx, domain);
        if !free_surface {
            let reached =
                geometry::walls_reached(&fluid, &walls.position, kernel.support(), domain);
            if !reached.iter().all(|r| *r) {
                walls = walls.retain(&reached);
            }
        }
        Placement { fluid, walls }
    }
}

/// Rings of fluid particles laid around each circle: enough to fill the kernel support.
fn circle_rings(kernel: &Kernel, dx: f64) -> usize {
    (kernel.support() / dx - 1e-9).ceil() as usize
}

impl Scene {
    /// The repulsive wall force of the rival treatments that have one: Lennard-Jones with
    /// r0 = dx and K = U^2 (seed Eq. 16: K the largest speed squared), Monaghan's with
    /// c = 10 U and the spacing as the wall particles' (Eqs. 17-19).
    pub fn wall_force(&self) -> Option<crate::sph::wall_force::WallForce> {
        use crate::sph::wall_force::{SOUND_SPEED_OVER_U, WallForce};
        match self.wall_treatment {
            WallTreatment::LennardJones => Some(WallForce::LennardJones {
                r0: self.dx,
                k: self.speed_scale * self.speed_scale,
            }),
            WallTreatment::Monaghan => Some(WallForce::Monaghan {
                h: self.kernel.h,
                spacing: self.dx,
                sound_speed: SOUND_SPEED_OVER_U * self.speed_scale,
            }),
            _ => None,
        }
    }

    /// WCSPH's equation of state: the fluid's density, the scene's speed of sound and its
    /// background pressure.
    pub fn tait(&self) -> crate::sph::wcsph::Tait {
        crate::sph::wcsph::Tait {
            rho0: self.density,
            c0: self.sound_speed,
            background: self.background_pressure,
        }
    }

    /// WCSPH's continuity settings: the delta-SPH coefficient, h and the speed of sound.
    pub fn continuity(&self) -> crate::sph::wcsph::ContinuityParams {
        crate::sph::wcsph::ContinuityParams {
            delta: self.density_diffusion,
            h: self.kernel.h,
            c0: self.sound_speed,
        }
    }

    /// Kinematic viscosity nu = mu / rho.
    pub fn nu(&self) -> f64 {
        self.viscosity / self.density
    }

    /// The dt of the next step at time `time` with fastest particle `max_speed`: the fixed
    /// dt or the adaptive rule, shortened to land on the end time.
    pub fn next_dt(&self, time: f64, max_speed: f64) -> f64 {
        let t = &self.time;
        let dt = match t.fixed_dt {
            Some(dt) => dt,
            None => {
                // A weakly compressible fluid's signals travel at the speed of sound
                // on top of the flow.
                let signal = match self.scheme {
                    case::Scheme::Isph => max_speed,
                    case::Scheme::Wcsph => self.sound_speed + max_speed,
                };
                let dt = crate::sph::timestep::time_step(
                    t.cfl,
                    self.kernel.h,
                    signal,
                    self.nu(),
                    self.body_force.length(),
                    t.dt_max,
                )
                .0;
                self.fringe.map_or(dt, |f| dt.min(f.dt_limit()))
            }
        };
        // Land on the next sample time (the end time is the last one).
        let target = self
            .sample_times
            .iter()
            .copied()
            .find(|s| *s > time * (1.0 + 1e-12))
            .unwrap_or(t.end);
        let left = target - time;
        if left > 0.0 && left < dt * (1.0 + 1e-9) {
            left
        } else if left > dt && left < 1.5 * dt {
            // Two near-equal steps rather than a sliver.
            0.5 * left
        } else {
            dt
        }
    }

    /// Rings of fluid particles laid around each circle: enough to fill the kernel support.
    pub fn circle_rings(&self) -> usize {
        circle_rings(&self.kernel, self.dx)
    }

    /// The fluid particles as the scene places them at t = 0 (before any perturbation).
    pub fn fluid_positions(&self) -> &[DVec2] {
        &self.placement.fluid
    }

    /// The scene's wall particles: every wall's ([`geometry::wall_particles`]), less, where
    /// there is no free surface, those no chain of neighbours joins to the fluid at t = 0
    /// ([`geometry::walls_reached`]), such as the domain's sides round a container polygon
    /// that keeps clear of them. Without a free surface the fluid fills what its walls
    /// enclose and never reaches them; kept, they would make a pressure system of their
    /// own, singular by its own constants, which the solve's one mean removal (over every
    /// unknown) would leave inconsistent.
    pub fn wall_particles(&self) -> &geometry::WallParticles {
        &self.placement.walls
    }

    /// Re = U L / nu with the scene's scales.
    pub fn reynolds(&self) -> f64 {
        self.speed_scale * self.length_scale / self.nu()
    }

    /// Loads a case file, applies `--set KEY=VALUE` overrides and checks it.
    pub fn load(path: &Path, overrides: &[String]) -> Result<Scene, CaseError> {
        let file = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|e| CaseError {
            file: file.clone(),
            line: None,
            key: String::new(),
            message: format!("cannot read the case file: {e}"),
        })?;
        Self::from_bytes(&file, &bytes, overrides)
    }

    /// As [`Scene::load`], from the bytes of a case file; `file` names it in errors.
    pub fn from_bytes(file: &str, bytes: &[u8], overrides: &[String]) -> Result<Scene, CaseError> {
        Self::from_source(file, parse::text_of(file, bytes)?, overrides)
    }

    /// As [`Scene::load`], from the text of a case file; `file` names it in errors.
    pub fn from_source(file: &str, source: &str, overrides: &[String]) -> Result<Scene, CaseError> {
        let case = parse::case_from_source(file, source)?;
        if overrides.is_empty() {
            return Scene::from_case(file, source, case);
        }
        let case = parse::case_with_overrides(file, source, overrides)?;
        Scene::from_case(file, source, case).map_err(|e| parse::blame_override(e, overrides))
    }

    /// Checks ranges and meaning; `source` is only used to find lines for messages.
    pub fn from_case(file: &str, source: &str, case: CaseFile) -> Result<Scene, CaseError> {
        let err = |key: &str, message: String| CaseError {
            file: file.to_string(),
            line: Some(error::line_or_end(source, key)),
            key: key.to_string(),
            message,
        };
        let positive = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(err(key, format!("expected a positive number, found {v}")))
            }
        };
        let finite2 = |key: &str, v: [f64; 2]| {
            if v.iter().all(|x| x.is_finite()) {
                Ok(DVec2::from(v))
            } else {
                Err(err(
                    key,
                    format!("expected two finite numbers, found {v:?}"),
                ))
            }
        };
        let density = positive("fluid.density", case.fluid.density)?;
        let viscosity = case.fluid.viscosity;
        if !(viscosity.is_finite() && viscosity >= 0.0) {
            return Err(err(
                "fluid.viscosity",
                format!("expected a non-negative dynamic viscosity in Pa s, found {viscosity}"),
            ));
        }
        let body_force = finite2("fluid.body_force", case.fluid.body_force)?;
        let min = finite2("domain.min", case.domain.min)?;
        let max = finite2("domain.max", case.domain.max)?;
        if !(max.x > min.x && max.y > min.y) {
            return Err(err(
                "domain.max",
                format!("expected max > min on both axes, found min {min} and max {max}"),
            ));
        }
        if !(max - min).is_finite() {
            return Err(err(
                "domain.max",
                format!("expected a domain of finite size, found min {min} and max {max}"),
            ));
        }
        let s = &case.domain.sides;
        let sides = [
            ("bottom", &s.bottom),
            ("right", &s.right),
            ("top", &s.top),
            ("left", &s.left),
        ];
        let periodic_x = s.left.condition == SideCondition::Periodic;
        let periodic_y = s.bottom.condition == SideCondition::Periodic;
        for (a, b, axis) in [("left", "right", "x"), ("bottom", "top", "y")] {
            let ca = sides.iter().find(|s| s.0 == a).unwrap().1.condition;
            let cb = sides.iter().find(|s| s.0 == b).unwrap().1.condition;
            if (ca == SideCondition::Periodic) != (cb == SideCondition::Periodic) {
                return Err(err(
                    &format!("domain.sides.{b}.condition"),
                    format!(
                        "a periodic {axis} axis needs both {a} and {b} periodic, found {a} {ca:?} and {b} {cb:?}; the fluid would not be enclosed"
                    ),
                ));
            }
        }
        let domain = Domain {
            min,
            max,
            periodic: [periodic_x, periodic_y],
        };
        let size = max - min;
        let shorter = size.x.min(size.y);

        let dx = match (case.resolution.particles, case.resolution.spacing) {
            (Some(_), Some(_)) => {
                return Err(err(
                    "resolution",
                    "expected either `particles` or `spacing`, not both".into(),
                ));
            }
            (None, None) => {
                return Err(err(
                    "resolution",
                    "expected `particles` (across the shorter side, wall rows included) or `spacing` (m)".into(),
                ));
            }
            (Some(n), None) => {
                if n < 2 {
                    return Err(err(
                        "resolution.particles",
                        format!("expected at least 2, found {n}"),
                    ));
                }
                shorter / (n - 1) as f64
            }
            (None, Some(dx)) => positive("resolution.spacing", dx)?,
        };
        let lattice = (size / dx).floor() + DVec2::ONE;
        let count = lattice.x * lattice.y;
        if !count.is_finite() || count > MAX_PARTICLES {
            let key = if case.resolution.particles.is_some() {
                "resolution.particles"
            } else {
                "resolution.spacing"
            };
            return Err(err(
                key,
                format!(
                    "gives a {:.0} x {:.0} lattice, more than the {} million particles a scene may hold",
                    lattice.x,
                    lattice.y,
                    MAX_PARTICLES / 1e6
                ),
            ));
        }
        let perturbation = case.resolution.perturbation;
        if !(perturbation.is_finite() && (0.0..=0.3).contains(&perturbation)) {
            return Err(err(
                "resolution.perturbation",
                format!(
                    "expected a fraction of the spacing in [0, 0.3] (more would put particles on the walls), found {perturbation}"
                ),
            ));
        }
        for axis in 0..2 {
            if domain.periodic[axis] {
                let cells = size[axis] / dx;
                if (cells - cells.round()).abs() > 1e-6 * cells {
                    return Err(err(
                        "resolution",
                        format!(
                            "the periodic {} axis is {} m long, which is not a whole number of spacings {dx} m ({cells:.4}); choose `spacing` so that it is",
                            ["x", "y"][axis],
                            size[axis]
                        ),
                    ));
                }
            }
        }

        let h_over_dx = positive("sph.h_over_dx", case.sph.h_over_dx)?;
        if !(0.5..=3.0).contains(&h_over_dx) {
            return Err(err(
                "sph.h_over_dx",
                format!("expected a value in [0.5, 3], found {h_over_dx}"),
            ));
        }
        let softening = case.sph.laplacian_softening;
        if !(softening.is_finite() && (0.0..=0.5).contains(&softening)) || softening == 0.0 {
            return Err(err(
                "sph.laplacian_softening",
                format!("expected eta / h in (0, 0.5], found {softening}"),
            ));
        }
        let kernel = Kernel::new(case.sph.kernel, h_over_dx * dx).with_softening(softening);
        if !(case.sph.shifting.is_finite() && case.sph.shifting >= 0.0) {
            return Err(err(
                "sph.shifting",
                format!(
                    "expected a non-negative shifting coefficient (0 turns it off), found {}",
                    case.sph.shifting
                ),
            ));
        }
        let tensile = case.sph.shifting_tensile_correction;
        if !(tensile.is_finite() && (0.0..=1.0).contains(&tensile)) {
            return Err(err(
                "sph.shifting_tensile_correction",
                format!(
                    "expected R in [0, 1] (Lind et al. 2012 use 0.2; 0 turns the correction off), found {tensile}"
                ),
            ));
        }
        let delta = case.sph.density_diffusion;
        if !(delta.is_finite() && (0.0..=1.0).contains(&delta)) {
            return Err(err(
                "sph.density_diffusion",
                format!("expected delta in [0, 1] (0 turns the diffusion off), found {delta}"),
            ));
        }
        let sound_speed_factor = case.sph.sound_speed_factor;
        if !(sound_speed_factor.is_finite() && sound_speed_factor > 0.0) {
            return Err(err(
                "sph.sound_speed_factor",
                format!(
                    "expected c0 / scales.speed > 0 (10 keeps the density within about 1%), found {sound_speed_factor}"
                ),
            ));
        }
        let background_pressure = case.sph.background_pressure;
        if !(background_pressure.is_finite() && background_pressure >= 0.0) {
            return Err(err(
                "sph.background_pressure",
                format!("expected a pressure >= 0 Pa, found {background_pressure}"),
            ));
        }
        let wall_distance = case.sph.shifting_wall_distance;
        if !(wall_distance.is_finite() && (0.0..=1.0).contains(&wall_distance)) {
            return Err(err(
                "sph.shifting_wall_distance",
                format!(
                    "expected a distance in particle spacings in [0, 1] (0 lets shifts take particles onto the walls), found {wall_distance}"
                ),
            ));
        }
        let needed = 2.0 * kernel.support() + 2.0 * dx;
        if shorter < needed {
            return Err(err(
                "resolution",
                format!(
                    "too coarse for the kernel support: the shorter side ({shorter} m) holds {:.1} spacings, and a {} kernel with h/dx = {h_over_dx} needs at least {:.1}",
                    shorter / dx,
                    case.sph.kernel.name(),
                    needed / dx
                ),
            ));
        }
        for axis in 0..2 {
            if domain.periodic[axis] && size[axis] < 3.0 * kernel.support() {
                return Err(err(
                    "domain",
                    format!(
                        "a periodic axis must be at least three kernel supports long ({} m), found {} m",
                        3.0 * kernel.support(),
                        size[axis]
                    ),
                ));
            }
        }

        // The sides become walls with the fluid on their left (counter-clockwise box).
        let corners = [min, DVec2::new(max.x, min.y), max, DVec2::new(min.x, max.y)];
        let mut walls = Vec::new();
        for (k, (name, side)) in sides.iter().enumerate() {
            let Some(condition) = side.condition.wall() else {
                continue;
            };
            let key = format!("domain.sides.{name}.velocity");
            let velocity = finite2(&key, side.velocity)?;
            let (from, to) = (corners[k], corners[(k + 1) % 4]);
            let along = (to - from).normalize();
            if velocity.dot(along.perp()).abs() > 1e-12 * velocity.length().max(1e-300) {
                return Err(err(
                    &key,
                    format!(
                        "expected a velocity along the side (a side cannot move through the fluid), found {velocity}"
                    ),
                ));
            }
            let axis_periodic = domain.periodic[if k % 2 == 0 { 0 } else { 1 }];
            walls.push(Wall {
                shape: Shape::Segment {
                    from,
                    to,
                    closed_end: !axis_periodic,
                },
                condition,
                velocity,
                label: format!("domain.sides.{name}"),
            });
        }
        for (k, w) in case.walls.iter().enumerate() {
            let key = |field: &str| format!("walls[{k}].{field}");
            let need = |field: &str| {
                err(
                    &key(field),
                    format!("required for shape = \"{}\"", shape_name(w.shape)),
                )
            };
            let unused = |field: &str, present: bool| {
                if present {
                    Err(err(
                        &key(field),
                        format!("not a key of shape = \"{}\"", shape_name(w.shape)),
                    ))
                } else {
                    Ok(())
                }
            };
            let velocity = finite2(&key("velocity"), w.velocity)?;
            let shape = match w.shape {
                ShapeKind::Segment => {
                    unused("points", w.points.is_some())?;
                    unused("center", w.center.is_some())?;
                    unused("radius", w.radius.is_some())?;
                    unused("solid", w.solid.is_some())?;
                    let from = finite2(&key("from"), w.from.ok_or_else(|| need("from"))?)?;
                    let to = finite2(&key("to"), w.to.ok_or_else(|| need("to"))?)?;
                    if (to - from).length() < dx {
                        return Err(err(
                            &key("to"),
                            format!("expected a segment at least one spacing ({dx} m) long"),
                        ));
                    }
                    Shape::Segment {
                        from,
                        to,
                        closed_end: true,
                    }
                }
                ShapeKind::Polygon => {
                    unused("from", w.from.is_some())?;
                    unused("to", w.to.is_some())?;
                    unused("center", w.center.is_some())?;
                    unused("radius", w.radius.is_some())?;
                    let raw = w.points.as_ref().ok_or_else(|| need("points"))?;
                    if raw.len() < 3 {
                        return Err(err(
                            &key("points"),
                            format!("expected at least 3 points, found {}", raw.len()),
                        ));
                    }
                    let points = raw
                        .iter()
                        .map(|p| finite2(&key("points"), *p))
                        .collect::<Result<Vec<_>, _>>()?;
                    Shape::Polygon {
                        points,
                        solid: w.solid.unwrap_or(true),
                    }
                }
                ShapeKind::Circle => {
                    unused("from", w.from.is_some())?;
                    unused("to", w.to.is_some())?;
                    unused("points", w.points.is_some())?;
                    unused("solid", w.solid.is_some())?;
                    let center = finite2(&key("center"), w.center.ok_or_else(|| need("center"))?)?;
                    let radius = positive(&key("radius"), w.radius.ok_or_else(|| need("radius"))?)?;
                    if std::f64::consts::TAU * radius < 8.0 * dx {
                        return Err(err(
                            &key("radius"),
                            format!(
                                "too small for the resolution: a circle needs a circumference of at least 8 spacings ({} m)",
                                8.0 * dx
                            ),
                        ));
                    }
                    if w.condition == WallCondition::NoSlip && velocity != DVec2::ZERO {
                        return Err(err(
                            &key("velocity"),
                            "a circle does not move in this version: expected [0, 0]".into(),
                        ));
                    }
                    Shape::Circle { center, radius }
                }
            };
            let inside = |p: DVec2| {
                let tol = 1e-9 * shorter;
                p.x >= min.x - tol && p.x <= max.x + tol && p.y >= min.y - tol && p.y <= max.y + tol
            };
            let fits = match &shape {
                Shape::Segment { from, to, .. } => inside(*from) && inside(*to),
                Shape::Polygon { points, .. } => points.iter().all(|p| inside(*p)),
                Shape::Circle { center, radius } => {
                    inside(*center - DVec2::splat(*radius))
                        && inside(*center + DVec2::splat(*radius))
                }
            };
            if !fits {
                return Err(err(
                    &key("shape"),
                    format!("the wall leaves the domain [{min}, {max}]"),
                ));
            }
            walls.push(Wall {
                shape,
                condition: w.condition,
                velocity,
                label: format!("walls[{k}]"),
            });
        }

        let fluid_regions = fluid_regions(&case, &domain, &walls, dx, &err)?;
        let threshold = case.sph.free_surface_threshold;
        if !(threshold.is_finite() && threshold > 0.0 && threshold < 2.0) {
            return Err(err(
                "sph.free_surface_threshold",
                format!(
                    "expected a position divergence in (0, 2) (2 in the interior, about 1 on a flat surface), found {threshold}"
                ),
            ));
        }
        // The free surface's stages are ISPH's (Dirichlet rows in the pressure solve);
        // WCSPH's continuity holds the mean density and has no surface condition.
        if !fluid_regions.is_empty() && case.sph.scheme == case::Scheme::Wcsph {
            return Err(err(
                "sph.scheme",
                "a free surface ([[fluid_regions]]) runs under sph.scheme = \"isph\" only".into(),
            ));
        }
        // Regions leave the rest of the domain empty, and the fluid's edge there is free.
        let free_surface = (!fluid_regions.is_empty()).then_some(FreeSurface {
            threshold,
            corrections: case.solver.surface_corrections,
        });

        let density_relaxation = case.sph.density_relaxation;
        if !(density_relaxation.is_finite() && (0.0..=1.0).contains(&density_relaxation)) {
            return Err(err(
                "sph.density_relaxation",
                format!(
                    "expected the share of the density error taken out per step in [0, 1] (0 turns it off), found {density_relaxation}"
                ),
            ));
        }
        // The relaxation is a source of the pressure solve, and it reads each particle's
        // Shepard sum as its density: at a free surface the sum falls short of one by the
        // support the surface cuts off, which it would take for a density error.
        if density_relaxation > 0.0 && case.sph.scheme == case::Scheme::Wcsph {
            return Err(err(
                "sph.density_relaxation",
                "the density relaxation is a source of ISPH's pressure solve: WCSPH's continuity carries the density itself (sph.scheme = \"wcsph\")".into(),
            ));
        }
        if density_relaxation > 0.0 && free_surface.is_some() {
            return Err(err(
                "sph.density_relaxation",
                "the density relaxation reads the Shepard sum as the density, which a free surface ([[fluid_regions]]) cuts short: it runs in closed and periodic domains only".into(),
            ));
        }

        let projections = case.solver.projections;
        if !(1..=MAX_PROJECTIONS).contains(&projections) {
            return Err(err(
                "solver.projections",
                format!(
                    "expected the projections a step makes, 1 to {MAX_PROJECTIONS}, found {projections}"
                ),
            ));
        }
        // A further projection solves the same system with a larger source: under a free
        // surface the surface's rows carry the pressure gradient on their right-hand side
        // as well, which a repeat would have to correct too.
        if projections > 1 && case.sph.scheme == case::Scheme::Wcsph {
            return Err(err(
                "solver.projections",
                "WCSPH makes no projection: its pressure comes from the equation of state (sph.scheme = \"wcsph\")".into(),
            ));
        }
        if projections > 1 && free_surface.is_some() {
            return Err(err(
                "solver.projections",
                "further projections run in closed and periodic domains only: under a free surface ([[fluid_regions]]) the surface's rows are corrected by solutions of their own (solver.surface_corrections)".into(),
            ));
        }

        let t = &case.time;
        let end = positive("time.end", t.end)?;
        let cfl = positive("time.cfl", t.cfl)?;
        if cfl > 1.0 {
            return Err(err(
                "time.cfl",
                format!("expected a CFL factor in (0, 1], found {cfl}"),
            ));
        }
        if let Some(tol) = t.steady_tolerance {
            positive("time.steady_tolerance", tol)?;
        }
        let dt_max = match t.dt_max {
            Some(v) => positive("time.dt_max", v)?,
            None => f64::INFINITY,
        };
        if let Some(v) = t.fixed_dt {
            positive("time.fixed_dt", v)?;
        }
        let tolerance = positive("solver.tolerance", case.solver.tolerance)?;
        if tolerance >= 1.0 {
            return Err(err(
                "solver.tolerance",
                format!("expected a relative residual below 1, found {tolerance}"),
            ));
        }
        if case.solver.max_iterations == 0 {
            return Err(err("solver.max_iterations", "expected at least 1".into()));
        }
        let blow_up_factor = case.solver.blow_up_factor;
        if !(blow_up_factor.is_finite() && blow_up_factor > 1.0) {
            return Err(err(
                "solver.blow_up_factor",
                format!(
                    "expected a multiple of the reference speed above 1, found {blow_up_factor}"
                ),
            ));
        }
        let length_scale = match case.scales.length {
            Some(v) => positive("scales.length", v)?,
            None => shorter,
        };
        let motions = motions_of(file, &case, &walls, &domain, dx, &err)?;
        let fastest_wall = walls
            .iter()
            .map(|w| w.velocity.length())
            .chain(
                motions
                    .iter()
                    .map(|m| m.largest_speed(motion::reach(&walls[m.wall].shape, m.center))),
            )
            .fold(0.0, f64::max);
        let speed_scale = match case.scales.speed {
            Some(v) => positive("scales.speed", v)?,
            None if fastest_wall > 0.0 => fastest_wall,
            None => {
                return Err(err(
                    "scales.speed",
                    "no wall moves, so the reference speed U cannot be inferred: expected `speed` (m/s)".into(),
                ));
            }
        };
        let steady_window = match t.steady_window {
            Some(v) => positive("time.steady_window", v)?,
            None => length_scale / speed_scale,
        };
        let output_interval = match case.output.interval {
            Some(v) => positive("output.interval", v)?,
            None => end / 20.0,
        };
        let checkpoint_interval = match case.output.checkpoint_interval {
            Some(v) => positive("output.checkpoint_interval", v)?,
            None => output_interval,
        };
        let nu = viscosity / density;
        let reference = match case.validation.as_ref().map(|v| v.reference) {
            None => None,
            Some(ReferenceData::Ghia1982) => {
                let re = speed_scale * length_scale / nu;
                let table = [100u32, 1000]
                    .into_iter()
                    .find(|r| (re / *r as f64 - 1.0).abs() < 0.01)
                    .ok_or_else(|| {
                        err(
                            "validation.reference",
                            format!("Ghia et al. (1982) data here are for Re = 100 and 1000; this scene has Re = U L / nu = {re:.3}"),
                        )
                    })?;
                Some(Reference::Ghia1982 { reynolds: table })
            }
            Some(ReferenceData::Cylinder) => {
                let circles: Vec<(DVec2, f64)> = walls.iter().filter_map(Wall::circle).collect();
                let [(center, radius)] = circles[..] else {
                    return Err(err(
                        "validation.reference",
                        format!(
                            "reference = \"cylinder\" needs exactly one circle in [[walls]], found {}",
                            circles.len()
                        ),
                    ));
                };
                if !domain.periodic[0] {
                    return Err(err(
                        "domain.sides.left.condition",
                        "reference = \"cylinder\" needs the flow periodic along x".into(),
                    ));
                }
                // The drive's momentum balance counts every wall's drag as the cylinder's.
                if let Some(m) = motions.first() {
                    return Err(err(
                        &format!("{}.motion", walls[m.wall].label),
                        "reference = \"cylinder\" measures the flow past a cylinder in walls that stand still (its wake and the drive's momentum balance): expected no motion".into(),
                    ));
                }
                Some(Reference::Cylinder {
                    center,
                    diameter: 2.0 * radius,
                })
            }
            Some(ReferenceData::DamBreak) => {
                let column = match &fluid_regions[..] {
                    [region] => region.bounds(),
                    _ => None,
                };
                let Some((min, max)) = column.filter(|(min, max)| {
                    let tol = 1e-9 * domain.size().max_element();
                    let corner = |p: &DVec2| {
                        ((p.x - min.x).abs() < tol || (p.x - max.x).abs() < tol)
                            && ((p.y - min.y).abs() < tol || (p.y - max.y).abs() < tol)
                    };
                    (*min - domain.min).abs().max_element() < tol
                        && fluid_regions[0].points.len() == 4
                        && fluid_regions[0].points.iter().all(corner)
                }) else {
                    return Err(err(
                        "validation.reference",
                        "reference = \"dam-break\" needs one rectangular [[fluid_regions]] entry standing on the domain's floor against its left side".into(),
                    ));
                };
                if body_force.x != 0.0 || body_force.y >= 0.0 {
                    return Err(err(
                        "fluid.body_force",
                        format!(
                            "reference = \"dam-break\" needs gravity along -y, found {body_force:?}"
                        ),
                    ));
                }
                Some(Reference::DamBreak {
                    width: max.x - min.x,
                    height: max.y - min.y,
                })
            }
            Some(kind) => Some(Reference::Exact(exact_solution(
                kind,
                &domain,
                &walls,
                body_force,
                nu,
                speed_scale,
                &err,
            )?)),
        };
        let drive = match &case.drive {
            None => None,
            Some(d) => {
                if !domain.periodic[0] {
                    return Err(err(
                        "drive",
                        "a flow drive pushes along x, which must be periodic (left and right sides)".into(),
                    ));
                }
                if !d.mean_velocity.is_finite() || d.mean_velocity == 0.0 {
                    return Err(err(
                        "drive.mean_velocity",
                        format!(
                            "expected a non-zero mean velocity in m/s, found {}",
                            d.mean_velocity
                        ),
                    ));
                }
                Some(FlowDrive {
                    target: d.mean_velocity,
                    response_time: positive("drive.response_time", d.response_time)?,
                    integral: body_force.x,
                })
            }
        };
        let fringe = match case
            .drive
            .as_ref()
            .and_then(|d| d.fringe.as_ref().zip(drive))
        {
            None => None,
            Some((f, d)) => {
                let (lo, hi) = (domain.min.x, domain.max.x);
                let inside = |v: f64| v.is_finite() && v >= lo && v <= hi;
                if !inside(f.start) || !inside(f.end) || f.start >= f.end {
                    return Err(err(
                        "drive.fringe",
                        format!(
                            "expected start < end inside the domain's x range [{lo}, {hi}] m, found start = {} and end = {}",
                            f.start, f.end
                        ),
                    ));
                }
                Some(Fringe {
                    start: f.start,
                    end: f.end,
                    rate: positive("drive.fringe.rate", f.rate)?,
                    velocity: DVec2::new(d.target, 0.0),
                })
            }
        };
        let mut sample_times: Vec<f64> = Vec::new();
        if let Some(v) = &case.validation {
            if !v.times.is_empty()
                && !matches!(
                    reference,
                    Some(Reference::Exact(_) | Reference::DamBreak { .. })
                )
            {
                return Err(err(
                    "validation.times",
                    "sample times are for exact solutions (poiseuille, couette, taylor-green) and the dam break's snapshots"
                        .into(),
                ));
            }
            for &ts in &v.times {
                if !(ts.is_finite() && ts > 0.0 && ts <= end) {
                    return Err(err(
                        "validation.times",
                        format!("expected times in (0, time.end = {end}] s, found {ts}"),
                    ));
                }
                sample_times.push(ts);
            }
        }
        // The dam break's snapshots: at T = 1, 2 and 3 unless the case names its own times.
        if let Some(Reference::DamBreak { width, .. }) = reference
            && sample_times.is_empty()
        {
            let scale = dam_break_time_scale(-body_force.y, width);
            sample_times.extend(
                DAM_BREAK_SNAPSHOTS
                    .iter()
                    .map(|t| t / scale)
                    .filter(|t| *t <= end),
            );
        }
        sample_times.sort_by(f64::total_cmp);
        sample_times.dedup();
        if matches!(reference, Some(Reference::Exact(_)))
            && sample_times.last().is_none_or(|l| *l < end)
        {
            sample_times.push(end);
        }
        let placement = Placement::of(
            &domain,
            &walls,
            &fluid_regions,
            dx,
            &kernel,
            free_surface.is_some(),
        );
        if placement.fluid.is_empty() {
            return Err(err(
                "domain",
                "no fluid particle fits inside the walls".into(),
            ));
        }
        Ok(Scene {
            name: case.name.clone(),
            description: case.description.clone(),
            density,
            viscosity,
            body_force,
            drive,
            fringe,
            domain,
            walls,
            fluid_regions,
            motions,
            dx,
            kernel,
            scheme: case.sph.scheme,
            density_diffusion: delta,
            sound_speed: sound_speed_factor * speed_scale,
            background_pressure,
            wall_treatment: case.sph.wall_treatment,
            shifting: case.sph.shifting,
            shifting_wall_distance: case.sph.shifting_wall_distance * dx,
            shifting_velocity_correction: case.sph.shifting_velocity_correction,
            shifting_tensile_correction: case.sph.shifting_tensile_correction,
            density_relaxation,
            time: TimeSpec {
                end,
                steady_tolerance: t.steady_tolerance,
                steady_window,
                steady_wake_tolerance: match t.steady_wake_tolerance {
                    Some(v) => positive("time.steady_wake_tolerance", v)?,
                    None => 0.01,
                },
                cfl,
                dt_max,
                fixed_dt: t.fixed_dt,
            },
            tolerance,
            max_iterations: case.solver.max_iterations,
            projections,
            preconditioner: case.solver.preconditioner,
            blow_up_speed: blow_up_factor * speed_scale,
            free_surface,
            max_lost_particles: case.solver.max_lost_particles,
            output_interval,
            checkpoint_interval,
            vtk: case.output.vtk,
            vtk_format: case.output.vtk_format,
            length_scale,
            speed_scale,
            reference,
            sample_times,
            case,
            placement: Arc::new(placement),
        })
    }
}

/// The motions of the case's `[[walls]]`, each refused at its key where it does not hold:
/// a moving wall takes its velocity from its motion alone, and starts at least half a
/// spacing from every other wall. Walls that meet share particles (merged into one, or a
/// face along another's dropped), which could not move apart; half a spacing keeps a
/// wall's particles off another's with room to spare. Across a periodic axis the other
/// wall's images count.
fn motions_of(
    file: &str,
    case: &CaseFile,
    walls: &[Wall],
    domain: &Domain,
    dx: f64,
    err: &dyn Fn(&str, String) -> CaseError,
) -> Result<Vec<motion::Motion>, CaseError> {
    let mut motions = Vec::new();
    for (k, w) in case.walls.iter().enumerate() {
        let Some(m) = &w.motion else {
            continue;
        };
        if w.velocity != [0.0, 0.0] {
            return Err(err(
                &format!("walls[{k}].velocity"),
                format!(
                    "a moving wall takes its velocity from `motion`: expected [0, 0], found {:?}",
                    w.velocity
                ),
            ));
        }
        let label = format!("walls[{k}]");
        let index = walls
            .iter()
            .position(|x| x.label == label)
            .expect("every [[walls]] entry is a wall of the scene");
        let centroid = motion::centroid(&walls[index].shape);
        motions.push(motion::parse(file, k, index, m, centroid, err)?);
        for other in walls.iter().filter(|o| o.label != label) {
            let gap = geometry::clearance(&walls[index].shape, &other.shape, domain);
            if gap < 0.5 * dx {
                return Err(err(
                    &format!("walls[{k}].motion"),
                    format!(
                        "a moving wall must stand clear of the other walls: it starts {gap:.3e} m from {}, less than half a spacing ({:.3e} m)",
                        other.label,
                        0.5 * dx
                    ),
                ));
            }
        }
    }
    Ok(motions)
}

/// The exact solution a scene is set up for, with its parameters read off the scene; the
/// set-up must be the one the solution describes.
fn exact_solution(
    kind: ReferenceData,
    domain: &Domain,
    walls: &[Wall],
    body_force: DVec2,
    nu: f64,
    speed: f64,
    err: &dyn Fn(&str, String) -> CaseError,
) -> Result<ExactSolution, CaseError> {
    let name = match kind {
        ReferenceData::Poiseuille => "poiseuille",
        ReferenceData::Couette => "couette",
        ReferenceData::TaylorGreen => "taylor-green",
        ReferenceData::Ghia1982 | ReferenceData::Cylinder | ReferenceData::DamBreak => {
            unreachable!("handled by the caller")
        }
    };
    let need = |ok: bool, key: &str, what: &str| {
        if ok {
            Ok(())
        } else {
            Err(err(key, format!("reference = \"{name}\" needs {what}")))
        }
    };
    let side = |label: &str| walls.iter().find(|w| w.label == label);
    let size = domain.size();
    need(nu > 0.0, "fluid.viscosity", "a positive viscosity")?;
    match kind {
        ReferenceData::Poiseuille | ReferenceData::Couette => {
            need(
                domain.periodic[0] && !domain.periodic[1],
                "domain.sides.left.condition",
                "periodic left and right sides and walls at the bottom and top",
            )?;
            need(
                walls.len() == 2,
                "walls",
                "no walls besides the bottom and top plates",
            )?;
            for (label, moving) in [
                ("domain.sides.bottom", false),
                ("domain.sides.top", kind == ReferenceData::Couette),
            ] {
                let w = side(label).expect("non-periodic sides are walls");
                need(
                    w.condition == WallCondition::NoSlip,
                    &format!("{label}.condition"),
                    "no-slip plates",
                )?;
                need(
                    moving || w.velocity == DVec2::ZERO,
                    &format!("{label}.velocity"),
                    "this plate at rest",
                )?;
            }
            let (y0, width) = (domain.min.y, size.y);
            if kind == ReferenceData::Poiseuille {
                need(
                    body_force.y == 0.0 && body_force.x != 0.0,
                    "fluid.body_force",
                    "a body force along x only",
                )?;
                Ok(ExactSolution::Poiseuille {
                    y0,
                    width,
                    force: body_force.x,
                    nu,
                })
            } else {
                need(
                    body_force == DVec2::ZERO,
                    "fluid.body_force",
                    "no body force",
                )?;
                let top = side("domain.sides.top").expect("a wall");
                need(
                    top.velocity.x != 0.0,
                    "domain.sides.top.velocity",
                    "a moving top plate",
                )?;
                Ok(ExactSolution::Couette {
                    y0,
                    width,
                    speed: top.velocity.x,
                    nu,
                })
            }
        }
        ReferenceData::TaylorGreen => {
            need(
                domain.periodic == [true, true] && walls.is_empty(),
                "domain.sides",
                "all four sides periodic and no walls",
            )?;
            need(
                (size.x - size.y).abs() < 1e-9 * size.x,
                "domain.max",
                "a square domain",
            )?;
            need(
                body_force == DVec2::ZERO,
                "fluid.body_force",
                "no body force",
            )?;
            Ok(ExactSolution::TaylorGreen {
                origin: domain.min,
                length: size.x,
                speed,
                nu,
            })
        }
        ReferenceData::Ghia1982 | ReferenceData::Cylinder | ReferenceData::DamBreak => {
            unreachable!("handled by the caller")
        }
    }
}

/// The `[[fluid_regions]]` entries as regions, each inside the domain, not inside a solid
/// and overlapping no other, and each holding at least one particle.
fn fluid_regions(
    case: &CaseFile,
    domain: &Domain,
    walls: &[Wall],
    dx: f64,
    err: &dyn Fn(&str, String) -> CaseError,
) -> Result<Vec<FluidRegion>, CaseError> {
    let tol = geometry::REGION_EDGE * dx;
    let mut regions: Vec<FluidRegion> = Vec::new();
    for (k, r) in case.fluid_regions.iter().enumerate() {
        let key = |field: &str| format!("fluid_regions[{k}].{field}");
        let shape_word = match r.shape {
            RegionShape::Rectangle => "rectangle",
            RegionShape::Polygon => "polygon",
        };
        let need = |field: &str| {
            err(
                &key(field),
                format!("required for shape = \"{shape_word}\""),
            )
        };
        let unused = |field: &str, present: bool| {
            if present {
                Err(err(
                    &key(field),
                    format!("not a key of shape = \"{shape_word}\""),
                ))
            } else {
                Ok(())
            }
        };
        let finite = |field: &str, v: [f64; 2]| {
            if v.iter().all(|x| x.is_finite()) {
                Ok(DVec2::from(v))
            } else {
                Err(err(
                    &key(field),
                    format!("expected two finite numbers, found {v:?}"),
                ))
            }
        };
        let label = format!("fluid_regions[{k}]");
        let (region, shape_key) = match r.shape {
            RegionShape::Rectangle => {
                unused("points", r.points.is_some())?;
                let min = finite("min", r.min.ok_or_else(|| need("min"))?)?;
                let max = finite("max", r.max.ok_or_else(|| need("max"))?)?;
                if !(max.x > min.x && max.y > min.y) {
                    return Err(err(
                        &key("max"),
                        format!("expected max > min on both axes, found min {min} and max {max}"),
                    ));
                }
                (FluidRegion::rectangle(min, max, label), key("max"))
            }
            RegionShape::Polygon => {
                unused("min", r.min.is_some())?;
                unused("max", r.max.is_some())?;
                let raw = r.points.as_ref().ok_or_else(|| need("points"))?;
                if raw.len() < 3 {
                    return Err(err(
                        &key("points"),
                        format!("expected at least 3 points, found {}", raw.len()),
                    ));
                }
                let points = raw
                    .iter()
                    .map(|p| finite("points", *p))
                    .collect::<Result<Vec<_>, _>>()?;
                (FluidRegion { points, label }, key("points"))
            }
        };
        let outside = region.points.iter().find(|p| {
            p.x < domain.min.x - tol
                || p.y < domain.min.y - tol
                || p.x > domain.max.x + tol
                || p.y > domain.max.y + tol
        });
        if let Some(p) = outside {
            return Err(err(
                &shape_key,
                format!(
                    "the region leaves the domain [{}, {}] at {p}",
                    domain.min, domain.max
                ),
            ));
        }
        let buried = walls.iter().find(|w| match &w.shape {
            Shape::Polygon {
                points,
                solid: true,
            } => region
                .points
                .iter()
                .chain(std::iter::once(&region.centre()))
                .any(|p| geometry::inside_polygon(*p, points)),
            Shape::Circle { center, radius } => region
                .points
                .iter()
                .chain(std::iter::once(&region.centre()))
                .any(|p| (*p - *center).length() < *radius),
            _ => false,
        });
        if let Some(w) = buried {
            return Err(err(
                &shape_key,
                format!("the region reaches inside the solid {}", w.label),
            ));
        }
        if let Some(other) = regions
            .iter()
            .find(|o| o.overlaps(&region, geometry::REGION_PROBE * dx))
        {
            return Err(err(
                &shape_key,
                format!("the region overlaps {}", other.label),
            ));
        }
        if geometry::fluid_particles_in(domain, walls, std::slice::from_ref(&region), dx, 0)
            .is_empty()
        {
            return Err(err(
                &shape_key,
                format!(
                    "the region holds no particle: no lattice point (spacing {dx} m) lies in it at least half a spacing from every wall"
                ),
            ));
        }
        regions.push(region);
    }
    Ok(regions)
}

fn shape_name(s: ShapeKind) -> &'static str {
    match s {
        ShapeKind::Segment => "segment",
        ShapeKind::Polygon => "polygon",
        ShapeKind::Circle => "circle",
    }
}

/// Applies one `KEY=VALUE` (dotted key; `walls[0].radius` or `walls.0.radius` reach into
/// arrays). The value is read as TOML, and as a string where it is not valid TOML.
pub fn apply_override(table: &mut toml::Table, assignment: &str) -> Result<(), String> {
    let (key, value) = assignment
        .split_once('=')
        .ok_or_else(|| "expected KEY=VALUE".to_string())?;
    let value: toml::Value = match toml::from_str::<toml::Table>(&format!("v = {}", value.trim())) {
        Ok(mut t) => t.remove("v").expect("parsed key"),
        Err(_) => toml::Value::String(value.trim().to_string()),
    };
    let path: Vec<String> = key
        .trim()
        .replace('[', ".")
        .replace(']', "")
        .split('.')
        .filter(|s| !s.is_empty())
        .map(str::to_string)
        .collect();
    if path.is_empty() {
        return Err("empty key".into());
    }
    let mut node = table
        .entry(path[0].clone())
        .or_insert_with(|| toml::Value::Table(Default::default()));
    for part in &path[1..] {
        node = match node {
            toml::Value::Table(t) if t.is_empty() && part.parse::<usize>().is_ok() => {
                return Err(format!(
                    "index {part} into an array that the case does not have"
                ));
            }
            toml::Value::Table(t) => t
                .entry(part.clone())
                .or_insert_with(|| toml::Value::Table(Default::default())),
            toml::Value::Array(a) => {
                let i: usize = part
                    .parse()
                    .map_err(|_| format!("`{part}` is not an array index"))?;
                let len = a.len();
                a.get_mut(i)
                    .ok_or_else(|| format!("index {i} is past the end of an array of {len}"))?
            }
            _ => return Err(format!("`{part}` is below a value that is not a table")),
        };
    }
    *node = value;
    Ok(())
}
