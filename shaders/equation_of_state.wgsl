// Equation of state (WCSPH): the Tait pressure of every fluid particle from its density
// excess d = rho / rho0 - 1, and for every wall particle the Shepard average over its fluid
// neighbours of their pressure carried to it hydrostatically, p_j + rho0 F . (r_w - r_j),
// with the excess that pressure gives; every particle's volume m / rho from its excess.
// Pressures over rho0 U^2, masses over rho0 L^2. CPU twin: cpu::stages::equation_of_state.

@group(0) @binding(0) var<uniform> params: StepParams;
@group(0) @binding(1) var<storage, read> position: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read> neighbours: array<u32>;
@group(0) @binding(3) var<storage, read_write> density: array<f32>;
@group(0) @binding(4) var<storage, read_write> volume: array<f32>;
@group(0) @binding(5) var<storage, read_write> pressure: array<f32>;

// c0 / U.
override SOUND_SPEED: f32 = 10.0;
// The fluid particles' and the wall particles' mass over rho0 L^2.
override FLUID_MASS: f32 = 1.0;
override WALL_MASS: f32 = 1.0;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = flat_index(id, nwg, 64u);
    if i >= params.n_total {
        return;
    }
    if i < params.n_fluid {
        let d = density[i];
        pressure[i] = tait_pressure(d, SOUND_SPEED);
        volume[i] = FLUID_MASS / (1.0 + d);
        return;
    }
    var sum = 0.0;
    var weight = 0.0;
    let span = row_span(i, params.n_total);
    // Rows are in index order: the fluid neighbours come first.
    for (var e = span.x; e < span.y; e++) {
        let j = neighbours[e];
        if j >= params.n_fluid {
            break;
        }
        let r = min_image(position[i] - position[j], params);
        let w = kernel_w(length(r), params.h);
        sum += w * (tait_pressure(density[j], SOUND_SPEED) + params.rho * dot(params.force, r));
        weight += w;
    }
    let pw = select(0.0, sum / weight, weight > 0.0);
    let d = tait_excess(pw, SOUND_SPEED);
    pressure[i] = pw;
    density[i] = d;
    volume[i] = WALL_MASS / (1.0 + d);
}
