// The fringe region, added to the predictor: v* += dt lambda(x) (U - v), lambda =
// RATE sin^2(pi (x - START) / (END - START)) inside the band, in the device's scaled units
// (x from the domain's lower corner). CPU twin: cpu::stages::fringe with sph::fringe::Fringe.

@group(0) @binding(0) var<uniform> params: StepParams;
@group(0) @binding(1) var<storage, read> position: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read> velocity: array<vec2<f32>>;
@group(0) @binding(3) var<storage, read_write> v_star: array<vec2<f32>>;

override START: f32 = 0.0;
override END: f32 = 1.0;
override RATE: f32 = 0.0;
override STREAM_X: f32 = 1.0;
override STREAM_Y: f32 = 0.0;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = flat_index(id, nwg, 64u);
    if i >= params.n_fluid {
        return;
    }
    let x = position[i].x;
    if x <= START || x >= END {
        return;
    }
    let s = sin(PI * (x - START) / (END - START));
    let stream = vec2<f32>(STREAM_X, STREAM_Y);
    v_star[i] += params.dt * RATE * s * s * (stream - velocity[i]);
}
