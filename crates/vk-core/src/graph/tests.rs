//! Tests of `graph`.

use super::*;
use vk::Handle as _;

fn fake_buffer(n: u64) -> vk::Buffer {
    vk::Buffer::from_raw(n)
}

#[test]
fn a_new_kind_of_reader_after_a_transition_is_ordered_after_it() {
    let mut g = FrameGraph::new();
    let range = vk::ImageSubresourceRange::default()
        .aspect_mask(vk::ImageAspectFlags::COLOR)
        .level_count(1)
        .layer_count(1);
    let map = g.image(
        "map",
        vk::Image::from_raw(9),
        range,
        AccessType::ColorAttachmentWrite,
    );
    // Transitioned for a compute reader...
    let (_, i, _) = g.derive(&[access(map, AccessType::ComputeShaderReadSampledImage)]);
    assert_eq!(i.len(), 1);
    // ...then read by a fragment shader in the same layout: ordered after the compute read.
    let (_, i, t) = g.derive(&[access(map, AccessType::FragmentShaderReadSampledImage)]);
    assert_eq!(i.len(), 1, "{t:?}");
    assert_eq!(i[0].src_stage_mask, vk::PipelineStageFlags2::COMPUTE_SHADER);
    assert_eq!(i[0].dst_stage_mask, vk::PipelineStageFlags2::FRAGMENT_SHADER);
    assert_eq!(i[0].old_layout, i[0].new_layout);
    // The same reader again needs nothing.
    let (_, i, _) = g.derive(&[access(map, AccessType::FragmentShaderReadSampledImage)]);
    assert!(i.is_empty());
}

#[test]
fn barriers_follow_declared_accesses() {
    let mut g = FrameGraph::new();
    let pos = g.buffer("positions", fake_buffer(1), AccessType::Nothing);
    let verts = g.buffer("vertices", fake_buffer(2), AccessType::Nothing);
    // sim writes positions: first use, nothing to wait for.
    let (b, _, _) = g.derive(&[access(pos, AccessType::ComputeShaderWrite)]);
    assert!(b.is_empty());
    // geometry reads positions, writes vertices.
    let (b, _, t) = g.derive(&[
        access(pos, AccessType::ComputeShaderReadOther),
        access(verts, AccessType::ComputeShaderWrite),
    ]);
    assert_eq!(b.len(), 1, "{t:?}");
    assert_eq!(b[0].src_access_mask, vk::AccessFlags2::SHADER_STORAGE_WRITE);
    // draw reads vertices as vertex buffer.
    let (b, _, _) = g.derive(&[access(verts, AccessType::VertexBuffer)]);
    assert_eq!(
        b[0].dst_stage_mask,
        vk::PipelineStageFlags2::VERTEX_ATTRIBUTE_INPUT
    );
    // a second kind of reader still waits for the write (not covered by the first barrier)...
    let (b, _, _) = g.derive(&[access(verts, AccessType::ComputeShaderReadOther)]);
    assert_eq!(b.len(), 1);
    assert_eq!(b[0].src_access_mask, vk::AccessFlags2::SHADER_STORAGE_WRITE);
    assert_eq!(b[0].dst_stage_mask, vk::PipelineStageFlags2::COMPUTE_SHADER);
    // ...a repeat of a read already made visible needs nothing...
    let (b, _, _) = g.derive(&[access(verts, AccessType::VertexBuffer)]);
    assert!(b.is_empty());
    // ...but the next frame's write waits for both readers.
    let (b, _, _) = g.derive(&[access(verts, AccessType::ComputeShaderWrite)]);
    assert_eq!(
        b[0].src_stage_mask,
        vk::PipelineStageFlags2::VERTEX_ATTRIBUTE_INPUT | vk::PipelineStageFlags2::COMPUTE_SHADER
    );
}

#[test]
fn state_persists_across_frames_and_skips() {
    let mut g = FrameGraph::new();
    let range = vk::ImageSubresourceRange::default()
        .aspect_mask(vk::ImageAspectFlags::COLOR)
        .level_count(1)
        .layer_count(1);
    let lut = g.image("lut", vk::Image::from_raw(3), range, AccessType::Nothing);
    let (_, i, _) = g.derive(&[overwrite(lut, AccessType::ComputeShaderWrite)]);
    assert_eq!(i[0].new_layout, vk::ImageLayout::GENERAL);
    let (_, i, _) = g.derive(&[access(lut, AccessType::FragmentShaderReadSampledImage)]);
    assert_eq!(i[0].old_layout, vk::ImageLayout::GENERAL);
    g.begin_frame();
    g.skip("lut build", "parameters unchanged");
    // Next frame: the table is still in the sampled layout; reading it again needs nothing.
    let (_, i, _) = g.derive(&[access(lut, AccessType::FragmentShaderReadSampledImage)]);
    assert!(i.is_empty());
    assert!(g.describe().contains("skipped: parameters unchanged"));
    assert_eq!(g.skipped(), vec![("lut build", "parameters unchanged")]);
    assert!(g.ran().is_empty());
}

