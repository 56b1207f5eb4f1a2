//! Each GPU predictor and kernel-sum pass (`viscous`, `divergence` with and without the
//! density relaxation and as a further projection's source, `projection`, `wall_force`, `fringe`) and each reduction
//! (`fringe_force`, `shifting_force`, `max_speed`, `mean_velocity`) gives what its CPU twin gives on the same disordered input, ghosts and
//! a body force included, to f32 accuracy, and so does `shifting` under its tensile
//! correction; so do the free surface's passes (`free_surface`,
//! the Dirichlet assembly and its solve, `first_moment`, the renormalised projection and
//! the shifting at the surface) on a collapsing water column.

mod common;

use glam::DVec2;
use tangent::cpu::CpuSolver;
use tangent::cpu::ghosts::GhostLists;
use tangent::cpu::neighbours::NeighbourLists;
use tangent::cpu::ppe::{
    PressureSystem, accumulate_divergence, assemble, assemble_into, cholesky_solve_definite,
    correct_first_moment, pcg,
};
use tangent::cpu::stages::{
    Neighbourhood, ShiftParams, density_relaxation, divergence, free_surface, fringe, fringe_force,
    momentum_x, projection, renormalised_gradient, shifting, shifting_force, viscous, wall_force,
    without_body_force,
};
use tangent::gpu::GpuContext;
use tangent::gpu::buffers;
use tangent::gpu::passes::{
    Divergence, FirstMoment, FreeSurfacePass, FringeForce, FringePass, MaxSpeed, MeanVelocity,
    Multigrid, Pcg, PcgLimits, PpeAssemble, Projection, Shifting, ShiftingForce, Viscous,
    WallForcePass,
};
use tangent::gpu::state::{GpuState, Scales};
use tangent::sph::fringe::Fringe;

/// A cavity after 20 CPU steps: particles off the lattice, every ghost kind in use.
fn seeded() -> (CpuSolver, NeighbourLists, GhostLists, f64) {
    let solver = common::cavity_after(
        20,
        &["resolution.particles=31", "fluid.body_force=[1e-6, -2e-6]"],
    );
    let (nl, gl) = solver.neighbourhood().unwrap();
    let dt = solver.next_dt();
    (solver, nl, gl, dt)
}

/// The device's shift of the first `n` particles, m.
fn read_shift(ctx: &GpuContext, state: &GpuState, n: usize, scales: Scales) -> Vec<DVec2> {
    let raw: Vec<[f32; 2]> = buffers::read(ctx, &state.shift, n).unwrap();
    raw.iter()
        .map(|d| DVec2::new(d[0] as f64, d[1] as f64) * scales.length)
        .collect()
}

fn submit(ctx: &GpuContext, record: impl FnOnce(&mut wgpu::CommandEncoder)) {
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    record(&mut encoder);
    ctx.queue.submit([encoder.finish()]);
}

/// max |a - b| over max |b|.
fn relative<T: Copy>(a: &[T], b: &[T], norm: impl Fn(T, T) -> f64, size: impl Fn(T) -> f64) -> f64 {
    let largest = b.iter().map(|x| size(*x)).fold(0.0, f64::max);
    assert!(largest > 0.0);
    a.iter()
        .zip(b)
        .map(|(x, y)| norm(*x, *y))
        .fold(0.0, f64::max)
        / largest
}

#[test]
fn viscous_matches_its_twin() {
    let Some(ctx) = common::gpu("viscous_matches_its_twin") else {
        return;
    };
    let (solver, nl, gl, dt) = seeded();
    let s = &solver.scene;
    let cpu = viscous(
        &Neighbourhood::of(&solver, &nl, &gl),
        s.nu(),
        s.body_force,
        dt,
    );
    let state = GpuState::upload(&ctx, s, &solver.particles, &nl, &gl, dt).unwrap();
    let pass = Viscous::new(&ctx, s.kernel.kind);
    let bind = pass.bind(&ctx, &state);
    submit(&ctx, |e| pass.record(e, &bind, &state));
    let gpu = state
        .read_velocity(&ctx, &state.v_star, Scales::of(s))
        .unwrap();
    // The increments dt (nu lap v + F) are what the pass computes.
    let v = &solver.particles.velocity;
    let inc = |w: &[DVec2]| -> Vec<DVec2> { w.iter().zip(v).map(|(a, b)| *a - *b).collect() };
    let worst = relative(
        &inc(&gpu),
        &inc(&cpu),
        |a, b| (a - b).length(),
        |b| b.length(),
    );
    eprintln!("viscous: worst difference {worst:.2e} of the largest increment");
    assert!(worst < 1e-3, "{worst}");
}

