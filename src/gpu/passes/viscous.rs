//! `shaders/viscous.wgsl`: the predictor. CPU twin: [`crate::cpu::stages::viscous`].

use super::{Binding, bind_group, bind_group_layout, compute_pipeline, groups};
use crate::gpu::context::GpuContext;
use crate::gpu::state::GpuState;
use crate::sph::kernel::KernelKind;

pub struct Viscous {
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
}

impl Viscous {
    pub fn new(ctx: &GpuContext, kernel: KernelKind, capacity: u32) -> Viscous {
        use Binding::*;
        let layout = bind_group_layout(
            ctx,
            "viscous",
            &[Uniform, Read, Read, Read, Read, Read, Read, Read, ReadWrite],
        );
        let pipeline = compute_pipeline(
            ctx,
            "viscous",
            include_str!("../../../shaders/viscous.wgsl"),
            &layout,
            kernel,
            capacity,
        );
        Viscous { layout, pipeline }
    }

    /// Binds the state's buffers; the result goes to `state.v_star`.
    pub fn bind(&self, ctx: &GpuContext, s: &GpuState) -> wgpu::BindGroup {
        bind_group(
            ctx,
            "viscous",
            &self.layout,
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

    pub fn record(&self, encoder: &mut wgpu::CommandEncoder, bind: &wgpu::BindGroup, n_total: u32) {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("viscous"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, bind, &[]);
        pass.dispatch_workgroups(groups(n_total), 1, 1);
    }
}
