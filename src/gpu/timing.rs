//! Per-stage GPU times from timestamp queries written between the stages of a step
//! (Features::TIMESTAMP_QUERY_INSIDE_ENCODERS). Every `PROFILE_EVERY`-th step is timed, so
//! the read-back costs one round trip in that many steps.

use super::buffers;
use super::context::{GpuContext, GpuError};

/// Timed steps in a run: one in this many.
pub const PROFILE_EVERY: u64 = 16;

/// Timestamps at the boundaries of named stages; stage k runs from mark k to mark k + 1.
pub struct StageClock {
    names: Vec<&'static str>,
    query_set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    staging: wgpu::Buffer,
    period_ns: f64,
    /// Total milliseconds per stage over the timed steps, and how many were timed.
    totals_ms: Vec<f64>,
    timed: u64,
}

impl StageClock {
    /// `None` where the device cannot write timestamps inside encoders.
    pub fn new(ctx: &GpuContext, names: Vec<&'static str>) -> Option<StageClock> {
        if !ctx.timestamps {
            return None;
        }
        let marks = names.len() as u32 + 1;
        let query_set = ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("stage clock"),
            ty: wgpu::QueryType::Timestamp,
            count: marks,
        });
        let bytes = marks as u64 * 8;
        let resolve = super::buffers::plain(
            ctx,
            "stage clock resolve",
            bytes,
            wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
        );
        let staging = super::buffers::plain(
            ctx,
            "stage clock staging",
            bytes,
            wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        );
        Some(StageClock {
            totals_ms: vec![0.0; names.len()],
            names,
            query_set,
            resolve,
            staging,
            period_ns: ctx.queue.get_timestamp_period() as f64,
            timed: 0,
        })
    }

    /// Writes mark `index` (0 before the first stage, k after stage k - 1).
    pub fn mark(&self, encoder: &mut wgpu::CommandEncoder, index: usize) {
        encoder.write_timestamp(&self.query_set, index as u32);
    }

    /// Reads the marks of the step just submitted and adds its stage times.
    pub fn collect(&mut self, ctx: &GpuContext) -> Result<(), GpuError> {
        let marks = self.names.len() as u32 + 1;
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        encoder.resolve_query_set(&self.query_set, 0..marks, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.staging, 0, marks as u64 * 8);
        let ticks: Vec<u64> = buffers::map_read(ctx, encoder, &self.staging)?;
        for (k, total) in self.totals_ms.iter_mut().enumerate() {
            *total += ticks[k + 1].saturating_sub(ticks[k]) as f64 * self.period_ns * 1e-6;
        }
        self.timed += 1;
        Ok(())
    }

    /// Forgets the steps timed so far.
    pub fn reset(&mut self) {
        self.totals_ms.iter_mut().for_each(|t| *t = 0.0);
        self.timed = 0;
    }

    /// Mean milliseconds per timed step, by stage.
    pub fn mean_ms(&self) -> Vec<(String, f64)> {
        let n = self.timed.max(1) as f64;
        self.names
            .iter()
            .zip(&self.totals_ms)
            .map(|(name, t)| (name.to_string(), t / n))
            .collect()
    }
}
