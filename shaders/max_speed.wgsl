// max |v| over all particles, reduced by shared/reduce.wgsl into `result[0]`. The CPU
// computes the same maximum for the time step (cpu::CpuSolver::next_dt) and for shifting.

@group(0) @binding(3) var<storage, read> velocity: array<vec2<f32>>;

fn combine(a: vec4<f32>, b: vec4<f32>) -> vec4<f32> {
    return max(a, b);
}

fn term(i: u32) -> vec4<f32> {
    var m = length(velocity[i]);
    // NaN or Inf becomes the largest f32, so that the maximum carries it to the host
    // (max() may drop a NaN); the exponent bits are tested because x != x may be folded.
    if (bitcast<u32>(m) & 0x7f800000u) == 0x7f800000u {
        m = 3.4e38;
    }
    return vec4<f32>(m, 0.0, 0.0, 0.0);
}
