//! `shaders/neighbours.wgsl` with `shaders/scan.wgsl`: the cell sort and the neighbour
//! lists on the device. CPU twins: [`crate::cpu::neighbours::CellGrid`] and
//! [`crate::cpu::neighbours::NeighbourLists`].

use super::{
    Binding, bind_group, bind_group_layout, dispatch, dispatch_workgroups, pipelines,
    workgroups_per_dimension,
};
use crate::cpu::neighbours::CellGrid;
use crate::gpu::buffers;
use crate::gpu::context::{GpuContext, GpuError};
use crate::gpu::state::{GpuState, Scales};
use crate::scene::Scene;
use crate::sph::kernel::KernelKind;
use bytemuck::{Pod, Zeroable};

/// WGSL: `GridParams` in shaders/neighbours.wgsl, in the device's scaled units.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GridParams {
    pub origin: [f32; 2],
    pub inv_cell: f32,
    pub support: f32,
    pub dims: [u32; 2],
    pub periodic: [u32; 2],
    pub size: [f32; 2],
    pub n: u32,
    pub cells: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
struct ScanParams {
    n: u32,
    pad: [u32; 3],
}

const WORKGROUP: u32 = 256;

/// Multi-level exclusive scan of a u32 buffer (`shaders/scan.wgsl`): levels of 256, as many
/// as the entries need (three cover 16M, four 4G).
pub struct PrefixScan {
    scan_blocks: wgpu::ComputePipeline,
    add_offsets: wgpu::ComputePipeline,
    /// Per level: (params, totals buffer, entries at this level, bind group).
    levels: Vec<(wgpu::Buffer, wgpu::Buffer, u32, wgpu::BindGroup)>,
    per_dimension: u32,
}

impl PrefixScan {
    /// A scan of the first `n` entries of `data`, in place.
    pub fn new(ctx: &GpuContext, data: &wgpu::Buffer, n: u32) -> Result<PrefixScan, GpuError> {
        use Binding::*;
        let layout = bind_group_layout(ctx, "scan", &[Uniform, ReadWrite, ReadWrite]);
        let mut p = pipelines(
            ctx,
            "scan",
            include_str!("../../../shaders/scan.wgsl"),
            &layout,
            &["scan_blocks", "add_offsets"],
            KernelKind::QuinticSpline,
        );
        let add_offsets = p.pop().expect("two entry points");
        let scan_blocks = p.pop().expect("two entry points");
        let mut levels: Vec<(wgpu::Buffer, wgpu::Buffer, u32, wgpu::BindGroup)> = Vec::new();
        let mut len = n;
        loop {
            let blocks = len.div_ceil(WORKGROUP).max(1);
            let params = buffers::uniform(
                ctx,
                "scan params",
                &ScanParams {
                    n: len,
                    pad: [0; 3],
                },
            );
            let totals = buffers::storage(
                ctx,
                "scan totals",
                &vec![0u32; blocks as usize],
                wgpu::BufferUsages::empty(),
            )?;
            let source = levels.last().map(|l| &l.1).unwrap_or(data);
            let bind = bind_group(ctx, "scan", &layout, &[&params, source, &totals]);
            levels.push((params, totals, len, bind));
            if blocks == 1 {
                break;
            }
            len = blocks;
        }
        Ok(PrefixScan {
            scan_blocks,
            add_offsets,
            levels,
            per_dimension: workgroups_per_dimension(ctx),
        })
    }

    pub fn record(&self, encoder: &mut wgpu::CommandEncoder) {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("scan"),
            timestamp_writes: None,
        });
        for (_, _, len, bind) in &self.levels {
            pass.set_pipeline(&self.scan_blocks);
            pass.set_bind_group(0, bind, &[]);
            let blocks = len.div_ceil(WORKGROUP).max(1);
            dispatch_workgroups(&mut pass, blocks, self.per_dimension);
        }
        // Level l's blocks get the scanned totals of level l + 1; the top level is one block.
        for (_, _, len, bind) in self.levels.iter().rev().skip(1) {
            pass.set_pipeline(&self.add_offsets);
            pass.set_bind_group(0, bind, &[]);
            let blocks = len.div_ceil(WORKGROUP).max(1);
            dispatch_workgroups(&mut pass, blocks, self.per_dimension);
        }
    }
}

