//! Every kernel integrates to one, vanishes outside its support, and on a lattice gives
//! sum V W = 1 and sum V r_ij (x) grad W = -I.

mod common;

use glam::DVec2;
use tangent::sph::kernel::{Kernel, KernelKind};
use tangent::sph::operators::grad_w;

#[test]
fn integral_is_one() {
    for kind in KernelKind::ALL {
        let k = Kernel::new(kind, 0.37);
        let n = 200_000;
        let dr = k.support() / n as f64;
        let total: f64 = (0..n)
            .map(|i| {
                let r = (i as f64 + 0.5) * dr;
                std::f64::consts::TAU * r * k.w(r) * dr
            })
            .sum();
        assert!((total - 1.0).abs() < 1e-8, "{kind:?}: {total}");
    }
}

#[test]
fn support_is_compact() {
    for kind in KernelKind::ALL {
        let k = Kernel::new(kind, 1.0);
        for r in [k.support(), k.support() * 1.0001, 2.0 * k.support()] {
            assert_eq!(k.w(r), 0.0, "{kind:?} at {r}");
            assert_eq!(k.dw(r), 0.0, "{kind:?} at {r}");
        }
        assert!(k.w(0.999 * k.support()) > 0.0);
        assert!(k.dw(0.5 * k.support()) < 0.0);
    }
}

#[test]
fn lattice_sums_are_partition_of_unity_and_minus_identity() {
    for kind in KernelKind::ALL {
        let dx = 0.01;
        let k = Kernel::new(kind, common::h_over_dx(kind) * dx);
        let reach = (k.support() / dx).ceil() as i32 + 1;
        let mut shepard = 0.0;
        let mut m = [[0.0f64; 2]; 2];
        let mut grad_sum = DVec2::ZERO;
        for a in -reach..=reach {
            for b in -reach..=reach {
                let rij = -DVec2::new(a as f64, b as f64) * dx;
                let v = dx * dx;
                shepard += v * k.w(rij.length());
                let g = grad_w(&k, rij);
                grad_sum += v * g;
                for (p, row) in m.iter_mut().enumerate() {
                    for (q, e) in row.iter_mut().enumerate() {
                        *e += v * rij[p] * g[q];
                    }
                }
            }
        }
        assert!(
            (shepard - 1.0).abs() < 5e-3,
            "{kind:?}: sum V W = {shepard}"
        );
        assert!(
            grad_sum.length() * dx < 1e-12,
            "{kind:?}: sum V grad W = {grad_sum}"
        );
        eprintln!("{kind:?}: sum V W = {shepard:.6}, moment = {:.6}", m[0][0]);
        let tol = 1.5e-2;
        assert!(
            (m[0][0] + 1.0).abs() < tol && (m[1][1] + 1.0).abs() < tol,
            "{kind:?}: {m:?}"
        );
        assert!(
            m[0][1].abs() < 1e-12 && m[1][0].abs() < 1e-12,
            "{kind:?}: {m:?}"
        );
    }
}
