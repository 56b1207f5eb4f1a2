//! Throughput of one CPU step of the cavity (particle-steps per second) and of its
//! stages (the pressure solve with each preconditioner, and one multigrid V-cycle), at two
//! resolutions; and the multigrid's build and V-cycle on the cavity's pressure equation at
//! about 10 000 and 100 000 particles. Run with `cargo bench --bench cpu_step`.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::path::Path;
use std::time::Duration;
use tangent::Scene;
use tangent::cpu::CpuSolver;
use tangent::cpu::multigrid::{AggregateGrid, Multigrid};
use tangent::cpu::ppe::{
    AGGREGATE_SPACINGS, CoarseCorrection, Preconditioning, PressureSystem, assemble, pcg,
    pcg_preconditioned, pcg_with,
};
use tangent::cpu::stages::{Neighbourhood, divergence, viscous};

/// The cavity with `n` particles across after `steps` steps, solved with `preconditioner`.
fn cavity_after(n: u32, steps: usize, preconditioner: &str) -> CpuSolver {
    let case = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/cavity-re100.toml");
    let scene = Scene::load(
        &case,
        &[
            format!("resolution.particles={n}"),
            "output.vtk=false".into(),
            format!("solver.preconditioner=\"{preconditioner}\""),
        ],
    )
    .unwrap();
    let mut solver = CpuSolver::new(scene);
    for _ in 0..steps {
        solver.step().unwrap();
    }
    solver
}

/// Past the start-up transient, so the PCG warm start is representative.
fn cavity(n: u32) -> CpuSolver {
    cavity_after(n, 50, "jacobi")
}

/// The pressure equation of the solver's next step.
fn pressure_system(solver: &CpuSolver) -> PressureSystem {
    let s = &solver.scene;
    let (nl, gl) = solver.neighbourhood().unwrap();
    let nb = Neighbourhood::of(solver, &nl, &gl);
    let dt = solver.next_dt();
    let v_star = viscous(&nb, s.nu(), s.body_force, dt);
    let div = divergence(&nb, &v_star);
    assemble(&nb, &div, dt, s.density, s.body_force)
}

fn step(c: &mut Criterion) {
    let mut group = c.benchmark_group("cavity_step");
    group.sample_size(10);
    for n in [41u32, 81] {
        let mut solver = cavity(n);
        group.throughput(Throughput::Elements(solver.particles.len() as u64));
        group.bench_function(BenchmarkId::from_parameter(n), |b| {
            b.iter(|| solver.step().unwrap())
        });
    }
    group.finish();
}

fn stages(c: &mut Criterion) {
    let solver = cavity(81);
    let s = &solver.scene;
    let mut group = c.benchmark_group("cavity81_stage");
    group.sample_size(10);
    group.bench_function("neighbours_and_ghosts", |b| {
        b.iter(|| solver.neighbourhood().unwrap())
    });
    let (nl, gl) = solver.neighbourhood().unwrap();
    let nb = Neighbourhood::of(&solver, &nl, &gl);
    let dt = solver.next_dt();
    group.bench_function("viscous", |b| {
        b.iter(|| viscous(&nb, s.nu(), s.body_force, dt))
    });
    let v_star = viscous(&nb, s.nu(), s.body_force, dt);
    let div = divergence(&nb, &v_star);
    group.bench_function("assemble", |b| {
        b.iter(|| assemble(&nb, &div, dt, s.density, s.body_force))
    });
    let sys = assemble(&nb, &div, dt, s.density, s.body_force);
    group.bench_function("pcg_warm", |b| {
        b.iter(|| {
            let mut p = solver.particles.pressure.clone();
            pcg(&sys.matrix, &sys.rhs, &mut p, s.tolerance, s.max_iterations)
        })
    });
    // The two-level preconditioner's set-up (aggregates, Galerkin product, factorisation)
    // is paid every step, so it is timed with the solve.
    group.bench_function("pcg_warm_two_level", |b| {
        b.iter(|| {
            let coarse = CoarseCorrection::new(
                &sys.matrix,
                &solver.particles.position,
                AGGREGATE_SPACINGS * s.dx,
            )
            .unwrap();
            let mut p = solver.particles.pressure.clone();
            pcg_with(
                &sys.matrix,
                &sys.rhs,
                &mut p,
                Some(&coarse),
                s.tolerance,
                s.max_iterations,
            )
        })
    });
    // The multigrid's levels (aggregates, Galerkin products, the coarsest factorisation)
    // are rebuilt every step too.
    group.bench_function("pcg_warm_multigrid", |b| {
        b.iter(|| {
            let mg = Multigrid::new(
                &sys.matrix,
                &solver.particles.position,
                &AggregateGrid::for_scene(&solver.scene),
            )
            .unwrap();
            let mut p = solver.particles.pressure.clone();
            pcg_preconditioned(
                &sys.matrix,
                &sys.rhs,
                &mut p,
                Preconditioning::Multigrid(&mg),
                s.tolerance,
                s.max_iterations,
            )
        })
    });
    // One V-cycle alone, the unit a device version is compared by.
    let mg = Multigrid::new(
        &sys.matrix,
        &solver.particles.position,
        &AggregateGrid::for_scene(&solver.scene),
    )
    .unwrap();
    let mut z = vec![0.0; sys.rhs.len()];
    group.bench_function("multigrid_cycle", |b| {
        b.iter(|| mg.apply(&sys.matrix, &sys.rhs, &mut z))
    });
    group.finish();
}

/// The multigrid at the bench's particle counts: its build (aggregates, Galerkin products,
/// the coarsest factorisation), paid every step, and one V-cycle, paid every PCG iteration.
/// The equation's values do not change the work of either, so a few steps (with the
/// multigrid itself, the cheapest solve) stand in for the fifty of the other groups.
fn multigrid(c: &mut Criterion) {
    let mut group = c.benchmark_group("cavity_multigrid");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    for n in [100u32, 316] {
        let solver = cavity_after(n, 3, "multigrid");
        let sys = pressure_system(&solver);
        let grid = AggregateGrid::for_scene(&solver.scene);
        let position = &solver.particles.position;
        let rows = sys.rhs.len();
        group.throughput(Throughput::Elements(rows as u64));
        group.bench_function(BenchmarkId::new("build", rows), |b| {
            b.iter(|| Multigrid::new(&sys.matrix, position, &grid).unwrap())
        });
        let mg = Multigrid::new(&sys.matrix, position, &grid).unwrap();
        let mut z = vec![0.0; rows];
        group.bench_function(BenchmarkId::new("v_cycle", rows), |b| {
            b.iter(|| mg.apply(&sys.matrix, &sys.rhs, &mut z))
        });
    }
    group.finish();
}

criterion_group!(benches, step, stages, multigrid);
criterion_main!(benches);
