//! `shaders/shifting.wgsl`, `shaders/advection.wgsl`, `shaders/max_speed.wgsl` and
//! `shaders/mean_velocity.wgsl`: moving the particles, the speed reduction behind dt and
//! shifting, and the flow drive's mean velocity. CPU twins:
//! [`crate::cpu::stages::shifting`], [`crate::cpu::stages::advection`], the maximum in
//! [`crate::cpu::CpuSolver::next_dt`] and [`crate::Particles::mean_velocity`].

use super::{
    Binding, bind_group, bind_group_layout, dispatch, groups, pipelines, pipelines_with,
    workgroups_per_dimension,
};
use crate::gpu::buffers;
use crate::gpu::context::{GpuContext, GpuError};
use crate::gpu::state::{GpuState, Scales};
use crate::scene::FreeSurface;
use crate::sph::kernel::KernelKind;
use bytemuck::{Pod, Zeroable};

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
struct ReduceParams {
    n: u32,
    groups: u32,
    pad: [u32; 2],
}

/// A two-level, fixed-order reduction: `shaders/shared/reduce.wgsl` before a shader that
/// gives each entry's vec4 and the operation that combines them. Bindings: the parameters,
/// the partials (one vec4 per workgroup of 256), the result, then the shader's inputs.
pub(super) struct Reduction {
    label: &'static str,
    partial: wgpu::ComputePipeline,
    last: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    groups: u32,
    per_dimension: u32,
    pub(super) result: wgpu::Buffer,
}

impl Reduction {
    /// `overrides`: the shader's own `override` constants.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new(
        ctx: &GpuContext,
        label: &'static str,
        source: &str,
        inputs: &[&wgpu::Buffer],
        n: u32,
        result_floats: usize,
        overrides: &[(&str, f64)],
    ) -> Result<Reduction, GpuError> {
        use Binding::*;
        let mut kinds = vec![Uniform, ReadWrite, ReadWrite];
        kinds.extend(inputs.iter().map(|_| Read));
        let layout = bind_group_layout(ctx, label, &kinds);
        let source = format!(
            "{}\n{source}",
            include_str!("../../../shaders/shared/reduce.wgsl")
        );
        let mut p = pipelines_with(
            ctx,
            label,
            &source,
            &layout,
            &["reduce_partial", "reduce_final"],
            KernelKind::QuinticSpline,
            overrides,
        );
        let last = p.pop().expect("two entry points");
        let partial = p.pop().expect("two entry points");
        let groups = n.div_ceil(256).max(1);
        let none = wgpu::BufferUsages::empty();
        let params = buffers::uniform(
            ctx,
            label,
            &ReduceParams {
                n,
                groups,
                pad: [0; 2],
            },
        );
        let partials = buffers::storage(ctx, label, &vec![0.0f32; 4 * groups as usize], none)?;
        let result = buffers::storage(ctx, label, &vec![0.0f32; result_floats], none)?;
        let mut bound = vec![&params, &partials, &result];
        bound.extend_from_slice(inputs);
        let bind = bind_group(ctx, label, &layout, &bound);
        Ok(Reduction {
            label,
            partial,
            last,
            bind,
            groups,
            per_dimension: workgroups_per_dimension(ctx),
            result,
        })
    }

    pub(super) fn record(&self, encoder: &mut wgpu::CommandEncoder) {
        dispatch(
            encoder,
            self.label,
            &self.bind,
            self.per_dimension,
            &[(&self.partial, self.groups), (&self.last, 1)],
        );
    }
}

/// max |v| of a velocity buffer into a one-entry result buffer (`shaders/max_speed.wgsl`).
pub struct MaxSpeed(Reduction);

impl MaxSpeed {
    pub fn new(ctx: &GpuContext, velocity: &wgpu::Buffer, n: u32) -> Result<MaxSpeed, GpuError> {
        Ok(MaxSpeed(Reduction::new(
            ctx,
            "max_speed",
            include_str!("../../../shaders/max_speed.wgsl"),
            &[velocity],
            n,
            1,
            &[],
        )?))
    }

    /// One f32: max |v|.
    pub fn result(&self) -> &wgpu::Buffer {
        &self.0.result
    }

    pub fn record(&self, encoder: &mut wgpu::CommandEncoder) {
        self.0.record(encoder);
    }
}

/// The fluid's volume-weighted velocity sums into a three-entry result buffer
/// (`shaders/mean_velocity.wgsl`).
pub struct MeanVelocity(Reduction);

impl MeanVelocity {
    pub fn new(ctx: &GpuContext, s: &GpuState) -> Result<MeanVelocity, GpuError> {
        Ok(MeanVelocity(Reduction::new(
            ctx,
            "mean_velocity",
            include_str!("../../../shaders/mean_velocity.wgsl"),
            &[&s.velocity, &s.volume],
            s.n_fluid,
            3,
            &[],
        )?))
    }

