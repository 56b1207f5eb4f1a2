//! One struct per shader. A pass owns its pipeline and an explicit bind group layout and
//! records into the caller's encoder; the stepper decides when to submit.

mod fringe;
mod ghosts;
mod motion;
mod multigrid;
mod neighbours;
mod particle_sum;
mod ppe;
mod reorder;
mod wall_force;

pub use fringe::{FringeForce, FringePass};
pub use ghosts::MbtGhosts;
pub use motion::{Advection, MaxSpeed, MeanVelocity, ShiftParams, Shifting};
pub use multigrid::{DeviceLevel, Multigrid};
pub use neighbours::{GridParams, NeighbourSearch, PrefixScan};
pub use particle_sum::{Divergence, Projection, Viscous};
pub use ppe::{Pcg, PcgBuffers, PcgLimits, PcgParams, PpeAssemble};
pub use reorder::Reorder;
pub use wall_force::WallForcePass;

use super::context::GpuContext;
use crate::sph::kernel::KernelKind;

/// How a pass binds one buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Binding {
    Uniform,
    Read,
    ReadWrite,
}

pub(crate) fn bind_group_layout(
    ctx: &GpuContext,
    label: &str,
    bindings: &[Binding],
) -> wgpu::BindGroupLayout {
    let entries: Vec<wgpu::BindGroupLayoutEntry> = bindings
        .iter()
        .enumerate()
        .map(|(k, b)| wgpu::BindGroupLayoutEntry {
            binding: k as u32,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: match b {
                    Binding::Uniform => wgpu::BufferBindingType::Uniform,
                    Binding::Read => wgpu::BufferBindingType::Storage { read_only: true },
                    Binding::ReadWrite => wgpu::BufferBindingType::Storage { read_only: false },
                },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        })
        .collect();
    ctx.device
        .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(label),
            entries: &entries,
        })
}

/// What a shader that walks the neighbour rows puts before its own source
/// (`shaders/shared/rows.wgsl`).
pub(crate) const ROWS: &str = include_str!("../../../shaders/shared/rows.wgsl");

/// A compute pipeline from the shared WGSL and a pass's own source, with the kernel
/// family as an `override` constant.
pub(crate) fn compute_pipeline(
    ctx: &GpuContext,
    label: &str,
    source: &str,
    layout: &wgpu::BindGroupLayout,
    kernel: KernelKind,
) -> wgpu::ComputePipeline {
    pipelines(ctx, label, source, layout, &["main"], kernel)
        .pop()
        .expect("one entry point")
}

/// Pipelines for several entry points of one shader (shared WGSL prepended), with the
/// kernel family as an `override` constant.
pub(crate) fn pipelines(
    ctx: &GpuContext,
    label: &str,
    source: &str,
    layout: &wgpu::BindGroupLayout,
    entries: &[&str],
    kernel: KernelKind,
) -> Vec<wgpu::ComputePipeline> {
    pipelines_with(ctx, label, source, layout, entries, kernel, &[])
}

/// As [`pipelines`], with the shader's own `override` constants besides KERNEL.
pub(crate) fn pipelines_with(
    ctx: &GpuContext,
    label: &str,
    source: &str,
    layout: &wgpu::BindGroupLayout,
    entries: &[&str],
    kernel: KernelKind,
    overrides: &[(&str, f64)],
) -> Vec<wgpu::ComputePipeline> {
    let mut constants = vec![("KERNEL", kernel_id(kernel))];
    constants.extend_from_slice(overrides);
    let code = format!(
        "{}\n{}",
        include_str!("../../../shaders/shared/common.wgsl"),
        source
    );
    let module = ctx
        .device
        .create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(label),
            source: wgpu::ShaderSource::Wgsl(code.into()),
        });
    let pipeline_layout = ctx
        .device
        .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts: &[Some(layout)],
            immediate_size: 0,
        });
    entries
        .iter()
        .map(|name| {
            ctx.device
                .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(name),
                    layout: Some(&pipeline_layout),
                    module: &module,
                    entry_point: Some(name),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: &constants,
                        zero_initialize_workgroup_memory: false,
                    },
                    cache: None,
                })
        })
        .collect()
}

pub(crate) fn bind_group(
    ctx: &GpuContext,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    buffers: &[&wgpu::Buffer],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = buffers
        .iter()
        .enumerate()
        .map(|(k, b)| wgpu::BindGroupEntry {
            binding: k as u32,
            resource: b.as_entire_binding(),
        })
        .collect();
    ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &entries,
    })
}

/// The KERNEL override of shaders/shared/common.wgsl.
fn kernel_id(kernel: KernelKind) -> f64 {
    match kernel {
        KernelKind::QuinticSpline => 0.0,
        KernelKind::CubicSpline => 1.0,
        KernelKind::WendlandC2 => 2.0,
    }
}

/// Records one compute pass that binds `bind` and runs each (pipeline, workgroups) in turn.
pub(crate) fn dispatch(
    encoder: &mut wgpu::CommandEncoder,
    label: &str,
    bind: &wgpu::BindGroup,
    steps: &[(&wgpu::ComputePipeline, u32)],
) {
    let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
        label: Some(label),
        timestamp_writes: None,
    });
    pass.set_bind_group(0, bind, &[]);
    for (pipeline, workgroups) in steps {
        pass.set_pipeline(pipeline);
        pass.dispatch_workgroups(*workgroups, 1, 1);
    }
}

/// Workgroups of 64 to cover `n` invocations.
pub(crate) fn groups(n: u32) -> u32 {
    n.div_ceil(64).max(1)
}
