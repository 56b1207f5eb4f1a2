//! `shaders/wall_force.wgsl`: the Lennard-Jones or Monaghan wall repulsion of the rival
//! treatments, added to v*. CPU twin: [`crate::cpu::stages::wall_force`].

use super::{
    Binding, bind_group, bind_group_layout, dispatch, groups, pipelines_with,
    workgroups_per_dimension,
};
use crate::gpu::context::GpuContext;
use crate::gpu::state::{GpuState, Scales};
use crate::sph::kernel::KernelKind;
use crate::sph::wall_force::WallForce;

pub struct WallForcePass {
    pipeline: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    n_fluid: u32,
    per_dimension: u32,
}

impl WallForcePass {
    pub fn new(
        ctx: &GpuContext,
        kernel: KernelKind,
        state: &GpuState,
        force: WallForce,
        scales: Scales,
    ) -> WallForcePass {
        use Binding::*;
        let layout = bind_group_layout(ctx, "wall_force", &[Uniform, Read, Read, Read, ReadWrite]);
        // Lengths over the length scale, speeds over the speed scale: the device's units.
        let (l, u) = (scales.length, scales.speed);
        let overrides: Vec<(&str, f64)> = match force {
            WallForce::LennardJones { r0, k } => {
                vec![("MODEL", 0.0), ("R0", r0 / l), ("STRENGTH", k / (u * u))]
            }
            WallForce::Monaghan {
                spacing,
                sound_speed,
                ..
            } => vec![
                ("MODEL", 1.0),
                ("SPACING", spacing / l),
                ("SOUND_SPEED", sound_speed / u),
            ],
        };
        let pipeline = pipelines_with(
            ctx,
            "wall_force",
            &[
                super::ROWS,
                include_str!("../../../shaders/wall_force.wgsl"),
            ]
            .concat(),
            &layout,
            &["main"],
            kernel,
            &overrides,
        )
        .pop()
        .expect("one entry point");
        let bind = bind_group(
            ctx,
            "wall_force",
            &layout,
            &[
                &state.params,
                &state.position,
                &state.walls,
                &state.neighbours,
                &state.v_star,
            ],
        );
        WallForcePass {
            pipeline,
            bind,
            n_fluid: state.n_fluid,
            per_dimension: workgroups_per_dimension(ctx),
        }
    }

    pub fn record(&self, encoder: &mut wgpu::CommandEncoder) {
        dispatch(
            encoder,
            "wall_force",
            &self.bind,
            self.per_dimension,
            &[(&self.pipeline, groups(self.n_fluid))],
        );
    }
}