/// The divergence pass against its twins, with the density relaxation's share `alpha`.
fn divergence_against_its_twin(name: &str, alpha: f64) {
    let Some(ctx) = common::gpu(name) else {
        return;
    };
    let (solver, nl, gl, dt) = seeded();
    let s = &solver.scene;
    let nb = Neighbourhood::of(&solver, &nl, &gl);
    let v_star = viscous(&nb, s.nu(), s.body_force, dt);
    let mut cpu = divergence(&nb, &v_star);
    if alpha > 0.0 {
        let plain = cpu.clone();
        density_relaxation(&nb, &mut cpu, alpha, dt);
        let moved = cpu.iter().zip(&plain).filter(|(a, b)| a != b).count();
        assert!(moved > solver.particles.n_fluid / 2, "{moved}");
    }
    let state = GpuState::upload(&ctx, s, &solver.particles, &nl, &gl, dt).unwrap();
    let scales = Scales::of(s);
    state.write_v_star(&ctx, &v_star, scales);
    let pass = Divergence::new(&ctx, s.kernel.kind, None, alpha);
    let bind = pass.bind(&ctx, &state);
    submit(&ctx, |e| pass.record(e, &bind, &state));
    let gpu = state
        .read_scalar(&ctx, &state.divergence, 1.0 / scales.time())
        .unwrap();
    let worst = relative(&gpu, &cpu, |a, b| (a - b).abs(), f64::abs);
    eprintln!("{name}: worst difference {worst:.2e} of the largest source");
    assert!(worst < 1e-3, "{worst}");
}

#[test]
fn divergence_matches_its_twin() {
    divergence_against_its_twin("divergence_matches_its_twin", 0.0);
}

#[test]
fn divergence_with_density_relaxation_matches_its_twin() {
    divergence_against_its_twin("divergence_with_density_relaxation_matches_its_twin", 0.1);
}

/// A further projection's source (`solver.projections`): the divergence of the velocity
/// the first projection left, with the density relaxation, taken into the right-hand side.
#[test]
fn accumulated_divergence_matches_its_twin() {
    let Some(ctx) = common::gpu("accumulated_divergence_matches_its_twin") else {
        return;
    };
    let alpha = 0.1;
    let (solver, nl, gl, dt) = seeded();
    let s = &solver.scene;
    let nb = Neighbourhood::of(&solver, &nl, &gl);
    let v_star = viscous(&nb, s.nu(), s.body_force, dt);
    let mut div = divergence(&nb, &v_star);
    density_relaxation(&nb, &mut div, alpha, dt);
    let mut sys = assemble(&nb, &div, dt, s.density, s.body_force);
    let mut pressure = solver.particles.pressure.clone();
    assert!(pcg(&sys.matrix, &sys.rhs, &mut pressure, 1e-10, 10_000).converged);
    let projected = projection(&nb, &v_star, &pressure, s.density, s.body_force, dt, false);
    let mut again = divergence(&nb, &projected);
    density_relaxation(&nb, &mut again, alpha, dt);
    let first = sys.rhs.clone();
    accumulate_divergence(&mut sys, &nb, &again, dt, s.density);

    let state = GpuState::upload(&ctx, s, &solver.particles, &nl, &gl, dt).unwrap();
    let scales = Scales::of(s);
    let rhs_scale = s.density * s.speed_scale * s.speed_scale;
    state.write_scalar(&ctx, &state.divergence, &first, rhs_scale);
    state.write_v_star(&ctx, &projected, scales);
    let pass = Divergence::accumulating(&ctx, s.kernel.kind, alpha);
    let bind = pass.bind(&ctx, &state);
    submit(&ctx, |e| pass.record(e, &bind, &state));
    let gpu = state
        .read_scalar(&ctx, &state.divergence, rhs_scale)
        .unwrap();
    let added = |b: &[f64]| -> Vec<f64> { b.iter().zip(&first).map(|(a, f)| a - f).collect() };
    let walls_kept = (solver.particles.n_fluid..gpu.len())
        .all(|i| (gpu[i] - first[i]).abs() <= 1e-6 * first[i].abs().max(1e-30));
    let worst = relative(
        &added(&gpu),
        &added(&sys.rhs),
        |a, b| (a - b).abs(),
        f64::abs,
    );
    eprintln!("accumulated divergence: worst difference {worst:.2e} of the largest addition");
    assert!(walls_kept, "the wall rows' right-hand sides changed");
    assert!(worst < 1e-3, "{worst}");
}

