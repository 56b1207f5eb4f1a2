//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use tangent::Scene;

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The shipped cavity case with overrides.
pub fn cavity(overrides: &[&str]) -> Scene {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scene::load(&repo().join("cases/cavity-re100.toml"), &o).expect("the cavity case loads")
}

/// A scene from TOML text.
pub fn scene(text: &str) -> Scene {
    Scene::from_source("test.toml", text, &[]).unwrap_or_else(|e| panic!("{e}"))
}

/// A fresh, empty folder under the target directory.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The text of a case in the box [0, size] with no-slip sides: `fluid` holds the
/// `[fluid]` keys, `lid` (where given) moves the top side along itself, and `rest` follows
/// as written (resolution, time, scales, walls, fluid regions).
pub fn box_case(name: &str, size: [f64; 2], fluid: &str, lid: Option<f64>, rest: &str) -> String {
    let top = match lid {
        Some(u) => format!("{{ condition = \"no-slip\", velocity = [{u:e}, 0.0] }}"),
        None => "{ condition = \"no-slip\" }".to_string(),
    };
    format!(
        r#"name = "{name}"
[fluid]
{fluid}
[domain]
min = [0.0, 0.0]
max = [{}, {}]
[domain.sides]
bottom = {{ condition = "no-slip" }}
right = {{ condition = "no-slip" }}
top = {top}
left = {{ condition = "no-slip" }}
{rest}
"#,
        size[0], size[1]
    )
}

/// Circular Couette flow in the box [0, size]^2: a cylinder of radius 0.1 turning at
/// 1 rad/s inside a still 48-sided container of radius 0.2 (corners), both about the box's
/// centre, rho = 1, nu = 0.01, spacing 0.0125 (8 spacings across the gap), to `end`.
pub fn circular_couette(size: f64, end: f64) -> String {
    let c = size / 2.0;
    let ring: Vec<String> = (0..48)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 48.0;
            format!("[{}, {}]", c + 0.2 * a.cos(), c + 0.2 * a.sin())
        })
        .collect();
    box_case(
        "circular-couette",
        [size, size],
        "density = 1.0\nviscosity = 1.0e-2",
        None,
        &format!(
            r#"[[walls]]
shape = "polygon"
solid = false
condition = "no-slip"
points = [{}]
[[walls]]
shape = "circle"
condition = "no-slip"
center = [{c}, {c}]
radius = 0.1
motion.angular_velocity = 1.0
motion.center = [{c}, {c}]
[resolution]
spacing = 0.0125
[time]
end = {end}
[scales]
length = 0.2
speed = 0.1"#,
            ring.join(", ")
        ),
    )
}

/// Water at rest under gravity filling `[0, water]` of a no-slip box `[0, size]`
/// (metres, spacing 0.025 m), a free surface above it, with `overrides`.
pub fn water_in_a_box(water: [f64; 2], size: [f64; 2], speed: f64, overrides: &[&str]) -> Scene {
    let text = box_case(
        "water-in-a-box",
        size,
        "density = 1000.0\nviscosity = 1.0e-3\nbody_force = [0.0, -9.81]",
        None,
        &format!(
            "[[fluid_regions]]\nshape = \"rectangle\"\nmin = [0.0, 0.0]\nmax = [{}, {}]\n\
             [resolution]\nspacing = 0.025\n[time]\nend = 1.0\n[scales]\nspeed = {speed}",
            water[0], water[1]
        ),
    );
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scene::from_source("water-in-a-box.toml", &text, &o).unwrap_or_else(|e| panic!("{e}"))
}

/// A square box of water-like fluid with no-slip sides, the lid moving at 1 mm/s, and an
/// optional extra block (walls, scales).
pub fn boxed(size: f64, particles: u32, extra: &str) -> String {
    box_case(
        "box",
        [size, size],
        "density = 1000.0\nviscosity = 1.0e-3",
        Some(1.0e-3),
        &format!("[resolution]\nparticles = {particles}\n[time]\nend = 1.0\n{extra}"),
    )
}

/// The GPU context for a GPU test, or `None` (the test prints that it was skipped) where
/// no adapter exists. With TANGENT_REQUIRE_GPU=1 (set by .ci/run) a missing adapter fails.
pub fn gpu(test: &str) -> Option<tangent::gpu::GpuContext> {
    match tangent::gpu::GpuContext::new(&tangent::gpu::AdapterChoice::Best) {
        Ok(ctx) => {
            eprintln!(
                "{test}: on {} ({}, {})",
                ctx.adapter.name, ctx.adapter.backend, ctx.adapter.driver
            );
            Some(ctx)
        }
        Err(e) => {
            if std::env::var("TANGENT_REQUIRE_GPU").as_deref() == Ok("1") {
                panic!("{test}: TANGENT_REQUIRE_GPU=1 but no GPU: {e}");
            }
            eprintln!("{test}: skipped, no GPU adapter ({e})");
            None
        }
    }
}

