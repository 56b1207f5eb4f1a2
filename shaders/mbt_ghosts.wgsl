// MBT ghosts of every fluid particle, as in src/sph/mbt.rs: for each fluid neighbour j
// (itself first, then its list in index order) and each wall particle b in its list, the
// mirror of j about b's tangent is a ghost when b, j (from b) and the image are inside
// the support and both i and j are in front of b's tangent; the n_ij images of one
// mother share its mass. `count_ghosts` writes the count per particle, a prefix scan
// turns the counts into starts, `fill_ghosts` writes them compacted; more than the
// buffer holds raises `overflow`. The support test keeps a
// margin suited to f32. With SINGLE_TANGENT (the rival treatment of Morris et al. 1997)
// only the wall particle nearest i is mirrored about. CPU twin: cpu::ghosts::ghosts.

override SINGLE_TANGENT: bool = false;

@group(0) @binding(0) var<uniform> params: StepParams;
@group(0) @binding(1) var<storage, read> position: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read> walls: array<Wall>;
@group(0) @binding(3) var<storage, read> neighbours: array<u32>;
@group(0) @binding(4) var<storage, read_write> ghost_start: array<u32>;
@group(0) @binding(5) var<storage, read_write> ghosts: array<Ghost>;
@group(0) @binding(6) var<storage, read_write> overflow: array<atomic<u32>>;

fn inside(d: vec2<f32>, s: f32) -> bool {
    return dot(d, d) < s * s;
}

// Visits the ghosts of fluid particle i; writes them from `first` when `write`.
fn visit(i: u32, write: bool, first: u32) -> u32 {
    let s = kernel_support(params.h) * (1.0 - 1e-5);
    let front = 1e-5 * s;
    let span = row_span(i, params.n_total);
    let count = span.y - span.x;
    let pi = position[i];
    var n = 0u;
    // The single tangent: the nearest wall particle, ties to the lower index (GhostRule).
    var only = 0xffffffffu;
    if SINGLE_TANGENT {
        var best = 3.4e38;
        for (var e = span.x; e < span.y; e++) {
            let b = neighbours[e];
            if b < params.n_fluid {
                continue;
            }
            let db = min_image(position[b] - pi, params);
            let d2 = dot(db, db);
            if d2 < best || (d2 == best && b < only) {
                best = d2;
                only = b;
            }
        }
    }
    for (var kj = 0u; kj <= count; kj++) {
        // kj = 0 is the particle itself: its own mirror images are ghosts too.
        var j = i;
        if kj > 0u {
            j = neighbours[span.x + kj - 1u];
        }
        if j >= params.n_fluid {
            continue;
        }
        let dj = min_image(position[j] - pi, params);
        if !inside(dj, s) {
            continue;
        }
        var images = 0u;
        let rounds = select(1u, 2u, write);
        for (var round = 0u; round < rounds; round++) {
            for (var e = span.x; e < span.y; e++) {
                let b = neighbours[e];
                if b < params.n_fluid || (SINGLE_TANGENT && b != only) {
                    continue;
                }
                let db = min_image(position[b] - pi, params);
                let nb = walls[b - params.n_fluid].normal;
                // Receiver and mother both in front of b's tangent (sph::mbt).
                if !inside(db, s) || !inside(dj - db, s) || -dot(db, nb) <= front || dot(dj - db, nb) <= front {
                    continue;
                }
                let g = dj - 2.0 * dot(dj - db, nb) * nb;
                if !inside(g, s) {
                    continue;
                }
                if round == 0u {
                    images += 1u;
                } else if write {
                    let at = first + n;
                    if at < arrayLength(&ghosts) {
                        ghosts[at] = Ghost(-g, j, b, 1.0 / f32(images), 0u);
                    } else {
                        atomicMax(&overflow[0], at + 1u);
                    }
                    n += 1u;
                }
            }
            if images == 0u {
                break;
            }
        }
        if !write {
            n += images;
        }
    }
    return n;
}

@compute @workgroup_size(64)
fn count_ghosts(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = flat_index(gid, nwg, 64u);
    if i > params.n_fluid {
        return;
    }
    // Entry n_fluid stays 0, so that after the scan it holds the total.
    if i == params.n_fluid {
        ghost_start[i] = 0u;
        return;
    }
    ghost_start[i] = visit(i, false, 0u);
}

@compute @workgroup_size(64)
fn fill_ghosts(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = flat_index(gid, nwg, 64u);
    if i >= params.n_fluid {
        return;
    }
    visit(i, true, ghost_start[i]);
}
