//! `shaders/shifting.wgsl`, `shaders/advection.wgsl`, `shaders/max_speed.wgsl` and
//! `shaders/mean_velocity.wgsl`: moving the particles, the speed reduction behind dt and
//! shifting, and the flow drive's mean velocity. CPU twins:
//! [`crate::cpu::stages::shifting`], [`crate::cpu::stages::advection`], the maximum in
//! [`crate::cpu::CpuSolver::next_dt`] and [`crate::Particles::mean_velocity`].

use super::{Binding, bind_group, bind_group_layout, dispatch, groups, pipelines};
use crate::gpu::buffers;
use crate::gpu::context::{GpuContext, GpuError};
use crate::gpu::state::GpuState;
use crate::sph::kernel::KernelKind;
use bytemuck::{Pod, Zeroable};

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
struct ReduceParams {
    n: u32,
    groups: u32,
    pad: [u32; 2],
}

/// max |v| of a velocity buffer into a one-entry result buffer.
pub struct MaxSpeed {
    partial: wgpu::ComputePipeline,
    last: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    groups: u32,
    pub result: wgpu::Buffer,
}

impl MaxSpeed {
    pub fn new(ctx: &GpuContext, velocity: &wgpu::Buffer, n: u32) -> Result<MaxSpeed, GpuError> {
        use Binding::*;
        let layout = bind_group_layout(ctx, "max_speed", &[Uniform, Read, ReadWrite, ReadWrite]);
        let mut p = pipelines(
            ctx,
            "max_speed",
            include_str!("../../../shaders/max_speed.wgsl"),
            &layout,
            &["partial_max", "final_max"],
            1,
            KernelKind::QuinticSpline,
        );
        let last = p.pop().expect("entry");
        let partial = p.pop().expect("entry");
        let groups = n.div_ceil(256).max(1);
        let none = wgpu::BufferUsages::empty();
        let params = buffers::uniform(
            ctx,
            "max_speed params",
            &ReduceParams {
                n,
                groups,
                pad: [0; 2],
            },
        );
        let partials = buffers::storage(
            ctx,
            "max_speed partials",
            &vec![0.0f32; groups as usize],
            none,
        )?;
        let result = buffers::storage(ctx, "max_speed result", &[0.0f32], none)?;
        let bind = bind_group(
            ctx,
            "max_speed",
            &layout,
            &[&params, velocity, &partials, &result],
        );
        Ok(MaxSpeed {
            partial,
            last,
            bind,
            groups,
            result,
        })
    }

    pub fn record(&self, encoder: &mut wgpu::CommandEncoder) {
        dispatch(
            encoder,
            "partial_max",
            &self.bind,
            &[(&self.partial, self.groups)],
        );
        dispatch(encoder, "final_max", &self.bind, &[(&self.last, 1)]);
    }
}

/// The fluid's volume-weighted velocity sums [sum V v_x, sum V v_y, sum V] into a
/// three-entry result buffer (`shaders/mean_velocity.wgsl`).
pub struct MeanVelocity {
    partial: wgpu::ComputePipeline,
    last: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    groups: u32,
    pub result: wgpu::Buffer,
}

impl MeanVelocity {
    pub fn new(ctx: &GpuContext, s: &GpuState) -> Result<MeanVelocity, GpuError> {
        use Binding::*;
        let layout = bind_group_layout(
            ctx,
            "mean_velocity",
            &[Uniform, Read, Read, ReadWrite, ReadWrite],
        );
        let mut p = pipelines(
            ctx,
            "mean_velocity",
            include_str!("../../../shaders/mean_velocity.wgsl"),
            &layout,
            &["partial_sum", "final_sum"],
            1,
            KernelKind::QuinticSpline,
        );
        let last = p.pop().expect("entry");
        let partial = p.pop().expect("entry");
        let n = s.n_fluid;
        let groups = n.div_ceil(256).max(1);
        let none = wgpu::BufferUsages::empty();
        let params = buffers::uniform(
            ctx,
            "mean_velocity params",
            &ReduceParams {
                n,
                groups,
                pad: [0; 2],
            },
        );
        let partials = buffers::storage(
            ctx,
            "mean_velocity partials",
            &vec![[0.0f32; 4]; groups as usize],
            none,
        )?;
        let result = buffers::storage(ctx, "mean_velocity result", &[0.0f32; 3], none)?;
        let bind = bind_group(
            ctx,
            "mean_velocity",
            &layout,
            &[&params, &s.velocity, &s.volume, &partials, &result],
        );
        Ok(MeanVelocity {
            partial,
            last,
            bind,
            groups,
            result,
        })
    }

