// Fickian particle shifting (Lind et al. 2012): dr = -A h |v|max dt grad C, grad C over
// real neighbours and ghosts (|v|max of the projected velocity, reduced on the device), and the velocity carried to the shifted position,
// v += (grad v) dr. Reads v (after projection) from `v_star`, writes the corrected
// velocity into `velocity` and dr into `shift`. CPU twin: cpu::stages::shifting.

struct ShiftParams {
    // The shifting coefficient A.
    coefficient: f32,
    pad0: f32,
    pad1: f32,
    pad2: f32,
}

@group(0) @binding(0) var<uniform> params: StepParams;
@group(0) @binding(1) var<uniform> sh: ShiftParams;
@group(0) @binding(2) var<storage, read> position: array<vec2<f32>>;
@group(0) @binding(3) var<storage, read> volume: array<f32>;
@group(0) @binding(4) var<storage, read> walls: array<Wall>;
@group(0) @binding(5) var<storage, read> neighbours: array<u32>;
@group(0) @binding(6) var<storage, read> ghost_start: array<u32>;
@group(0) @binding(7) var<storage, read> ghosts: array<Ghost>;
@group(0) @binding(8) var<storage, read> v_star: array<vec2<f32>>;
@group(0) @binding(9) var<storage, read_write> velocity: array<vec2<f32>>;
@group(0) @binding(10) var<storage, read_write> shift: array<vec2<f32>>;
// max |v| after projection, from the max_speed reduction.
@group(0) @binding(11) var<storage, read> max_speed: array<f32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= params.n_total {
        return;
    }
    let vi = v_star[i];
    if i >= params.n_fluid {
        velocity[i] = vi;
        return;
    }
    let h = params.h;
    var grad_c = vec2<f32>(0.0);
    // Columns of grad v: d v / dx and d v / dy.
    var gx = vec2<f32>(0.0);
    var gy = vec2<f32>(0.0);
    let row = i * (CAPACITY + 1u);
    let count = neighbours[row];
    for (var k = 0u; k < count; k++) {
        let j = neighbours[row + 1u + k];
        let g = grad_w(min_image(position[i] - position[j], params), h) * volume[j];
        grad_c += g;
        var vj = v_star[j];
        if j >= params.n_fluid {
            let wj = walls[j - params.n_fluid];
            vj = wall_velocity_seen(wj.condition, vi, vj, wj.normal);
        }
        let dv = vj - vi;
        gx += dv * g.x;
        gy += dv * g.y;
    }
    for (var n = ghost_start[i]; n < ghost_start[i + 1u]; n++) {
        let gh = ghosts[n];
        let w = walls[gh.wall - params.n_fluid];
        let g = grad_w(gh.offset, h) * (volume[gh.mother] * gh.share);
        grad_c += g;
        let dv = ghost_velocity(w.condition, v_star[gh.mother], v_star[gh.wall], w.normal) - vi;
        gx += dv * g.x;
        gy += dv * g.y;
    }
    let dr = grad_c * (-sh.coefficient * h * max_speed[0] * params.dt);
    shift[i] = dr;
    velocity[i] = vi + gx * dr.x + gy * dr.y;
}