#[test]
fn projection_matches_its_twin() {
    let Some(ctx) = common::gpu("projection_matches_its_twin") else {
        return;
    };
    let (solver, nl, gl, dt) = seeded();
    let s = &solver.scene;
    let nb = Neighbourhood::of(&solver, &nl, &gl);
    let v_star = viscous(&nb, s.nu(), s.body_force, dt);
    let div = divergence(&nb, &v_star);
    let sys = assemble(&nb, &div, dt, s.density, s.body_force);
    let mut pressure = solver.particles.pressure.clone();
    assert!(pcg(&sys.matrix, &sys.rhs, &mut pressure, 1e-10, 10_000).converged);
    let cpu = projection(&nb, &v_star, &pressure, s.density, s.body_force, dt, false);

    let mut with_pressure = solver.particles.clone();
    with_pressure.pressure = pressure;
    let state = GpuState::upload(&ctx, s, &with_pressure, &nl, &gl, dt).unwrap();
    let scales = Scales::of(s);
    state.write_v_star(&ctx, &v_star, scales);
    let pass = Projection::new(&ctx, s.kernel.kind, None);
    let bind = pass.bind(&ctx, &state);
    submit(&ctx, |e| pass.record(e, &bind, &state));
    let gpu = state.read_velocity(&ctx, &state.v_star, scales).unwrap();
    let inc = |w: &[DVec2]| -> Vec<DVec2> { w.iter().zip(&v_star).map(|(a, b)| *a - *b).collect() };
    let worst = relative(
        &inc(&gpu),
        &inc(&cpu),
        |a, b| (a - b).length(),
        |b| b.length(),
    );
    eprintln!("projection: worst difference {worst:.2e} of the largest pressure correction");
    assert!(worst < 1e-3, "{worst}");
}

#[test]
fn wall_force_matches_its_twin() {
    let Some(ctx) = common::gpu("wall_force_matches_its_twin") else {
        return;
    };
    for treatment in ["lennard-jones", "monaghan"] {
        let set = format!("sph.wall_treatment=\"{treatment}\"");
        let solver = common::cavity_after(20, &["resolution.particles=31", &set]);
        let (nl, gl) = solver.neighbourhood().unwrap();
        let dt = solver.next_dt();
        let s = &solver.scene;
        let force = s.wall_force().expect("a rival treatment with a force");
        let cpu: Vec<DVec2> = wall_force(&Neighbourhood::of(&solver, &nl, &gl), force)
            .into_iter()
            .map(|a| a * dt)
            .collect();
        let state = GpuState::upload(&ctx, s, &solver.particles, &nl, &gl, dt).unwrap();
        let scales = Scales::of(s);
        state.write_v_star(&ctx, &vec![DVec2::ZERO; cpu.len()], scales);
        let pass = WallForcePass::new(&ctx, s.kernel.kind, &state, force, scales);
        submit(&ctx, |e| pass.record(e));
        let gpu = state.read_velocity(&ctx, &state.v_star, scales).unwrap();
        let worst = relative(&gpu, &cpu, |a, b| (a - b).length(), |b| b.length());
        eprintln!("{treatment}: worst difference {worst:.2e} of the largest dt a");
        assert!(worst < 1e-3, "{treatment}: {worst}");
    }
}

/// A band over the middle of the cavity, off the domain's corner, restoring a stream
/// across the lid's flow.
fn band_across(solver: &CpuSolver, dt: f64) -> Fringe {
    let s = &solver.scene;
    let (lo, hi) = (s.domain.min.x, s.domain.max.x);
    Fringe {
        start: lo + 0.3 * (hi - lo),
        end: lo + 0.8 * (hi - lo),
        rate: 3.0 / dt,
        velocity: DVec2::new(0.5, -0.2) * s.speed_scale,
    }
}

#[test]
fn fringe_matches_its_twin() {
    let Some(ctx) = common::gpu("fringe_matches_its_twin") else {
        return;
    };
    let (solver, nl, gl, dt) = seeded();
    let s = &solver.scene;
    let band = band_across(&solver, dt);
    let cpu: Vec<DVec2> = fringe(&solver.particles, band)
        .into_iter()
        .map(|a| a * dt)
        .collect();
    let inside = cpu.iter().filter(|a| a.length() > 0.0).count();
    assert!(inside > cpu.len() / 4, "{inside} of {} forced", cpu.len());
    let state = GpuState::upload(&ctx, s, &solver.particles, &nl, &gl, dt).unwrap();
    let scales = Scales::of(s);
    state.write_v_star(&ctx, &vec![DVec2::ZERO; cpu.len()], scales);
    let pass = FringePass::new(&ctx, s.kernel.kind, &state, band, scales);
    submit(&ctx, |e| pass.record(e));
    let gpu = state.read_velocity(&ctx, &state.v_star, scales).unwrap();
    let worst = relative(&gpu, &cpu, |a, b| (a - b).length(), |b| b.length());
    eprintln!("fringe: worst difference {worst:.2e} of the largest dt a");
    assert!(worst < 1e-4, "{worst}");
}

