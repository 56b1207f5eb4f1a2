// The rival treatments' wall repulsion, added to the predictor: v* += dt a, a the sum
// over the wall particles among i's neighbours of the Lennard-Jones force (MODEL 0, seed
// Eq. 16) or Monaghan's boundary force (MODEL 1, seed Eqs. 17-19), in the device's scaled
// units. CPU twin: cpu::stages::wall_force with sph::wall_force::WallForce.

@group(0) @binding(0) var<uniform> params: StepParams;
@group(0) @binding(1) var<storage, read> position: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read> walls: array<Wall>;
@group(0) @binding(3) var<storage, read> neighbours: array<u32>;
@group(0) @binding(4) var<storage, read_write> v_star: array<vec2<f32>>;

override MODEL: u32 = 0u;
// Lennard-Jones: cut-off r0 and strength K.
override R0: f32 = 1.0;
override STRENGTH: f32 = 1.0;
// Monaghan: the wall particles' spacing and the sound speed.
override SPACING: f32 = 1.0;
override SOUND_SPEED: f32 = 10.0;

fn acceleration(d: vec2<f32>, n: vec2<f32>) -> vec2<f32> {
    if MODEL == 0u {
        let r2 = dot(d, d);
        if r2 == 0.0 || r2 > R0 * R0 {
            return vec2<f32>(0.0);
        }
        let q = R0 / sqrt(r2);
        let q4 = q * q * q * q;
        return d * (STRENGTH * (q4 * q4 * q4 - q4) / r2);
    }
    let rn = dot(d, n);
    let rt = length(d - rn * n);
    if rn <= 0.0 || rt >= SPACING {
        return vec2<f32>(0.0);
    }
    let s = rn / params.h;
    var shape = 0.0;
    if s < 2.0 / 3.0 {
        shape = 2.0 / 3.0;
    } else if s < 1.0 {
        shape = 2.0 * s - 1.5 * s * s;
    } else if s < 2.0 {
        shape = 0.5 * (2.0 - s) * (2.0 - s);
    }
    let beta = 0.02 * SOUND_SPEED * SOUND_SPEED / rn;
    return n * (beta * shape * (1.0 - rt / SPACING));
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = flat_index(id, nwg, 64u);
    if i >= params.n_fluid {
        return;
    }
    var a = vec2<f32>(0.0);
    let span = row_span(i, params.n_total);
    for (var e = span.x; e < span.y; e++) {
        let j = neighbours[e];
        if j < params.n_fluid {
            continue;
        }
        let d = min_image(position[i] - position[j], params);
        a += acceleration(d, walls[j - params.n_fluid].normal);
    }
    v_star[i] += params.dt * a;
}
