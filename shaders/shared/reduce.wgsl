// The two-level, fixed-order reduction that max_speed.wgsl, mean_velocity.wgsl and
// fringe_force.wgsl share (gpu::passes::motion::Reduction puts it before each): every
// workgroup of 256 combines its entries' `term(i)` into `partials`, then one workgroup
// combines the partials into `result`, as many of the vec4's components as `result` holds.
// The order of the combinations is fixed, so that a run repeats bit for bit. The shader
// gives `term(i)`, entry i's vec4 (i < rp.n), and `combine(a, b)`, an associative operation
// with the zero vector as its identity.

struct ReduceParams {
    n: u32,
    groups: u32,
    pad0: u32,
    pad1: u32,
}

@group(0) @binding(0) var<uniform> rp: ReduceParams;
@group(0) @binding(1) var<storage, read_write> partials: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> result: array<f32>;

var<workgroup> tile: array<vec4<f32>, 256>;

fn combine_tile(lid: u32) {
    for (var s = 128u; s > 0u; s = s / 2u) {
        workgroupBarrier();
        if lid < s {
            tile[lid] = combine(tile[lid], tile[lid + s]);
        }
    }
    workgroupBarrier();
}

@compute @workgroup_size(256)
fn reduce_partial(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = flat_index(gid, nwg, 256u);
    var m = vec4<f32>(0.0);
    if i < rp.n {
        m = term(i);
    }
    tile[lid.x] = m;
    combine_tile(lid.x);
    // The workgroups of the grid past rp.groups have no partial.
    let group = flat_group(wid, nwg);
    if lid.x == 0u && group < rp.groups {
        partials[group] = tile[0];
    }
}

@compute @workgroup_size(256)
fn reduce_final(@builtin(local_invocation_id) lid: vec3<u32>) {
    var m = vec4<f32>(0.0);
    for (var g = lid.x; g < rp.groups; g += 256u) {
        m = combine(m, partials[g]);
    }
    tile[lid.x] = m;
    combine_tile(lid.x);
    if lid.x == 0u {
        for (var k = 0u; k < min(arrayLength(&result), 4u); k++) {
            result[k] = tile[0][k];
        }
    }
}