    pub fn record(&self, encoder: &mut wgpu::CommandEncoder) {
        dispatch(
            encoder,
            "mean_velocity",
            &self.bind,
            &[(&self.partial, self.groups), (&self.last, 1)],
        );
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ShiftParams {
    pub coefficient: f32,
    pub pad: [f32; 3],
}

/// Shifting from `v_star` (projected) into `velocity` and `shift`; `max_speed` must hold
/// max |v_star|.
pub struct Shifting {
    pipeline: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
}

impl Shifting {
    pub fn new(
        ctx: &GpuContext,
        kernel: KernelKind,
        s: &GpuState,
        coefficient: f64,
        max_speed: &wgpu::Buffer,
    ) -> Shifting {
        use Binding::*;
        let layout = bind_group_layout(
            ctx,
            "shifting",
            &[
                Uniform, Uniform, Read, Read, Read, Read, Read, Read, Read, ReadWrite, ReadWrite,
                Read,
            ],
        );
        let pipeline = pipelines(
            ctx,
            "shifting",
            include_str!("../../../shaders/shifting.wgsl"),
            &layout,
            &["main"],
            s.capacity,
            kernel,
        )
        .pop()
        .expect("entry");
        let params = buffers::uniform(
            ctx,
            "shift params",
            &ShiftParams {
                coefficient: coefficient as f32,
                pad: [0.0; 3],
            },
        );
        let bind = bind_group(
            ctx,
            "shifting",
            &layout,
            &[
                &s.params,
                &params,
                &s.position,
                &s.volume,
                &s.walls,
                &s.neighbours,
                &s.ghost_start,
                &s.ghosts,
                &s.v_star,
                &s.velocity,
                &s.shift,
                max_speed,
            ],
        );
        Shifting { pipeline, bind }
    }

    pub fn record(&self, encoder: &mut wgpu::CommandEncoder, s: &GpuState) {
        dispatch(
            encoder,
            "shifting",
            &self.bind,
            &[(&self.pipeline, groups(s.n_total))],
        );
    }
}

/// Advection with the wall-crossing guard into `position_next`, then copied over
/// `position`; crossings accumulate in `crossings`.
pub struct Advection {
    pipeline: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
}

impl Advection {
    pub fn new(ctx: &GpuContext, kernel: KernelKind, s: &GpuState) -> Advection {
        use Binding::*;
        let layout = bind_group_layout(
            ctx,
            "advection",
            &[
                Uniform, Read, Read, Read, Read, ReadWrite, ReadWrite, ReadWrite,
            ],
        );
        let pipeline = pipelines(
            ctx,
            "advection",
            include_str!("../../../shaders/advection.wgsl"),
            &layout,
            &["main"],
            s.capacity,
            kernel,
        )
        .pop()
        .expect("entry");
        let bind = bind_group(
            ctx,
            "advection",
            &layout,
            &[
                &s.params,
                &s.position,
                &s.walls,
                &s.neighbours,
                &s.shift,
                &s.velocity,
                &s.position_next,
                &s.crossings,
            ],
        );
        Advection { pipeline, bind }
    }

    pub fn record(&self, encoder: &mut wgpu::CommandEncoder, s: &GpuState) {
        dispatch(
            encoder,
            "advection",
            &self.bind,
            &[(&self.pipeline, groups(s.n_total))],
        );
        let bytes = s.n_total as u64 * 8;
        encoder.copy_buffer_to_buffer(&s.position_next, 0, &s.position, 0, bytes);
    }
}
