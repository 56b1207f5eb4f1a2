// The fluid's volume-weighted velocity sums, the flow drive's input, reduced by
// shared/reduce.wgsl into `result` = [sum V v_x, sum V v_y, sum V]. CPU twin:
// Particles::mean_velocity.

@group(0) @binding(3) var<storage, read> velocity: array<vec2<f32>>;
@group(0) @binding(4) var<storage, read> volume: array<f32>;

fn combine(a: vec4<f32>, b: vec4<f32>) -> vec4<f32> {
    return a + b;
}

fn term(i: u32) -> vec4<f32> {
    let v = volume[i];
    return vec4<f32>(velocity[i] * v, v, 0.0);
}