/// A CPU solver after `warm_up` steps of `scene` and a GPU solver started from its state,
/// both then stepped five times with time steps that agree to 1e-6; returns them and the
/// GPU's five step reports.
pub fn five_steps_on_both(
    scene: &Scene,
    warm_up: usize,
) -> (
    tangent::cpu::CpuSolver,
    tangent::gpu::solver::GpuSolver,
    Vec<tangent::cpu::StepReport>,
) {
    let mut cpu = tangent::cpu::CpuSolver::new(scene.clone());
    for _ in 0..warm_up {
        cpu.step().unwrap();
    }
    let mut gpu = tangent::gpu::solver::GpuSolver::from_state(
        scene.clone(),
        cpu.particles.clone(),
        cpu.time,
        &tangent::gpu::AdapterChoice::Best,
    )
    .unwrap();
    let reports = (0..5)
        .map(|_| {
            let (c, g) = (cpu.step().unwrap(), gpu.step().unwrap());
            assert!((c.dt / g.dt - 1.0).abs() < 1e-6, "dt {} vs {}", c.dt, g.dt);
            g
        })
        .collect();
    (cpu, gpu, reports)
}

/// The largest velocity difference over the fluid, over the scene's speed scale, and the
/// largest position difference, over dx.
pub fn largest_differences(
    gpu: &tangent::Particles,
    cpu: &tangent::Particles,
    scene: &Scene,
) -> (f64, f64) {
    let largest = |f: &dyn Fn(usize) -> f64| (0..cpu.n_fluid).map(f).fold(0.0, f64::max);
    (
        largest(&|i| (gpu.velocity[i] - cpu.velocity[i]).length()) / scene.speed_scale,
        largest(&|i| (gpu.position[i] - cpu.position[i]).length()) / scene.dx,
    )
}

/// The h / dx at which each kernel is tested: Wendland C2 needs a wider support to reach
/// the partition of unity on a lattice.
pub fn h_over_dx(kind: tangent::sph::kernel::KernelKind) -> f64 {
    use tangent::sph::kernel::KernelKind;
    match kind {
        KernelKind::QuinticSpline => 1.0,
        KernelKind::CubicSpline => 1.3,
        KernelKind::WendlandC2 => 2.0,
    }
}

/// A seeded uniform generator on [0, 1) (a 64-bit LCG): the same numbers on every machine.
pub fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The shipped cavity with overrides after `steps` CPU steps: particles off the lattice,
/// the seeded input of the GPU-against-CPU and solver tests.
pub fn cavity_after(steps: usize, overrides: &[&str]) -> tangent::cpu::CpuSolver {
    let mut solver = tangent::cpu::CpuSolver::new(cavity(overrides));
    for _ in 0..steps {
        solver.step().expect("a cavity step");
    }
    solver
}

/// A backend that hands each step's report, with the steps taken, to `tap` before the run
/// sees it: a test's way to act mid-run or to alter what a step reports.
pub struct Tapped<F: FnMut(u64, &mut tangent::cpu::StepReport)> {
    pub inner: Box<dyn tangent::run::Backend>,
    pub tap: F,
}

impl<F: FnMut(u64, &mut tangent::cpu::StepReport)> tangent::run::Backend for Tapped<F> {
    fn name(&self) -> String {
        self.inner.name()
    }
    fn scene(&self) -> &Scene {
        self.inner.scene()
    }
    fn body_force(&self) -> glam::DVec2 {
        self.inner.body_force()
    }
    fn step(&mut self) -> Result<tangent::cpu::StepReport, tangent::cpu::StepError> {
        let mut r = self.inner.step()?;
        (self.tap)(self.inner.steps(), &mut r);
        Ok(r)
    }
    fn time(&self) -> f64 {
        self.inner.time()
    }
    fn steps(&self) -> u64 {
        self.inner.steps()
    }
    fn particles(&mut self) -> Result<&tangent::Particles, tangent::cpu::StepError> {
        self.inner.particles()
    }
    fn drive_integral(&self) -> Option<f64> {
        self.inner.drive_integral()
    }
    fn forcing(&self) -> Option<f64> {
        self.inner.forcing()
    }
    fn shifting_force(&self) -> Option<f64> {
        self.inner.shifting_force()
    }
    fn solver_state(
        &mut self,
    ) -> Result<tangent::output::checkpoint::SolverState, tangent::cpu::StepError> {
        self.inner.solver_state()
    }
}

/// One array of a binary .vtp frame, decoded from its appended bytes.
pub struct FrameArray {
    pub name: String,
    pub ty: String,
    pub components: usize,
    pub values: Vec<f64>,
}