#[test]
fn fringe_force_matches_its_twin() {
    let Some(ctx) = common::gpu("fringe_force_matches_its_twin") else {
        return;
    };
    let (solver, nl, gl, dt) = seeded();
    let s = &solver.scene;
    let band = band_across(&solver, dt);
    let p = &solver.particles;
    let cpu = fringe_force(p, band);
    // The scale of the sum's terms, so that a cancelling sum is not held to its own size.
    let terms: f64 = (0..p.n_fluid)
        .map(|i| (p.mass[i] * band.acceleration(p.position[i], p.velocity[i]).x).abs())
        .sum();
    assert!(cpu.abs() > 0.1 * terms, "{cpu} of {terms}");
    let state = GpuState::upload(&ctx, s, p, &nl, &gl, dt).unwrap();
    let scales = Scales::of(s);
    let pass = FringeForce::new(&ctx, &state, band, scales).unwrap();
    submit(&ctx, |e| pass.record(e));
    let device: Vec<f32> = buffers::read(&ctx, pass.result(), 1).unwrap();
    let gpu = FringeForce::si(device[0], s.density, scales);
    let worst = (gpu - cpu).abs() / terms;
    eprintln!("fringe force: {gpu:.6e} against {cpu:.6e} N/m ({worst:.2e} of the terms)");
    assert!(worst < 1e-4, "{worst}");
}

/// The CPU's shifting of the seeded state's velocity as v*: (shift, shifted velocity).
fn shift_on_host(
    solver: &CpuSolver,
    nl: &NeighbourLists,
    gl: &GhostLists,
    dt: f64,
    params: ShiftParams,
) -> (Vec<DVec2>, Vec<DVec2>) {
    let nb = Neighbourhood::of(solver, nl, gl);
    let mut shifted = solver.particles.velocity.clone();
    let max_speed = shifted.iter().fold(0.0f64, |m, x| m.max(x.length()));
    let shift = shifting(&nb, &mut shifted, &[], params, max_speed, dt);
    (shift, shifted)
}

/// The device's shifting of `v` as v* in the seeded state: its inputs and outputs stay in
/// the state's buffers.
fn shift_on_device(
    ctx: &GpuContext,
    solver: &CpuSolver,
    nl: &NeighbourLists,
    gl: &GhostLists,
    dt: f64,
    params: ShiftParams,
    v: &[DVec2],
) -> (GpuState, Scales) {
    let s = &solver.scene;
    let state = GpuState::upload(ctx, s, &solver.particles, nl, gl, dt).unwrap();
    let scales = Scales::of(s);
    state.write_v_star(ctx, v, scales);
    let speed = MaxSpeed::new(ctx, &state.v_star, state.n_total).unwrap();
    let pass = Shifting::new(
        ctx,
        s.kernel.kind,
        &state,
        params,
        scales.length,
        speed.result(),
    );
    submit(ctx, |e| {
        speed.record(e);
        pass.record(e, &state);
    });
    (state, scales)
}

#[test]
fn shifting_force_matches_its_twin() {
    let Some(ctx) = common::gpu("shifting_force_matches_its_twin") else {
        return;
    };
    let (solver, nl, gl, dt) = seeded();
    let s = &solver.scene;
    let p = &solver.particles;
    let params = ShiftParams::of(s);
    assert!(params.velocity_correction);
    let v = p.velocity.clone();
    let (_, shifted) = shift_on_host(&solver, &nl, &gl, dt, params);
    let cpu = shifting_force(p, momentum_x(p, &v), &shifted, dt);
    // The scale of the sum's terms, so that a cancelling sum is not held to its own size.
    let terms: f64 = (0..p.n_fluid)
        .map(|i| (p.mass[i] * (shifted[i] - v[i]).x).abs())
        .sum::<f64>()
        / dt;
    assert!(cpu.abs() > 1e-3 * terms, "{cpu} of {terms}");
    let (state, scales) = shift_on_device(&ctx, &solver, &nl, &gl, dt, params, &v);
    let force = ShiftingForce::new(&ctx, &state).unwrap();
    submit(&ctx, |e| force.record(e));
    let device: Vec<f32> = buffers::read(&ctx, force.result(), 1).unwrap();
    let gpu = ShiftingForce::si(device[0], s.density, scales, dt);
    let worst = (gpu - cpu).abs() / terms;
    eprintln!("shifting force: cpu {cpu:.6e}, gpu {gpu:.6e} N/m, {worst:.2e} of the terms");
    assert!(worst < 1e-4, "{worst}");
}

