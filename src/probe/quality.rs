//! The particle field's quality on output steps (particle_quality.csv) and at the end of
//! a run (summary.json's `particle_quality`): the pressure noise, the density error and,
//! behind every circle wall, the particle distribution's defect. These are the measures
//! of the seed's ISPH/WCSPH comparison (`tangent validate schemes`; docs/validation.md
//! defines each).
//!
//! Computed with the CPU reference's neighbour lists and MBT ghosts whatever the backend
//! (a GPU run downloads its state), so that both backends and both schemes are judged by
//! the same numbers.

use super::{Probe, ProbeError, Probing};
use crate::cpu::StepError;
use crate::cpu::neighbours::CellGrid;
use crate::cpu::stages::Neighbourhood;
use crate::output::csv;
use crate::output::summary::Summary;
use crate::particles::Particles;
use crate::scene::Scene;
use crate::scene::case::Scheme;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// A Shepard sum below this marks a particle whose kernel is not filled.
pub const LOW_SHEPARD: f64 = 0.9;

/// The region behind a body: this many diameters downstream of its rear...
pub const WAKE_LENGTH_OVER_D: f64 = 3.0;
/// ...and this many to either side of its centre line.
pub const WAKE_HALF_WIDTH_OVER_D: f64 = 1.5;

/// Sampling points per dx along each axis for the largest empty disc.
const SAMPLES_PER_DX: f64 = 4.0;

/// How the density error was measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DensityErrorSource {
    /// WCSPH: |rho_i / rho0 - 1| of the density the continuity equation carries.
    DensityField,
    /// ISPH (whose density stays rho0): |C_i - 1| with the Shepard sum
    /// C_i = sum_j V_j W_ij, the relative error of a summation density sum_j m_j W_ij.
    Summation,
}

/// The quality of one state's particle field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParticleQuality {
    /// The state's time, s.
    pub time_s: f64,
    /// rms over the fluid of p_i minus its Shepard average, over rho U^2.
    pub pressure_noise: f64,
    pub density_error_source: DensityErrorSource,
    pub density_error_max: f64,
    pub density_error_rms: f64,
    /// One per circle wall, in the order of the case's walls.
    pub behind_bodies: Vec<WakeDefect>,
}

/// The particle distribution in a rectangle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WakeDefect {
    /// The rectangle's corners, m.
    pub min: [f64; 2],
    pub max: [f64; 2],
    /// Fluid particles in it.
    pub fluid_particles: usize,
    /// The share of them whose Shepard sum is below [`LOW_SHEPARD`].
    pub low_shepard_share: f64,
    /// The largest distance from a point of the rectangle to its nearest particle (fluid
    /// or wall), over dx: the radius of the largest empty disc centred in it.
    pub largest_empty_disc_over_dx: f64,
}

/// The rectangle behind a circle of centre `center` and diameter `d`, the flow along +x:
/// x in (x_c + D/2, x_c + D/2 + 3 D), |y - y_c| < 1.5 D.
pub fn wake_region(center: DVec2, d: f64) -> (DVec2, DVec2) {
    let rear = center.x + 0.5 * d;
    (
        DVec2::new(rear, center.y - WAKE_HALF_WIDTH_OVER_D * d),
        DVec2::new(
            rear + WAKE_LENGTH_OVER_D * d,
            center.y + WAKE_HALF_WIDTH_OVER_D * d,
        ),
    )
}

