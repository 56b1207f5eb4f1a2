//! Errors of a state against an exact solution ([`crate::sph::exact`]).

use crate::particles::Particles;
pub use crate::sph::exact::ExactSolution;
use serde::Serialize;

/// The errors of one state against the solution, relative to its largest speed.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct ExactErrors {
    pub time_s: f64,
    /// max over fluid particles of |v - v_exact| / max |v_exact|.
    pub velocity_linf_rel: f64,
    /// Root mean square of the same.
    pub velocity_l2_rel: f64,
    /// The exact solution's largest speed at this time, m/s.
    pub exact_max_speed: f64,
    /// Mean kinetic energy per unit mass of the fluid, and the exact value (Taylor-Green).
    pub mean_kinetic_energy: f64,
    pub exact_mean_kinetic_energy: Option<f64>,
}

/// Compares the fluid particles' velocities with the solution at their positions.
pub fn compare(p: &Particles, exact: &ExactSolution, t: f64) -> ExactErrors {
    let scale = exact.max_speed(t).max(f64::MIN_POSITIVE);
    let diff = (0..p.n_fluid).map(|i| (p.velocity[i] - exact.velocity(p.position[i], t)).length());
    let (linf, l2) = super::linf_l2(diff);
    let mass = p.fluid_mass();
    ExactErrors {
        time_s: t,
        velocity_linf_rel: linf / scale,
        velocity_l2_rel: l2 / scale,
        exact_max_speed: exact.max_speed(t),
        mean_kinetic_energy: p.kinetic_energy() / mass.max(f64::MIN_POSITIVE),
        exact_mean_kinetic_energy: exact.mean_kinetic_energy(t),
    }
}

/// The decay rate b of the mean kinetic energy (E ~ e^{2bt}) by least squares on log E,
/// from (time, energy) samples.
pub fn fitted_decay_rate(samples: &[(f64, f64)]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = samples
        .iter()
        .filter(|s| s.1 > 0.0)
        .map(|s| (s.0, s.1.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let (st, se) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let (mt, me) = (st / n, se / n);
    let (num, den) = pts.iter().fold((0.0, 0.0), |a, p| {
        (a.0 + (p.0 - mt) * (p.1 - me), a.1 + (p.0 - mt).powi(2))
    });
    (den > 0.0).then(|| 0.5 * num / den)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    #[test]
    fn taylor_green_energy_is_the_mean_of_its_field() {
        let tg = ExactSolution::TaylorGreen {
            origin: DVec2::ZERO,
            length: 1.0,
            speed: 1.0,
            nu: 0.01,
        };
        let n = 64;
        let t = 0.3;
        let mean: f64 = (0..n * n)
            .map(|k| {
                let x = DVec2::new((k % n) as f64 + 0.5, (k / n) as f64 + 0.5) / n as f64;
                0.5 * tg.velocity(x, t).length_squared()
            })
            .sum::<f64>()
            / (n * n) as f64;
        assert!((mean / tg.mean_kinetic_energy(t).unwrap() - 1.0).abs() < 1e-12);
        let samples: Vec<(f64, f64)> = (0..5)
            .map(|k| {
                (
                    k as f64 * 0.1,
                    tg.mean_kinetic_energy(k as f64 * 0.1).unwrap(),
                )
            })
            .collect();
        assert!((fitted_decay_rate(&samples).unwrap() / tg.decay_rate() - 1.0).abs() < 1e-12);
    }
}