#[test]
fn shifting_with_the_tensile_correction_matches_its_twin() {
    let Some(ctx) = common::gpu("shifting_with_the_tensile_correction_matches_its_twin") else {
        return;
    };
    let (solver, nl, gl, dt) = seeded();
    let s = &solver.scene;
    let p = &solver.particles;
    let plain = ShiftParams::of(s);
    assert_eq!(plain.tensile_correction, 0.0);
    let params = ShiftParams {
        tensile_correction: 0.2,
        ..plain
    };
    let v = p.velocity.clone();
    let (shift, shifted) = shift_on_host(&solver, &nl, &gl, dt, params);
    let (plain_shift, _) = shift_on_host(&solver, &nl, &gl, dt, plain);

    let (state, scales) = shift_on_device(&ctx, &solver, &nl, &gl, dt, params, &v);
    let n = p.n_fluid;
    let device_shift = read_shift(&ctx, &state, n, scales);
    let distance = |a: DVec2, b: DVec2| (a - b).length();
    let shift_worst = relative(&device_shift, &shift, distance, |b| b.length());
    let correction = relative(&plain_shift, &shift, distance, |b| b.length());
    let device_velocity = state.read_velocity(&ctx, &state.velocity, scales).unwrap();
    let velocity_worst = relative(&device_velocity[..n], &shifted[..n], distance, |b| {
        b.length()
    });
    eprintln!(
        "tensile shift: worst difference {shift_worst:.2e} (the plain shift differs by {correction:.2e}), velocity {velocity_worst:.2e}"
    );
    // The correction changes the shift well beyond f32 round-off.
    assert!(correction > 1e-2, "{correction}");
    assert!(shift_worst < 1e-4, "{shift_worst}");
    assert!(velocity_worst < 1e-4, "{velocity_worst}");
}

#[test]
fn max_speed_matches_its_twin() {
    let Some(ctx) = common::gpu("max_speed_matches_its_twin") else {
        return;
    };
    let (solver, nl, gl, dt) = seeded();
    let s = &solver.scene;
    let p = &solver.particles;
    // A seeded field whose largest speed, 3x the lid's, sits on one fluid particle, so that
    // the lid's speed (the cavity's own maximum) cannot pass for it.
    let mut next = common::uniform(7);
    let lid = s.speed_scale;
    let mut v: Vec<DVec2> = (0..p.len())
        .map(|_| DVec2::new(next() - 0.5, next() - 0.5) * lid)
        .collect();
    let fastest = p.n_fluid / 2 + 17;
    v[fastest] = DVec2::new(-2.4, 1.8) * lid;
    let cpu = v.iter().map(|x| x.length()).fold(0.0, f64::max);
    assert_eq!(cpu, v[fastest].length());
    let state = GpuState::upload(&ctx, s, p, &nl, &gl, dt).unwrap();
    let scales = Scales::of(s);
    state.write_v_star(&ctx, &v, scales);
    let pass = MaxSpeed::new(&ctx, &state.v_star, state.n_total).unwrap();
    submit(&ctx, |e| pass.record(e));
    let device: Vec<f32> = buffers::read(&ctx, pass.result(), 1).unwrap();
    let gpu = device[0] as f64 * scales.speed;
    eprintln!("max speed: {gpu:.6e} against {cpu:.6e} m/s");
    assert!((gpu - cpu).abs() < 1e-5 * cpu, "{gpu} against {cpu}");

    // One non-finite velocity anywhere reaches the host as the largest f32, which max()
    // alone might drop.
    let third = v.len() / 3;
    v[third].x = f64::NAN;
    state.write_v_star(&ctx, &v, scales);
    let pass = MaxSpeed::new(&ctx, &state.v_star, state.n_total).unwrap();
    submit(&ctx, |e| pass.record(e));
    let device: Vec<f32> = buffers::read(&ctx, pass.result(), 1).unwrap();
    assert!(device[0] >= 0.5 * f32::MAX, "{}", device[0]);
}

#[test]
fn mean_velocity_matches_its_twin() {
    let Some(ctx) = common::gpu("mean_velocity_matches_its_twin") else {
        return;
    };
    let (solver, nl, gl, dt) = seeded();
    let s = &solver.scene;
    let p = &solver.particles;
    let cpu = p.mean_velocity();
    // The scale of the sum's terms: the cavity's mean velocity is a cancelling sum.
    let (moved, volume) = (0..p.n_fluid).fold((0.0, 0.0), |(m, v), i| {
        (m + p.volume(i) * p.velocity[i].length(), v + p.volume(i))
    });
    let terms = moved / volume;
    assert!(cpu.length() > 1e-3 * terms, "{cpu} of {terms}");
    let state = GpuState::upload(&ctx, s, p, &nl, &gl, dt).unwrap();
    let scales = Scales::of(s);
    let pass = MeanVelocity::new(&ctx, &state).unwrap();
    submit(&ctx, |e| pass.record(e));
    let device: Vec<f32> = buffers::read(&ctx, pass.result(), 3).unwrap();
    let gpu = DVec2::new(device[0] as f64, device[1] as f64) / device[2] as f64 * scales.speed;
    let worst = (gpu - cpu).length() / terms;
    eprintln!("mean velocity: {gpu:?} against {cpu:?} m/s ({worst:.2e} of the terms)");
    assert!(worst < 1e-4, "{worst}");
}

