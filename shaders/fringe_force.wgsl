// The x-force of the fringe region on the fluid over density, sum V lambda(x) (U_x - v_x),
// for the drag's momentum balance: two-level, fixed order, as mean_velocity.wgsl, with the
// band's constants as fringe.wgsl's. CPU twin: cpu::stages::fringe_force.

struct ReduceParams {
    n: u32,
    groups: u32,
    pad0: u32,
    pad1: u32,
}

@group(0) @binding(0) var<uniform> rp: ReduceParams;
@group(0) @binding(1) var<storage, read> position: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read> velocity: array<vec2<f32>>;
@group(0) @binding(3) var<storage, read> volume: array<f32>;
@group(0) @binding(4) var<storage, read_write> partials: array<f32>;
@group(0) @binding(5) var<storage, read_write> result: array<f32>;

override START: f32 = 0.0;
override END: f32 = 1.0;
override RATE: f32 = 0.0;
override STREAM_X: f32 = 1.0;

var<workgroup> tile: array<f32, 256>;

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
    var f = 0.0;
    if gid.x < rp.n {
        let x = position[gid.x].x;
        if x > START && x < END {
            let s = sin(PI * (x - START) / (END - START));
            f = volume[gid.x] * RATE * s * s * (STREAM_X - velocity[gid.x].x);
        }
    }
    tile[lid.x] = f;
    tree_sum(lid.x);
    if lid.x == 0u {
        partials[wid.x] = tile[0];
    }
}

@compute @workgroup_size(256)
fn final_sum(@builtin(local_invocation_id) lid: vec3<u32>) {
    var f = 0.0;
    for (var g = lid.x; g < rp.groups; g += 256u) {
        f = f + partials[g];
    }
    tile[lid.x] = f;
    tree_sum(lid.x);
    if lid.x == 0u {
        result[0] = tile[0];
    }
}
