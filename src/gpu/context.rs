//! The only place that touches adapter and device set-up.
//!
//! `gpu` takes the best adapter present, software ones included; `auto` takes a hardware
//! adapter if there is one. The device is created with the adapter's own limits, so that
//! storage bindings can be as large as the card allows (wgpu's defaults cap them at
//! 128 MiB).

use serde::Serialize;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

/// Storage buffers of the widest pass (`shifting`).
pub const STORAGE_BUFFERS_NEEDED: u32 = 10;

/// Which adapter to take.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum AdapterChoice {
    /// The best adapter present: discrete, integrated, virtual, then software (CPU).
    #[default]
    Best,
    /// A hardware adapter only (not a software rasteriser).
    Hardware,
    /// The first adapter whose name contains this text (case-insensitive).
    Named(String),
}

/// What `tangent info` and summary.json say about an adapter.
#[derive(Clone, Debug, Serialize)]
pub struct AdapterSummary {
    pub name: String,
    pub backend: String,
    pub device_type: String,
    pub driver: String,
    pub driver_info: String,
    pub max_storage_buffer_binding_size: u64,
    pub max_buffer_size: u64,
    pub max_compute_workgroup_size_x: u32,
    pub max_compute_invocations_per_workgroup: u32,
    pub max_storage_buffers_per_shader_stage: u32,
    pub timestamp_query: bool,
}

#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error(
        "no GPU adapter found (on Linux without a GPU, install Mesa's software Vulkan device: apt-get install mesa-vulkan-drivers)"
    )]
    NoAdapter,
    #[error("no hardware GPU adapter found; adapters present: {0}")]
    NoHardwareAdapter(String),
    #[error("no adapter's name contains \"{wanted}\"; adapters present: {present}")]
    NoSuchAdapter { wanted: String, present: String },
    #[error("the adapter {adapter} refused a device: {source}")]
    Device {
        adapter: String,
        #[source]
        source: wgpu::RequestDeviceError,
    },
    #[error(
        "{what} needs {needed} bytes in one buffer, more than the device allows ({limit} bytes)"
    )]
    TooLarge {
        what: String,
        needed: u64,
        limit: u64,
    },
    #[error(
        "the adapter {adapter} allows {found} storage buffers per shader stage; the passes need {needed}"
    )]
    Unsupported {
        adapter: String,
        found: u32,
        needed: u32,
    },
    #[error("the GPU device was lost or a command failed: {0}")]
    Lost(String),
    #[error("the GPU backend does not run {0}")]
    NotOnGpu(String),
}

/// A device and its queue, with what was learned about the adapter.
pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub adapter: AdapterSummary,
    pub limits: wgpu::Limits,
    pub timestamps: bool,
    /// The first validation error or device loss, reported by [`GpuContext::wait`]
    /// instead of wgpu's default panic.
    failure: Arc<Mutex<Option<String>>>,
    /// Bytes of the buffers made through [`crate::gpu::buffers`] and still held.
    allocated: AtomicU64,
}

/// Vulkan, Metal and DX12 (WGPU_BACKEND overrides): GL's compute is not worth its set-up
/// noise on headless machines.
fn backends() -> wgpu::Backends {
    wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY)
}

fn instance() -> wgpu::Instance {
    // Headless compute: no display handle.
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    desc.backends = backends();
    wgpu::Instance::new(desc)
}

fn summary(adapter: &wgpu::Adapter) -> AdapterSummary {
    let info = adapter.get_info();
    let limits = adapter.limits();
    AdapterSummary {
        name: info.name,
        backend: format!("{:?}", info.backend),
        device_type: format!("{:?}", info.device_type),
        driver: info.driver,
        driver_info: info.driver_info,
        max_storage_buffer_binding_size: limits.max_storage_buffer_binding_size,
        max_buffer_size: limits.max_buffer_size,
        max_compute_workgroup_size_x: limits.max_compute_workgroup_size_x,
        max_compute_invocations_per_workgroup: limits.max_compute_invocations_per_workgroup,
        max_storage_buffers_per_shader_stage: limits.max_storage_buffers_per_shader_stage,
        timestamp_query: adapter.features().contains(
            wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS,
        ),
    }
}

fn rank(t: wgpu::DeviceType) -> u8 {
    match t {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    }
}

