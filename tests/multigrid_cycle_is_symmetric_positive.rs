//! The multigrid V-cycle, as an operator M, is symmetric (x^T M y = y^T M x to round-off)
//! and positive on the range of the pressure matrix (x^T M x > 0 for mean-free x), so it
//! is a valid preconditioner for CG; on a closed cavity and on a doubly periodic box.

mod common;

use tangent::Scene;
use tangent::cpu::CpuSolver;
use tangent::cpu::multigrid::{AggregateGrid, Multigrid};
use tangent::cpu::ppe::{dot, remove_mean};

/// Mean-free pseudo-random vectors from a fixed seed.
fn vectors(n: usize, count: usize) -> Vec<Vec<f64>> {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    (0..count)
        .map(|_| {
            let mut v: Vec<f64> = (0..n)
                .map(|_| {
                    state ^= state << 13;
                    state ^= state >> 7;
                    state ^= state << 17;
                    (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
                })
                .collect();
            remove_mean(&mut v);
            v
        })
        .collect()
}

fn check(name: &str, solver: &CpuSolver) {
    let sys = common::pressure_system(solver);
    let a = &sys.matrix;
    let mg = Multigrid::new(
        a,
        &solver.particles.position,
        &AggregateGrid::for_scene(&solver.scene),
    )
    .unwrap();
    let vs = vectors(a.n(), 8);
    let applied: Vec<Vec<f64>> = vs
        .iter()
        .map(|v| {
            let mut z = vec![0.0; v.len()];
            mg.apply(a, v, &mut z);
            z
        })
        .collect();
    let mut worst = 0.0f64;
    let mut least = f64::INFINITY;
    for i in 0..vs.len() {
        let energy = dot(&vs[i], &applied[i]);
        least = least.min(energy / dot(&vs[i], &vs[i]));
        for j in 0..i {
            let (xy, yx) = (dot(&vs[i], &applied[j]), dot(&vs[j], &applied[i]));
            let scale = (dot(&vs[i], &vs[i]) * dot(&applied[j], &applied[j])).sqrt();
            worst = worst.max((xy - yx).abs() / scale);
        }
    }
    println!("{name}: asymmetry {worst:.1e}, least x^T M x / x^T x {least:.3e}");
    assert!(
        worst < 1e-12,
        "{name}: x^T M y - y^T M x relative {worst:e}"
    );
    assert!(least > 0.0, "{name}: x^T M x / x^T x = {least:e}");
}

#[test]
fn the_cycle_is_symmetric_and_positive() {
    check(
        "cavity",
        &common::cavity_after(3, &["resolution.particles=41"]),
    );
    let case = common::repo().join("cases/taylor-green.toml");
    let scene = Scene::load(&case, &["output.vtk=false".to_string()]).unwrap();
    check("taylor-green", &CpuSolver::new(scene));
}
