// The x-force of the fringe region on the fluid over density, sum V lambda(x) (U_x - v_x),
// for the drag's momentum balance, reduced by shared/reduce.wgsl into `result[0]`, with the
// band's constants as fringe.wgsl's. CPU twin: cpu::stages::fringe_force.

@group(0) @binding(3) var<storage, read> position: array<vec2<f32>>;
@group(0) @binding(4) var<storage, read> velocity: array<vec2<f32>>;
@group(0) @binding(5) var<storage, read> volume: array<f32>;

override START: f32 = 0.0;
override END: f32 = 1.0;
override RATE: f32 = 0.0;
override STREAM_X: f32 = 1.0;

fn combine(a: vec4<f32>, b: vec4<f32>) -> vec4<f32> {
    return a + b;
}

fn term(i: u32) -> vec4<f32> {
    var f = 0.0;
    let x = position[i].x;
    if x > START && x < END {
        let s = sin(PI * (x - START) / (END - START));
        f = volume[i] * RATE * s * s * (STREAM_X - velocity[i].x);
    }
    return vec4<f32>(f, 0.0, 0.0, 0.0);
}