/// The dam break's column, 10 particles across, after 40 CPU steps: a surface that a
/// corner cuts, particles off the lattice, a pressure under way.
fn column() -> (CpuSolver, NeighbourLists, GhostLists, f64) {
    let scene = tangent::scene::Scene::open(
        std::path::Path::new("dam-break"),
        &["resolution.spacing=0.005715".to_string()],
    )
    .unwrap();
    let mut solver = CpuSolver::new(scene);
    for _ in 0..40 {
        solver.step().unwrap();
    }
    let (nl, gl) = solver.neighbourhood().unwrap();
    let dt = solver.next_dt();
    (solver, nl, gl, dt)
}

/// The column's device state with v* and the CPU's position divergence written to it, and
/// the CPU's surface flags, PPE source and Dirichlet system.
struct SurfaceCase {
    solver: CpuSolver,
    nl: NeighbourLists,
    gl: GhostLists,
    dt: f64,
    surface: Vec<f64>,
    flags: Vec<bool>,
    v_star: Vec<DVec2>,
    system: PressureSystem,
}

fn surface_case() -> SurfaceCase {
    let (solver, nl, gl, dt) = column();
    let s = &solver.scene;
    let nb = Neighbourhood::of(&solver, &nl, &gl);
    let surface = free_surface(&nb);
    let threshold = s.free_surface.unwrap().threshold;
    let flags: Vec<bool> = surface.iter().map(|d| *d < threshold).collect();
    let v_star = viscous(&nb, s.nu(), s.body_force, dt);
    let div = divergence(&nb, &without_body_force(&nb, &v_star, s.body_force, dt));
    let system = assemble_into(&nb, &div, dt, s.density, s.body_force, None, Some(&flags));
    SurfaceCase {
        surface,
        flags,
        v_star,
        system,
        solver,
        nl,
        gl,
        dt,
    }
}

impl SurfaceCase {
    /// The device state, v* and the CPU's surface written to it.
    fn upload(&self, ctx: &GpuContext) -> GpuState {
        let s = &self.solver.scene;
        let state =
            GpuState::upload(ctx, s, &self.solver.particles, &self.nl, &self.gl, self.dt).unwrap();
        state.write_v_star(ctx, &self.v_star, Scales::of(s));
        state.write_scalar(ctx, &state.surface, &self.surface, 1.0);
        state
    }

    /// The device's Dirichlet assembly from the state's v*.
    fn assemble(&self, ctx: &GpuContext, state: &GpuState) {
        let s = &self.solver.scene;
        let (kind, f) = (s.kernel.kind, s.free_surface);
        let div = Divergence::new(ctx, kind, f, 0.0);
        let div_bind = div.bind(ctx, state);
        let assembly = PpeAssemble::new(ctx, kind, f);
        let assembly_bind = assembly.bind(ctx, state);
        submit(ctx, |e| {
            div.record(e, &div_bind, state);
            assembly.record(e, &assembly_bind, state);
        });
    }
}

#[test]
fn free_surface_matches_its_twin() {
    let Some(ctx) = common::gpu("free_surface_matches_its_twin") else {
        return;
    };
    let case = surface_case();
    let s = &case.solver.scene;
    let state = case.upload(&ctx);
    let pass = FreeSurfacePass::new(&ctx, s.kernel.kind, &state, s.free_surface.unwrap());
    submit(&ctx, |e| pass.record(e, &state));
    let gpu = state.read_scalar(&ctx, &state.surface, 1.0).unwrap();
    let worst = relative(&gpu, &case.surface, |a, b| (a - b).abs(), f64::abs);
    let n_fluid = case.solver.particles.n_fluid;
    let at_surface = case.flags[..n_fluid].iter().filter(|f| **f).count();
    eprintln!(
        "free surface: worst difference {worst:.2e}; {at_surface} of {n_fluid} at the surface"
    );
    assert!(at_surface > 10 && at_surface < n_fluid / 2, "{at_surface}");
    assert!(worst < 1e-5, "{worst}");
}

