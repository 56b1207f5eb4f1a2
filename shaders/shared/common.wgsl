// Shared by every pass: the flat index of a dispatch, the step's scalars, the kernel (its
// family picked by the KERNEL override), minimum-image vectors and the ghost velocity rule.
// CPU twins: src/gpu/buffers.rs (StepParams, GpuWall, GpuGhost), src/sph/kernel.rs,
// src/sph/domain.rs, src/sph/boundary.rs.

// A device allows at most max_compute_workgroups_per_dimension (65535 on most) workgroups
// along one dimension, so gpu::passes::dispatch spreads a larger count over x and y, x
// running fastest. These give the invocation's and the workgroup's place in that flat
// order; `width` is the entry point's workgroup size. The grid may hold a few workgroups
// past the count asked for: an entry point guards the flat index against its length, and
// a workgroup that writes a per-workgroup result guards its flat group the same way.
fn flat_index(gid: vec3<u32>, nwg: vec3<u32>, width: u32) -> u32 {
    return gid.x + gid.y * nwg.x * width;
}

fn flat_group(wid: vec3<u32>, nwg: vec3<u32>) -> u32 {
    return wid.x + wid.y * nwg.x;
}

struct StepParams {
    n_fluid: u32,
    n_total: u32,
    h: f32,
    dt: f32,
    nu: f32,
    rho: f32,
    force: vec2<f32>,
    size: vec2<f32>,
    periodic: vec2<u32>,
    softening: f32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

struct Wall {
    normal: vec2<f32>,
    condition: u32,
    // 1 where walls meet (the normal is their bisector).
    corner: u32,
}

struct Ghost {
    offset: vec2<f32>,
    mother: u32,
    wall: u32,
    share: f32,
    pad: u32,
}

// 0: quintic spline (seed Eq. 1), 1: cubic spline, 2: Wendland C2.
override KERNEL: u32 = 0u;

const PI: f32 = 3.14159265358979;

fn kernel_support(h: f32) -> f32 {
    return select(2.0, 3.0, KERNEL == 0u) * h;
}

fn kernel_sigma(h: f32) -> f32 {
    switch KERNEL {
        case 1u: { return 10.0 / (7.0 * PI * h * h); }
        case 2u: { return 7.0 / (4.0 * PI * h * h); }
        default: { return 7.0 / (478.0 * PI * h * h); }
    }
}

// W(r). CPU twin: Kernel::w.
fn kernel_w(r: f32, h: f32) -> f32 {
    let q = r / h;
    var w = 0.0;
    switch KERNEL {
        case 1u: {
            if q < 1.0 {
                w = 1.0 - 1.5 * q * q + 0.75 * q * q * q;
            } else if q < 2.0 {
                let a = 2.0 - q;
                w = 0.25 * a * a * a;
            }
        }
        case 2u: {
            if q < 2.0 {
                let a = 1.0 - 0.5 * q;
                w = a * a * a * a * (2.0 * q + 1.0);
            }
        }
        default: {
            let a = max(3.0 - q, 0.0);
            let b = max(2.0 - q, 0.0);
            let c = max(1.0 - q, 0.0);
            w = a * a * a * a * a - 6.0 * b * b * b * b * b + 15.0 * c * c * c * c * c;
        }
    }
    return kernel_sigma(h) * w;
}

// dW/dr.
fn kernel_dw(r: f32, h: f32) -> f32 {
    let q = r / h;
    var d = 0.0;
    switch KERNEL {
        case 1u: {
            if q < 1.0 {
                d = -3.0 * q + 2.25 * q * q;
            } else if q < 2.0 {
                d = -0.75 * (2.0 - q) * (2.0 - q);
            }
        }
        case 2u: {
            if q < 2.0 {
                let a = 1.0 - 0.5 * q;
                d = -5.0 * q * a * a * a;
            }
        }
        default: {
            let a = max(3.0 - q, 0.0);
            let b = max(2.0 - q, 0.0);
            let c = max(1.0 - q, 0.0);
            d = -5.0 * (a * a * a * a - 6.0 * b * b * b * b + 15.0 * c * c * c * c);
        }
    }
    return kernel_sigma(h) * d / h;
}

// grad_i W_ij = (r_ij / r) W'(r); zero at r = 0.
fn grad_w(rij: vec2<f32>, h: f32) -> vec2<f32> {
    let r = length(rij);
    if r <= 0.0 {
        return vec2<f32>(0.0);
    }
    return rij * (kernel_dw(r, h) / r);
}

// The Laplacian weight 2 W'(r) r / (r^2 + eta^2) of Eq. 8, eta = softening h.
fn laplacian_weight(r: f32, h: f32, softening: f32) -> f32 {
    let eta = softening * h;
    return 2.0 * kernel_dw(r, h) * r / (r * r + eta * eta);
}

fn min_image(d: vec2<f32>, p: StepParams) -> vec2<f32> {
    var out = d;
    if p.periodic.x != 0u {
        out.x -= p.size.x * round(out.x / p.size.x);
    }
    if p.periodic.y != 0u {
        out.y -= p.size.y * round(out.y / p.size.y);
    }
    return out;
}

fn ghost_velocity(condition: u32, v_mother: vec2<f32>, v_wall: vec2<f32>, n: vec2<f32>) -> vec2<f32> {
    switch condition {
        case 1u: { return v_mother - 2.0 * dot(v_mother - v_wall, n) * n; }
        case 2u: { return v_mother; }
        default: { return 2.0 * v_wall - v_mother; }
    }
}

// The velocity wall particle j shows fluid particle i in velocity sums: its own for a
// no-slip wall, i's tangential velocity for a free-slip or zero-gradient wall (no shear).
// CPU twin: WallCondition::wall_velocity_seen.
fn wall_velocity_seen(condition: u32, v_fluid: vec2<f32>, v_wall: vec2<f32>, n: vec2<f32>) -> vec2<f32> {
    if condition == 0u {
        return v_wall;
    }
    let rel = v_fluid - v_wall;
    return v_wall + rel - dot(rel, n) * n;
}

