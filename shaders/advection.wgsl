// r += dt v + dr with the wall-crossing guard: a fluid particle that ends behind the
// tangent of its nearest wall particle (faces before corners, ties to the lower index) is
// reflected back in front of it, its normal velocity relative to the wall reversed, and
// counted; if that lands behind another wall it stays where it was; positions
// wrap on periodic axes. Writes `position_next` (the old positions are still read by
// others). CPU twin: cpu::stages::advection.

@group(0) @binding(0) var<uniform> params: StepParams;
@group(0) @binding(1) var<storage, read> position: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read> walls: array<Wall>;
@group(0) @binding(3) var<storage, read> neighbours: array<u32>;
@group(0) @binding(4) var<storage, read> shift: array<vec2<f32>>;
@group(0) @binding(5) var<storage, read_write> velocity: array<vec2<f32>>;
@group(0) @binding(6) var<storage, read_write> position_next: array<vec2<f32>>;
@group(0) @binding(7) var<storage, read_write> crossings: array<atomic<u32>>;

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

// The wall particle among i's neighbours that `r` is judged against: faces before
// corners (a corner's bisector tangent would let a particle slip past it), then the
// nearest, ties to the lower index. Returns n_total when i has no wall neighbour.
fn nearest_wall(i: u32, r: vec2<f32>) -> u32 {
    let span = row_span(i, params.n_total);
    var best = params.n_total;
    var best_corner = 2u;
    var best_r2 = 3.4e38;
    for (var e = span.x; e < span.y; e++) {
        let w = neighbours[e];
        if w < params.n_fluid {
            continue;
        }
        let d = min_image(r - position[w], params);
        let r2 = dot(d, d);
        let corner = walls[w - params.n_fluid].corner;
        if corner < best_corner || (corner == best_corner && (r2 < best_r2 || (r2 == best_r2 && w < best))) {
            best_corner = corner;
            best_r2 = r2;
            best = w;
        }
    }
    return best;
}

// How far `r` is in front of wall particle w's tangent (negative: behind it).
fn ahead(w: u32, r: vec2<f32>) -> f32 {
    return dot(min_image(r - position[w], params), walls[w - params.n_fluid].normal);
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = flat_index(id, nwg, 64u);
    if i >= params.n_total {
        return;
    }
    if i >= params.n_fluid {
        position_next[i] = position[i];
        return;
    }
    var v = velocity[i];
    var r = position[i] + params.dt * v + shift[i];
    let w = nearest_wall(i, r);
    if w < params.n_total {
        let s = ahead(w, r);
        if s < 0.0 {
            let n = walls[w - params.n_fluid].normal;
            r -= 2.0 * s * n;
            let rel = v - velocity[w];
            v -= 2.0 * min(dot(rel, n), 0.0) * n;
            atomicAdd(&crossings[0], 1u);
            let again = nearest_wall(i, r);
            if again < params.n_total && ahead(again, r) < 0.0 {
                r = position[i];
            }
        }
    }
    velocity[i] = v;
    position_next[i] = wrap(r);
}
