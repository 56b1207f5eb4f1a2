//! The GPU MBT ghost pass creates the ghosts of the CPU rule: the same count per fluid
//! particle, the same mothers, wall particles and shares in the same order, and offsets to
//! f32 accuracy, on the lattice and on a disordered cavity, and round the convex corners
//! of a moving square, where the shares follow the shadows' weights. Only an image within
//! the f32 margin of the support's edge may be the CPU's alone.

mod common;

use glam::DVec2;
use tangent::Particles;
use tangent::cpu::ghosts::mbt_ghosts;
use tangent::cpu::neighbours::NeighbourLists;
use tangent::gpu::buffers::{self, GpuGhost};
use tangent::gpu::passes::MbtGhosts;
use tangent::gpu::state::GpuState;
use tangent::sph::mbt::GhostRule;

/// `share`: how far a share may be from the CPU's (1 / n_ij in f32, or a shadow's weight
/// from positions in f32).
fn compare(ctx: &tangent::gpu::GpuContext, scene: &tangent::Scene, p: &Particles, share: f64) {
    let support = scene.kernel.support();
    let cap = NeighbourLists::capacity_for(support / scene.dx);
    let nl = NeighbourLists::build(&scene.domain, support, &p.position, cap).unwrap();
    let gl = mbt_ghosts(p, &nl, &scene.domain, support);
    let state = GpuState::upload(ctx, scene, p, &nl, &gl, 1.0).unwrap();
    let pass = MbtGhosts::new(ctx, scene.kernel.kind, &state, GhostRule::MultipleTangents).unwrap();
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    encoder.clear_buffer(&state.ghosts, 0, None);
    pass.record(&mut encoder);
    ctx.queue.submit([encoder.finish()]);
    assert_eq!(pass.overflow(ctx).unwrap(), 0);
    let start: Vec<u32> = buffers::read(ctx, &state.ghost_start, p.n_fluid + 1).unwrap();
    let ghosts: Vec<GpuGhost> =
        buffers::read(ctx, &state.ghosts, start[p.n_fluid] as usize).unwrap();
    let l = scene.length_scale;
    // The GPU's support test keeps a relative margin of 1e-5 for f32
    // (shaders/mbt_ghosts.wgsl), the CPU's one of 1e-9 (sph::mbt::MARGIN): an image whose
    // distance from its receiver falls between the two is the CPU's alone, and its
    // receiver's shares differ with it.
    let in_band = |d: f64| d > support * (1.0 - 2e-5) && d < support;
    let mut apart = 0;
    for i in 0..p.n_fluid {
        let gpu = &ghosts[start[i] as usize..start[i + 1] as usize];
        let cpu = &gl.ghosts[gl.start[i] as usize..gl.start[i + 1] as usize];
        if gpu.len() != cpu.len() {
            apart += 1;
            let pair = |g: &GpuGhost| (g.mother, g.wall);
            assert!(
                gpu.iter()
                    .all(|g| cpu.iter().any(|c| (c.mother, c.wall) == pair(g))),
                "particle {i}: a GPU ghost the CPU does not make"
            );
            for c in cpu
                .iter()
                .filter(|c| !gpu.iter().any(|g| pair(g) == (c.mother, c.wall)))
            {
                assert!(
                    in_band(c.offset.length()),
                    "particle {i}: the CPU's ghost of {} about {} at {} of the support",
                    c.mother,
                    c.wall,
                    c.offset.length() / support
                );
            }
            continue;
        }
        for (k, (g, c)) in gpu.iter().zip(cpu).enumerate() {
            assert_eq!(
                (g.mother, g.wall),
                (c.mother, c.wall),
                "particle {i}, ghost {k}"
            );
            assert!(
                (g.share as f64 - c.share).abs() < share,
                "particle {i}, ghost {k}: share {} against {}",
                g.share,
                c.share
            );
            let offset = DVec2::new(g.offset[0] as f64, g.offset[1] as f64) * l;
            assert!(
                (offset - c.offset).length() < 1e-5 * support,
                "particle {i}, ghost {k}: offset"
            );
        }
    }
    assert!(
        apart * 100 <= p.n_fluid,
        "{apart} of {} particles with other ghosts than the CPU's",
        p.n_fluid
    );
    eprintln!(
        "{} ghosts on the CPU, equal on the GPU but for {apart} particles' images at the \
         support's edge",
        gl.ghosts.len()
    );
}

#[test]
fn ghosts_match_on_the_lattice_and_off_it() {
    let Some(ctx) = common::gpu("ghosts_match_on_the_lattice_and_off_it") else {
        return;
    };
    let scene = common::cavity(&["resolution.particles=41"]);
    let mut p = Particles::for_scene(&scene);
    compare(&ctx, &scene, &p, 1e-7);
    let mut unit = common::uniform(99u64);
    let mut rand = || unit() - 0.5;
    for x in &mut p.position[..p.n_fluid] {
        *x += DVec2::new(rand(), rand()) * 0.4 * scene.dx;
    }
    compare(&ctx, &scene, &p, 1e-7);
}

#[test]
fn ghosts_match_round_the_corners_of_a_moving_square() {
    let Some(ctx) = common::gpu("ghosts_match_round_the_corners_of_a_moving_square") else {
        return;
    };
    let path = common::repo().join("cases/moving-square-re100.toml");
    let overrides = ["resolution.particles=41".to_string()];
    let scene = tangent::Scene::load(&path, &overrides).unwrap();
    let mut solver = tangent::cpu::CpuSolver::new(scene.clone());
    for _ in 0..150 {
        solver.step().unwrap();
    }
    compare(&ctx, &scene, &solver.particles, 1e-5);
}
