//! SPH operators of DESIGN.md §4 (seed Eqs. 6-8), written over a stream of neighbour
//! samples so that real neighbours and MBT ghosts go through the same code.
//!
//! A sample is `(r_ij, V_j, f_j)` with `r_ij = r_i - r_j`; ghosts are samples like any other.

pub use super::kernel::ETA_OVER_H;
use super::kernel::Kernel;
use glam::{DMat2, DVec2};

/// grad_i W_ij = (r_ij / r) W'(r); zero at r = 0.
#[inline]
pub fn grad_w(kernel: &Kernel, rij: DVec2) -> DVec2 {
    let r = rij.length();
    if r <= 0.0 {
        DVec2::ZERO
    } else {
        rij * (kernel.dw(r) / r)
    }
}

/// The Laplacian weight `2 W'(r) r / (r^2 + eta^2)` of Eq. 8 (softened where r -> 0).
#[inline]
pub fn laplacian_weight(kernel: &Kernel, r: f64) -> f64 {
    let eta = kernel.softening * kernel.h;
    2.0 * kernel.dw(r) * r / (r * r + eta * eta)
}

/// Eq. 6: <grad f>_i = sum_j V_j (f_j - f_i) grad_i W_ij.
pub fn gradient(
    kernel: &Kernel,
    fi: f64,
    samples: impl Iterator<Item = (DVec2, f64, f64)>,
) -> DVec2 {
    samples.fold(DVec2::ZERO, |acc, (rij, vj, fj)| {
        acc + grad_w(kernel, rij) * (vj * (fj - fi))
    })
}

/// <grad v>_i as the matrix (d v^a / d x^b) = sum_j V_j (v_j - v_i)^a (grad_i W_ij)^b.
pub fn vector_gradient(
    kernel: &Kernel,
    vi: DVec2,
    samples: impl Iterator<Item = (DVec2, f64, DVec2)>,
) -> DMat2 {
    samples.fold(DMat2::ZERO, |acc, (rij, vj, fj)| {
        let g = grad_w(kernel, rij) * vj;
        let dv = fj - vi;
        // DMat2 is column-major: column b holds d/dx^b.
        acc + DMat2::from_cols(dv * g.x, dv * g.y)
    })
}

/// <div v>_i = sum_j V_j (v_j - v_i) . grad_i W_ij.
pub fn divergence(
    kernel: &Kernel,
    vi: DVec2,
    samples: impl Iterator<Item = (DVec2, f64, DVec2)>,
) -> f64 {
    samples.fold(0.0, |acc, (rij, vj, fj)| {
        acc + vj * (fj - vi).dot(grad_w(kernel, rij))
    })
}

/// Eq. 8: <lap f>_i = 2 sum_j V_j (f_i - f_j) W'(r_ij) / r_ij, softened by eta.
pub fn laplacian(
    kernel: &Kernel,
    fi: f64,
    samples: impl Iterator<Item = (DVec2, f64, f64)>,
) -> f64 {
    samples.fold(0.0, |acc, (rij, vj, fj)| {
        acc + vj * (fi - fj) * laplacian_weight(kernel, rij.length())
    })
}

/// Eq. 8 applied to each component of a vector field.
pub fn vector_laplacian(
    kernel: &Kernel,
    vi: DVec2,
    samples: impl Iterator<Item = (DVec2, f64, DVec2)>,
) -> DVec2 {
    samples.fold(DVec2::ZERO, |acc, (rij, vj, fj)| {
        acc + (vi - fj) * (vj * laplacian_weight(kernel, rij.length()))
    })
}

/// Eq. 7 in n dimensions (here n = 2, so the constant is n + 2 = 4):
/// <d2 f / dx^l dx^m>_i = sum_j V_j (f_i - f_j) (1/r) ((n+2) r^l r^m / r^2 - delta^lm) W'.
/// Its trace is Eq. 8 without softening.
pub fn second_derivative(
    kernel: &Kernel,
    fi: f64,
    samples: impl Iterator<Item = (DVec2, f64, f64)>,
) -> DMat2 {
    const N_PLUS_2: f64 = 4.0;
    samples.fold(DMat2::ZERO, |acc, (rij, vj, fj)| {
        let r = rij.length();
        if r <= 0.0 {
            return acc;
        }
        let e = rij / r;
        let outer = DMat2::from_cols(e * e.x, e * e.y) * N_PLUS_2 - DMat2::IDENTITY;
        acc + outer * (vj * (fi - fj) * kernel.dw(r) / r)
    })
}

/// Shepard sum C_i = sum_j V_j W_ij, the particle's own term included by the caller.
pub fn shepard(kernel: &Kernel, samples: impl Iterator<Item = (DVec2, f64)>) -> f64 {
    samples.fold(0.0, |acc, (rij, vj)| acc + vj * kernel.w(rij.length()))
}
