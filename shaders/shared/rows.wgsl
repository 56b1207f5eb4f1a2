// The neighbour rows in compressed sparse row form (layout in src/gpu/state.rs), for the
// shaders that walk them; each declares `neighbours`. Entries 0..=n hold offsets into the
// rows' entries, which start at n + 1: row i is the entries from n + 1 + neighbours[i] up
// to n + 1 + neighbours[i + 1], in index order, and the PPE coefficients sit at the same
// entries as their pairs. When the rows' total outgrew the buffer the search wrote no
// row, and every row reads empty here: the host reads the total before the pressure solve
// and redoes the step with a larger buffer, and empty rows keep the discarded passes short
// and free of garbage.
fn row_span(i: u32, n: u32) -> vec2<u32> {
    let base = n + 1u;
    if base + neighbours[n] > arrayLength(&neighbours) {
        return vec2<u32>(base, base);
    }
    return vec2<u32>(base + neighbours[i], base + neighbours[i + 1u]);
}
