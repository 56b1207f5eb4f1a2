//! `shaders/wall_motion.wgsl`: the wall-motion stage on the device (the moving walls
//! given their velocities at the step's end before the viscous stage; after the
//! advection placed where their laws put them, normals turned where a wall rotates, swept
//! fluid pushed out). CPU twins: [`crate::cpu::wall_motion::WallMotion::lead`],
//! [`crate::cpu::wall_motion::wall_motion`] and
//! [`crate::cpu::wall_motion::WallMotion::push_out`].

use super::{
    Binding, bind_group, bind_group_layout, dispatch, groups, pipelines_with,
    workgroups_per_dimension,
};
use crate::cpu::wall_motion::WallMotion;
use crate::gpu::buffers;
use crate::gpu::context::{GpuContext, GpuError};
use crate::gpu::state::{GpuState, Scales};
use crate::sph::kernel::KernelKind;
use bytemuck::{Pod, Zeroable};
use glam::DVec2;

/// A moving wall particle as it stood at t = 0 (scaled units).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
struct GpuMoving {
    position: [f32; 2],
    normal: [f32; 2],
    index: u32,
    body: u32,
}

/// A body's state at one time (scaled units), as the shader's `Body`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
struct GpuBody {
    center0: [f32; 2],
    center: [f32; 2],
    velocity: [f32; 2],
    rotation: [f32; 2],
    angular_velocity: f32,
    pad: f32,
}

pub struct WallMotionPass {
    motion: WallMotion,
    scales: Scales,
    bodies: wgpu::Buffer,
    lead: wgpu::ComputePipeline,
    place: wgpu::ComputePipeline,
    push_out: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    n_fluid: u32,
    per_dimension: u32,
}

fn f2(v: DVec2) -> [f32; 2] {
    [v.x as f32, v.y as f32]
}

impl WallMotionPass {
    /// The pass for the moving walls of `motion` over `state`; `turn`: the walls'
    /// normals turn (a wall rotates).
    pub fn new(
        ctx: &GpuContext,
        kernel: KernelKind,
        state: &GpuState,
        motion: &WallMotion,
        scales: Scales,
        turn: bool,
    ) -> Result<WallMotionPass, GpuError> {
        use Binding::*;
        let at = |x: DVec2| f2((x - scales.origin) / scales.length);
        let moving: Vec<GpuMoving> = motion
            .particles
            .iter()
            .map(|m| GpuMoving {
                position: at(m.position),
                normal: f2(m.normal),
                index: m.index,
                body: m.body,
            })
            .collect();
        let moves: Vec<u32> = motion.moving.iter().map(|&m| u32::from(m)).collect();
        let none = wgpu::BufferUsages::empty();
        let moving_buffer = buffers::storage(ctx, "wall_motion moving", &moving, none)?;
        let moves = buffers::storage(ctx, "wall_motion moves", &moves, none)?;
        let bodies = buffers::storage(
            ctx,
            "wall_motion bodies",
            &vec![GpuBody::default(); motion.motions.len()],
            none,
        )?;
        let layout = bind_group_layout(
            ctx,
            "wall_motion",
            &[
                Uniform, Read, Read, ReadWrite, ReadWrite, ReadWrite, Read, Read, ReadWrite,
            ],
        );
        let mut pipelines = pipelines_with(
            ctx,
            "wall_motion",
            &[
                super::ROWS,
                include_str!("../../../shaders/wall_motion.wgsl"),
            ]
            .concat(),
            &layout,
            &["lead", "place", "push_out"],
            kernel,
            &[
                ("COUNT", moving.len() as f64),
                ("TURN", if turn { 1.0 } else { 0.0 }),
            ],
        );
        let push_out = pipelines.pop().expect("three entry points");
        let place = pipelines.pop().expect("three entry points");
        let lead = pipelines.pop().expect("three entry points");
        let bind = bind_group(
            ctx,
            "wall_motion",
            &layout,
            &[
                &state.params,
                &moving_buffer,
                &bodies,
                &state.position,
                &state.velocity,
                &state.walls,
                &state.neighbours,
                &moves,
                &state.crossings,
            ],
        );
        Ok(WallMotionPass {
            motion: motion.clone(),
            scales,
            bodies,
            lead,
            place,
            push_out,
            bind,
            n_fluid: state.n_fluid,
            per_dimension: workgroups_per_dimension(ctx),
        })
    }

    /// Writes the bodies' states at time `t` (SI), for the next [`WallMotionPass::record_lead`]
    /// and [`WallMotionPass::record`] to read.
    pub fn write_states(&self, ctx: &GpuContext, t: f64) {
        let s = self.scales;
        let bodies: Vec<GpuBody> = self
            .motion
            .states(t)
            .iter()
            .zip(self.motion.centers())
            .map(|(b, c0)| GpuBody {
                center0: f2((c0 - s.origin) / s.length),
                center: f2((b.center - s.origin) / s.length),
                velocity: f2(b.velocity / s.speed),
                rotation: [b.angle.cos() as f32, b.angle.sin() as f32],
                angular_velocity: (b.angular_velocity * s.time()) as f32,
                pad: 0.0,
            })
            .collect();
        ctx.queue
            .write_buffer(&self.bodies, 0, bytemuck::cast_slice(&bodies));
    }

    /// Gives the moving walls their velocities at the written time, where they stand.
    pub fn record_lead(&self, encoder: &mut wgpu::CommandEncoder) {
        dispatch(
            encoder,
            "wall_motion lead",
            &self.bind,
            self.per_dimension,
            &[(&self.lead, groups(self.motion.particles.len() as u32))],
        );
    }

    /// Places the walls, then pushes out the fluid they swept over.
    pub fn record(&self, encoder: &mut wgpu::CommandEncoder) {
        dispatch(
            encoder,
            "wall_motion",
            &self.bind,
            self.per_dimension,
            &[
                (&self.place, groups(self.motion.particles.len() as u32)),
                (&self.push_out, groups(self.n_fluid)),
            ],
        );
    }
}
