//! Foundation tests on a real Vulkan device (lavapipe in CI) with validation on.

use nalu_tests::{describe, gpu, test_options};
use vk_core::access::{cmd_buffer_barrier, AccessType};
use vk_core::demo::{scale_pipeline, scale_reference, Sample, ScalePush, SCALE_GROUP_SIZE};
use vk_core::pipeline::Bound;
use vk_core::profiler::GpuProfiler;
use vk_core::{group_count, vk, Buffer, Context, ContextOptions, Image};

fn samples(n: usize) -> Vec<Sample> {
    (0..n)
        .map(|i| Sample {
            value: i as f32 - 300.0,
            index: u32::MAX,
        })
        .collect()
}

#[test]
fn compute_round_trip_matches_cpu_reference() {
    let gpu = gpu();
    // 1000 is not a multiple of 64 and the buffer is longer than `count`: the dispatch must
    // round up and the shader must bounds-check.
    let input = samples(1030);
    let push = ScalePush {
        scale: 2.0,
        offset: 0.5,
        count: 1000,
    };
    let buffer =
        Buffer::from_slice(&gpu, "round trip", vk::BufferUsageFlags::STORAGE_BUFFER, &input).unwrap();
    let pipeline = scale_pipeline(&gpu).unwrap();
    gpu.submit_and_wait(|cmd| {
        pipeline.dispatch(
            cmd,
            &[Bound::Buffer(buffer.raw())],
            bytemuck::bytes_of(&push),
            [group_count(push.count, SCALE_GROUP_SIZE), 1, 1],
        );
        cmd_buffer_barrier(
            &gpu,
            cmd,
            buffer.raw(),
            &[AccessType::ComputeShaderWrite],
            &[AccessType::General],
        );
        Ok(())
    })
    .unwrap();
    let out: Vec<Sample> = buffer.download().unwrap();
    let expected = scale_reference(&input, &push);
    let max_err = out
        .iter()
        .zip(&expected)
        .map(|(a, b)| (a.value - b.value).abs())
        .fold(0.0f32, f32::max);
    println!("round trip: {} samples, max abs error {max_err}", out.len());
    assert_eq!(out, expected, "GPU result differs from the CPU reference");
}

#[test]
fn timestamps_are_nonzero_and_ordered() {
    let gpu = gpu();
    let n = 1 << 20;
    let input = samples(n);
    let push = ScalePush {
        scale: 1.0001,
        offset: 0.0,
        count: n as u32,
    };
    let buffer = Buffer::from_slice(&gpu, "timed", vk::BufferUsageFlags::STORAGE_BUFFER, &input).unwrap();
    let pipeline = scale_pipeline(&gpu).unwrap();
    let mut profiler = GpuProfiler::new(&gpu, 2, 8).unwrap();
    gpu.submit_and_wait(|cmd| {
        profiler.begin_frame(cmd, 0);
        for name in ["first dispatch", "second dispatch"] {
            profiler.scope(cmd, name, || {
                pipeline.dispatch(
                    cmd,
                    &[Bound::Buffer(buffer.raw())],
                    bytemuck::bytes_of(&push),
                    [group_count(push.count, SCALE_GROUP_SIZE), 1, 1],
                );
            });
            cmd_buffer_barrier(
                &gpu,
                cmd,
                buffer.raw(),
                &[AccessType::ComputeShaderWrite],
                &[AccessType::ComputeShaderWrite],
            );
        }
        Ok(())
    })
    .unwrap();
    let timings = profiler.resolve(0).unwrap();
    for t in &timings {
        println!("{:>16}: {:.4} ms (starts at {:.4} ms)", t.name, t.ms, t.start_ms);
    }
    assert_eq!(timings.len(), 2);
    assert!(timings.iter().all(|t| t.ms > 0.0), "a real dispatch takes time");
    assert!(
        timings[1].start_ms >= timings[0].start_ms + timings[0].ms,
        "scopes must be ordered"
    );
}

