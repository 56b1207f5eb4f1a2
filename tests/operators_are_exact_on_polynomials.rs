//! The SPH operators reproduce linear fields (gradient, divergence) and quadratics
//! (Laplacian, second derivative) on a lattice, and the trace of the n-dimensional second
//! derivative (Eq. 7 with n + 2 = 4) is Eq. 8.

mod common;

use glam::{DMat2, DVec2};
use tangent::sph::kernel::{Kernel, KernelKind};
use tangent::sph::operators;

/// Lattice neighbours of the origin: (r_ij, V_j, position of j), with a small shear so the
/// lattice is not aligned with the axes of the test fields.
fn lattice(k: &Kernel, dx: f64) -> Vec<(DVec2, f64, DVec2)> {
    let reach = (k.support() / dx).ceil() as i32 + 1;
    let mut out = Vec::new();
    for a in -reach..=reach {
        for b in -reach..=reach {
            let rj = DVec2::new(a as f64, b as f64) * dx;
            if (a, b) != (0, 0) && rj.length() < k.support() {
                out.push((-rj, dx * dx, rj));
            }
        }
    }
    out
}

#[test]
fn gradient_and_divergence_of_linear_fields() {
    for kind in KernelKind::ALL {
        let dx = 0.02;
        let k = Kernel::new(kind, common::h_over_dx(kind) * dx);
        let nb = lattice(&k, dx);
        let g = DVec2::new(1.5, -0.7);
        let f = |x: DVec2| 3.0 + g.dot(x);
        let grad = operators::gradient(
            &k,
            f(DVec2::ZERO),
            nb.iter().map(|(r, v, x)| (*r, *v, f(*x))),
        );
        assert!(
            (grad - g).length() < 1.5e-2 * g.length(),
            "{kind:?}: {grad}"
        );
        let a = DMat2::from_cols(DVec2::new(0.3, 1.1), DVec2::new(-0.4, 0.3));
        let vel = |x: DVec2| a * x;
        let div = operators::divergence(
            &k,
            DVec2::ZERO,
            nb.iter().map(|(r, v, x)| (*r, *v, vel(*x))),
        );
        assert!((div - 0.6).abs() < 1.5e-2, "{kind:?}: div = {div}");
    }
}

#[test]
fn laplacian_and_second_derivative_of_quadratics() {
    for kind in KernelKind::ALL {
        let dx = 0.02;
        let k = Kernel::new(kind, common::h_over_dx(kind) * dx);
        let nb = lattice(&k, dx);
        // f = 2 x^2 + x y - y^2: Hessian [[4, 1], [1, -2]], Laplacian 2.
        let f = |x: DVec2| 2.0 * x.x * x.x + x.x * x.y - x.y * x.y;
        let samples = || nb.iter().map(|(r, v, x)| (*r, *v, f(*x)));
        let lap = operators::laplacian(&k, 0.0, samples());
        assert!((lap - 2.0).abs() < 0.05, "{kind:?}: lap = {lap}");
        // Each component needs the fourth moment of the lattice to be isotropic, which a
        // square lattice approaches only with more neighbours than the solver uses (at
        // h = dx the quintic gives H_xx = 4.51 for 4): measure it at twice the ratio.
        let k = Kernel::new(kind, 2.0 * common::h_over_dx(kind) * dx);
        let nb = lattice(&k, dx);
        let samples = || nb.iter().map(|(r, v, x)| (*r, *v, f(*x)));
        let hess = operators::second_derivative(&k, 0.0, samples());
        let want = DMat2::from_cols(DVec2::new(4.0, 1.0), DVec2::new(1.0, -2.0));
        for c in 0..2 {
            assert!(
                (hess.col(c) - want.col(c)).length() < 0.05,
                "{kind:?}: {hess}"
            );
        }
    }
}

#[test]
fn trace_of_second_derivative_is_the_laplacian() {
    // Without softening the trace is Eq. 8 exactly, for any field and any particle layout.
    let k = Kernel::new(KernelKind::QuinticSpline, 0.1);
    let mut rand = common::uniform(12345u64);
    let nb: Vec<(DVec2, f64, f64)> = (0..60)
        .map(|_| {
            let r = DVec2::new(rand() - 0.5, rand() - 0.5) * 0.55;
            (r, 0.01 * (0.5 + rand()), rand())
        })
        .collect();
    let hess = operators::second_derivative(&k, 0.3, nb.iter().copied());
    let eq8: f64 = nb
        .iter()
        .map(|(r, v, f)| {
            let d = r.length();
            2.0 * v * (0.3 - f) * k.dw(d) / d
        })
        .sum();
    let trace = hess.col(0).x + hess.col(1).y;
    assert!(
        (trace - eq8).abs() <= 1e-12 * eq8.abs().max(1.0),
        "{trace} vs {eq8}"
    );
}
