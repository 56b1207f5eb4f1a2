// Particle reordering by cell: the fluid particles are gathered in the order of the last
// cell sort, so that neighbours sit close together in memory. Wall particles stay where
// they are, after the fluid. `flag_fluid` marks the sorted slots that hold a fluid
// particle; after the scan of the marks, `gather` copies each fluid particle's fields to
// its rank. CPU twin: cpu::neighbours::CellGrid::fluid_order.

struct ReorderParams {
    n_fluid: u32,
    n_total: u32,
    pad0: u32,
    pad1: u32,
}

@group(0) @binding(0) var<uniform> rp: ReorderParams;
@group(0) @binding(1) var<storage, read> order: array<u32>;
@group(0) @binding(2) var<storage, read_write> rank: array<u32>;
@group(0) @binding(3) var<storage, read> position: array<vec2<f32>>;
@group(0) @binding(4) var<storage, read> velocity: array<vec2<f32>>;
@group(0) @binding(5) var<storage, read> volume: array<f32>;
@group(0) @binding(6) var<storage, read> pressure: array<f32>;
@group(0) @binding(7) var<storage, read> id: array<u32>;
@group(0) @binding(8) var<storage, read_write> vectors_out: array<vec2<f32>>;
@group(0) @binding(9) var<storage, read_write> scalars_out: array<f32>;
@group(0) @binding(10) var<storage, read_write> id_out: array<u32>;

@compute @workgroup_size(256)
fn flag_fluid(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let s = flat_index(gid, nwg, 256u);
    if s >= rp.n_total {
        return;
    }
    rank[s] = select(0u, 1u, order[s] < rp.n_fluid);
}

// vectors_out holds position then velocity, scalars_out volume then pressure, n_fluid
// entries each.
@compute @workgroup_size(256)
fn gather(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let s = flat_index(gid, nwg, 256u);
    if s >= rp.n_total {
        return;
    }
    let src = order[s];
    if src >= rp.n_fluid {
        return;
    }
    let k = rank[s];
    vectors_out[k] = position[src];
    vectors_out[rp.n_fluid + k] = velocity[src];
    scalars_out[k] = volume[src];
    scalars_out[rp.n_fluid + k] = pressure[src];
    id_out[k] = id[src];
}