impl GridParams {
    /// The grid of `dims` cells of side `cell` from `origin` (SI), for the `n` particles of
    /// a scene, in the device's units.
    pub fn new(
        scene: &Scene,
        (origin, cell, dims): (glam::DVec2, f64, [usize; 2]),
        support: f64,
        n: u32,
    ) -> GridParams {
        let s = Scales::of(scene);
        let size = scene.domain.size() / s.length;
        GridParams {
            origin: [
                ((origin.x - s.origin.x) / s.length) as f32,
                ((origin.y - s.origin.y) / s.length) as f32,
            ],
            inv_cell: (s.length / cell) as f32,
            support: (support / s.length) as f32,
            dims: [dims[0] as u32, dims[1] as u32],
            periodic: [
                scene.domain.periodic[0] as u32,
                scene.domain.periodic[1] as u32,
            ],
            size: [size.x as f32, size.y as f32],
            n,
            cells: (dims[0] * dims[1]) as u32,
        }
    }
}

/// The cell sort of `shaders/neighbours.wgsl` on a grid: each particle's cell key, the
/// cells' starts by prefix scan, the particles scattered into cell order and each cell's
/// run sorted by index. The neighbour search sorts on the support's grid, the multigrid on
/// its aggregate grid. CPU twin: [`crate::cpu::neighbours::CellGrid`].
pub struct CellSort {
    pub params: GridParams,
    cell_keys: wgpu::ComputePipeline,
    scatter: wgpu::ComputePipeline,
    sort_cells: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    scan: PrefixScan,
    per_dimension: u32,
    pub keys: wgpu::Buffer,
    pub cell_start: wgpu::Buffer,
    pub cursor: wgpu::Buffer,
    pub order: wgpu::Buffer,
}

impl CellSort {
    /// The sort on `params`' grid of `state`'s positions, and the pipelines of `more`
    /// entry points of the same shader, which share its bindings.
    pub fn new(
        ctx: &GpuContext,
        label: &str,
        state: &GpuState,
        params: GridParams,
        kind: KernelKind,
        more: &[&str],
    ) -> Result<(CellSort, Vec<wgpu::ComputePipeline>), GpuError> {
        use Binding::*;
        let layout = bind_group_layout(
            ctx,
            label,
            &[
                Uniform, Read, ReadWrite, ReadWrite, ReadWrite, ReadWrite, ReadWrite,
            ],
        );
        let names: Vec<&str> = ["cell_keys", "scatter", "sort_cells"]
            .into_iter()
            .chain(more.iter().copied())
            .collect();
        let mut p = pipelines(
            ctx,
            label,
            include_str!("../../../shaders/neighbours.wgsl"),
            &layout,
            &names,
            kind,
        );
        let rest = p.split_off(3);
        let sort_cells = p.pop().expect("entry");
        let scatter = p.pop().expect("entry");
        let cell_keys = p.pop().expect("entry");
        let none = wgpu::BufferUsages::empty();
        let (n, cells) = (params.n as usize, params.cells as usize);
        let uniform = buffers::uniform(ctx, &format!("{label} grid"), &params);
        let keys = buffers::storage(ctx, &format!("{label} keys"), &vec![0u32; n], none)?;
        let cell_start = buffers::storage(
            ctx,
            &format!("{label} cell_start"),
            &vec![0u32; cells],
            none,
        )?;
        let cursor = buffers::storage(ctx, &format!("{label} cursor"), &vec![0u32; cells], none)?;
        let order = buffers::storage(ctx, &format!("{label} order"), &vec![0u32; n], none)?;
        let bind = bind_group(
            ctx,
            label,
            &layout,
            &[
                &uniform,
                &state.position,
                &keys,
                &cell_start,
                &cursor,
                &order,
                &state.neighbours,
            ],
        );
        let scan = PrefixScan::new(ctx, &cell_start, params.cells)?;
        let sort = CellSort {
            params,
            cell_keys,
            scatter,
            sort_cells,
            bind,
            scan,
            per_dimension: workgroups_per_dimension(ctx),
            keys,
            cell_start,
            cursor,
            order,
        };
        Ok((sort, rest))
    }

