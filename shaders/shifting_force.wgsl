// The x-momentum the shifting's velocity correction puts into the fluid over density,
// sum V (v - v*)_x, v* the projected velocity the shifting read and v the one it wrote,
// for the drag's momentum balance, reduced by shared/reduce.wgsl into `result[0]`. CPU
// twin: cpu::stages::shifting_force.

@group(0) @binding(3) var<storage, read> velocity: array<vec2<f32>>;
@group(0) @binding(4) var<storage, read> v_star: array<vec2<f32>>;
@group(0) @binding(5) var<storage, read> volume: array<f32>;

fn combine(a: vec4<f32>, b: vec4<f32>) -> vec4<f32> {
    return a + b;
}

fn term(i: u32) -> vec4<f32> {
    return vec4<f32>(volume[i] * (velocity[i].x - v_star[i].x), 0.0, 0.0, 0.0);
}
