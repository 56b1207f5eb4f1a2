//! Repulsive wall forces, the seed's rivals to MBT (§2.3): the Lennard-Jones force of
//! Monaghan (1994) (seed Eq. 16) and Monaghan's boundary force (Monaghan 2005; seed Eqs.
//! 17-19). Each is an acceleration on a fluid particle from every wall particle near it,
//! added in the predictor; the wall particles are otherwise plain neighbours (the kernel
//! stays truncated at the wall).

use glam::DVec2;

/// Exponents of the Lennard-Jones force (seed Eq. 16: n1 = 12, n2 = 4).
const N1: i32 = 12;
const N2: i32 = 4;
/// The artificial sound speed of Monaghan's force over the reference speed: the weakly
/// compressible convention of Mach 0.1 (this ISPH has no sound speed of its own).
pub const SOUND_SPEED_OVER_U: f64 = 10.0;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WallForce {
    /// F = K [(r0/r)^12 - (r0/r)^4] r / r^2 for r <= r0 (seed Eq. 16), K the reference
    /// speed squared and r0 the particle spacing.
    LennardJones { r0: f64, k: f64 },
    /// F = Gamma(r_n) chi(r_t) n (seed Eqs. 17-19) with beta = 0.02 c^2 / r_n,
    /// s = r_n / h and chi = 1 - r_t / spacing.
    Monaghan {
        h: f64,
        spacing: f64,
        sound_speed: f64,
    },
}

impl WallForce {
    pub fn name(self) -> &'static str {
        match self {
            WallForce::LennardJones { .. } => "lennard-jones",
            WallForce::Monaghan { .. } => "monaghan",
        }
    }

    /// The acceleration on a fluid particle at `d` = r_fluid - r_wall from a wall particle
    /// whose unit normal (into the fluid) is `normal`.
    #[inline]
    pub fn acceleration(self, d: DVec2, normal: DVec2) -> DVec2 {
        match self {
            WallForce::LennardJones { r0, k } => {
                let r2 = d.length_squared();
                if r2 == 0.0 || r2 > r0 * r0 {
                    return DVec2::ZERO;
                }
                let q = r0 / r2.sqrt();
                d * (k * (q.powi(N1) - q.powi(N2)) / r2)
            }
            WallForce::Monaghan {
                h,
                spacing,
                sound_speed,
            } => {
                let rn = d.dot(normal);
                let rt = (d - rn * normal).length();
                if rn <= 0.0 || rt >= spacing {
                    return DVec2::ZERO;
                }
                let s = rn / h;
                let shape = if s < 2.0 / 3.0 {
                    2.0 / 3.0
                } else if s < 1.0 {
                    2.0 * s - 1.5 * s * s
                } else if s < 2.0 {
                    0.5 * (2.0 - s) * (2.0 - s)
                } else {
                    return DVec2::ZERO;
                };
                let beta = 0.02 * sound_speed * sound_speed / rn;
                normal * (beta * shape * (1.0 - rt / spacing))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lennard_jones_repels_inside_r0_only() {
        let f = WallForce::LennardJones { r0: 1.0, k: 1.0 };
        let n = DVec2::Y;
        assert!(f.acceleration(DVec2::new(0.0, 0.5), n).y > 0.0);
        assert_eq!(f.acceleration(DVec2::new(0.0, 1.0), n), DVec2::ZERO);
        assert_eq!(f.acceleration(DVec2::new(0.0, 1.5), n), DVec2::ZERO);
    }

    #[test]
    fn monaghan_pushes_along_the_normal_between_two_wall_particles() {
        let f = WallForce::Monaghan {
            h: 1.0,
            spacing: 1.0,
            sound_speed: 10.0,
        };
        let n = DVec2::Y;
        let a = f.acceleration(DVec2::new(0.25, 0.5), n);
        assert_eq!(a.x, 0.0);
        // s < 2/3: Gamma = beta 2/3, chi = 0.75.
        assert!((a.y - 0.02 * 100.0 / 0.5 * (2.0 / 3.0) * 0.75).abs() < 1e-12);
        assert_eq!(f.acceleration(DVec2::new(1.0, 0.5), n), DVec2::ZERO);
        assert_eq!(f.acceleration(DVec2::new(0.0, -0.1), n), DVec2::ZERO);
        assert_eq!(f.acceleration(DVec2::new(0.0, 2.0), n), DVec2::ZERO);
        // Continuous at s = 2/3 and s = 1.
        let g = |s: f64| f.acceleration(DVec2::new(0.0, s), n).y * s;
        assert!((g(2.0 / 3.0 - 1e-9) - g(2.0 / 3.0 + 1e-9)).abs() < 1e-6);
        assert!((g(1.0 - 1e-9) - g(1.0 + 1e-9)).abs() < 1e-6);
    }
}
