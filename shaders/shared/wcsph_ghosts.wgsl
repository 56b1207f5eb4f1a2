// The state a WCSPH ghost carries, for the shaders that bind `density`, `walls` and
// `position`. CPU twin: cpu::stages::ghost_state.

// A ghost's pressure and density excess: its mother's, under a body force its pressure
// plus the hydrostatic offset along the wall normal and the excess that gives.
fn ghost_state(gh: Ghost, p: StepParams, c: f32) -> vec2<f32> {
    let d = density[gh.mother];
    let pm = tait_pressure(d, c);
    if all(p.force == vec2<f32>(0.0)) {
        return vec2<f32>(pm, d);
    }
    let n = walls[gh.wall - p.n_fluid].normal;
    let dist = dot(min_image(position[gh.mother] - position[gh.wall], p), n);
    let pg = pm - 2.0 * p.rho * dot(p.force, n) * dist;
    return vec2<f32>(pg, tait_excess(pg, c));
}
