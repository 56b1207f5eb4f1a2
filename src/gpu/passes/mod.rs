//! One struct per shader. A pass owns its pipeline and an explicit bind group layout and
//! records into the caller's encoder; the stepper decides when to submit.

mod free_surface;
mod fringe;
mod ghosts;
mod motion;
mod multigrid;
mod neighbours;
mod particle_sum;
mod ppe;
mod reorder;
mod wall_force;
mod wall_motion;
mod wcsph;

pub use free_surface::{FirstMoment, FreeSurfacePass};
pub use fringe::{FringeForce, FringePass};
pub use ghosts::MbtGhosts;
pub use motion::{Advection, MaxSpeed, MeanVelocity, ShiftParams, Shifting, ShiftingForce};
pub use multigrid::{DeviceLevel, Multigrid};
pub use neighbours::{CellSort, GridParams, NeighbourSearch, PrefixScan};
pub use particle_sum::{Divergence, Projection, Viscous};
pub use ppe::{Pcg, PcgBuffers, PcgLimits, PcgParams, PpeAssemble};
pub use reorder::Reorder;
pub use wall_force::WallForcePass;
pub use wall_motion::WallMotionPass;
pub use wcsph::{Continuity, EquationOfState, PressureForce, WcsphConstants};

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

/// The most workgroups one dispatch may have along a dimension on `ctx`'s device
/// (`max_compute_workgroups_per_dimension`, 65535 on most devices). A pass reads it when it
/// is made and spreads larger counts over two dimensions ([`dispatch`]).
///
/// The test hook: a pass made while `ctx.limits.max_compute_workgroups_per_dimension` is
/// lowered below the device's own limit spreads its dispatches at that lower count, so that
/// a small scene takes the path of a large one (tests/gpu_dispatch_spans_two_dimensions.rs).
/// The device itself is not asked for less.
pub fn workgroups_per_dimension(ctx: &GpuContext) -> u32 {
    ctx.limits.max_compute_workgroups_per_dimension.max(1)
}

/// The grid of at least `count` workgroups with at most `per_dimension` along x:
/// x = min(count, per_dimension), y = ceil(count / x). It holds fewer than x workgroups past
/// `count`, which the shaders guard against (`flat_index` in shaders/shared/common.wgsl);
/// y stays within `per_dimension` up to `per_dimension`^2 workgroups (4.29e9 at 65535).
pub(crate) fn workgroup_grid(count: u32, per_dimension: u32) -> [u32; 2] {
    let x = count.min(per_dimension.max(1)).max(1);
    [x, count.div_ceil(x).max(1)]
}

/// Records `count` workgroups of the pipeline set on `pass`, spread over x and y past
/// `per_dimension`.
pub(crate) fn dispatch_workgroups(
    pass: &mut wgpu::ComputePass<'_>,
    count: u32,
    per_dimension: u32,
) {
    let [x, y] = workgroup_grid(count, per_dimension);
    pass.dispatch_workgroups(x, y, 1);
}

/// Records one compute pass that binds `bind` and runs each (pipeline, workgroups) in turn,
/// each count spread over x and y past `per_dimension` ([`workgroups_per_dimension`]);
/// nothing where `steps` is empty (a pass with no dispatch still costs the driver one).
pub(crate) fn dispatch(
    encoder: &mut wgpu::CommandEncoder,
    label: &str,
    bind: &wgpu::BindGroup,
    per_dimension: u32,
    steps: &[(&wgpu::ComputePipeline, u32)],
) {
    if steps.is_empty() {
        return;
    }
    let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
        label: Some(label),
        timestamp_writes: None,
    });
    pass.set_bind_group(0, bind, &[]);
    for (pipeline, workgroups) in steps {
        pass.set_pipeline(pipeline);
        dispatch_workgroups(&mut pass, *workgroups, per_dimension);
    }
}

/// Workgroups of 64 to cover `n` invocations.
pub(crate) fn groups(n: u32) -> u32 {
    n.div_ceil(64).max(1)
}

#[cfg(test)]
mod tests {
    use super::workgroup_grid;

    #[test]
    fn a_grid_within_the_limit_is_one_row() {
        assert_eq!(workgroup_grid(1, 65535), [1, 1]);
        assert_eq!(workgroup_grid(65535, 65535), [65535, 1]);
        assert_eq!(workgroup_grid(0, 65535), [1, 1]);
    }

    #[test]
    fn a_grid_past_the_limit_covers_the_count_with_less_than_a_row_to_spare() {
        for (count, limit) in [(65536, 65535), (781_250, 65535), (10, 3), (9, 3), (7, 1)] {
            let [x, y] = workgroup_grid(count, limit);
            assert!(x <= limit && y > 1, "{count} over {limit}: {x} x {y}");
            assert!(x * y >= count && x * y - count < x, "{count}: {x} x {y}");
        }
    }
}
