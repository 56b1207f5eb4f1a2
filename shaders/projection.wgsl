// v = v* - dt grad p / rho at fluid particles, in place on v* (Eq. 6 for grad p; ghosts
// carry their mother's pressure plus the hydrostatic offset along the wall normal).
// CPU twin: cpu::stages::projection.

@group(0) @binding(0) var<uniform> params: StepParams;
@group(0) @binding(1) var<storage, read> position: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read> volume: array<f32>;
@group(0) @binding(3) var<storage, read> walls: array<Wall>;
@group(0) @binding(4) var<storage, read> neighbours: array<u32>;
@group(0) @binding(5) var<storage, read> ghost_start: array<u32>;
@group(0) @binding(6) var<storage, read> ghosts: array<Ghost>;
@group(0) @binding(7) var<storage, read> pressure: array<f32>;
@group(0) @binding(8) var<storage, read_write> v_star: array<vec2<f32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = flat_index(id, nwg, 64u);
    if i >= params.n_fluid {
        return;
    }
    let h = params.h;
    let pi = pressure[i];
    var grad = vec2<f32>(0.0);
    let span = row_span(i, params.n_total);
    for (var e = span.x; e < span.y; e++) {
        let j = neighbours[e];
        let r = min_image(position[i] - position[j], params);
        grad += grad_w(r, h) * (volume[j] * (pressure[j] - pi));
    }
    for (var g = ghost_start[i]; g < ghost_start[i + 1u]; g++) {
        let gh = ghosts[g];
        let pg = pressure[gh.mother] + ghost_pressure_offset(gh, params);
        grad += grad_w(gh.offset, h) * (volume[gh.mother] * gh.share * (pg - pi));
    }
    v_star[i] = v_star[i] - params.dt / params.rho * grad;
}

// p_g - p_mother under a body force: rho (F . n) (n . (r_g - r_j)) = -2 rho (F . n) ((r_j - r_b) . n).
fn ghost_pressure_offset(gh: Ghost, p: StepParams) -> f32 {
    let n = walls[gh.wall - p.n_fluid].normal;
    let d = dot(min_image(position[gh.mother] - position[gh.wall], p), n);
    return -2.0 * p.rho * dot(p.force, n) * d;
}