/// Every fluid particle's Shepard sum C_i = sum_j V_j W_ij over itself, its real
/// neighbours (fluid and wall) and its MBT ghosts, as the solver counts them; and its
/// pressure's Shepard average over itself, its fluid neighbours and its ghosts (which carry
/// their mother's pressure with the hydrostatic offset under `force`, as the pressure
/// gradient sees them). Wall particles are left out of the pressure average: ISPH gives
/// them no pressure. `None` when a particle has more neighbours than even the doubled
/// capacity holds (the state has collapsed).
pub fn shepard_sums(scene: &Scene, p: &Particles, force: DVec2) -> Option<(Vec<f64>, Vec<f64>)> {
    let (nl, gl) = crate::diagnostics::state_lists(scene, p)?;
    let nb = Neighbourhood {
        particles: p,
        neighbours: &nl,
        ghosts: &gl,
        kernel: &scene.kernel,
        domain: &scene.domain,
    };
    let k = &scene.kernel;
    let rho = scene.density;
    let mut shepard = Vec::with_capacity(p.n_fluid);
    let mut smoothed = Vec::with_capacity(p.n_fluid);
    for i in 0..p.n_fluid {
        let ghosts = nb.ghosts_of(i);
        shepard.push(nb.shepard(i));
        let w0 = p.volume(i) * k.w(0.0);
        let (mut num, mut den) = (w0 * p.pressure[i], w0);
        for (j, r, vol) in nb.real(i).filter(|(j, _, _)| p.is_fluid(*j)) {
            let w = vol * k.w(r.length());
            num += w * p.pressure[j];
            den += w;
        }
        for g in ghosts {
            let w = nb.ghost_volume(g) * k.w(g.offset.length());
            let pg = p.pressure[g.mother as usize] + nb.ghost_pressure_offset(g, rho, force);
            num += w * pg;
            den += w;
        }
        smoothed.push(num / den);
    }
    Some((shepard, smoothed))
}

/// The largest distance from a point of the rectangle [`min`, `max`] to its nearest
/// particle, sampled on a grid of dx / 4.
pub fn largest_empty_disc(scene: &Scene, p: &Particles, min: DVec2, max: DVec2) -> f64 {
    let step = scene.dx / SAMPLES_PER_DX;
    let cells = ((max - min) / step).ceil().max(DVec2::ONE);
    let (nx, ny) = (cells.x as usize, cells.y as usize);
    let grid = CellGrid::build(&scene.domain, scene.kernel.support(), &p.position);
    let nearest = |x: DVec2| {
        let mut best = f64::INFINITY;
        grid.for_each_candidate(x, |j| {
            best = best.min(scene.domain.min_image(p.position[j as usize] - x).length());
        });
        // The candidates hold every particle within one cell; a wider void is searched
        // over all of them.
        if best > grid.cell() {
            best = p
                .position
                .iter()
                .map(|q| scene.domain.min_image(*q - x).length())
                .fold(f64::INFINITY, f64::min);
        }
        best
    };
    let mut largest: f64 = 0.0;
    for a in 0..=nx {
        for b in 0..=ny {
            let x = min + DVec2::new(a as f64 / nx as f64, b as f64 / ny as f64) * (max - min);
            largest = largest.max(nearest(x));
        }
    }
    largest
}

/// The defect of the distribution in the rectangle [`min`, `max`], given every fluid
/// particle's Shepard sum.
pub fn defect(scene: &Scene, p: &Particles, shepard: &[f64], min: DVec2, max: DVec2) -> WakeDefect {
    let inside = |x: DVec2| x.x > min.x && x.x < max.x && x.y > min.y && x.y < max.y;
    let (mut count, mut low) = (0usize, 0usize);
    for (x, c) in p.position[..p.n_fluid].iter().zip(shepard) {
        if inside(*x) {
            count += 1;
            if *c < LOW_SHEPARD {
                low += 1;
            }
        }
    }
    WakeDefect {
        min: min.to_array(),
        max: max.to_array(),
        fluid_particles: count,
        low_shepard_share: if count > 0 {
            low as f64 / count as f64
        } else {
            0.0
        },
        largest_empty_disc_over_dx: largest_empty_disc(scene, p, min, max) / scene.dx,
    }
}