    /// Three f32: [sum V v_x, sum V v_y, sum V].
    pub fn result(&self) -> &wgpu::Buffer {
        &self.0.result
    }

    pub fn record(&self, encoder: &mut wgpu::CommandEncoder) {
        self.0.record(encoder);
    }
}

/// `shaders/shifting_force.wgsl`: the x-momentum the shifting's velocity correction put
/// into the fluid, sum V (v - v*)_x, into a one-entry result buffer in the device's units
/// of volume times speed ([`ShiftingForce::si`] converts it). CPU twin:
/// [`crate::cpu::stages::shifting_force`].
pub struct ShiftingForce(Reduction);

impl ShiftingForce {
    pub fn new(ctx: &GpuContext, s: &GpuState) -> Result<ShiftingForce, GpuError> {
        Ok(ShiftingForce(Reduction::new(
            ctx,
            "shifting_force",
            include_str!("../../../shaders/shifting_force.wgsl"),
            &[&s.velocity, &s.v_star, &s.volume],
            s.n_fluid,
            1,
            &[],
        )?))
    }

    /// One f32: sum V (v - v*)_x in the device's units.
    pub fn result(&self) -> &wgpu::Buffer {
        &self.0.result
    }

    /// Records the sum: after the shifting, which reads v* and writes v.
    pub fn record(&self, encoder: &mut wgpu::CommandEncoder) {
        self.0.record(encoder);
    }

    /// The result as a force in N/m, over a step of `dt` seconds, for fluid of density
    /// `density`: volumes scale with length^2.
    pub fn si(device: f32, density: f64, scales: Scales, dt: f64) -> f64 {
        density * device as f64 * scales.length * scales.length * scales.speed / dt
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ShiftParams {
    pub coefficient: f32,
    /// In the device's length unit.
    pub wall_distance: f32,
    /// The particle spacing, in the device's length unit.
    pub spacing: f32,
    /// 1 to carry the velocity to the shifted position, 0 not to.
    pub velocity_correction: f32,
}

/// Shifting from `v_star` (projected) into `velocity` and `shift`; `max_speed` must hold
/// max |v_star|.
pub struct Shifting {
    pipeline: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    per_dimension: u32,
}

impl Shifting {
    pub fn new(
        ctx: &GpuContext,
        kernel: KernelKind,
        s: &GpuState,
        params: crate::cpu::stages::ShiftParams,
        length: f64,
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
        let [free_surface, threshold] = super::ppe::surface_overrides(params.free_surface);
        let pipeline = pipelines_with(
            ctx,
            "shifting",
            &[super::ROWS, include_str!("../../../shaders/shifting.wgsl")].concat(),
            &layout,
            &["main"],
            kernel,
            &[
                free_surface,
                threshold,
                ("BAND", FreeSurface::BAND),
                ("TENSILE_CORRECTION", params.tensile_correction),
            ],
        )
        .pop()
        .expect("entry");
        let uniform = buffers::uniform(
            ctx,
            "shift params",
            &ShiftParams {
                coefficient: params.coefficient as f32,
                wall_distance: (params.wall_distance / length) as f32,
                spacing: (params.spacing / length) as f32,
                velocity_correction: if params.velocity_correction { 1.0 } else { 0.0 },
            },
        );
        let bind = bind_group(
            ctx,
            "shifting",
            &layout,
            &[
                &s.params,
                &uniform,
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
        Shifting {
            pipeline,
            bind,
            per_dimension: workgroups_per_dimension(ctx),
        }
    }

    pub fn record(&self, encoder: &mut wgpu::CommandEncoder, s: &GpuState) {
        dispatch(
            encoder,
            "shifting",
            &self.bind,
            self.per_dimension,
            &[(&self.pipeline, groups(s.n_total))],
        );
    }
}

/// Advection with the wall-crossing guard into `position_next`, then copied over
/// `position`; crossings accumulate in `crossings`.
pub struct Advection {
    pipeline: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    per_dimension: u32,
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
            &[super::ROWS, include_str!("../../../shaders/advection.wgsl")].concat(),
            &layout,
            &["main"],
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
        Advection {
            pipeline,
            bind,
            per_dimension: workgroups_per_dimension(ctx),
        }
    }

    pub fn record(&self, encoder: &mut wgpu::CommandEncoder, s: &GpuState) {
        dispatch(
            encoder,
            "advection",
            &self.bind,
            self.per_dimension,
            &[(&self.pipeline, groups(s.n_total))],
        );
        let bytes = s.n_total as u64 * 8;
        encoder.copy_buffer_to_buffer(&s.position_next, 0, &s.position, 0, bytes);
    }
}
