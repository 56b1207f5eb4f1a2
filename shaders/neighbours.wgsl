// Cell sort and neighbour lists. `cell_keys` bins each particle and counts per cell;
// after the scan of the counts, `scatter` places particles by cell and `sort_cells` puts
// each cell's particles in index order, so the result is the stable counting sort of the
// CPU whatever order the atomics took. The lists are compressed rows (shared/rows.wgsl):
// `count_lists` scans the 3 x 3 cells around each particle and writes its count into the
// offsets, a prefix scan turns the counts into offsets with the total in entry n, and
// `fill_lists` walks the cells again and writes each row in index order. A total beyond
// the buffer writes no row (the host reads the total and grows the buffer). CPU twins:
// cpu::neighbours::CellGrid::build and NeighbourLists::build.

struct GridParams {
    origin: vec2<f32>,
    inv_cell: f32,
    support: f32,
    dims: vec2<u32>,
    periodic: vec2<u32>,
    size: vec2<f32>,
    n: u32,
    cells: u32,
}

@group(0) @binding(0) var<uniform> gp: GridParams;
@group(0) @binding(1) var<storage, read> position: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read_write> keys: array<u32>;
@group(0) @binding(3) var<storage, read_write> cell_start: array<atomic<u32>>;
@group(0) @binding(4) var<storage, read_write> cursor: array<atomic<u32>>;
@group(0) @binding(5) var<storage, read_write> order: array<u32>;
@group(0) @binding(6) var<storage, read_write> neighbours: array<u32>;

fn coord(p: vec2<f32>) -> vec2<i32> {
    let c = vec2<i32>(floor((p - gp.origin) * gp.inv_cell));
    let d = vec2<i32>(gp.dims);
    var out = c;
    for (var a = 0; a < 2; a++) {
        if gp.periodic[a] != 0u {
            out[a] = ((c[a] % d[a]) + d[a]) % d[a];
        } else {
            out[a] = clamp(c[a], 0, d[a] - 1);
        }
    }
    return out;
}

fn grid_min_image(d: vec2<f32>) -> vec2<f32> {
    var out = d;
    if gp.periodic.x != 0u {
        out.x -= gp.size.x * round(out.x / gp.size.x);
    }
    if gp.periodic.y != 0u {
        out.y -= gp.size.y * round(out.y / gp.size.y);
    }
    return out;
}

@compute @workgroup_size(256)
fn cell_keys(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = flat_index(gid, nwg, 256u);
    if i >= gp.n {
        return;
    }
    let c = coord(position[i]);
    let k = u32(c.y) * gp.dims.x + u32(c.x);
    keys[i] = k;
    atomicAdd(&cell_start[k], 1u);
}

@compute @workgroup_size(256)
fn scatter(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = flat_index(gid, nwg, 256u);
    if i >= gp.n {
        return;
    }
    let k = keys[i];
    let slot = atomicLoad(&cell_start[k]) + atomicAdd(&cursor[k], 1u);
    order[slot] = i;
}

@compute @workgroup_size(256)
fn sort_cells(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let c = flat_index(gid, nwg, 256u);
    if c >= gp.cells {
        return;
    }
    let a = atomicLoad(&cell_start[c]);
    let b = a + atomicLoad(&cursor[c]);
    for (var s = a + 1u; s < b; s++) {
        let v = order[s];
        var t = s;
        while t > a && order[t - 1u] > v {
            order[t] = order[t - 1u];
            t -= 1u;
        }
        order[t] = v;
    }
}

// Walks the 3 x 3 cells around particle i and counts its neighbours; writes them from
// entry `first` on when `write`.
fn walk(i: u32, write: bool, first: u32) -> u32 {
    let p = position[i];
    let c = coord(p);
    let d = vec2<i32>(gp.dims);
    // The support test keeps a margin suited to f32 (pairs closer to the support radius
    // than that carry no weight).
    let s = gp.support * (1.0 - 1e-5);
    var count = 0u;
    for (var dy = -1; dy <= 1; dy++) {
        for (var dx = -1; dx <= 1; dx++) {
            var x = c.x + dx;
            var y = c.y + dy;
            if gp.periodic.x != 0u {
                x = (x + d.x) % d.x;
            } else if x < 0 || x >= d.x {
                continue;
            }
            if gp.periodic.y != 0u {
                y = (y + d.y) % d.y;
            } else if y < 0 || y >= d.y {
                continue;
            }
            let k = u32(y) * gp.dims.x + u32(x);
            let a = atomicLoad(&cell_start[k]);
            let b = a + atomicLoad(&cursor[k]);
            for (var t = a; t < b; t++) {
                let j = order[t];
                if j == i {
                    continue;
                }
                let r = grid_min_image(p - position[j]);
                if dot(r, r) < s * s {
                    if write {
                        neighbours[first + count] = j;
                    }
                    count += 1u;
                }
            }
        }
    }
    return count;
}

@compute @workgroup_size(64)
fn count_lists(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = flat_index(gid, nwg, 64u);
    if i > gp.n {
        return;
    }
    // Entry n stays 0, so that after the scan it holds the rows' total.
    if i == gp.n {
        neighbours[i] = 0u;
        return;
    }
    neighbours[i] = walk(i, false, 0u);
}

@compute @workgroup_size(64)
fn fill_lists(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = flat_index(gid, nwg, 64u);
    if i >= gp.n {
        return;
    }
    let base = gp.n + 1u;
    if base + neighbours[gp.n] > arrayLength(&neighbours) {
        return;
    }
    let first = base + neighbours[i];
    let count = walk(i, true, first);
    // Index order, as on the CPU: insertion sort of the row.
    for (var u = first + 1u; u < first + count; u++) {
        let v = neighbours[u];
        var t = u;
        while t > first && neighbours[t - 1u] > v {
            neighbours[t] = neighbours[t - 1u];
            t -= 1u;
        }
        neighbours[t] = v;
    }
}
