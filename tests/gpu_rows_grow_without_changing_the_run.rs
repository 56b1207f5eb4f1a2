//! When the GPU's neighbour rows outgrow their buffer, the step is redone with a larger
//! one and the run goes on as if the buffer had been large enough from the start: the same
//! state bit for bit, and once grown the same device memory to within the rows' room (the
//! buffers that bind the rows are made again, not counted twice), also where the step
//! redone gathers the fluid in cell order first.

mod common;

use tangent::gpu::AdapterChoice;
use tangent::gpu::solver::GpuSolver;

/// Two GPU solvers of one small cavity: the one whose rows fit, the one made to grow them.
fn fits_and_grows() -> (GpuSolver, GpuSolver) {
    let scene = common::cavity(&["resolution.particles=31"]);
    let fits = GpuSolver::new(scene.clone(), &AdapterChoice::Best).unwrap();
    let grows = GpuSolver::new(scene, &AdapterChoice::Best).unwrap();
    (fits, grows)
}

/// Steps both and holds them to the same dt and PCG iterations each step; `before(step,
/// grows)` acts on the growing one first.
fn step_both(
    fits: &mut GpuSolver,
    grows: &mut GpuSolver,
    steps: u64,
    before: impl Fn(u64, &mut GpuSolver),
) {
    for step in 1..=steps {
        before(step, grows);
        let (a, b) = (fits.step().unwrap(), grows.step().unwrap());
        assert_eq!(a.dt, b.dt, "step {step}");
        assert_eq!(a.pcg.iterations, b.pcg.iterations, "step {step}");
    }
    assert_eq!((fits.rows_regrown, grows.rows_regrown), (0, 1));
}

fn assert_same_state(fits: &mut GpuSolver, grows: &mut GpuSolver) {
    let (p, q) = (fits.download().unwrap().clone(), grows.download().unwrap());
    assert_eq!(p.position, q.position);
    assert_eq!(p.velocity, q.velocity);
    assert_eq!(p.pressure, q.pressure);
}

#[test]
fn a_run_whose_rows_grow_equals_one_whose_rows_fit() {
    if common::gpu("a_run_whose_rows_grow_equals_one_whose_rows_fit").is_none() {
        return;
    }
    let (mut fits, mut grows) = fits_and_grows();
    let full = grows.device_bytes();
    grows.shrink_rows().unwrap();
    assert!(grows.device_bytes() < full, "the shrunk rows hold less");
    step_both(&mut fits, &mut grows, 3, |_, _| {});
    let (a, b) = (fits.device_bytes() as f64, grows.device_bytes() as f64);
    assert!((b / a - 1.0).abs() < 0.01, "{b} bytes grown, {a} fitting");
    assert_same_state(&mut fits, &mut grows);
}

#[test]
fn rows_that_grow_on_a_reordering_step_leave_the_run_as_it_was() {
    if common::gpu("rows_that_grow_on_a_reordering_step_leave_the_run_as_it_was").is_none() {
        return;
    }
    let (mut fits, mut grows) = fits_and_grows();
    // Every other step gathers the fluid in the order of the step before: step 3 does.
    fits.set_reorder_every(2);
    grows.set_reorder_every(2);
    step_both(&mut fits, &mut grows, 5, |step, grows| {
        if step == 3 {
            grows.shrink_rows().unwrap();
        }
    });
    assert_same_state(&mut fits, &mut grows);
}