/// A binary frame (`output.vtk_format = "binary"`): its XML header as text and every array
/// decoded from the appended raw data (UInt64 byte count, then little-endian values),
/// unnamed arrays (the points) with an empty name. Panics on a frame not of that form.
pub fn binary_frame(path: &Path) -> (String, Vec<FrameArray>) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let marker = b"<AppendedData encoding=\"raw\">\n_";
    let at = bytes
        .windows(marker.len())
        .position(|w| w == marker)
        .unwrap_or_else(|| panic!("{}: no raw appended data", path.display()));
    let xml = std::str::from_utf8(&bytes[..at])
        .expect("the XML header is UTF-8")
        .to_string();
    let data = &bytes[at + marker.len()..];
    let attr = |tag: &str, key: &str| {
        let start = tag.find(&format!(" {key}=\""))? + key.len() + 3;
        Some(tag[start..start + tag[start..].find('"')?].to_string())
    };
    let arrays = xml
        .split("<DataArray")
        .skip(1)
        .map(|tag| {
            let tag = &tag[..tag.find('>').expect("a closed DataArray tag")];
            assert_eq!(attr(tag, "format").as_deref(), Some("appended"), "{tag}");
            let offset: usize = attr(tag, "offset").expect("an offset").parse().unwrap();
            let len = u64::from_le_bytes(data[offset..offset + 8].try_into().unwrap()) as usize;
            let raw = &data[offset + 8..offset + 8 + len];
            let ty = attr(tag, "type").expect("a type");
            let values = match ty.as_str() {
                "Float64" => raw
                    .chunks_exact(8)
                    .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
                    .collect(),
                "Int64" => raw
                    .chunks_exact(8)
                    .map(|c| i64::from_le_bytes(c.try_into().unwrap()) as f64)
                    .collect(),
                "UInt8" => raw.iter().map(|&b| f64::from(b)).collect(),
                other => panic!("{}: unexpected array type {other}", path.display()),
            };
            FrameArray {
                name: attr(tag, "Name").unwrap_or_default(),
                ty,
                components: attr(tag, "NumberOfComponents").map_or(1, |c| c.parse().unwrap()),
                values,
            }
        })
        .collect();
    (xml, arrays)
}

/// The pressure system of the solver's next step, as the step assembles it.
pub fn pressure_system(solver: &tangent::cpu::CpuSolver) -> tangent::cpu::ppe::PressureSystem {
    use tangent::cpu::stages::{Neighbourhood, divergence, viscous};
    let (nl, gl) = solver.neighbourhood().unwrap();
    let s = &solver.scene;
    let nb = Neighbourhood::of(solver, &nl, &gl);
    let dt = solver.next_dt();
    let v_star = viscous(&nb, s.nu(), s.body_force, dt);
    let div = divergence(&nb, &v_star);
    tangent::cpu::ppe::assemble(&nb, &div, dt, s.density, s.body_force)
}

/// ||x - exact|| / ||exact|| (Euclidean norms): how far a solve is from the reference.
pub fn relative_difference(x: &[f64], exact: &[f64]) -> f64 {
    let norm = exact.iter().map(|e| e * e).sum::<f64>().sqrt();
    let diff = x
        .iter()
        .zip(exact)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt();
    diff / norm
}

/// The solver's next pressure system on the device: the state uploaded with the step's
/// divergence (and, `cold`, a zero pressure to start the solve from instead of the last
/// step's), the system assembled, the PCG's buffers and the multigrid's levels built.
pub struct DeviceSystem {
    pub state: tangent::gpu::state::GpuState,
    pub pcg: tangent::gpu::passes::Pcg,
    pub buffers: tangent::gpu::passes::PcgBuffers,
    pub bind: wgpu::BindGroup,
    pub multigrid: tangent::gpu::passes::Multigrid,
}

pub fn device_system(
    ctx: &tangent::gpu::GpuContext,
    solver: &tangent::cpu::CpuSolver,
    cold: bool,
) -> DeviceSystem {
    use tangent::cpu::stages::{Neighbourhood, divergence, viscous};
    use tangent::gpu::passes::{Multigrid, Pcg, PpeAssemble};
    use tangent::gpu::state::{GpuState, Scales};
    let (nl, gl) = solver.neighbourhood().unwrap();
    let s = &solver.scene;
    let nb = Neighbourhood::of(solver, &nl, &gl);
    let dt = solver.next_dt();
    let div = divergence(&nb, &viscous(&nb, s.nu(), s.body_force, dt));
    let scales = Scales::of(s);
    let state = GpuState::upload(ctx, s, &solver.particles, &nl, &gl, dt).unwrap();
    state.write_scalar(ctx, &state.divergence, &div, scales.speed / scales.length);
    if cold {
        state.write_scalar(ctx, &state.pressure, &vec![0.0; div.len()], 1.0);
    }
    let assembly = PpeAssemble::new(ctx, s.kernel.kind, None);
    let assembly_bind = assembly.bind(ctx, &state);
    let pcg = Pcg::new(ctx, false);
    let buffers = pcg.buffers(ctx, state.n_total).unwrap();
    let bind = pcg.bind(ctx, &state, &buffers);
    let multigrid = Multigrid::new(ctx, s, &state, &buffers).unwrap();
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    assembly.record(&mut encoder, &assembly_bind, &state);
    multigrid.record_levels(&mut encoder);
    ctx.queue.submit([encoder.finish()]);
    DeviceSystem {
        state,
        pcg,
        buffers,
        bind,
        multigrid,
    }
}
