//! A dispatch of more workgroups than the device allows along one dimension is spread over
//! x and y, and every shader reads its flat index back from the two: a GPU run whose
//! passes spread every dispatch past 3 workgroups gives the unspread run's state bit for
//! bit, in the cavity (MBT ghosts, shifting, reordering every step), in the driven cylinder
//! flow (the fringe, its force, the mean velocity), under a rival wall force, and with the
//! multigrid preconditioner (its cell sort, levels and cycle).

mod common;

use tangent::Scene;
use tangent::gpu::AdapterChoice;
use tangent::gpu::passes::workgroups_per_dimension;
use tangent::gpu::solver::GpuSolver;

/// Lowered far below the device's limit (65535 on most), so that a scene of a thousand
/// particles spreads its dispatches over several rows, most with workgroups to spare.
const SPREAD_PAST: u32 = 3;

/// A solver whose passes are made again under `per_dimension`, or under the device's own
/// limit where that is `None`; both go through the same rebuild, so that they differ in
/// the dispatch grids alone.
fn solver(scene: &Scene, per_dimension: Option<u32>) -> GpuSolver {
    let mut s = GpuSolver::new(scene.clone(), &AdapterChoice::Best).unwrap();
    if let Some(limit) = per_dimension {
        s.ctx.limits.max_compute_workgroups_per_dimension = limit;
    }
    // Makes every pass again (with the rows, which the first step grows back), so that
    // they read the limit above.
    s.shrink_rows().unwrap();
    s.set_reorder_every(1);
    s
}

fn spread_equals_unspread(scene: &Scene, steps: usize) {
    let mut plain = solver(scene, None);
    let mut spread = solver(scene, Some(SPREAD_PAST));
    assert_eq!(workgroups_per_dimension(&spread.ctx), SPREAD_PAST);
    assert!(
        workgroups_per_dimension(&plain.ctx) > 64,
        "the device's own limit leaves a thousand particles unspread"
    );
    for step in 1..=steps {
        let (a, b) = (plain.step().unwrap(), spread.step().unwrap());
        assert_eq!(a.dt, b.dt, "{}: dt at step {step}", scene.name);
        assert_eq!(
            a.pcg.iterations, b.pcg.iterations,
            "{}: PCG iterations at step {step}",
            scene.name
        );
    }
    assert_eq!(plain.force, spread.force, "{}: the body force", scene.name);
    assert_eq!(plain.forcing, spread.forcing, "{}: the forcing", scene.name);
    assert_eq!(
        plain.shifting_force, spread.shifting_force,
        "{}: the shifting force",
        scene.name
    );
    let p = plain.download().unwrap().clone();
    let q = spread.download().unwrap();
    assert_eq!(p.position, q.position, "{}: positions", scene.name);
    assert_eq!(p.velocity, q.velocity, "{}: velocities", scene.name);
    assert_eq!(p.pressure, q.pressure, "{}: pressures", scene.name);
}

#[test]
fn spread_dispatches_give_the_unspread_run_bit_for_bit() {
    if common::gpu("spread_dispatches_give_the_unspread_run_bit_for_bit").is_none() {
        return;
    }
    spread_equals_unspread(&common::cavity(&["resolution.particles=31"]), 4);
    let cylinder = common::repo().join("cases/cylinder-re20.toml");
    let cylinder = Scene::load(&cylinder, &["resolution.particles=55".to_string()]).unwrap();
    assert!(cylinder.drive.is_some() && cylinder.fringe.is_some());
    spread_equals_unspread(&cylinder, 3);
    spread_equals_unspread(
        &common::cavity(&[
            "resolution.particles=31",
            "sph.wall_treatment=\"lennard-jones\"",
        ]),
        3,
    );
    spread_equals_unspread(
        &common::cavity(&[
            "resolution.particles=31",
            "solver.preconditioner=\"multigrid\"",
        ]),
        3,
    );
}
