// div v at fluid particles (zero at wall particles), ghosts included. Under a free surface
// (WITHOUT_BODY_FORCE) the fluid's v* is taken less dt F: the walls' Neumann condition
// already holds the fluid against the body force, and the ghosts of dt F would count that
// wall flux twice. With DENSITY_RELAXATION = alpha > 0 the source also asks for that share
// of the particle's density error in one step, alpha (C_i - 1) / dt with C_i its Shepard
// sum over itself, its real neighbours and its ghosts (Asai et al. 2012). With ACCUMULATE
// (a further projection, `solver.projections`) the buffer holds the pressure system's
// right-hand side, and each fluid row takes V_i rho div_i / dt off it, div that of the
// velocity the last projection left; the wall rows keep theirs. CPU twins:
// cpu::stages::divergence, cpu::stages::without_body_force,
// cpu::stages::density_relaxation, cpu::ppe::accumulate_divergence.

@group(0) @binding(0) var<uniform> params: StepParams;
@group(0) @binding(1) var<storage, read> position: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read> velocity: array<vec2<f32>>;
@group(0) @binding(3) var<storage, read> volume: array<f32>;
@group(0) @binding(4) var<storage, read> walls: array<Wall>;
@group(0) @binding(5) var<storage, read> neighbours: array<u32>;
@group(0) @binding(6) var<storage, read> ghost_start: array<u32>;
@group(0) @binding(7) var<storage, read> ghosts: array<Ghost>;
@group(0) @binding(8) var<storage, read_write> divergence: array<f32>;

override WITHOUT_BODY_FORCE: bool = false;
override DENSITY_RELAXATION: f32 = 0.0;
override ACCUMULATE: bool = false;

fn v_of(k: u32) -> vec2<f32> {
    let less = WITHOUT_BODY_FORCE && k < params.n_fluid;
    return velocity[k] - select(vec2<f32>(0.0), params.dt * params.force, less);
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = flat_index(id, nwg, 64u);
    if i >= params.n_total {
        return;
    }
    if i >= params.n_fluid {
        if !ACCUMULATE {
            divergence[i] = 0.0;
        }
        return;
    }
    let h = params.h;
    let vi = v_of(i);
    let relax = DENSITY_RELAXATION > 0.0;
    var div = 0.0;
    var shepard = select(0.0, volume[i] * kernel_w(0.0, h), relax);
    let span = row_span(i, params.n_total);
    for (var e = span.x; e < span.y; e++) {
        let j = neighbours[e];
        let r = min_image(position[i] - position[j], params);
        var vj = v_of(j);
        if j >= params.n_fluid {
            let wj = walls[j - params.n_fluid];
            vj = wall_velocity_seen(wj.condition, vi, vj, wj.normal);
        }
        div += volume[j] * dot(vj - vi, grad_w(r, h));
        if relax {
            shepard += volume[j] * kernel_w(length(r), h);
        }
    }
    for (var g = ghost_start[i]; g < ghost_start[i + 1u]; g++) {
        let gh = ghosts[g];
        let w = walls[gh.wall - params.n_fluid];
        let vg = ghost_velocity(w.condition, v_of(gh.mother), v_of(gh.wall), w.normal);
        let vol = volume[gh.mother] * gh.share;
        div += vol * dot(vg - vi, grad_w(gh.offset, h));
        if relax {
            shepard += vol * kernel_w(length(gh.offset), h);
        }
    }
    if relax {
        div -= DENSITY_RELAXATION * (shepard - 1.0) / params.dt;
    }
    if ACCUMULATE {
        divergence[i] -= volume[i] * params.rho * div / params.dt;
    } else {
        divergence[i] = div;
    }
}
