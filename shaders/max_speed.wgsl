// max |v| over all particles, two-level: each workgroup's maximum into `partials`, then
// one workgroup over the partials into `result[0]`. The CPU computes the same maximum for
// the time step (cpu::CpuSolver::next_dt) and for shifting.

struct ReduceParams {
    n: u32,
    groups: u32,
    pad0: u32,
    pad1: u32,
}

@group(0) @binding(0) var<uniform> rp: ReduceParams;
@group(0) @binding(1) var<storage, read> velocity: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read_write> partials: array<f32>;
@group(0) @binding(3) var<storage, read_write> result: array<f32>;

var<workgroup> tile: array<f32, 256>;

fn tree_max(lid: u32) {
    for (var s = 128u; s > 0u; s = s / 2u) {
        workgroupBarrier();
        if lid < s {
            tile[lid] = max(tile[lid], tile[lid + s]);
        }
    }
    workgroupBarrier();
}

@compute @workgroup_size(256)
fn partial_max(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>) {
    var m = 0.0;
    if gid.x < rp.n {
        m = length(velocity[gid.x]);
        // NaN or Inf becomes the largest f32, so that the maximum carries it to the host
        // (max() may drop a NaN); the exponent bits are tested because x != x may be folded.
        if (bitcast<u32>(m) & 0x7f800000u) == 0x7f800000u {
            m = 3.4e38;
        }
    }
    tile[lid.x] = m;
    tree_max(lid.x);
    if lid.x == 0u {
        partials[wid.x] = tile[0];
    }
}

@compute @workgroup_size(256)
fn final_max(@builtin(local_invocation_id) lid: vec3<u32>) {
    var m = 0.0;
    for (var g = lid.x; g < rp.groups; g += 256u) {
        m = max(m, partials[g]);
    }
    tile[lid.x] = m;
    tree_max(lid.x);
    if lid.x == 0u {
        result[0] = tile[0];
    }
}
