//! `shaders/reorder.wgsl`: the fluid particles gathered in cell order (DESIGN.md §5), for
//! memory locality; results do not depend on it beyond f32 summation order. It gathers
//! position, velocity, pressure, the id and, under ISPH, the volume or, under WCSPH, the
//! density excess, from which the equation of state makes the volumes again. CPU twin:
//! [`crate::cpu::neighbours::CellGrid::fluid_order`].

use super::{
    Binding, PrefixScan, bind_group, bind_group_layout, dispatch, pipelines,
    workgroups_per_dimension,
};
use crate::gpu::buffers;
use crate::gpu::context::{GpuContext, GpuError};
use crate::gpu::state::GpuState;
use crate::sph::kernel::KernelKind;
use bytemuck::{Pod, Zeroable};

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
struct ReorderParams {
    n_fluid: u32,
    n_total: u32,
    pad: [u32; 2],
}

const WORKGROUP: u32 = 256;

pub struct Reorder {
    flag_fluid: wgpu::ComputePipeline,
    gather: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    scan: PrefixScan,
    n_fluid: u32,
    n_total: u32,
    per_dimension: u32,
    vectors_out: wgpu::Buffer,
    scalars_out: wgpu::Buffer,
    id_out: wgpu::Buffer,
    /// The volume (ISPH) or the density excess (WCSPH): the scalar gathered besides the
    /// pressure.
    carried: Carried,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Carried {
    Volume,
    Density,
}

impl Reorder {
    /// Gathers by `order`, the sorted particle indices of a cell sort (a copy of the
    /// neighbour search's, kept by the solver from the step before).
    pub fn new(
        ctx: &GpuContext,
        state: &GpuState,
        order: &wgpu::Buffer,
    ) -> Result<Reorder, GpuError> {
        use Binding::*;
        let layout = bind_group_layout(
            ctx,
            "reorder",
            &[
                Uniform, Read, ReadWrite, Read, Read, Read, Read, Read, ReadWrite, ReadWrite,
                ReadWrite,
            ],
        );
        let mut p = pipelines(
            ctx,
            "reorder",
            include_str!("../../../shaders/reorder.wgsl"),
            &layout,
            &["flag_fluid", "gather"],
            KernelKind::QuinticSpline,
        );
        let gather = p.pop().expect("two entry points");
        let flag_fluid = p.pop().expect("two entry points");
        let (n_fluid, n_total) = (state.n_fluid, state.n_total);
        let none = wgpu::BufferUsages::empty();
        let params = buffers::uniform(
            ctx,
            "reorder params",
            &ReorderParams {
                n_fluid,
                n_total,
                pad: [0; 2],
            },
        );
        let rank = buffers::storage(ctx, "rank", &vec![0u32; n_total as usize], none)?;
        let fluid = n_fluid.max(1) as usize;
        let vectors_out =
            buffers::storage(ctx, "reordered vectors", &vec![[0f32; 2]; 2 * fluid], none)?;
        let scalars_out = buffers::storage(ctx, "reordered scalars", &vec![0f32; 2 * fluid], none)?;
        let id_out = buffers::storage(ctx, "reordered id", &vec![0u32; fluid], none)?;
        let carried = match state.pressure_solve {
            true => Carried::Volume,
            false => Carried::Density,
        };
        let bind = bind_group(
            ctx,
            "reorder",
            &layout,
            &[
                &params,
                order,
                &rank,
                &state.position,
                &state.velocity,
                match carried {
                    Carried::Volume => &state.volume,
                    Carried::Density => &state.density,
                },
                &state.pressure,
                &state.id,
                &vectors_out,
                &scalars_out,
                &id_out,
            ],
        );
        let scan = PrefixScan::new(ctx, &rank, n_total)?;
        Ok(Reorder {
            flag_fluid,
            gather,
            bind,
            scan,
            n_fluid,
            n_total,
            per_dimension: workgroups_per_dimension(ctx),
            vectors_out,
            scalars_out,
            id_out,
            carried,
        })
    }

    /// Gathers the fluid by the order in the sort buffer and writes it back over the
    /// state's fields. The sort must be current for the state (no reorder since it ran).
    pub fn record(&self, encoder: &mut wgpu::CommandEncoder, state: &GpuState) {
        if self.n_fluid == 0 {
            return;
        }
        let per_slot = self.n_total.div_ceil(WORKGROUP).max(1);
        dispatch(
            encoder,
            "reorder flags",
            &self.bind,
            self.per_dimension,
            &[(&self.flag_fluid, per_slot)],
        );
        self.scan.record(encoder);
        dispatch(
            encoder,
            "reorder gather",
            &self.bind,
            self.per_dimension,
            &[(&self.gather, per_slot)],
        );
        let (v, s) = (8 * self.n_fluid as u64, 4 * self.n_fluid as u64);
        encoder.copy_buffer_to_buffer(&self.vectors_out, 0, &state.position, 0, v);
        encoder.copy_buffer_to_buffer(&self.vectors_out, v, &state.velocity, 0, v);
        let carried = match self.carried {
            Carried::Volume => &state.volume,
            Carried::Density => &state.density,
        };
        encoder.copy_buffer_to_buffer(&self.scalars_out, 0, carried, 0, s);
        encoder.copy_buffer_to_buffer(&self.scalars_out, s, &state.pressure, 0, s);
        encoder.copy_buffer_to_buffer(&self.id_out, 0, &state.id, 0, s);
    }
}
