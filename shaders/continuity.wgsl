// Continuity with delta-SPH density diffusion (WCSPH), in the density excess d = rho / rho0
// - 1: d += dt (-(1 + d_i) sum_j V_j (v_j - v_i) . grad_i W_ij + delta h c0 sum_j V_j w_ij
// (d_i - d_j + F . r_ji / c0^2)), w_ij the Laplacian's weight, the hydrostatic part of
// d_j - d_i left out of the diffusion. `velocity` is the step's end velocity (v* after the
// pressure force); the result goes to `density_next`, wall particles keeping theirs.
// CPU twin: cpu::stages::continuity.

@group(0) @binding(0) var<uniform> params: StepParams;
@group(0) @binding(1) var<storage, read> position: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read> velocity: array<vec2<f32>>;
@group(0) @binding(3) var<storage, read> volume: array<f32>;
@group(0) @binding(4) var<storage, read> walls: array<Wall>;
@group(0) @binding(5) var<storage, read> neighbours: array<u32>;
@group(0) @binding(6) var<storage, read> ghost_start: array<u32>;
@group(0) @binding(7) var<storage, read> ghosts: array<Ghost>;
@group(0) @binding(8) var<storage, read> density: array<f32>;
@group(0) @binding(9) var<storage, read_write> density_next: array<f32>;

// c0 / U.
override SOUND_SPEED: f32 = 10.0;
// delta h c0 over L U.
override DIFFUSION: f32 = 0.0;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = flat_index(id, nwg, 64u);
    if i >= params.n_total {
        return;
    }
    let d_i = density[i];
    if i >= params.n_fluid {
        density_next[i] = d_i;
        return;
    }
    let h = params.h;
    let vi = velocity[i];
    let c2 = SOUND_SPEED * SOUND_SPEED;
    var div = 0.0;
    var lap = 0.0;
    let span = row_span(i, params.n_total);
    for (var e = span.x; e < span.y; e++) {
        let j = neighbours[e];
        let r = min_image(position[i] - position[j], params);
        var vj = velocity[j];
        if j >= params.n_fluid {
            let wj = walls[j - params.n_fluid];
            vj = wall_velocity_seen(wj.condition, vi, vj, wj.normal);
        }
        div += volume[j] * dot(vj - vi, grad_w(r, h));
        let w = laplacian_weight(length(r), h, params.softening);
        lap += volume[j] * w * (d_i - density[j] - dot(params.force, r) / c2);
    }
    for (var g = ghost_start[i]; g < ghost_start[i + 1u]; g++) {
        let gh = ghosts[g];
        let wall = walls[gh.wall - params.n_fluid];
        let vg = ghost_velocity(wall.condition, velocity[gh.mother], velocity[gh.wall], wall.normal);
        let vol = volume[gh.mother] * gh.share;
        div += vol * dot(vg - vi, grad_w(gh.offset, h));
        let d_g = ghost_state(gh, params, SOUND_SPEED).y;
        let w = laplacian_weight(length(gh.offset), h, params.softening);
        lap += vol * w * (d_i - d_g - dot(params.force, gh.offset) / c2);
    }
    density_next[i] = d_i + params.dt * (-(1.0 + d_i) * div + DIFFUSION * lap);
}
