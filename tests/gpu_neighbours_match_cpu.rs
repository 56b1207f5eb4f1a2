//! The GPU cell sort equals the CPU's stable counting sort bit for bit, and the GPU
//! neighbour lists equal the CPU's except for pairs within f32 round-off of the support
//! radius (which carry no kernel weight); the reorder pass gathers the fluid in the CPU's
//! cell order.

mod common;

use glam::DVec2;
use tangent::Particles;
use tangent::cpu::ghosts::mbt_ghosts;
use tangent::cpu::neighbours::{CellGrid, NeighbourLists};
use tangent::gpu::buffers;
use tangent::gpu::passes::{NeighbourSearch, Reorder};
use tangent::gpu::state::GpuState;

/// The cavity with its fluid moved off the lattice by up to 0.3 dx (seeded).
fn seeded(scene: &tangent::Scene) -> Particles {
    let mut p = Particles::for_scene(scene);
    let mut unit = common::uniform(2024u64);
    let mut rand = || unit() - 0.5;
    for x in &mut p.position[..p.n_fluid] {
        *x += DVec2::new(rand(), rand()) * 0.6 * scene.dx;
    }
    p
}

#[test]
fn sort_and_lists_match_the_cpu() {
    let Some(ctx) = common::gpu("sort_and_lists_match_the_cpu") else {
        return;
    };
    let scene = common::cavity(&["resolution.particles=41"]);
    let p = seeded(&scene);
    let support = scene.kernel.support();
    let grid = CellGrid::build(&scene.domain, support, &p.position);
    let cap = NeighbourLists::capacity_for(support / scene.dx);
    let nl = NeighbourLists::build(&scene.domain, support, &p.position, cap).unwrap();
    let gl = mbt_ghosts(&p, &nl, &scene.domain, support);
    let state = GpuState::upload(&ctx, &scene, &p, &nl, &gl, 1.0).unwrap();
    let search = NeighbourSearch::new(&ctx, &scene, &state).unwrap();
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    encoder.clear_buffer(&state.neighbours, 0, None);
    search.record(&mut encoder);
    ctx.queue.submit([encoder.finish()]);

    let order: Vec<u32> = buffers::read(&ctx, &search.sort.order, p.len()).unwrap();
    assert_eq!(order, grid.order(), "cell order");
    let cells = grid.start().len() - 1;
    let start: Vec<u32> = buffers::read(&ctx, &search.sort.cell_start, cells).unwrap();
    assert_eq!(start, grid.start()[..cells], "cell starts");
    assert_eq!(search.overflow(&ctx).unwrap(), 0);

    let rows = state.read_rows(&ctx).unwrap();
    assert_eq!(rows.len(), p.len());
    let mut borderline = 0;
    for (i, gpu) in rows.iter().enumerate() {
        let gpu = &gpu[..];
        let cpu = nl.of(i);
        if gpu != cpu {
            // Only pairs at the support radius, to f32 round-off, may differ.
            for j in gpu
                .iter()
                .filter(|j| !cpu.contains(j))
                .chain(cpu.iter().filter(|j| !gpu.contains(j)))
            {
                let r = scene
                    .domain
                    .min_image(p.position[i] - p.position[*j as usize])
                    .length();
                assert!(
                    (r / support - 1.0).abs() < 2e-5,
                    "particle {i}: neighbour {j} at r = {} support",
                    r / support
                );
                borderline += 1;
            }
        }
    }
    eprintln!(
        "neighbour lists: {} rows equal but for {borderline} pairs at the support radius",
        p.len()
    );
}

