//! `tangent info`: the CPU threads and the GPU adapters with their limits.

pub fn main() {
    println!("CPU backend: {} threads", rayon::current_num_threads());
    let adapters = tangent::gpu::list_adapters();
    if adapters.is_empty() {
        println!(
            "GPU adapters: none (on Linux without a GPU: apt-get install mesa-vulkan-drivers)"
        );
    }
    for (k, a) in adapters.iter().enumerate() {
        println!(
            "GPU adapter {k}: {} ({}, {}), driver {} {}",
            a.name, a.backend, a.device_type, a.driver, a.driver_info
        );
        println!(
            "  max storage binding {} MiB, max buffer {} MiB, {} storage buffers per stage, workgroup x <= {}, {} invocations, timestamp queries: {}",
            a.max_storage_buffer_binding_size >> 20,
            a.max_buffer_size >> 20,
            a.max_storage_buffers_per_shader_stage,
            a.max_compute_workgroup_size_x,
            a.max_compute_invocations_per_workgroup,
            if a.timestamp_query { "yes" } else { "no" }
        );
    }
}
