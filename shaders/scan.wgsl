// Exclusive prefix sum of u32, multi-level: `scan_blocks` scans each block of 256 in
// workgroup memory and writes the block's total to the next level; the host scans the
// totals the same way (three levels cover 16M entries), then `add_offsets` adds each
// block's scanned total back. Deterministic: integer sums in a fixed tree.
// CPU twin: the prefix sum in cpu::neighbours::CellGrid::build.

struct ScanParams {
    n: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

@group(0) @binding(0) var<uniform> sp: ScanParams;
@group(0) @binding(1) var<storage, read_write> data: array<u32>;
@group(0) @binding(2) var<storage, read_write> totals: array<u32>;

var<workgroup> tile: array<u32, 256>;

@compute @workgroup_size(256)
fn scan_blocks(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>) {
    let i = gid.x;
    var v = 0u;
    if i < sp.n {
        v = data[i];
    }
    tile[lid.x] = v;
    // Hillis-Steele inclusive scan in the tile.
    for (var offset = 1u; offset < 256u; offset = offset * 2u) {
        workgroupBarrier();
        var add = 0u;
        if lid.x >= offset {
            add = tile[lid.x - offset];
        }
        workgroupBarrier();
        tile[lid.x] += add;
    }
    workgroupBarrier();
    if i < sp.n {
        data[i] = tile[lid.x] - v;
    }
    if lid.x == 255u {
        totals[wid.x] = tile[255];
    }
}

@compute @workgroup_size(256)
fn add_offsets(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>) {
    let i = gid.x;
    if i < sp.n {
        data[i] += totals[wid.x];
    }
}