#[test]
fn dirichlet_assembly_matches_its_twin() {
    let Some(ctx) = common::gpu("dirichlet_assembly_matches_its_twin") else {
        return;
    };
    let case = surface_case();
    let s = &case.solver.scene;
    let state = case.upload(&ctx);
    case.assemble(&ctx, &state);
    let sys = &case.system;
    let largest = sys.matrix.val().iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let coeff = state.read_coefficients(&ctx).unwrap();
    let mut worst = 0.0f64;
    for (i, (diagonal, row)) in coeff.iter().enumerate() {
        worst = worst.max((*diagonal as f64 - sys.matrix.get(i, i)).abs());
        for (k, &j) in case.nl.of(i).iter().enumerate() {
            worst = worst.max((row[k] as f64 - sys.matrix.get(i, j as usize)).abs());
        }
    }
    let excess = state.read_scalar(&ctx, &state.excess, 1.0).unwrap();
    let cpu_excess = sys.excess.as_ref().unwrap();
    let excess_worst = relative(&excess, cpu_excess, |a, b| (a - b).abs(), f64::abs);
    let u = s.speed_scale;
    let rhs = state
        .read_scalar(&ctx, &state.divergence, s.density * u * u)
        .unwrap();
    let rhs_worst = relative(&rhs, &sys.rhs, |a, b| (a - b).abs(), f64::abs);
    eprintln!(
        "Dirichlet assembly: worst coefficient {:.2e}, excess {excess_worst:.2e}, right-hand side {rhs_worst:.2e}",
        worst / largest
    );
    assert!(case.flags.iter().filter(|f| **f).count() > 10);
    assert!(worst < 1e-5 * largest && excess_worst < 1e-5 && rhs_worst < 1e-4);
}

#[test]
fn first_moment_and_its_dirichlet_solve_match_their_twins() {
    let Some(ctx) = common::gpu("first_moment_and_its_dirichlet_solve_match_their_twins") else {
        return;
    };
    let mut case = surface_case();
    let s = case.solver.scene.clone();
    let nb = Neighbourhood::of(&case.solver, &case.nl, &case.gl);
    let p = &case.solver.particles;
    let gradient = renormalised_gradient(&nb, &p.pressure, s.density, s.body_force);
    correct_first_moment(&mut case.system, &nb, &gradient, &case.flags);
    let exact = cholesky_solve_definite(&case.system.matrix, &case.system.rhs).unwrap();

    let state = case.upload(&ctx);
    case.assemble(&ctx, &state);
    let (kind, f) = (s.kernel.kind, s.free_surface.unwrap());
    let first_moment = FirstMoment::new(&ctx, kind, &state, f);
    let projection = Projection::new(&ctx, kind, Some(f));
    let projection_bind = projection.bind(&ctx, &state);
    let surface = FreeSurfacePass::new(&ctx, kind, &state, f);
    submit(&ctx, |e| {
        first_moment.record_keep(e, &state);
        projection.record_gradient(e, &projection_bind, &state);
        first_moment.record(e, &state);
        surface.record_pin(e, &state);
    });
    let u = s.speed_scale;
    let pressure_scale = s.density * u * u;
    let raw: Vec<[f32; 2]> = buffers::read(&ctx, &state.pressure_gradient, p.n_fluid).unwrap();
    let device_gradient: Vec<DVec2> = raw
        .iter()
        .map(|g| DVec2::new(g[0] as f64, g[1] as f64) * (pressure_scale / s.length_scale))
        .collect();
    let gradient_worst = relative(
        &device_gradient,
        &gradient,
        |a, b| (a - b).length(),
        |b| b.length(),
    );
    let rhs = state
        .read_scalar(&ctx, &state.divergence, pressure_scale)
        .unwrap();
    let rhs_worst = relative(&rhs, &case.system.rhs, |a, b| (a - b).abs(), f64::abs);

    let pcg = Pcg::new(&ctx, true);
    let buffers = pcg.buffers(&ctx, state.n_total).unwrap();
    let bind = pcg.bind(&ctx, &state, &buffers);
    let limits = PcgLimits {
        tolerance: 1e-6,
        max_iterations: 5000,
        check_every: 10,
    };
    let report = pcg
        .solve(&ctx, &state, &buffers, &bind, limits, None)
        .unwrap();
    let pressure = state
        .read_scalar(&ctx, &state.pressure, pressure_scale)
        .unwrap();
    let solve_worst = relative(&pressure, &exact, |a, b| (a - b).abs(), f64::abs);
    let pinned_worst = pressure
        .iter()
        .zip(&case.flags)
        .filter(|(_, f)| **f)
        .fold(0.0f64, |m, (x, _)| m.max(x.abs()));
    // The multigrid, its levels carrying the rows' excess, from a cold start.
    state.write_scalar(&ctx, &state.pressure, &vec![0.0; pressure.len()], 1.0);
    let multigrid = Multigrid::new(&ctx, &s, &state, &buffers).unwrap();
    submit(&ctx, |e| multigrid.record_levels(e));
    let cycled = pcg
        .solve(&ctx, &state, &buffers, &bind, limits, Some(&multigrid))
        .unwrap();
    let multigrid_pressure = state
        .read_scalar(&ctx, &state.pressure, pressure_scale)
        .unwrap();
    let multigrid_worst = relative(&multigrid_pressure, &exact, |a, b| (a - b).abs(), f64::abs);
    eprintln!(
        "first moment: gradient {gradient_worst:.2e}, right-hand side {rhs_worst:.2e}; solve {solve_worst:.2e} of max |p| in {} iterations (Jacobi), {multigrid_worst:.2e} in {} (multigrid)",
        report.iterations, cycled.iterations
    );
    assert!(report.converged, "{report:?}");
    assert!(
        cycled.converged && multigrid_worst < 1e-4,
        "{cycled:?} {multigrid_worst}"
    );
    assert!(cycled.iterations < report.iterations, "{cycled:?}");
    assert!(
        gradient_worst < 1e-4 && rhs_worst < 1e-4,
        "{gradient_worst} {rhs_worst}"
    );
    assert!(solve_worst < 1e-4, "{solve_worst}");
    assert_eq!(pinned_worst, 0.0, "a surface particle's pressure");
}