#[test]
fn objects_are_tracked_from_their_first_use_and_forgotten_once_dropped() {
    let mut g = FrameGraph::new();
    let token = GraphToken::new(AccessType::General);
    let handle = Handle::Buffer(fake_buffer(11));
    let scratch = |t: &GraphToken| Target::Object(Tracked::of(t, "scratch", handle));
    // The first use waits for whatever the creator left (General), then the graph knows it.
    let (b, _, t) = g.derive(&[access(scratch(&token), AccessType::ComputeShaderWrite)]);
    assert_eq!(b.len(), 1, "{t:?}");
    assert_eq!(b[0].src_stage_mask, vk::PipelineStageFlags2::ALL_COMMANDS);
    let (b, _, _) = g.derive(&[access(scratch(&token), AccessType::ComputeShaderReadOther)]);
    assert_eq!(b[0].src_access_mask, vk::AccessFlags2::SHADER_STORAGE_WRITE);
    assert_eq!(g.tracked.len(), 1, "one object, one resource");
    assert_eq!(
        g.last_access(scratch(&token)),
        vec![AccessType::ComputeShaderReadOther]
    );
    // A replacement (same handle value, new object) starts from its own initial access.
    let replacement = GraphToken::new(AccessType::Nothing);
    let (b, _, _) = g.derive(&[access(scratch(&replacement), AccessType::ComputeShaderReadOther)]);
    assert!(b.is_empty(), "nothing to wait for on a new buffer");
    drop(token);
    g.begin_frame();
    assert_eq!(g.tracked.len(), 1, "the dropped object is forgotten");
}

#[test]
fn versions_count_the_passes_that_wrote() {
    let mut g = FrameGraph::new();
    let buf = g.buffer("vertices", fake_buffer(6), AccessType::Nothing);
    assert_eq!(g.version(buf), 0);
    g.derive(&[overwrite(buf, AccessType::ComputeShaderWrite)]);
    g.derive(&[access(buf, AccessType::VertexBuffer)]);
    assert_eq!(g.version(buf), 1, "a read leaves the version");
    // Two writes in one pass are one version.
    g.derive(&[
        access(buf, AccessType::ComputeShaderWrite),
        access(buf, AccessType::ComputeShaderReadOther),
    ]);
    assert_eq!(g.version(buf), 2);
    let token = GraphToken::new(AccessType::General);
    let t = Target::Object(Tracked::of(&token, "unseen", Handle::Buffer(fake_buffer(8))));
    assert_eq!(g.version(t), 0, "an object no pass has used");
}

#[test]
fn last_access_is_what_the_last_pass_left() {
    let mut g = FrameGraph::new();
    let range = vk::ImageSubresourceRange::default()
        .aspect_mask(vk::ImageAspectFlags::COLOR)
        .level_count(1)
        .layer_count(1);
    let colour = g.image("colour", vk::Image::from_raw(4), range, AccessType::Nothing);
    assert_eq!(g.last_access(colour), vec![AccessType::Nothing]);
    g.derive(&[overwrite(colour, AccessType::ColorAttachmentReadWrite)]);
    g.derive(&[access(colour, AccessType::TransferWrite)]);
    assert_eq!(g.last_access(colour), vec![AccessType::TransferWrite]);
    let buf = g.buffer("vertices", fake_buffer(5), AccessType::Nothing);
    g.derive(&[access(buf, AccessType::ComputeShaderWrite)]);
    assert_eq!(g.last_access(buf), vec![AccessType::ComputeShaderWrite]);
    g.derive(&[access(buf, AccessType::VertexBuffer)]);
    g.derive(&[access(buf, AccessType::TransferRead)]);
    assert_eq!(
        g.last_access(buf),
        vec![AccessType::VertexBuffer, AccessType::TransferRead]
    );
}

#[test]
fn rebinding_a_buffer_restarts_its_history() {
    let mut g = FrameGraph::new();
    let pos = g.buffer("positions", fake_buffer(1), AccessType::Nothing);
    let (b, _, _) = g.derive(&[access(pos, AccessType::ComputeShaderWrite)]);
    assert!(b.is_empty());
    // The replacement was last written by a transfer: the next read waits for that, on the
    // new handle.
    g.rebind_buffer(pos, fake_buffer(7), AccessType::TransferWrite);
    let (b, _, t) = g.derive(&[access(pos, AccessType::ComputeShaderReadOther)]);
    assert_eq!(b.len(), 1, "{t:?}");
    assert_eq!(b[0].buffer, fake_buffer(7));
    assert_eq!(b[0].src_access_mask, vk::AccessFlags2::TRANSFER_WRITE);
    assert!(t[0].starts_with("positions:"), "{t:?}");
}

#[test]
fn log_keeps_reasons_for_ran_and_skipped_passes() {
    let mut g = FrameGraph::new();
    g.begin_frame();
    g.skip("sim", "hair at rest");
    g.log.push(PassLog {
        name: "main".into(),
        status: PassStatus::Ran,
        uses: Vec::new(),
        barriers: Vec::new(),
        why: None,
    });
    g.explain("camera moved");
    let text = g.describe();
    assert!(text.contains(" 0. sim (skipped: hair at rest)"), "{text}");
    assert!(text.contains(" 1. main (ran: camera moved)"), "{text}");
    assert_eq!(g.entry("main").unwrap().why.as_deref(), Some("camera moved"));
    assert!(g.entry("tessellate").is_none());
}
