//! The three kernel-sum passes over the neighbour lists and ghosts: `viscous`,
//! `divergence` and `projection`. Each has its own shader and CPU twin in
//! [`crate::cpu::stages`]; they share the pipeline plumbing here, and differ in the buffers
//! they bind.

use super::{
    Binding, bind_group, bind_group_layout, compute_pipeline, dispatch, groups,
    workgroups_per_dimension,
};
use crate::gpu::context::GpuContext;
use crate::gpu::state::GpuState;
use crate::sph::kernel::KernelKind;

/// A pipeline with one uniform, seven read-only buffers and one output, one invocation per
/// particle.
struct ParticlePass {
    label: &'static str,
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
    per_dimension: u32,
}

impl ParticlePass {
    fn new(ctx: &GpuContext, label: &'static str, source: &str, kernel: KernelKind) -> Self {
        use Binding::*;
        let layout = bind_group_layout(
            ctx,
            label,
            &[Uniform, Read, Read, Read, Read, Read, Read, Read, ReadWrite],
        );
        let source = [super::ROWS, source].concat();
        let pipeline = compute_pipeline(ctx, label, &source, &layout, kernel);
        ParticlePass {
            label,
            layout,
            pipeline,
            per_dimension: workgroups_per_dimension(ctx),
        }
    }

    fn bind(&self, ctx: &GpuContext, buffers: &[&wgpu::Buffer]) -> wgpu::BindGroup {
        bind_group(ctx, self.label, &self.layout, buffers)
    }

    fn record(&self, encoder: &mut wgpu::CommandEncoder, bind: &wgpu::BindGroup, invocations: u32) {
        dispatch(
            encoder,
            self.label,
            bind,
            self.per_dimension,
            &[(&self.pipeline, groups(invocations))],
        );
    }
}

/// `shaders/viscous.wgsl`: v* = v + dt (nu lap v + F) into `v_star`.
/// CPU twin: [`crate::cpu::stages::viscous`].
pub struct Viscous(ParticlePass);

impl Viscous {
    pub fn new(ctx: &GpuContext, kernel: KernelKind) -> Viscous {
        Viscous(ParticlePass::new(
            ctx,
            "viscous",
            include_str!("../../../shaders/viscous.wgsl"),
            kernel,
        ))
    }

    pub fn bind(&self, ctx: &GpuContext, s: &GpuState) -> wgpu::BindGroup {
        self.0.bind(
            ctx,
            &[
                &s.params,
                &s.position,
                &s.velocity,
                &s.volume,
                &s.walls,
                &s.neighbours,
                &s.ghost_start,
                &s.ghosts,
                &s.v_star,
            ],
        )
    }

    pub fn record(&self, encoder: &mut wgpu::CommandEncoder, bind: &wgpu::BindGroup, s: &GpuState) {
        self.0.record(encoder, bind, s.n_total);
    }
}

/// `shaders/divergence.wgsl`: div v* into `divergence`.
/// CPU twin: [`crate::cpu::stages::divergence`].
pub struct Divergence(ParticlePass);

impl Divergence {
    pub fn new(ctx: &GpuContext, kernel: KernelKind) -> Divergence {
        Divergence(ParticlePass::new(
            ctx,
            "divergence",
            include_str!("../../../shaders/divergence.wgsl"),
            kernel,
        ))
    }

    pub fn bind(&self, ctx: &GpuContext, s: &GpuState) -> wgpu::BindGroup {
        self.0.bind(
            ctx,
            &[
                &s.params,
                &s.position,
                &s.v_star,
                &s.volume,
                &s.walls,
                &s.neighbours,
                &s.ghost_start,
                &s.ghosts,
                &s.divergence,
            ],
        )
    }

    pub fn record(&self, encoder: &mut wgpu::CommandEncoder, bind: &wgpu::BindGroup, s: &GpuState) {
        self.0.record(encoder, bind, s.n_total);
    }
}

/// `shaders/projection.wgsl`: v* - dt grad p / rho, in place on `v_star`.
/// CPU twin: [`crate::cpu::stages::projection`].
pub struct Projection(ParticlePass);

impl Projection {
    pub fn new(ctx: &GpuContext, kernel: KernelKind) -> Projection {
        Projection(ParticlePass::new(
            ctx,
            "projection",
            include_str!("../../../shaders/projection.wgsl"),
            kernel,
        ))
    }

    pub fn bind(&self, ctx: &GpuContext, s: &GpuState) -> wgpu::BindGroup {
        self.0.bind(
            ctx,
            &[
                &s.params,
                &s.position,
                &s.volume,
                &s.walls,
                &s.neighbours,
                &s.ghost_start,
                &s.ghosts,
                &s.pressure,
                &s.v_star,
            ],
        )
    }

    pub fn record(&self, encoder: &mut wgpu::CommandEncoder, bind: &wgpu::BindGroup, s: &GpuState) {
        self.0.record(encoder, bind, s.n_fluid);
    }
}