    /// The bindings that `new`'s further entry points take.
    pub fn bind(&self) -> &wgpu::BindGroup {
        &self.bind
    }

    pub fn record(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.clear_buffer(&self.cell_start, 0, None);
        encoder.clear_buffer(&self.cursor, 0, None);
        let per_particle = self.params.n.div_ceil(WORKGROUP).max(1);
        dispatch(
            encoder,
            "cell_keys",
            &self.bind,
            self.per_dimension,
            &[(&self.cell_keys, per_particle)],
        );
        self.scan.record(encoder);
        dispatch(
            encoder,
            "cell sort",
            &self.bind,
            self.per_dimension,
            &[
                (&self.scatter, per_particle),
                (
                    &self.sort_cells,
                    self.params.cells.div_ceil(WORKGROUP).max(1),
                ),
            ],
        );
    }
}

/// The device's cell sort and neighbour lists, writing the compressed rows of
/// `state.neighbours`.
pub struct NeighbourSearch {
    pub sort: CellSort,
    count_lists: wgpu::ComputePipeline,
    fill_lists: wgpu::ComputePipeline,
    row_scan: PrefixScan,
    per_dimension: u32,
    /// Entries `state.neighbours` holds, offsets included.
    room: u64,
    neighbours: wgpu::Buffer,
}

impl NeighbourSearch {
    pub fn new(
        ctx: &GpuContext,
        scene: &Scene,
        state: &GpuState,
    ) -> Result<NeighbourSearch, GpuError> {
        let support = scene.kernel.support();
        let params = GridParams::new(
            scene,
            CellGrid::layout(&scene.domain, support),
            support,
            state.n_total,
        );
        let (sort, mut p) = CellSort::new(
            ctx,
            "neighbours",
            state,
            params,
            scene.kernel.kind,
            &["count_lists", "fill_lists"],
        )?;
        let fill_lists = p.pop().expect("entry");
        let count_lists = p.pop().expect("entry");
        let row_scan = PrefixScan::new(ctx, &state.neighbours, state.n_total + 1)?;
        Ok(NeighbourSearch {
            sort,
            count_lists,
            fill_lists,
            row_scan,
            per_dimension: workgroups_per_dimension(ctx),
            room: state.neighbours.size() / 4,
            neighbours: state.neighbours.clone(),
        })
    }

    pub fn record(&self, encoder: &mut wgpu::CommandEncoder) {
        self.sort.record(encoder);
        let n = self.sort.params.n;
        dispatch(
            encoder,
            "neighbour lists",
            self.sort.bind(),
            self.per_dimension,
            &[(&self.count_lists, (n + 1).div_ceil(64))],
        );
        self.row_scan.record(encoder);
        dispatch(
            encoder,
            "neighbour rows",
            self.sort.bind(),
            self.per_dimension,
            &[(&self.fill_lists, n.div_ceil(64).max(1))],
        );
    }

    /// Whether rows of `total` entries fit the buffer.
    pub fn fits(&self, total: u32) -> bool {
        self.sort.params.n as u64 + 1 + total as u64 <= self.room
    }

    /// The rows' total of the last search where it did not fit the buffer (then no row was
    /// written), 0 where it did.
    pub fn overflow(&self, ctx: &GpuContext) -> Result<u32, GpuError> {
        let n = self.sort.params.n as usize;
        let total = buffers::read::<u32>(ctx, &self.neighbours, n + 1)?[n];
        Ok(if self.fits(total) { 0 } else { total })
    }
}