#[test]
fn missing_barrier_is_reported_by_synchronization_validation() {
    // A transfer write (clear) then a compute write of the same buffer, without and with the
    // named-access barrier between them. Without it the dispatch races the clear: a hazard the
    // harness must see. If the messenger were disconnected, the first assertion fails.
    // (Layer 1.3.239 does not flag dispatch-after-dispatch on one buffer, so the test pairs two
    // different write kinds.)
    let run = |with_barrier: bool| {
        let gpu = gpu();
        let input = samples(256);
        let push = ScalePush {
            scale: 2.0,
            offset: 1.0,
            count: 256,
        };
        let buffer =
            Buffer::from_slice(&gpu, "hazard", vk::BufferUsageFlags::STORAGE_BUFFER, &input).unwrap();
        let pipeline = scale_pipeline(&gpu).unwrap();
        gpu.submit_and_wait(|cmd| {
            // SAFETY: cmd is recording; the buffer is live and has TRANSFER_DST usage.
            unsafe {
                gpu.device()
                    .cmd_fill_buffer(cmd, buffer.raw(), 0, vk::WHOLE_SIZE, 0)
            };
            if with_barrier {
                cmd_buffer_barrier(
                    &gpu,
                    cmd,
                    buffer.raw(),
                    &[AccessType::TransferWrite],
                    &[AccessType::ComputeShaderWrite],
                );
            }
            let groups = [group_count(push.count, SCALE_GROUP_SIZE), 1, 1];
            pipeline.dispatch(
                cmd,
                &[Bound::Buffer(buffer.raw())],
                bytemuck::bytes_of(&push),
                groups,
            );
            Ok(())
        })
        .unwrap();
        drop(pipeline);
        drop(buffer);
        gpu.finish()
    };
    let without = run(false);
    println!("without the barrier:\n{}", describe(&without));
    assert!(
        without
            .iter()
            .any(|m| m.id_name.starts_with("SYNC-HAZARD-WRITE-AFTER-WRITE")),
        "synchronization validation must report the missing barrier; got:\n{}",
        describe(&without)
    );
    let with = run(true);
    assert!(
        with.is_empty(),
        "with the barrier there must be no message:\n{}",
        describe(&with)
    );
}

#[test]
fn all_allocations_are_freed() {
    let gpu = gpu();
    {
        let _a = Buffer::from_slice(
            &gpu,
            "leak check buffer",
            vk::BufferUsageFlags::STORAGE_BUFFER,
            &[1u32; 100],
        )
        .unwrap();
        let _b = Image::new_2d(
            &gpu,
            "leak check image",
            vk::Format::R32G32B32A32_SFLOAT,
            16,
            16,
            4,
            vk::ImageUsageFlags::SAMPLED,
        )
        .unwrap();
        let live = gpu.live_allocations();
        assert!(
            live.iter().any(|n| n == "leak check buffer") && live.iter().any(|n| n == "leak check image"),
            "{live:?}"
        );
    }
    let _ = vk_core::demo::render_triangle(&gpu, 32, 32).unwrap();
    let live = gpu.live_allocations();
    println!("live allocations after drop: {live:?}");
    assert!(live.is_empty(), "leaked: {live:?}");
}

#[test]
fn nonexistent_device_is_a_clear_error() {
    let options = ContextOptions {
        device_name: Some("nonexistent".into()),
        ..test_options()
    };
    let err = match Context::new(&options) {
        Ok(_) => panic!("NALU_DEVICE=nonexistent must fail"),
        Err(e) => e.to_string(),
    };
    println!("error: {err}");
    assert!(err.contains("nonexistent") && err.contains("available:"), "{err}");
}

#[test]
fn test_triangle_matches_coverage_reference() {
    let gpu = gpu();
    let (w, h) = (64u32, 48u32);
    let pixels = vk_core::demo::render_triangle(&gpu, w, h).unwrap();
    // CPU reference: a pixel centre inside the NDC triangle is covered. Edge pixels may go
    // either way under the rasteriser's tie rules; count disagreements away from edges.
    let tri = vk_core::demo::TRIANGLE_NDC;
    let edge =
        |a: [f32; 2], b: [f32; 2], p: [f32; 2]| (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
    let mut wrong = 0;
    let mut covered = 0;
    for y in 0..h {
        for x in 0..w {
            let p = [
                (x as f32 + 0.5) / w as f32 * 2.0 - 1.0,
                (y as f32 + 0.5) / h as f32 * 2.0 - 1.0,
            ];
            let e = [
                edge(tri[0], tri[1], p),
                edge(tri[1], tri[2], p),
                edge(tri[2], tri[0], p),
            ];
            let inside = e.iter().all(|&v| v > 0.0) || e.iter().all(|&v| v < 0.0);
            let near_edge = e.iter().any(|v| v.abs() < 0.05);
            let px = &pixels[((y * w + x) * 4) as usize..][..4];
            let is_clear = px[0] == (vk_core::demo::TRIANGLE_CLEAR[0] * 255.0).round() as u8 && px[2] < 40;
            covered += usize::from(!is_clear);
            if !near_edge && inside == is_clear {
                wrong += 1;
            }
        }
    }
    println!("triangle: {covered} covered pixels, {wrong} disagreeing with the reference");
    assert_eq!(wrong, 0);
    assert!(covered > 200);
}