impl ParticleQuality {
    /// The quality of `p` at time `time` under the body force `force`; `None` where the
    /// state has collapsed (see [`shepard_sums`]).
    pub fn of(scene: &Scene, p: &Particles, force: DVec2, time: f64) -> Option<ParticleQuality> {
        let (shepard, smoothed) = shepard_sums(scene, p, force)?;
        let n = p.n_fluid.max(1) as f64;
        let u = scene.speed_scale;
        let dynamic = scene.density * u * u;
        let noise_sq: f64 = (0..p.n_fluid)
            .map(|i| ((p.pressure[i] - smoothed[i]) / dynamic).powi(2))
            .sum();
        let (source, errors): (_, Vec<f64>) = match scene.scheme {
            Scheme::Wcsph => (
                DensityErrorSource::DensityField,
                p.density[..p.n_fluid]
                    .iter()
                    .map(|rho| (rho / scene.density - 1.0).abs())
                    .collect(),
            ),
            Scheme::Isph => (
                DensityErrorSource::Summation,
                shepard.iter().map(|c| (c - 1.0).abs()).collect(),
            ),
        };
        let behind_bodies = scene
            .walls
            .iter()
            .filter_map(|w| w.circle())
            .map(|(center, radius)| {
                let (min, max) = wake_region(center, 2.0 * radius);
                defect(scene, p, &shepard, min, max)
            })
            .collect();
        Some(ParticleQuality {
            time_s: time,
            pressure_noise: (noise_sq / n).sqrt(),
            density_error_source: source,
            density_error_max: errors.iter().copied().fold(0.0, f64::max),
            density_error_rms: (errors.iter().map(|e| e * e).sum::<f64>() / n).sqrt(),
            behind_bodies,
        })
    }
}

/// The probe: measures the state on output steps (particle_quality.csv) and at the end
/// (summary.json; a failed run's last good state too: a distribution's defect is what such
/// a run has to show).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Quality {
    /// particle_quality.csv's rows.
    #[serde(default, rename = "quality_rows")]
    rows: Vec<Vec<f64>>,
}

impl Quality {
    /// particle_quality.csv's columns for a scene with `bodies` circle walls.
    fn columns(bodies: usize) -> Vec<String> {
        let mut c: Vec<String> = [
            "time_s",
            "steps",
            "pressure_noise",
            "density_error_max",
            "density_error_rms",
        ]
        .map(String::from)
        .to_vec();
        for k in 0..bodies {
            c.push(format!("body{k}_low_shepard_share"));
            c.push(format!("body{k}_largest_empty_disc_over_dx"));
        }
        c
    }
}

impl Probe for Quality {
    fn name(&self) -> &'static str {
        "particle_quality"
    }

    fn begin(&mut self, run: &mut Probing, resumed: bool) -> Result<(), ProbeError> {
        if resumed {
            return Ok(());
        }
        self.output(run)
    }

    fn output(&mut self, run: &mut Probing) -> Result<(), ProbeError> {
        let (t, steps, force) = (
            run.backend.time(),
            run.backend.steps(),
            run.backend.body_force(),
        );
        if self.rows.last().is_some_and(|r| r[0] >= t) {
            return Ok(());
        }
        let Some(q) = ParticleQuality::of(run.scene, run.backend.particles()?, force, t) else {
            return Ok(());
        };
        let mut row = vec![
            t,
            steps as f64,
            q.pressure_noise,
            q.density_error_max,
            q.density_error_rms,
        ];
        for b in &q.behind_bodies {
            row.extend([b.low_shepard_share, b.largest_empty_disc_over_dx]);
        }
        self.rows.push(row);
        let columns = Self::columns(q.behind_bodies.len());
        let columns: Vec<&str> = columns.iter().map(String::as_str).collect();
        let density = match q.density_error_source {
            DensityErrorSource::DensityField => "|rho / rho0 - 1| of the density field",
            DensityErrorSource::Summation => "|C - 1| of the Shepard sum C (summation density)",
        };
        csv::write_table(
            &run.out.join("particle_quality.csv"),
            &format!(
                "{}: the particle field on output steps: pressure noise (rms of p minus its Shepard average, over rho U^2), density error ({density}), and behind each circle wall the share of fluid particles with C < {LOW_SHEPARD} and the largest empty disc over dx",
                run.scene.name
            ),
            &columns,
            &self.rows,
        )?;
        Ok(())
    }

    fn finish(
        &mut self,
        run: &mut Probing,
        _failure: Option<&StepError>,
        summary: &mut Summary,
    ) -> Result<(), ProbeError> {
        let (force, time) = (run.backend.body_force(), run.backend.time());
        let p = run.backend.particles()?;
        summary.particle_quality = ParticleQuality::of(run.scene, p, force, time)
            .map(|q| serde_json::to_value(q).expect("results serialise"));
        Ok(())
    }

    fn save(&self) -> serde_json::Value {
        super::save(self)
    }

    fn restore(&mut self, state: serde_json::Value) -> Result<(), serde_json::Error> {
        *self = serde_json::from_value(state)?;
        Ok(())
    }
}
