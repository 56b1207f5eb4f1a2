//! The device's multigrid builds the CPU twin's levels (each particle in the same level-1
//! cell, the same cells left out, every stencil within f32 round-off) and, as the CG's
//! preconditioner, solves the pressure system to faer's sparse Cholesky within 1e-4 in a
//! few iterations, on a closed cavity and on periodic domains (Taylor-Green: both axes;
//! Poiseuille: one).

mod common;

use tangent::Scene;
use tangent::cpu::CpuSolver;
use tangent::cpu::multigrid::{AggregateGrid, Multigrid as CpuMultigrid};
use tangent::cpu::ppe::cholesky_solve;
use tangent::gpu::GpuContext;
use tangent::gpu::passes::PcgLimits;
use tangent::gpu::state::Scales;

fn shipped(name: &str, steps: usize) -> CpuSolver {
    let case = common::repo().join(format!("cases/{name}.toml"));
    let scene = Scene::load(&case, &["output.vtk=false".to_string()]).expect("the case loads");
    let mut solver = CpuSolver::new(scene);
    for _ in 0..steps {
        solver.step().expect("a step");
    }
    solver
}

fn check(ctx: &GpuContext, name: &str, solver: &CpuSolver) {
    let s = &solver.scene;
    let sys = common::pressure_system(solver);
    let exact = cholesky_solve(&sys.matrix, &sys.rhs).unwrap();
    let cpu = CpuMultigrid::new(
        &sys.matrix,
        &solver.particles.position,
        &AggregateGrid::for_scene(s),
    )
    .unwrap();
    let d = common::device_system(ctx, solver, false);
    let (state, mg) = (&d.state, &d.multigrid);

    // Level 1's cells, level by level the stencils.
    let cells = mg.read_cells(ctx).unwrap();
    assert_eq!(cells.as_slice(), cpu.cell_of(), "{name}: level-1 cells");
    let device = mg.read_levels(ctx).unwrap();
    assert_eq!(device.len(), cpu.levels().len(), "{name}: levels");
    assert_eq!(mg.coarsest_rows(), cpu.coarsest_rows());
    for (k, (d, c)) in device.iter().zip(cpu.levels()).enumerate() {
        assert_eq!(d.dims, c.dims, "{name}, level {}", k + 1);
        let largest = c.stencil.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut worst = 0.0f64;
        for cell in 0..c.cells() {
            assert_eq!(
                d.inv_diag[cell] > 0.0,
                c.kept(cell),
                "{name}, level {}: cell {cell} kept on one side only",
                k + 1
            );
        }
        for (a, b) in d.stencil.iter().zip(&c.stencil) {
            worst = worst.max((*a as f64 - b).abs());
        }
        eprintln!(
            "{name}, level {}: {:?} cells, worst stencil difference {:.1e} of the largest",
            k + 1,
            c.dims,
            worst / largest
        );
        assert!(worst <= 1e-5 * largest, "{name}, level {}", k + 1);
    }

    let limits = PcgLimits {
        tolerance: 1e-5,
        max_iterations: 500,
        check_every: 1,
    };
    let report = d
        .pcg
        .solve(ctx, state, &d.buffers, &d.bind, limits, Some(mg))
        .unwrap();
    assert!(report.converged, "{name}: {report:?}");
    let u = Scales::of(s).speed;
    let p = state
        .read_scalar(ctx, &state.pressure, s.density * u * u)
        .unwrap();
    let err = common::relative_difference(&p, &exact);
    eprintln!(
        "{name}: {} unknowns, {} iterations, relative difference from Cholesky {err:.2e}",
        exact.len(),
        report.iterations
    );
    assert!(err < 1e-4, "{name}: {err}");
    assert!(report.iterations <= 25, "{name}: {report:?}");
}

#[test]
fn device_multigrid_matches_its_twin() {
    let Some(ctx) = common::gpu("device_multigrid_matches_its_twin") else {
        return;
    };
    check(
        &ctx,
        "cavity",
        &common::cavity_after(20, &["resolution.particles=31"]),
    );
    check(
        &ctx,
        "cavity, four levels",
        &common::cavity_after(3, &["resolution.particles=121"]),
    );
    check(&ctx, "taylor-green", &shipped("taylor-green", 3));
    check(&ctx, "poiseuille", &shipped("poiseuille", 3));
}
