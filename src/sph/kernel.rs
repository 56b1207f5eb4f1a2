//! Smoothing kernels in their 2D normalisation (DESIGN.md §4).
//!
//! Every kernel is written as `W(r) = sigma(h) f(q)` with `q = r / h`, compact support
//! `kappa h`. `dw` is `dW/dr` (negative inside the support), which is what the operators of
//! [`crate::sph::operators`] need.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The default softening of `1/r` in the Laplacian, as a fraction of h (case key
/// `sph.laplacian_softening`). Two distinct particles (or a
/// particle and a ghost) are never closer than about dx / 2, so eta only guards the
/// division. Morris et al.'s eta = 0.1 h biases the Laplacian by -1 % at the nearest
/// neighbours (r = h = dx): the plate flows measured a viscosity 0.6 % low at every
/// resolution, a floor of 0.4 % in the Poiseuille error. At 0.01 h the bias is 1e-4.
pub const ETA_OVER_H: f64 = 0.01;

/// The kernel families a scene can name (`[sph] kernel = "..."`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum KernelKind {
    /// Quintic spline of the seed paper, Eq. 1 (support 3h). The default.
    #[default]
    QuinticSpline,
    /// Cubic spline (support 2h).
    CubicSpline,
    /// Wendland C2 (support 2h).
    WendlandC2,
}

impl KernelKind {
    pub const ALL: [KernelKind; 3] = [
        KernelKind::QuinticSpline,
        KernelKind::CubicSpline,
        KernelKind::WendlandC2,
    ];

    /// Support radius in units of h.
    pub fn kappa(self) -> f64 {
        match self {
            KernelKind::QuinticSpline => 3.0,
            KernelKind::CubicSpline | KernelKind::WendlandC2 => 2.0,
        }
    }

    /// The word a case file uses for this kernel.
    pub fn name(self) -> &'static str {
        match self {
            KernelKind::QuinticSpline => "quintic-spline",
            KernelKind::CubicSpline => "cubic-spline",
            KernelKind::WendlandC2 => "wendland-c2",
        }
    }
}

/// A kernel with its smoothing length fixed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kernel {
    pub kind: KernelKind,
    pub h: f64,
    /// eta / h, the softening of 1/r in the Laplacian
    /// ([`crate::sph::operators::laplacian_weight`]).
    pub softening: f64,
    sigma: f64,
}

impl Kernel {
    pub fn new(kind: KernelKind, h: f64) -> Self {
        let sigma = match kind {
            KernelKind::QuinticSpline => 7.0 / (478.0 * PI * h * h),
            KernelKind::CubicSpline => 10.0 / (7.0 * PI * h * h),
            KernelKind::WendlandC2 => 7.0 / (4.0 * PI * h * h),
        };
        Kernel {
            kind,
            h,
            softening: ETA_OVER_H,
            sigma,
        }
    }

    /// The same kernel with the Laplacian's softening eta = `softening` h.
    pub fn with_softening(self, softening: f64) -> Self {
        Kernel { softening, ..self }
    }

    /// Support radius kappa h.
    pub fn support(&self) -> f64 {
        self.kind.kappa() * self.h
    }

    /// W(r).
    pub fn w(&self, r: f64) -> f64 {
        let q = r / self.h;
        self.sigma
            * match self.kind {
                KernelKind::QuinticSpline => {
                    let a = (3.0 - q).max(0.0);
                    let b = (2.0 - q).max(0.0);
                    let c = (1.0 - q).max(0.0);
                    a.powi(5) - 6.0 * b.powi(5) + 15.0 * c.powi(5)
                }
                KernelKind::CubicSpline => {
                    if q < 1.0 {
                        1.0 - 1.5 * q * q + 0.75 * q * q * q
                    } else if q < 2.0 {
                        0.25 * (2.0 - q).powi(3)
                    } else {
                        0.0
                    }
                }
                KernelKind::WendlandC2 => {
                    if q < 2.0 {
                        (1.0 - 0.5 * q).powi(4) * (2.0 * q + 1.0)
                    } else {
                        0.0
                    }
                }
            }
    }

    /// dW/dr (zero at r = 0 and outside the support, negative in between).
    pub fn dw(&self, r: f64) -> f64 {
        let q = r / self.h;
        let d = match self.kind {
            KernelKind::QuinticSpline => {
                let a = (3.0 - q).max(0.0);
                let b = (2.0 - q).max(0.0);
                let c = (1.0 - q).max(0.0);
                -5.0 * (a.powi(4) - 6.0 * b.powi(4) + 15.0 * c.powi(4))
            }
            KernelKind::CubicSpline => {
                if q < 1.0 {
                    -3.0 * q + 2.25 * q * q
                } else if q < 2.0 {
                    -0.75 * (2.0 - q).powi(2)
                } else {
                    0.0
                }
            }
            KernelKind::WendlandC2 => {
                if q < 2.0 {
                    // d/dq [(1 - q/2)^4 (2q + 1)] = -5 q (1 - q/2)^3
                    -5.0 * q * (1.0 - 0.5 * q).powi(3)
                } else {
                    0.0
                }
            }
        };
        self.sigma * d / self.h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivative_matches_finite_difference() {
        for kind in KernelKind::ALL {
            let k = Kernel::new(kind, 0.7);
            for i in 1..60 {
                let r = i as f64 * k.support() / 61.0;
                let e = 1e-6;
                let fd = (k.w(r + e) - k.w(r - e)) / (2.0 * e);
                assert!(
                    (fd - k.dw(r)).abs() < 1e-6 * k.w(0.0).abs(),
                    "{kind:?} r={r}"
                );
            }
        }
    }
}
