// The fluid's volume-weighted mean velocity, the flow drive's input: two-level, fixed
// order (each workgroup's sums of V v and V into `partials`, then one workgroup over the
// partials into `result` = [sum V v_x, sum V v_y, sum V]). CPU twin:
// Particles::mean_velocity.

struct ReduceParams {
    n: u32,
    groups: u32,
    pad0: u32,
    pad1: u32,
}

@group(0) @binding(0) var<uniform> rp: ReduceParams;
@group(0) @binding(1) var<storage, read> velocity: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read> volume: array<f32>;
@group(0) @binding(3) var<storage, read_write> partials: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read_write> result: array<f32>;

var<workgroup> tile: array<vec4<f32>, 256>;

fn tree_sum(lid: u32) {
    for (var s = 128u; s > 0u; s = s / 2u) {
        workgroupBarrier();
        if lid < s {
            tile[lid] = tile[lid] + tile[lid + s];
        }
    }
    workgroupBarrier();
}

@compute @workgroup_size(256)
fn partial_sum(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>) {
    var m = vec4<f32>(0.0);
    if gid.x < rp.n {
        let v = volume[gid.x];
        m = vec4<f32>(velocity[gid.x] * v, v, 0.0);
    }
    tile[lid.x] = m;
    tree_sum(lid.x);
    if lid.x == 0u {
        partials[wid.x] = tile[0];
    }
}

@compute @workgroup_size(256)
fn final_sum(@builtin(local_invocation_id) lid: vec3<u32>) {
    var m = vec4<f32>(0.0);
    for (var g = lid.x; g < rp.groups; g += 256u) {
        m = m + partials[g];
    }
    tile[lid.x] = m;
    tree_sum(lid.x);
    if lid.x == 0u {
        result[0] = tile[0].x;
        result[1] = tile[0].y;
        result[2] = tile[0].z;
    }
}
