//! Buffer helpers: upload a slice, read a buffer back, and the host structs shared with
//! WGSL (`#[repr(C)]` + `bytemuck::Pod`, sizes checked by tests).

use super::context::{GpuContext, GpuError};
use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

/// Per-step scalars of the passes, in the solver's scaled units (lengths over L,
/// velocities over U, times over L / U). WGSL: `StepParams` in shaders/shared/common.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct StepParams {
    pub n_fluid: u32,
    pub n_total: u32,
    pub h: f32,
    pub dt: f32,
    pub nu: f32,
    pub rho: f32,
    pub force: [f32; 2],
    pub size: [f32; 2],
    pub periodic: [u32; 2],
    /// eta / h of the Laplacian.
    pub softening: f32,
    pub pad: [u32; 3],
}

/// A wall particle's normal, condition (0 no-slip, 1 free-slip, 2 zero-gradient) and
/// whether it is a corner (1), where walls meet.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuWall {
    pub normal: [f32; 2],
    pub condition: u32,
    pub corner: u32,
}

/// An MBT ghost: receiver-minus-ghost offset, mother, wall particle, share of the mass.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuGhost {
    pub offset: [f32; 2],
    pub mother: u32,
    pub wall: u32,
    pub share: f32,
    pub pad: u32,
}

/// A storage buffer holding `data`; empty data gets one zeroed element, as empty bindings
/// are not allowed and a shader's array needs room for one of its elements.
pub fn storage<T: Pod>(
    ctx: &GpuContext,
    label: &str,
    data: &[T],
    extra: wgpu::BufferUsages,
) -> Result<wgpu::Buffer, GpuError> {
    let bytes: &[u8] = bytemuck::cast_slice(data);
    ctx.check_size(label, bytes.len() as u64)?;
    let padded;
    let contents = if bytes.is_empty() {
        padded = vec![0u8; std::mem::size_of::<T>().max(4)];
        &padded[..]
    } else {
        bytes
    };
    ctx.hold(contents.len() as u64);
    Ok(ctx
        .device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents,
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST
                | extra,
        }))
}

pub fn uniform<T: Pod>(ctx: &GpuContext, label: &str, value: &T) -> wgpu::Buffer {
    ctx.hold(std::mem::size_of::<T>() as u64);
    ctx.device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytemuck::bytes_of(value),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        })
}

/// A zeroed storage buffer of `bytes` (a multiple of 4, at least 4).
pub fn zeroed(ctx: &GpuContext, label: &str, bytes: u64) -> Result<wgpu::Buffer, GpuError> {
    ctx.check_size(label, bytes)?;
    Ok(plain(
        ctx,
        label,
        bytes,
        wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
    ))
}

/// A buffer the solver keeps (wgpu zeroes it), counted in [`GpuContext::allocated`].
pub fn plain(ctx: &GpuContext, label: &str, bytes: u64, usage: wgpu::BufferUsages) -> wgpu::Buffer {
    ctx.hold(bytes);
    ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: bytes,
        usage,
        mapped_at_creation: false,
    })
}

/// Copies `len` elements of `buffer` back to the host (waits for the GPU).
pub fn read<T: Pod>(
    ctx: &GpuContext,
    buffer: &wgpu::Buffer,
    len: usize,
) -> Result<Vec<T>, GpuError> {
    let bytes = (len * std::mem::size_of::<T>()) as u64;
    if bytes == 0 {
        return Ok(Vec::new());
    }
    let staging = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: bytes,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, bytes);
    map_read(ctx, encoder, &staging)
}

/// Submits `encoder` (which copies into `staging`), waits, and returns the staging buffer's
/// contents.
pub fn map_read<T: Pod>(
    ctx: &GpuContext,
    encoder: wgpu::CommandEncoder,
    staging: &wgpu::Buffer,
) -> Result<Vec<T>, GpuError> {
    ctx.queue.submit([encoder.finish()]);
    let slice = staging.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    ctx.wait()?;
    rx.recv()
        .map_err(|e| GpuError::Lost(e.to_string()))?
        .map_err(|e| GpuError::Lost(e.to_string()))?;
    let view = slice
        .get_mapped_range()
        .map_err(|e| GpuError::Lost(e.to_string()))?;
    let out = bytemuck::cast_slice(&view).to_vec();
    drop(view);
    staging.unmap();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn host_structs_match_their_wgsl_sizes() {
        assert_eq!(std::mem::size_of::<StepParams>(), 64);
        assert_eq!(std::mem::size_of::<GpuWall>(), 16);
        assert_eq!(std::mem::size_of::<GpuGhost>(), 24);
        assert_eq!(std::mem::size_of::<crate::gpu::passes::GridParams>(), 48);
        assert_eq!(std::mem::size_of::<crate::gpu::passes::PcgParams>(), 16);
        assert_eq!(std::mem::size_of::<crate::gpu::passes::ShiftParams>(), 16);
    }
}