#[test]
fn renormalised_projection_and_surface_shifting_match_their_twins() {
    let Some(ctx) = common::gpu("renormalised_projection_and_surface_shifting_match_their_twins")
    else {
        return;
    };
    let case = surface_case();
    let s = &case.solver.scene;
    let nb = Neighbourhood::of(&case.solver, &case.nl, &case.gl);
    let p = &case.solver.particles;
    let (rho, force, dt) = (s.density, s.body_force, case.dt);
    let projected = projection(&nb, &case.v_star, &p.pressure, rho, force, dt, true);
    let plain = projection(&nb, &case.v_star, &p.pressure, rho, force, dt, false);
    let params = ShiftParams::of(s);
    let max_speed = projected.iter().fold(0.0f64, |m, v| m.max(v.length()));
    let mut shifted = projected.clone();
    let shift = shifting(&nb, &mut shifted, &case.surface, params, max_speed, dt);

    let state = case.upload(&ctx);
    let scales = Scales::of(s);
    let kind = s.kernel.kind;
    let pass = Projection::new(&ctx, kind, s.free_surface);
    let bind = pass.bind(&ctx, &state);
    let speed = MaxSpeed::new(&ctx, &state.v_star, state.n_total).unwrap();
    let shifting_pass = Shifting::new(&ctx, kind, &state, params, scales.length, speed.result());
    submit(&ctx, |e| {
        pass.record(e, &bind, &state);
        speed.record(e);
        shifting_pass.record(e, &state);
    });
    let device_projected = state.read_velocity(&ctx, &state.v_star, scales).unwrap();
    let increment =
        |w: &[DVec2]| -> Vec<DVec2> { w.iter().zip(&case.v_star).map(|(a, b)| *a - *b).collect() };
    let n = p.n_fluid;
    let projection_worst = relative(
        &increment(&device_projected)[..n],
        &increment(&projected)[..n],
        |a, b| (a - b).length(),
        |b| b.length(),
    );
    // The renormalisation matters here: the plain projection is far from it.
    let renormalised = relative(
        &increment(&plain)[..n],
        &increment(&projected)[..n],
        |a, b| (a - b).length(),
        |b| b.length(),
    );
    let device_shift = read_shift(&ctx, &state, n, scales);
    let shift_worst = relative(
        &device_shift,
        &shift,
        |a, b| (a - b).length(),
        |b| b.length(),
    );
    let device_velocity = state.read_velocity(&ctx, &state.velocity, scales).unwrap();
    let velocity_worst = relative(
        &device_velocity[..n],
        &shifted[..n],
        |a, b| (a - b).length(),
        |b| b.length(),
    );
    eprintln!(
        "surface: projection {projection_worst:.2e} (plain differs by {renormalised:.2e}), shift {shift_worst:.2e}, velocity {velocity_worst:.2e}"
    );
    assert!(renormalised > 1e-2, "{renormalised}");
    assert!(projection_worst < 1e-3, "{projection_worst}");
    assert!(
        shift_worst < 1e-3 && velocity_worst < 1e-4,
        "{shift_worst} {velocity_worst}"
    );
}
