//! `shaders/fringe.wgsl`: the fringe region's forcing, added to v*. CPU twin:
//! [`crate::cpu::stages::fringe`].

use super::{Binding, bind_group, bind_group_layout, dispatch, groups, pipelines_with};
use crate::gpu::context::GpuContext;
use crate::gpu::state::{GpuState, Scales};
use crate::sph::fringe::Fringe;
use crate::sph::kernel::KernelKind;

pub struct FringePass {
    pipeline: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    n_fluid: u32,
}

impl FringePass {
    pub fn new(
        ctx: &GpuContext,
        kernel: KernelKind,
        state: &GpuState,
        fringe: Fringe,
        scales: Scales,
    ) -> FringePass {
        use Binding::*;
        let layout = bind_group_layout(ctx, "fringe", &[Uniform, Read, Read, ReadWrite]);
        // Positions from the domain's corner over the length scale, speeds over the speed
        // scale, rates times the time scale: the device's units.
        let (l, u, x0) = (scales.length, scales.speed, scales.origin.x);
        let overrides = [
            ("START", (fringe.start - x0) / l),
            ("END", (fringe.end - x0) / l),
            ("RATE", fringe.rate * scales.time()),
            ("STREAM_X", fringe.velocity.x / u),
            ("STREAM_Y", fringe.velocity.y / u),
        ];
        let pipeline = pipelines_with(
            ctx,
            "fringe",
            include_str!("../../../shaders/fringe.wgsl"),
            &layout,
            &["main"],
            state.capacity,
            kernel,
            &overrides,
        )
        .pop()
        .expect("one entry point");
        let bind = bind_group(
            ctx,
            "fringe",
            &layout,
            &[
                &state.params,
                &state.position,
                &state.velocity,
                &state.v_star,
            ],
        );
        FringePass {
            pipeline,
            bind,
            n_fluid: state.n_fluid,
        }
    }

    pub fn record(&self, encoder: &mut wgpu::CommandEncoder) {
        dispatch(
            encoder,
            "fringe",
            &self.bind,
            &[(&self.pipeline, groups(self.n_fluid))],
        );
    }
}
