//! The hair and surface draws of hair-render on a device, against CPU references of what each
//! pixel must hold: a flat textured skin quad (its colour map's quadrants where they belong, the
//! f64 skin model, the film curve, the sRGB target) and one straight hair line in analytic shading, whose pixels are the f64 Marschner
//! reference's radiance through the same film curve, weighted by the strand's coverage and
//! blended over the background. Validation and synchronization validation on.

use glam::{DVec3, Mat4, Vec3};
use hair_render::camera::Camera;
use hair_render::frame_uniforms::{FrameLighting, FrameUniforms};
use hair_render::hair_pass::{HairDraw, HairPass, HairVariant, ShadingMode, ALL_LOBES};
use hair_render::hair_vertex::HairVertex;
use hair_render::marschner::gpu_pass::{MarschnerLutPass, MarschnerLuts};
use hair_render::marschner::params::MarschnerParams;
use hair_render::marschner::reference::scattering_from_dots;
use hair_render::marschner::LutVariant;
use hair_render::shadow::gpu::OpacityMaps;
use hair_render::strand_lod::StrandLod;
use hair_render::surface::shading::{radiance, SurfaceInputs};
use hair_render::surface::shadow_map::SurfaceShadowFrame;
use hair_render::surface::skin_lut::SkinLut;
use hair_render::surface::texture::{SurfaceImage, SurfaceTexture, TextureEncoding};
use hair_render::surface::{SurfaceDraw, SurfaceModel, SurfacePass, SurfacePush, SurfaceVertex};
use nalu_tests::gpu;
use std::sync::Arc;
use vk_core::access::{cmd_image_barrier, AccessType};
use vk_core::rendering::{cleared_colour, cleared_depth, cmd_begin_full};
use vk_core::{vk, Buffer, Context, Image, MemoryLocation};

/// Odd, so the image's middle row is centred on y = 0 (where the hair line lies).
const W: u32 = 81;
const H: u32 = 61;
const COLOR: vk::Format = vk::Format::R8G8B8A8_SRGB;
const DEPTH: vk::Format = vk::Format::D32_SFLOAT;
const BACKGROUND: [f32; 4] = [0.05, 0.06, 0.07, 1.0];

fn camera() -> Camera {
    Camera {
        eye_m: Vec3::new(0.0, 0.0, 1.0),
        target_m: Vec3::ZERO,
        up: Vec3::Y,
        fov_y_rad: 40f32.to_radians(),
        near_m: 0.05,
        far_m: 10.0,
    }
}

fn lighting() -> FrameLighting {
    FrameLighting {
        toward_light: Vec3::new(0.3, 0.6, 0.74).normalize(),
        light_radiance: Vec3::new(3.0, 2.8, 2.6),
        ambient: Vec3::new(0.08, 0.09, 0.1),
        exposure: 1.2,
        // A third of a pixel at 1 m: coverage from the width, above the minimum.
        strand_width_m: 0.004,
        hair_ambient: Vec3::new(0.6, 0.45, 0.25),
        multiple_scattering: 0.3,
        ..FrameLighting::default()
    }
}

