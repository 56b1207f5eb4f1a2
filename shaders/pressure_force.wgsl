// The pressure force (WCSPH): v = v* - dt sum_j m_j (p_i / rho_i^2 + p_j / rho_j^2)
// grad_i W_ij over real neighbours and ghosts at fluid particles, in place on v*, from the
// equation of state's pressures and the density excesses (rho = 1 + d in units of rho0).
// CPU twin: cpu::stages::pressure_force.

@group(0) @binding(0) var<uniform> params: StepParams;
@group(0) @binding(1) var<storage, read> position: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read> density: array<f32>;
@group(0) @binding(3) var<storage, read> walls: array<Wall>;
@group(0) @binding(4) var<storage, read> neighbours: array<u32>;
@group(0) @binding(5) var<storage, read> ghost_start: array<u32>;
@group(0) @binding(6) var<storage, read> ghosts: array<Ghost>;
@group(0) @binding(7) var<storage, read> pressure: array<f32>;
@group(0) @binding(8) var<storage, read_write> v_star: array<vec2<f32>>;

// c0 / U.
override SOUND_SPEED: f32 = 10.0;
// The fluid particles' and the wall particles' mass over rho0 L^2.
override FLUID_MASS: f32 = 1.0;
override WALL_MASS: f32 = 1.0;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = flat_index(id, nwg, 64u);
    if i >= params.n_fluid {
        return;
    }
    let h = params.h;
    let rho_i = 1.0 + density[i];
    let own = pressure[i] / (rho_i * rho_i);
    var a = vec2<f32>(0.0);
    let span = row_span(i, params.n_total);
    for (var e = span.x; e < span.y; e++) {
        let j = neighbours[e];
        let r = min_image(position[i] - position[j], params);
        let m = select(FLUID_MASS, WALL_MASS, j >= params.n_fluid);
        let rho_j = 1.0 + density[j];
        a -= grad_w(r, h) * (m * (own + pressure[j] / (rho_j * rho_j)));
    }
    for (var g = ghost_start[i]; g < ghost_start[i + 1u]; g++) {
        let gh = ghosts[g];
        let state = ghost_state(gh, params, SOUND_SPEED);
        let rho_g = 1.0 + state.y;
        a -= grad_w(gh.offset, h) * (FLUID_MASS * gh.share * (own + state.x / (rho_g * rho_g)));
    }
    v_star[i] = v_star[i] + params.dt * a;
}
