//! `nalu info`.

use anyhow::Context as _;
use vk_core::{Context, ContextOptions};

/// Prints the device facts the engine relies on.
pub fn run() -> anyhow::Result<()> {
    let ctx = Context::new(&ContextOptions::from_env()).context("creating the Vulkan context")?;
    let i = ctx.info();
    println!("device:                {} ({:?})", i.name, i.device_type);
    println!("driver:                {}", i.driver);
    println!("api version:           {}", i.api_version_string());
    println!(
        "validation:            {}",
        if i.validation {
            "on (with synchronization validation)"
        } else {
            "off (NALU_VALIDATION=1 to enable)"
        }
    );
    println!(
        "colour attachments:    {} (opacity maps need 4)",
        i.max_color_attachments
    );
    println!(
        "timestamps:            {} valid bits, period {} ns",
        i.timestamp_valid_bits, i.timestamp_period_ns
    );
    println!(
        "storage buffer range:  {} MiB",
        i.max_storage_buffer_range / (1024 * 1024)
    );
    println!(
        "device-local memory:   {:.1} GiB (largest heap)",
        i.device_local_heap_bytes as f64 / f64::from(1 << 30)
    );
    println!(
        "image size:            {} texels per side at most",
        i.max_image_dimension_2d
    );
    println!("push constants:        {} bytes", i.max_push_constants_size);
    println!("subgroup size:         {}", i.subgroup_size);
    match i.line_width_range {
        Some([lo, hi]) => println!("wide lines:            {lo}..{hi}"),
        None => println!("wide lines:            not supported"),
    }
    Ok(())
}
