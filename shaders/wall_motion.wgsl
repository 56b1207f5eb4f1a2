// The wall-motion stage, the bodies' states at the step's end. `lead` (before the viscous
// stage): every particle of a moving wall takes its velocity then, where it stands.
// `place` (after the advection): every particle of a moving wall where its body's law
// puts it, from where it stood at t = 0: r = c + R (r0 - c0), v = u + omega x r, and
// (TURN = 1, a wall rotates) its normal R n0. `push_out`: a fluid particle behind the
// moving wall particle nearest it (faces before corners, ties to the lower index) is
// mirrored back in front of its tangent, its normal velocity relative to the wall
// reversed where it points into the wall, and counted. Positions from the domain's
// lower corner over the length scale, speeds over the speed scale. CPU twins:
// cpu::wall_motion::wall_motion and WallMotion::push_out.

struct Moving {
    position: vec2<f32>,
    normal: vec2<f32>,
    index: u32,
    body: u32,
}

struct Body {
    center0: vec2<f32>,
    center: vec2<f32>,
    velocity: vec2<f32>,
    // (cos, sin) of the angle turned since t = 0.
    rotation: vec2<f32>,
    angular_velocity: f32,
    pad: f32,
}

@group(0) @binding(0) var<uniform> params: StepParams;
@group(0) @binding(1) var<storage, read> moving: array<Moving>;
@group(0) @binding(2) var<storage, read> bodies: array<Body>;
@group(0) @binding(3) var<storage, read_write> position: array<vec2<f32>>;
@group(0) @binding(4) var<storage, read_write> velocity: array<vec2<f32>>;
@group(0) @binding(5) var<storage, read_write> walls: array<Wall>;
@group(0) @binding(6) var<storage, read> neighbours: array<u32>;
// Per wall particle: 1 where it belongs to a moving wall.
@group(0) @binding(7) var<storage, read> moves: array<u32>;
@group(0) @binding(8) var<storage, read_write> crossings: array<atomic<u32>>;

override COUNT: u32 = 0u;
override TURN: u32 = 0u;

fn wrap(p: vec2<f32>) -> vec2<f32> {
    var out = p;
    for (var a = 0; a < 2; a++) {
        if params.periodic[a] != 0u {
            let l = params.size[a];
            out[a] = out[a] - l * floor(out[a] / l);
            if out[a] >= l {
                out[a] -= l;
            }
        }
    }
    return out;
}

fn rotate(c: vec2<f32>, d: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(c.x * d.x - c.y * d.y, c.y * d.x + c.x * d.y);
}

// The local velocity of a body's point at r from its centre.
fn local_velocity(b: Body, r: vec2<f32>) -> vec2<f32> {
    return b.velocity + b.angular_velocity * vec2<f32>(-r.y, r.x);
}

@compute @workgroup_size(64)
fn lead(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let k = flat_index(id, nwg, 64u);
    if k >= COUNT {
        return;
    }
    let m = moving[k];
    let b = bodies[m.body];
    velocity[m.index] = local_velocity(b, rotate(b.rotation, m.position - b.center0));
}

@compute @workgroup_size(64)
fn place(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let k = flat_index(id, nwg, 64u);
    if k >= COUNT {
        return;
    }
    let m = moving[k];
    let b = bodies[m.body];
    let r = rotate(b.rotation, m.position - b.center0);
    position[m.index] = wrap(b.center + r);
    velocity[m.index] = local_velocity(b, r);
    if TURN != 0u {
        walls[m.index - params.n_fluid].normal = rotate(b.rotation, m.normal);
    }
}

@compute @workgroup_size(64)
fn push_out(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = flat_index(id, nwg, 64u);
    if i >= params.n_fluid {
        return;
    }
    let r = position[i];
    let span = row_span(i, params.n_total);
    var best = params.n_total;
    var best_corner = 2u;
    var best_r2 = 3.4e38;
    var best_d = vec2<f32>(0.0);
    for (var e = span.x; e < span.y; e++) {
        let w = neighbours[e];
        if w < params.n_fluid || moves[w - params.n_fluid] == 0u {
            continue;
        }
        let d = min_image(r - position[w], params);
        let r2 = dot(d, d);
        let corner = walls[w - params.n_fluid].corner;
        if corner < best_corner || (corner == best_corner && (r2 < best_r2 || (r2 == best_r2 && w < best))) {
            best_corner = corner;
            best_r2 = r2;
            best = w;
            best_d = d;
        }
    }
    if best >= params.n_total {
        return;
    }
    let n = walls[best - params.n_fluid].normal;
    let s = dot(best_d, n);
    if s >= 0.0 {
        return;
    }
    let rel = velocity[i] - velocity[best];
    velocity[i] -= 2.0 * min(dot(rel, n), 0.0) * n;
    position[i] = wrap(r - 2.0 * s * n);
    atomicAdd(&crossings[0], 1u);
}
