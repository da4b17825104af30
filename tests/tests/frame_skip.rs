//! The pieces of the frame's skipping that live in the library crates, on a real device with
//! validation on: the interpolation variant with per-hair visibility flags
//! (`INTERPOLATE_CULLED_COMP`, `shaders/geom/interpolate.comp` with `HAIR_VISIBILITY`) against
//! the plain interpolation shader. (The renderer's own skipping, culling and lobe-mask tests
//! are in `tools/nalu/src/renderer/tests.rs`: the renderer lives in the binary crate.)

use hair_geom::gpu::{guide_position_buffer, run_geometry, GeomBuffers, GeomPasses, INTERPOLATE_BINDINGS};
use hair_geom::gpu_layout::{InterpolatePush, RenderVertex};
use hair_geom::scene::{default_assets_dir, default_scene_geometry, SceneParams};
use nalu_tests::gpu;
use vk_core::access::{buffer_barrier, cmd_barriers, AccessType};
use vk_core::pipeline::{BindingDesc, Bound, ComputePipeline};
use vk_core::{vk, Buffer, MemoryLocation};

/// The flag values documented in interpolate.comp.
const INTERPOLATE: u32 = 0;
const COLLAPSE: u32 = 1;
const KEEP: u32 = 2;

fn culled_bindings() -> Vec<BindingDesc> {
    let mut b = INTERPOLATE_BINDINGS.to_vec();
    b.push(hair_geom::gpu::INTERPOLATE_VISIBILITY_BINDING);
    b
}

#[test]
fn culled_interpolation_bindings_match_the_shader() {
    vk_core::reflect::check_bindings(hair_geom::shaders::INTERPOLATE_CULLED_COMP, &culled_bindings())
        .unwrap();
    // The variant does read the visibility flags: without their binding the check fails.
    assert!(vk_core::reflect::check_bindings(
        hair_geom::shaders::INTERPOLATE_CULLED_COMP,
        INTERPOLATE_BINDINGS
    )
    .is_err());
}

#[test]
fn visibility_flags_interpolate_collapse_or_keep_each_hair() {
    let scene = default_scene_geometry(&default_assets_dir(), &SceneParams::default()).unwrap();
    let gpu = gpu();
    {
        // The plain shader's output is the reference for the interpolated hairs.
        let passes = GeomPasses::new(&gpu).unwrap();
        let positions = guide_position_buffer(&gpu, &scene.guides).unwrap();
        let bufs = GeomBuffers::for_scene(&gpu, &scene).unwrap();
        run_geometry(&gpu, &passes, &positions, &bufs).unwrap();
        let reference: Vec<RenderVertex> = bufs.vertices().download().unwrap();

        // A sentinel everywhere, then the variant with flags cycling interpolate, collapse, keep.
        let counts = *bufs.counts();
        let points = counts.points_per_hair as usize;
        let sentinel = RenderVertex {
            position: [7.0, 8.0, 9.0],
            s: 0.25,
            tangent: [1.0, 0.0, 0.0],
            hair_id: 0xdead_beef,
        };
        bufs.vertices()
            .upload(bytemuck::cast_slice(&vec![
                sentinel;
                counts.vertex_count() as usize
            ]))
            .unwrap();
        let flags: Vec<u32> = (0..counts.hair_count)
            .map(|h| [INTERPOLATE, COLLAPSE, KEEP][h as usize % 3])
            .collect();
        let mut flag_buffer = Buffer::new(
            &gpu,
            "test visibility flags",
            (flags.len() * 4) as u64,
            vk::BufferUsageFlags::STORAGE_BUFFER,
            MemoryLocation::CpuToGpu,
        )
        .unwrap();
        flag_buffer.write_pod(&flags).unwrap();
        let pipeline = ComputePipeline::new(
            &gpu,
            "test interpolate culled",
            hair_geom::shaders::INTERPOLATE_CULLED_COMP,
            &culled_bindings(),
            std::mem::size_of::<InterpolatePush>() as u32,
            &[],
        )
        .unwrap();
        let push = bufs.interpolate_push();
        gpu.submit_and_wait(|cmd| {
            let before: Vec<_> = [
                bufs.smooth().raw(),
                bufs.hair_params().raw(),
                bufs.vertices().raw(),
            ]
            .into_iter()
            .filter_map(|b| buffer_barrier(b, &[AccessType::General], &[AccessType::ComputeShaderWrite]))
            .collect();
            cmd_barriers(&gpu, cmd, &before, &[]);
            pipeline.dispatch(
                cmd,
                &[
                    Bound::Buffer(bufs.smooth().raw()),
                    Bound::Buffer(bufs.hair_params().raw()),
                    Bound::Buffer(bufs.vertices().raw()),
                    Bound::Buffer(bufs.sample_map().raw()),
                    Bound::Buffer(flag_buffer.raw()),
                ],
                bytemuck::bytes_of(&push),
                [push.group_count(), 1, 1],
            );
            let after: Vec<_> = buffer_barrier(
                bufs.vertices().raw(),
                &[AccessType::ComputeShaderWrite],
                &[AccessType::General],
            )
            .into_iter()
            .collect();
            cmd_barriers(&gpu, cmd, &after, &[]);
            Ok(())
        })
        .unwrap();
        let out: Vec<RenderVertex> = bufs.vertices().download().unwrap();

        let mut counts_seen = [0usize; 3];
        for (h, &flag) in flags.iter().enumerate() {
            let got = &out[h * points..(h + 1) * points];
            match flag {
                INTERPOLATE => {
                    // Same code, same inputs: the same bits.
                    assert_eq!(
                        bytemuck::cast_slice::<RenderVertex, u32>(got),
                        bytemuck::cast_slice::<RenderVertex, u32>(&reference[h * points..(h + 1) * points]),
                        "hair {h}"
                    );
                }
                COLLAPSE => {
                    for v in got {
                        assert_eq!(
                            (v.position, v.s, v.tangent, v.hair_id),
                            ([0.0; 3], 0.0, [0.0, -1.0, 0.0], h as u32),
                            "hair {h}"
                        );
                    }
                }
                _ => {
                    for v in got {
                        assert_eq!(*v, sentinel, "hair {h} was touched");
                    }
                }
            }
            counts_seen[flag as usize] += 1;
        }
        println!(
            "{} hairs: {} interpolated bit-exactly, {} collapsed, {} left untouched",
            flags.len(),
            counts_seen[0],
            counts_seen[1],
            counts_seen[2]
        );
        assert!(counts_seen.iter().all(|&n| n > 1000));
    }
    drop(gpu);
}