#[test]
fn reorder_gathers_the_fluid_in_cell_order() {
    let Some(ctx) = common::gpu("reorder_gathers_the_fluid_in_cell_order") else {
        return;
    };
    let scene = common::cavity(&["resolution.particles=41"]);
    let mut p = seeded(&scene);
    let mut unit = common::uniform(99u64);
    for v in &mut p.velocity[..p.n_fluid] {
        *v = DVec2::new(unit(), unit());
    }
    let support = scene.kernel.support();
    let grid = CellGrid::build(&scene.domain, support, &p.position);
    let cap = NeighbourLists::capacity_for(support / scene.dx);
    let nl = NeighbourLists::build(&scene.domain, support, &p.position, cap).unwrap();
    let gl = mbt_ghosts(&p, &nl, &scene.domain, support);
    let state = GpuState::upload(&ctx, &scene, &p, &nl, &gl, 1.0).unwrap();
    let n = p.len();
    let before: Vec<[f32; 2]> = buffers::read(&ctx, &state.position, n).unwrap();
    let v_before: Vec<[f32; 2]> = buffers::read(&ctx, &state.velocity, n).unwrap();
    let search = NeighbourSearch::new(&ctx, &scene, &state).unwrap();
    let reorder = Reorder::new(&ctx, &state, &search.sort.order).unwrap();
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    search.record(&mut encoder);
    reorder.record(&mut encoder, &state);
    ctx.queue.submit([encoder.finish()]);

    let id: Vec<u32> = buffers::read(&ctx, &state.id, n).unwrap();
    assert_eq!(id[..p.n_fluid], grid.fluid_order(p.n_fluid), "fluid order");
    assert!(
        id[p.n_fluid..]
            .iter()
            .zip(p.n_fluid as u32..)
            .all(|(a, b)| *a == b),
        "wall particles stay in place"
    );
    assert_ne!(id[..p.n_fluid], (0..p.n_fluid as u32).collect::<Vec<_>>());
    let after: Vec<[f32; 2]> = buffers::read(&ctx, &state.position, n).unwrap();
    let v_after: Vec<[f32; 2]> = buffers::read(&ctx, &state.velocity, n).unwrap();
    for (k, &i) in id.iter().enumerate() {
        assert_eq!(after[k], before[i as usize], "position of {i}");
        assert_eq!(v_after[k], v_before[i as usize], "velocity of {i}");
    }
}

#[test]
fn overflow_is_reported() {
    let Some(ctx) = common::gpu("overflow_is_reported") else {
        return;
    };
    let scene = common::cavity(&["resolution.particles=41"]);
    let mut p = Particles::for_scene(&scene);
    let support = scene.kernel.support();
    let cap = NeighbourLists::capacity_for(support / scene.dx);
    let nl = NeighbourLists::build(&scene.domain, support, &p.position, cap).unwrap();
    let gl = mbt_ghosts(&p, &nl, &scene.domain, support);
    // Crowd 200 fluid particles onto one spot after the upload sized the rows: each then
    // has about 200 neighbours where it had 24, beyond the room the upload left.
    for x in &mut p.position[..200] {
        *x = DVec2::splat(0.05);
    }
    let state = GpuState::upload(&ctx, &scene, &p, &nl, &gl, 1.0).unwrap();
    let search = NeighbourSearch::new(&ctx, &scene, &state).unwrap();
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    search.record(&mut encoder);
    ctx.queue.submit([encoder.finish()]);
    let total = search.overflow(&ctx).unwrap();
    let held = state.neighbours.size() / 4;
    assert!(
        p.len() as u64 + 1 + total as u64 > held,
        "{total} entries reported in a buffer of {held}"
    );
}

#[test]
fn multi_level_scan_equals_the_sequential_prefix_sum() {
    let Some(ctx) = common::gpu("multi_level_scan_equals_the_sequential_prefix_sum") else {
        return;
    };
    // 3 levels: 70001 entries -> 274 block totals -> 2 -> 1.
    let mut unit = common::uniform(7);
    let data: Vec<u32> = (0..70_001).map(|_| (unit() * 20.0) as u32).collect();
    let buffer = buffers::storage(&ctx, "scan test", &data, wgpu::BufferUsages::empty()).unwrap();
    let scan = tangent::gpu::passes::PrefixScan::new(&ctx, &buffer, data.len() as u32).unwrap();
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    scan.record(&mut encoder);
    ctx.queue.submit([encoder.finish()]);
    let got: Vec<u32> = buffers::read(&ctx, &buffer, data.len()).unwrap();
    let mut want = Vec::with_capacity(data.len());
    let mut acc = 0u32;
    for v in &data {
        want.push(acc);
        acc += v;
    }
    assert_eq!(got, want);
}
