//! `shaders/fringe.wgsl`: the fringe region's forcing, added to v*; and
//! `shaders/fringe_force.wgsl`: its x-force on the fluid, for the drag. CPU twins:
//! [`crate::cpu::stages::fringe`] and [`crate::cpu::stages::fringe_force`].

use super::motion::Reduction;
use super::{
    Binding, bind_group, bind_group_layout, dispatch, groups, pipelines_with,
    workgroups_per_dimension,
};
use crate::gpu::context::{GpuContext, GpuError};
use crate::gpu::state::{GpuState, Scales};
use crate::sph::fringe::Fringe;
use crate::sph::kernel::KernelKind;

pub struct FringePass {
    pipeline: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    n_fluid: u32,
    per_dimension: u32,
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
        let mut overrides = band(fringe, scales).to_vec();
        overrides.push(("STREAM_Y", fringe.velocity.y / scales.speed));
        let pipeline = pipelines_with(
            ctx,
            "fringe",
            include_str!("../../../shaders/fringe.wgsl"),
            &layout,
            &["main"],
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
            per_dimension: workgroups_per_dimension(ctx),
        }
    }

    pub fn record(&self, encoder: &mut wgpu::CommandEncoder) {
        dispatch(
            encoder,
            "fringe",
            &self.bind,
            self.per_dimension,
            &[(&self.pipeline, groups(self.n_fluid))],
        );
    }
}

/// The band's `override` constants in the device's units: positions from the domain's
/// corner over the length scale, speeds over the speed scale, rates times the time scale.
fn band(fringe: Fringe, scales: Scales) -> [(&'static str, f64); 4] {
    let (l, x0) = (scales.length, scales.origin.x);
    [
        ("START", (fringe.start - x0) / l),
        ("END", (fringe.end - x0) / l),
        ("RATE", fringe.rate * scales.time()),
        ("STREAM_X", fringe.velocity.x / scales.speed),
    ]
}

/// The fringe's x-force on the fluid into a one-entry result buffer, in the device's
/// units of volume times acceleration ([`FringeForce::si`] converts it).
pub struct FringeForce(Reduction);

impl FringeForce {
    pub fn new(
        ctx: &GpuContext,
        state: &GpuState,
        fringe: Fringe,
        scales: Scales,
    ) -> Result<FringeForce, GpuError> {
        Ok(FringeForce(Reduction::new(
            ctx,
            "fringe_force",
            include_str!("../../../shaders/fringe_force.wgsl"),
            &[&state.position, &state.velocity, &state.volume],
            state.n_fluid,
            1,
            &band(fringe, scales),
        )?))
    }

    /// One f32: sum V lambda (U_x - v_x) in the device's units.
    pub fn result(&self) -> &wgpu::Buffer {
        &self.0.result
    }

    pub fn record(&self, encoder: &mut wgpu::CommandEncoder) {
        self.0.record(encoder);
    }

    /// The result in N/m for fluid of density `density`: volumes scale with length^2 and
    /// accelerations with speed^2 / length.
    pub fn si(device: f32, density: f64, scales: Scales) -> f64 {
        density * device as f64 * scales.length * scales.speed * scales.speed
    }
}