/// sRGB encoding of a linear value, as the target stores it.
fn srgb(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    if x <= 0.0031308 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// The film curve of `frame_tonemap`.
fn film(radiance: DVec3, exposure: f64) -> DVec3 {
    DVec3::ONE - (-radiance * exposure).exp()
}

/// The world point where the centre of pixel (x, y) looks at the plane z = 0.
fn on_plane(cam: &Camera, x: u32, y: u32) -> DVec3 {
    let inv = cam.view_proj(W as f32 / H as f32).as_dmat4().inverse();
    let ndc = |px: u32, n: u32| 2.0 * (px as f64 + 0.5) / n as f64 - 1.0;
    let near = inv.project_point3(DVec3::new(ndc(x, W), ndc(y, H), 0.0));
    let far = inv.project_point3(DVec3::new(ndc(x, W), ndc(y, H), 1.0));
    near + (far - near) * (-near.z / (far.z - near.z))
}

/// Colour and depth targets, one draw scope with `draw`, and the colour read back (RGBA8 sRGB).
fn draw_once(ctx: &Arc<Context>, draw: impl FnOnce(vk::CommandBuffer)) -> Vec<u8> {
    let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
    let color = Image::new_2d(ctx, "test colour", COLOR, W, H, 1, usage).unwrap();
    let depth = Image::new_2d(
        ctx,
        "test depth",
        DEPTH,
        W,
        H,
        1,
        vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
    )
    .unwrap();
    ctx.submit_and_wait(|cmd| {
        let to = [AccessType::ColorAttachmentReadWrite];
        cmd_image_barrier(
            ctx,
            cmd,
            color.raw(),
            color.full_range(),
            &[AccessType::Nothing],
            &to,
            true,
        );
        let to = [AccessType::DepthAttachmentWrite];
        cmd_image_barrier(
            ctx,
            cmd,
            depth.raw(),
            depth.full_range(),
            &[AccessType::Nothing],
            &to,
            true,
        );
        let colour = [cleared_colour(color.view(), BACKGROUND)];
        let d = cleared_depth(depth.view());
        let extent = vk::Extent2D { width: W, height: H };
        // SAFETY: cmd is recording outside a scope; both targets are in their attachment layouts.
        unsafe { cmd_begin_full(ctx, cmd, extent, &colour, Some(&d)) };
        draw(cmd);
        // SAFETY: closes the scope begun above.
        unsafe { ctx.device().cmd_end_rendering(cmd) };
        Ok(())
    })
    .unwrap();
    color
        .download_layer(0, AccessType::ColorAttachmentReadWrite, 4)
        .unwrap()
}

fn uniform_buffer<T: bytemuck::Pod>(ctx: &Arc<Context>, name: &str, value: &T) -> Buffer {
    let mut b = Buffer::new(
        ctx,
        name,
        std::mem::size_of::<T>() as u64,
        vk::BufferUsageFlags::UNIFORM_BUFFER,
        MemoryLocation::CpuToGpu,
    )
    .unwrap();
    b.write_pod(std::slice::from_ref(value)).unwrap();
    b
}

fn device_buffer<T: bytemuck::Pod>(
    ctx: &Arc<Context>,
    name: &str,
    data: &[T],
    usage: vk::BufferUsageFlags,
) -> Buffer {
    let mut b = Buffer::new(
        ctx,
        name,
        std::mem::size_of_val(data) as u64,
        usage,
        MemoryLocation::CpuToGpu,
    )
    .unwrap();
    b.write_pod(data).unwrap();
    b
}

fn pixel(pixels: &[u8], x: u32, y: u32) -> [u8; 3] {
    let i = ((y * W + x) * 4) as usize;
    [pixels[i], pixels[i + 1], pixels[i + 2]]
}

fn background_srgb() -> [u8; 3] {
    BACKGROUND[..3]
        .iter()
        .map(|&c| (srgb(c.into()) * 255.0).round() as u8)
        .collect::<Vec<_>>()
        .try_into()
        .unwrap()
}

/// The colour map of the quad: 4 x 4 texels in four 2 x 2 quadrants (top-left red, top-right
/// green, bottom-left blue, bottom-right grey), so bilinear filtering inside a quadrant's middle
/// returns the quadrant's own colour and a flipped or mirrored mapping shows.
const QUADRANTS: [[u8; 4]; 4] = [
    [200, 40, 30, 255],
    [40, 180, 60, 255],
    [30, 60, 200, 255],
    [128, 128, 128, 255],
];

#[test]
fn a_textured_skin_quad_shades_as_the_f64_surface_model_through_the_film_curve() {
    let ctx = gpu();
    let cam = camera();
    let light = lighting();
    let frame = FrameUniforms::new(&cam, W, H, Mat4::IDENTITY, &light);
    let frame_ubo = uniform_buffer(&ctx, "frame", &frame);
    let maps = OpacityMaps::new(&ctx, 16).unwrap();
    let rgba8: Vec<u8> = (0..16)
        .flat_map(|i| QUADRANTS[(i / 8) * 2 + (i % 4) / 2])
        .collect();
    let colour_map = SurfaceImage {
        name: "quadrants".into(),
        width: 4,
        height: 4,
        rgba8,
        encoding: TextureEncoding::Srgb,
    };
    let colour = SurfaceTexture::upload(&ctx, &colour_map).unwrap();
    let mask = SurfaceTexture::upload(
        &ctx,
        &SurfaceImage::solid("mask", [153, 0, 0, 255], TextureEncoding::Linear),
    )
    .unwrap();
    let lut = SkinLut::new(&ctx).unwrap();
    let texture_sampler = vk_core::texture::trilinear_repeat(&ctx, "test texture sampler").unwrap();
    let table_sampler = vk_core::pipeline::Sampler::linear_clamp(&ctx, "test table sampler").unwrap();
    // A square of skin facing the camera, half the view across, flat (no curvature); image rows
    // top-down: the top-left corner (-x, +y) has uv (0, 0).
    let n = [0.0, 0.0, 1.0];
    let corner = |x: f32, y: f32| SurfaceVertex {
        position: [x, y, 0.0],
        normal: n,
        uv: [(x + 0.15) / 0.3, (0.1 - y) / 0.2],
        curvature_per_m: 0.0,
    };
    let verts = [
        corner(-0.15, -0.1),
        corner(0.15, -0.1),
        corner(0.15, 0.1),
        corner(-0.15, 0.1),
    ];
    let vb = device_buffer(&ctx, "quad", &verts, vk::BufferUsageFlags::VERTEX_BUFFER);
    let ib = device_buffer(
        &ctx,
        "quad indices",
        &[0u32, 1, 2, 0, 2, 3],
        vk::BufferUsageFlags::INDEX_BUFFER,
    );
    let tint = [0.9f32, 1.0, 0.8];
    let strength = 2.0f32;
    let mut pass = SurfacePass::new(&ctx, COLOR, DEPTH);
    let draw = SurfaceDraw {
        frame_ubo: frame_ubo.raw(),
        osm: &maps,
        vertex_buffer: vb.raw(),
        index_buffer: ib.raw(),
        indices: (0, 6),
        model: SurfaceModel::Skin,
        textures: [
            (colour.view(), texture_sampler.raw()),
            (mask.view(), texture_sampler.raw()),
            (lut.view(), table_sampler.raw()),
            // Shadows are off: the shadow map's slot holds any sampled image.
            (mask.view(), table_sampler.raw()),
        ],
        push: SurfacePush::new(tint, strength, &SurfaceShadowFrame::new(Vec3::ZERO, 0.3, Vec3::Y)),
    };
    let pixels = draw_once(&ctx, |cmd| pass.record(cmd, false, &draw).unwrap());

    let l = light.toward_light.as_dvec3();
    let (mut covered, mut worst) = (0, 0.0f64);
    for y in 0..H {
        for x in 0..W {
            let p = on_plane(&cam, x, y);
            let outside = p.x.abs() > 0.15 + 0.004 || p.y.abs() > 0.1 + 0.004;
            let got = pixel(&pixels, x, y);
            if outside {
                assert_eq!(got, background_srgb(), "pixel ({x}, {y}) off the quad");
                continue;
            }
            // Only the middle of each quadrant, where filtering sees one colour.
            let (u, v) = ((p.x + 0.15) / 0.3, (0.1 - p.y) / 0.2);
            let middle = |t: f64| (0.15..0.35).contains(&t) || (0.65..0.85).contains(&t);
            if !(middle(u) && middle(v)) {
                continue;
            }
            let texel = QUADRANTS[usize::from(v > 0.5) * 2 + usize::from(u > 0.5)];
            let s = SurfaceInputs {
                n: DVec3::Z,
                l,
                v: (cam.eye_m.as_dvec3() - p).normalize(),
                albedo: std::array::from_fn(|c| linear(texel[c]) * f64::from(tint[c])),
                specular: 0.6 * f64::from(strength),
                curvature_per_m: 0.0,
                light_transmittance: 1.0,
                environment_visibility: 1.0,
            };
            let rad = radiance(
                SurfaceModel::Skin,
                &s,
                light.light_radiance.as_dvec3().to_array(),
                light.ambient.as_dvec3().to_array(),
            );
            let want = film(DVec3::from_array(rad), light.exposure.into());
            for c in 0..3 {
                worst = worst.max((f64::from(got[c]) - 255.0 * srgb(want[c])).abs());
            }
            covered += 1;
        }
    }
    println!("skin quad: {covered} quadrant-middle pixels, worst |GPU - reference| {worst:.2} / 255");
    // The quad is 0.3 x 0.2 m at 1 m with 61 pixels over 2 tan(20 deg) = 0.73 m: ~420 pixels,
    // of which the quadrants' middles are (0.4)^2.
    assert!(covered > 50, "{covered}");
    // 8-bit rounding (0.5), the texture's 8-bit mask (0.6 = 153 / 255) and f32 shading.
    assert!(worst <= 1.0, "worst {worst}");
    drop(pass);
    drop(ctx);
}

fn linear(level: u8) -> f64 {
    hair_render::fragment_list::linear(level)
}

#[test]
fn a_hair_line_shades_as_the_f64_marschner_reference_with_its_coverage() {
    check_hair_line(StrandLod::full(1), 0);
}

/// The same line as render hair 7 of 100 at a level of detail that keeps 6.5 of them: in the
/// fade band (weight 1 - 0.5 / 2.6), its coverage scaled by 100 over the weights' sum and
/// clamped to a pixel (`StrandLod::weight` and `coverage_scale` mirrored).
#[test]
fn a_hair_line_at_a_level_of_detail_takes_its_weight_and_coverage_scale() {
    let lod = StrandLod::with_kept(100, 6.5, 0.4);
    assert!(lod.weight(7) > 0.0 && lod.weight(7) < 1.0);
    check_hair_line(lod, 7);
}

/// One straight hair (`hair_id` of `lod`) through the view against the f64 Marschner
/// reference, with its coverage as the level of detail scales and fades it.
fn check_hair_line(lod: StrandLod, hair_id: u32) {
    let ctx = gpu();
    let cam = camera();
    let light = lighting();
    let mut frame = FrameUniforms::new(&cam, W, H, Mat4::IDENTITY, &light);
    frame.lod = lod.uniform();
    let frame_ubo = uniform_buffer(&ctx, "frame", &frame);
    let params = MarschnerParams::default();
    let luts = MarschnerLuts::new(&ctx, 32, 32, LutVariant::Sine).unwrap();
    let gpu_params = params.to_gpu(32, 32, LutVariant::Sine).unwrap();
    let marschner_ubo = uniform_buffer(&ctx, "marschner", &gpu_params);
    // The tables are bound even in analytic shading: built so they are readable.
    let lut_pass = MarschnerLutPass::new(&ctx).unwrap();
    let mut luts = luts;
    ctx.submit_and_wait(|cmd| {
        lut_pass
            .record_in_graph_if_changed(
                &ctx,
                cmd,
                &mut vk_core::graph::FrameGraph::new(),
                &mut luts,
                &params,
            )
            .unwrap();
        Ok(())
    })
    .unwrap();
    let maps = OpacityMaps::new(&ctx, 16).unwrap();
    // One straight hair along +x through the middle of the view, s = 1 (no root darkening).
    let half = 0.12f32;
    let vertex = |x: f32| HairVertex {
        position: [x, 0.0, 0.0],
        s: 1.0,
        tangent: [1.0, 0.0, 0.0],
        hair_id,
    };
    let vb = device_buffer(
        &ctx,
        "hair",
        &[vertex(-half), vertex(half)],
        vk::BufferUsageFlags::VERTEX_BUFFER,
    );
    let ib = device_buffer(
        &ctx,
        "hair indices",
        &[0u32, 1],
        vk::BufferUsageFlags::INDEX_BUFFER,
    );
    let mut pass = HairPass::new(&ctx, COLOR, DEPTH);
    let variant = HairVariant {
        shadows: false,
        shading: ShadingMode::Analytic,
        lut_variant: LutVariant::Sine,
        lobes: ALL_LOBES,
        dual: false,
    };
    let draw = HairDraw {
        frame_ubo: frame_ubo.raw(),
        marschner_ubo: marschner_ubo.raw(),
        luts: &luts,
        osm: &maps,
        vertex_buffer: vb.raw(),
        index_buffer: ib.raw(),
        index_count: 2,
    };
    let pixels = draw_once(&ctx, |cmd| pass.record(cmd, variant, &draw).unwrap());

    let row = H / 2;
    let (l, t) = (light.toward_light.as_dvec3(), DVec3::X);
    let eye = cam.eye_m.as_dvec3();
    let bg = DVec3::new(BACKGROUND[0].into(), BACKGROUND[1].into(), BACKGROUND[2].into());
    let pixel_at_1m = f64::from(cam.pixel_size_m(1.0, H));
    let (mut covered, mut worst, mut min_coverage) = (0, 0.0f64, 1.0f64);
    for y in 0..H {
        for x in 0..W {
            let p = on_plane(&cam, x, y);
            let got = pixel(&pixels, x, y);
            let on_line = y == row && p.x.abs() < f64::from(half) - 0.004;
            if y != row || p.x.abs() > f64::from(half) + 0.004 {
                assert_eq!(got, background_srgb(), "pixel ({x}, {y}) off the hair");
                continue;
            }
            if !on_line {
                continue;
            }
            let p = DVec3::new(p.x, 0.0, 0.0);
            let to_eye = eye - p;
            let dist = to_eye.length();
            let e = to_eye / dist;
            let (sin_ti, sin_tr) = (t.dot(l), t.dot(e));
            let denom = ((1.0 - sin_ti * sin_ti) * (1.0 - sin_tr * sin_tr)).sqrt();
            let cos_phi = ((l.dot(e) - sin_ti * sin_tr) / denom).clamp(-1.0, 1.0);
            let s = DVec3::from_array(scattering_from_dots(&params, sin_ti, sin_tr, cos_phi));
            let cos_ti = (1.0 - sin_ti * sin_ti).sqrt();
            let colour = light.hair_ambient.as_dvec3();
            let multiple = colour * (f64::from(light.multiple_scattering) / std::f64::consts::PI * cos_ti);
            let radiance =
                (s * cos_ti + multiple) * light.light_radiance.as_dvec3() + colour * light.ambient.as_dvec3();
            let coverage = (f64::from(light.strand_width_m) / (pixel_at_1m * dist))
                .clamp(f64::from(light.min_coverage), 1.0);
            min_coverage = min_coverage.min(coverage);
            let coverage =
                (coverage * f64::from(lod.coverage_scale())).min(1.0) * f64::from(lod.weight(hair_id));
            let want = film(radiance, light.exposure.into()) * coverage + bg * (1.0 - coverage);
            for c in 0..3 {
                worst = worst.max((f64::from(got[c]) - 255.0 * srgb(want[c])).abs());
            }
            covered += 1;
        }
    }
    println!(
        "hair line: {covered} pixels, coverage down to {min_coverage:.3}, worst |GPU - reference| {worst:.2} / 255"
    );
    // 0.24 m at 1 m with 84 pixels per metre: ~20 pixels.
    assert!(covered > 17, "{covered}");
    assert!(
        min_coverage < 1.0 && min_coverage > f64::from(light.min_coverage),
        "the strand must be thinner than a pixel and above the minimum coverage here"
    );
    // 8-bit rounding (0.5) plus f32 shading and blending.
    assert!(worst <= 1.0, "worst {worst}");
    drop(pass);
    drop(ctx);
}