/// Adapters that can run compute shaders, best first.
fn adapters() -> Vec<wgpu::Adapter> {
    let mut list: Vec<wgpu::Adapter> =
        pollster::block_on(instance().enumerate_adapters(backends()))
            .into_iter()
            .filter(|a| {
                a.get_downlevel_capabilities()
                    .flags
                    .contains(wgpu::DownlevelFlags::COMPUTE_SHADERS)
            })
            .collect();
    list.sort_by_key(|a| {
        let info = a.get_info();
        rank(info.device_type)
    });
    list
}

/// Every adapter present, best first.
pub fn list_adapters() -> Vec<AdapterSummary> {
    adapters().iter().map(summary).collect()
}

impl GpuContext {
    pub fn new(choice: &AdapterChoice) -> Result<GpuContext, GpuError> {
        let list = adapters();
        let names = || {
            let v: Vec<String> = list.iter().map(|a| a.get_info().name).collect();
            if v.is_empty() {
                "none".to_string()
            } else {
                v.join(", ")
            }
        };
        let adapter = match choice {
            AdapterChoice::Best => list.first().ok_or(GpuError::NoAdapter)?,
            AdapterChoice::Hardware => list
                .iter()
                .find(|a| a.get_info().device_type != wgpu::DeviceType::Cpu)
                .ok_or_else(|| GpuError::NoHardwareAdapter(names()))?,
            AdapterChoice::Named(wanted) => list
                .iter()
                .find(|a| {
                    a.get_info()
                        .name
                        .to_lowercase()
                        .contains(&wanted.to_lowercase())
                })
                .ok_or_else(|| GpuError::NoSuchAdapter {
                    wanted: wanted.clone(),
                    present: names(),
                })?,
        };
        let summary = summary(adapter);
        if summary.max_storage_buffers_per_shader_stage < STORAGE_BUFFERS_NEEDED {
            return Err(GpuError::Unsupported {
                adapter: summary.name,
                found: summary.max_storage_buffers_per_shader_stage,
                needed: STORAGE_BUFFERS_NEEDED,
            });
        }
        let limits = adapter.limits();
        let timestamps = summary.timestamp_query;
        let features = if timestamps {
            wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS
        } else {
            wgpu::Features::empty()
        };
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("tangent"),
            required_features: features,
            required_limits: limits.clone(),
            experimental_features: Default::default(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: Default::default(),
        }))
        .map_err(|source| GpuError::Device {
            adapter: summary.name.clone(),
            source,
        })?;
        let failure = Arc::new(Mutex::new(None));
        let record = |failure: &Arc<Mutex<Option<String>>>, message: String| {
            let mut slot = failure.lock().unwrap_or_else(|p| p.into_inner());
            slot.get_or_insert(message);
        };
        let on_error = failure.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            record(&on_error, e.to_string())
        }));
        let on_lost = failure.clone();
        device.set_device_lost_callback(move |reason, message| {
            record(&on_lost, format!("device lost ({reason:?}): {message}"))
        });
        Ok(GpuContext {
            device,
            queue,
            adapter: summary,
            limits,
            timestamps,
            failure,
            allocated: AtomicU64::new(0),
        })
    }

    /// The most bytes one storage binding (and one buffer) may hold.
    pub fn binding_limit(&self) -> u64 {
        self.limits
            .max_storage_buffer_binding_size
            .min(self.limits.max_buffer_size)
    }

    /// Device memory the solver's buffers hold, in bytes (staging copies of a moment left
    /// out).
    pub fn allocated(&self) -> u64 {
        self.allocated.load(Ordering::Relaxed)
    }

    pub(crate) fn hold(&self, bytes: u64) {
        self.allocated.fetch_add(bytes, Ordering::Relaxed);
    }

    /// What a buffer that is being replaced held.
    pub(crate) fn release(&self, bytes: u64) {
        self.allocated.fetch_sub(bytes, Ordering::Relaxed);
    }

    /// Checks that one buffer of `bytes` fits the device.
    pub fn check_size(&self, what: &str, bytes: u64) -> Result<(), GpuError> {
        let limit = self.binding_limit();
        if bytes > limit {
            return Err(GpuError::TooLarge {
                what: what.to_string(),
                needed: bytes,
                limit,
            });
        }
        Ok(())
    }

    /// Waits for all submitted work; a lost device or a failed command becomes an error.
    pub fn wait(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .map_err(|e| GpuError::Lost(e.to_string()))?;
        match self
            .failure
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .take()
        {
            Some(message) => Err(GpuError::Lost(message)),
            None => Ok(()),
        }
    }
}
