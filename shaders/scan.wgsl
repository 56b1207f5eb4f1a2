// Exclusive prefix sum of u32, multi-level: `scan_blocks` scans each block of 256 in
// workgroup memory and writes the block's total to the next level; the host scans the
// totals the same way (three levels cover 16M entries, four 4G), then `add_offsets` adds
// each block's scanned total back. Deterministic: integer sums in a fixed tree.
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
fn scan_blocks(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = flat_index(gid, nwg, 256u);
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
    // The workgroups of the grid past the blocks have no total.
    let block = flat_group(wid, nwg);
    if lid.x == 255u && block < max((sp.n + 255u) / 256u, 1u) {
        totals[block] = tile[255];
    }
}

@compute @workgroup_size(256)
fn add_offsets(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = flat_index(gid, nwg, 256u);
    if i < sp.n {
        data[i] += totals[flat_group(wid, nwg)];
    }
}
