// Predictor v* = v + dt (nu lap v + F) on fluid particles, wall particles keep their
// velocity. CPU twin: cpu::stages::viscous.

@group(0) @binding(0) var<uniform> params: StepParams;
@group(0) @binding(1) var<storage, read> position: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read> velocity: array<vec2<f32>>;
@group(0) @binding(3) var<storage, read> volume: array<f32>;
@group(0) @binding(4) var<storage, read> walls: array<Wall>;
@group(0) @binding(5) var<storage, read> neighbours: array<u32>;
@group(0) @binding(6) var<storage, read> ghost_start: array<u32>;
@group(0) @binding(7) var<storage, read> ghosts: array<Ghost>;
@group(0) @binding(8) var<storage, read_write> v_star: array<vec2<f32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = flat_index(id, nwg, 64u);
    if i >= params.n_total {
        return;
    }
    let vi = velocity[i];
    if i >= params.n_fluid {
        v_star[i] = vi;
        return;
    }
    let h = params.h;
    var lap = vec2<f32>(0.0);
    let span = row_span(i, params.n_total);
    for (var e = span.x; e < span.y; e++) {
        let j = neighbours[e];
        let r = length(min_image(position[i] - position[j], params));
        var vj = velocity[j];
        if j >= params.n_fluid {
            let wj = walls[j - params.n_fluid];
            vj = wall_velocity_seen(wj.condition, vi, vj, wj.normal);
        }
        lap += (vi - vj) * (volume[j] * laplacian_weight(r, h, params.softening));
    }
    for (var g = ghost_start[i]; g < ghost_start[i + 1u]; g++) {
        let gh = ghosts[g];
        let w = walls[gh.wall - params.n_fluid];
        let vg = ghost_velocity(w.condition, velocity[gh.mother], velocity[gh.wall], w.normal);
        lap += (vi - vg) * (volume[gh.mother] * gh.share * laplacian_weight(length(gh.offset), h, params.softening));
    }
    v_star[i] = vi + params.dt * (params.nu * lap + params.force);
}
