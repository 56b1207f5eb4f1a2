//! Exact solutions of the incompressible Navier-Stokes equations
//! (../shared/reference/analytic.md): transient plane Poiseuille and Couette flow between
//! plates (Morris, Fox & Zhu 1997), and the decaying Taylor-Green vortex. Each gives the
//! velocity anywhere at any time (`validate::exact::compare` measures a state against it).

use glam::DVec2;
use std::f64::consts::PI;

/// Terms of the series kept: the n-th term decays like exp(-n^2 pi^2 nu t / L^2) and falls
/// like 1/n^3 (Poiseuille) or 1/n (Couette), so at t = 0 a few thousand terms are needed
/// for the sum to vanish inside the channel; after the first step far fewer matter.
const SERIES_TERMS: usize = 4000;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ExactSolution {
    /// Plates at y = y0 and y0 + width, at rest; body force `force` along x from rest.
    Poiseuille {
        y0: f64,
        width: f64,
        force: f64,
        nu: f64,
    },
    /// Lower plate (y = y0) at rest, upper plate at y0 + width moving at `speed` along x
    /// from t = 0.
    Couette {
        y0: f64,
        width: f64,
        speed: f64,
        nu: f64,
    },
    /// The doubly periodic box [origin, origin + length]^2 with peak speed `speed` at t = 0.
    TaylorGreen {
        origin: DVec2,
        length: f64,
        speed: f64,
        nu: f64,
    },
}

impl ExactSolution {
    pub fn name(&self) -> &'static str {
        match self {
            ExactSolution::Poiseuille { .. } => "poiseuille",
            ExactSolution::Couette { .. } => "couette",
            ExactSolution::TaylorGreen { .. } => "taylor-green",
        }
    }

    /// Whether the solution has a Taylor-Green decay rate to check.
    pub fn is_taylor_green(&self) -> bool {
        matches!(self, ExactSolution::TaylorGreen { .. })
    }

    pub fn velocity(&self, x: DVec2, t: f64) -> DVec2 {
        match *self {
            ExactSolution::Poiseuille {
                y0,
                width: l,
                force: f,
                nu,
            } => {
                let y = (x.y - y0).clamp(0.0, l);
                let mut u = f / (2.0 * nu) * y * (l - y);
                for n in 0..SERIES_TERMS {
                    let k = (2 * n + 1) as f64;
                    let decay = (-k * k * PI * PI * nu * t / (l * l)).exp();
                    if decay < 1e-300 {
                        break;
                    }
                    u -= 4.0 * f * l * l / (nu * PI.powi(3) * k.powi(3))
                        * (k * PI * y / l).sin()
                        * decay;
                }
                DVec2::new(u, 0.0)
            }
            ExactSolution::Couette {
                y0,
                width: l,
                speed: v0,
                nu,
            } => {
                let y = (x.y - y0).clamp(0.0, l);
                let mut u = v0 * y / l;
                for n in 1..=SERIES_TERMS {
                    let k = n as f64;
                    let decay = (-nu * k * k * PI * PI * t / (l * l)).exp();
                    if decay < 1e-300 {
                        break;
                    }
                    let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
                    u += 2.0 * v0 / (k * PI) * sign * (k * PI * y / l).sin() * decay;
                }
                DVec2::new(u, 0.0)
            }
            ExactSolution::TaylorGreen {
                origin,
                length,
                speed,
                ..
            } => {
                let k = 2.0 * PI / length;
                let r = (x - origin) * k;
                let e = (self.decay_rate() * t).exp() * speed;
                DVec2::new(-e * r.x.cos() * r.y.sin(), e * r.x.sin() * r.y.cos())
            }
        }
    }

    /// The pressure over the density, m^2/s^2, where the solution has a pressure field of
    /// its own (Taylor-Green: -U^2 / 4 (cos 2kx + cos 2ky) e^{2bt}, k = 2 pi / L; the plate
    /// flows' pressure is uniform).
    pub fn kinematic_pressure(&self, x: DVec2, t: f64) -> Option<f64> {
        match *self {
            ExactSolution::TaylorGreen {
                origin,
                length,
                speed,
                ..
            } => {
                let r = (x - origin) * (4.0 * PI / length);
                let e = (self.decay_rate() * t).exp() * speed;
                Some(-0.25 * e * e * (r.x.cos() + r.y.cos()))
            }
            _ => None,
        }
    }

    /// b in u ~ e^{bt} for Taylor-Green: -8 pi^2 nu / L^2 (analytic.md's -8 pi^2 / Re in
    /// the unit box).
    pub fn decay_rate(&self) -> f64 {
        match *self {
            ExactSolution::TaylorGreen { length, nu, .. } => {
                -8.0 * PI * PI * nu / (length * length)
            }
            _ => 0.0,
        }
    }

    /// The largest speed of the solution at time t, the scale of the relative errors.
    pub fn max_speed(&self, t: f64) -> f64 {
        match *self {
            ExactSolution::Poiseuille { y0, width, .. } => {
                self.velocity(DVec2::new(0.0, y0 + 0.5 * width), t).x.abs()
            }
            ExactSolution::Couette { speed, .. } => speed.abs(),
            ExactSolution::TaylorGreen { speed, .. } => speed.abs() * (self.decay_rate() * t).exp(),
        }
    }

    /// Domain-averaged kinetic energy per unit mass: 0.25 U^2 e^{2bt} for Taylor-Green.
    pub fn mean_kinetic_energy(&self, t: f64) -> Option<f64> {
        match *self {
            ExactSolution::TaylorGreen { speed, .. } => {
                Some(0.25 * speed * speed * (2.0 * self.decay_rate() * t).exp())
            }
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plate_flows_start_at_rest_and_end_at_their_steady_profiles() {
        let p = ExactSolution::Poiseuille {
            y0: 0.0,
            width: 1e-3,
            force: 1e-4,
            nu: 1e-6,
        };
        let mid = DVec2::new(0.0, 0.5e-3);
        assert!(p.velocity(mid, 0.0).x.abs() < 1e-4 * 1.25e-5);
        assert!((p.velocity(mid, 100.0).x - 1.25e-5).abs() < 1e-12);
        let c = ExactSolution::Couette {
            y0: 0.0,
            width: 1e-3,
            speed: 1e-5,
            nu: 1e-6,
        };
        assert!(c.velocity(DVec2::new(0.0, 0.25e-3), 0.0).x.abs() < 1e-3 * 1e-5);
        assert!((c.velocity(DVec2::new(0.0, 0.25e-3), 100.0).x - 0.25e-5).abs() < 1e-15);
    }
}
