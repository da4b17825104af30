//! A small frame graph: each pass declares the resources it touches with named access types,
//! and the barriers (and image layout transitions) are derived here, in one place. Resources
//! are registered once and remember their last access across frames, so persistent buffers
//! (simulation state, lookup tables, opacity maps) are synchronised correctly even when the
//! passes that wrote them were skipped this frame. Every pass gets its debug label and
//! timestamp scope from the graph, and the graph keeps a log (passes, accesses, barriers,
//! skipped passes and why) for `nalu profile --print-graph`.

use crate::access::{buffer_barrier, image_barrier, is_write, AccessType};
use crate::memory::{Buffer, GraphToken, Image};
use crate::profiler::GpuProfiler;
use crate::Context;
use ash::vk;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::sync::Weak;

/// A registered resource.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ResourceId(usize);

#[derive(Debug, Clone, Copy)]
enum Handle {
    Buffer(vk::Buffer),
    Image(vk::Image, vk::ImageSubresourceRange),
}

#[derive(Debug, Clone)]
struct Resource {
    name: String,
    handle: Handle,
    /// For an object tracked by its token: dead once the object is dropped.
    alive: Option<Weak<()>>,
    /// Passes that have written it so far.
    version: u64,
    /// Images: the accesses since the last layout change.
    last: Vec<AccessType>,
    /// Buffers: the last write (empty before any).
    last_write: Vec<AccessType>,
    /// Buffers: reads made visible since the last write.
    reads: Vec<AccessType>,
}

impl Resource {
    fn new(name: &str, handle: Handle, last: AccessType) -> Self {
        let (last_write, reads) = if is_write(last) {
            (vec![last], Vec::new())
        } else if last == AccessType::Nothing {
            (Vec::new(), Vec::new())
        } else {
            (Vec::new(), vec![last])
        };
        Self {
            name: name.into(),
            handle,
            alive: None,
            version: 0,
            last: vec![last],
            last_write,
            reads,
        }
    }
}

/// What a use names: a resource registered by id (an external image, a test's handle), or a
/// vk-core [`Buffer`] or [`Image`] itself, which the graph tracks from its first use on (by the
/// object's [`GraphToken`], so a reallocated resource is a new one and a dropped one is
/// forgotten) without being registered.
#[derive(Debug, Clone)]
pub enum Target {
    /// A registered resource.
    Id(ResourceId),
    /// An object the graph tracks by its token.
    Object(Tracked),
}

/// An object as a use names it (see [`Target::Object`]).
#[derive(Debug, Clone)]
pub struct Tracked {
    serial: u64,
    alive: Weak<()>,
    name: String,
    handle: Handle,
    initial: AccessType,
}

impl From<ResourceId> for Target {
    fn from(id: ResourceId) -> Self {
        Target::Id(id)
    }
}

impl From<&Buffer> for Target {
    fn from(b: &Buffer) -> Self {
        Target::Object(Tracked::of(b.graph_token(), b.name(), Handle::Buffer(b.raw())))
    }
}

impl From<&Image> for Target {
    fn from(i: &Image) -> Self {
        let handle = Handle::Image(i.raw(), i.full_range());
        Target::Object(Tracked::of(i.graph_token(), i.name(), handle))
    }
}

/// What identifies a [`Target`]'s resource across frames (an object's serial, a registered
/// resource's id), for a pass that remembers what it read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TargetKey {
    /// A registered resource.
    Id(ResourceId),
    /// A tracked object's serial.
    Object(u64),
}

impl Target {
    /// An object's debug name (`None` for a registered id).
    pub fn name(&self) -> Option<&str> {
        match self {
            Target::Id(_) => None,
            Target::Object(t) => Some(&t.name),
        }
    }

    /// The resource's identity.
    pub fn key(&self) -> TargetKey {
        match self {
            Target::Id(id) => TargetKey::Id(*id),
            Target::Object(t) => TargetKey::Object(t.serial),
        }
    }
}

impl Tracked {
    fn of(token: &GraphToken, name: &str, handle: Handle) -> Self {
        Self {
            serial: token.serial(),
            alive: token.watch(),
            name: name.into(),
            handle,
            initial: token.initial_access(),
        }
    }
}

/// How a pass uses a resource.
#[derive(Debug, Clone)]
pub struct Use {
    /// The resource.
    pub target: Target,
    /// The access.
    pub access: AccessType,
    /// For images: the old contents are not needed (transition from UNDEFINED).
    pub discard: bool,
}

/// A read (or a write that keeps the old contents) of `target` as `access`.
pub fn access(target: impl Into<Target>, access: AccessType) -> Use {
    Use {
        target: target.into(),
        access,
        discard: false,
    }
}

/// A write of `target` as `access` that overwrites everything (images skip the old contents).
pub fn overwrite(target: impl Into<Target>, access: AccessType) -> Use {
    Use {
        target: target.into(),
        access,
        discard: true,
    }
}

/// A pass being recorded ([`FrameGraph::pass`]): its command buffer, and the barriers between
/// its own steps (the dispatches of a simulation's substeps, a build's two halves), derived from
/// what each step declares exactly as those before the pass are.
pub struct PassScope<'a> {
    graph: &'a mut FrameGraph,
    ctx: &'a Context,
    cmd: vk::CommandBuffer,
    /// The pass's name and what it declared: [`Self::buffer`] and [`Self::image`] hand out
    /// only those.
    name: &'a str,
    declared: Vec<TargetKey>,
}

impl PassScope<'_> {
    /// [`FrameGraph::version`] as of this pass (its own writes counted).
    pub fn version(&self, target: impl Into<Target>) -> u64 {
        self.graph.version(target)
    }

    /// The command buffer the pass records into.
    pub fn cmd(&self) -> vk::CommandBuffer {
        self.cmd
    }

    /// The context the pass records with.
    pub fn ctx(&self) -> &Context {
        self.ctx
    }

    /// `buffer`'s handle, to bind: a pass binds only what it declared (checked in debug builds).
    pub fn buffer(&self, buffer: &Buffer) -> vk::Buffer {
        self.check_declared(buffer.into(), buffer.name());
        buffer.raw()
    }

    /// `image`'s handle, to bind or copy: as [`Self::buffer`].
    pub fn image(&self, image: &Image) -> vk::Image {
        self.check_declared(image.into(), image.name());
        image.raw()
    }

    fn check_declared(&self, target: Target, name: &str) {
        debug_assert!(
            self.declared.contains(&target.key()),
            "pass {} binds {name} without declaring it",
            self.name
        );
    }

    /// Before the pass's next step: records the barriers `uses` need after everything recorded
    /// so far, and logs them with the pass (marked "within").
    pub fn sync(&mut self, uses: &[Use]) {
        let (buffers, images, text) = self.graph.derive(uses);
        crate::access::cmd_barriers(self.ctx, self.cmd, &buffers, &images);
        self.declared.extend(uses.iter().map(|u| u.target.key()));
        if let Some(entry) = self.graph.log.last_mut() {
            entry
                .barriers
                .extend(text.into_iter().map(|t| format!("within: {t}")));
        }
    }
}

/// What happened to a pass this frame.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PassStatus {
    /// It was recorded.
    Ran,
    /// It was not recorded, and why.
    Skipped(String),
}

/// The log entry of one pass.
#[derive(Debug, Clone)]
pub struct PassLog {
    /// Pass name (also its label and timestamp scope).
    pub name: String,
    /// Ran or skipped.
    pub status: PassStatus,
    /// `resource: access` for each use.
    pub uses: Vec<String>,
    /// The barriers recorded before the pass, readable.
    pub barriers: Vec<String>,
    /// Why a pass that ran was needed this frame (set by [`FrameGraph::explain`]); skipped
    /// passes carry their reason in [`PassStatus::Skipped`].
    pub why: Option<String>,
}

/// The graph. Keep one for the lifetime of the resources; call [`FrameGraph::begin_frame`]
/// each frame.
#[derive(Debug, Default)]
pub struct FrameGraph {
    resources: Vec<Resource>,
    /// The tracked objects' resources, by serial.
    tracked: HashMap<u64, ResourceId>,
    log: Vec<PassLog>,
}

impl FrameGraph {
    /// An empty graph.
    pub fn new() -> Self {
        Self::default()
    }

    /// Registers a buffer whose last access so far was `last` (`Nothing` for a new one).
    pub fn buffer(&mut self, name: &str, buffer: vk::Buffer, last: AccessType) -> ResourceId {
        self.resources
            .push(Resource::new(name, Handle::Buffer(buffer), last));
        ResourceId(self.resources.len() - 1)
    }

    /// Registers an image (whole subresource range) whose last access was `last`.
    pub fn image(
        &mut self,
        name: &str,
        image: vk::Image,
        range: vk::ImageSubresourceRange,
        last: AccessType,
    ) -> ResourceId {
        self.resources
            .push(Resource::new(name, Handle::Image(image, range), last));
        ResourceId(self.resources.len() - 1)
    }

    /// The accesses `id` was last left in by a pass (for an image, those since its last layout
    /// change; for a buffer, the reads since its last write, else that write): what a caller
    /// that touches it after the frame (a read-back, a copy) orders against.
    /// An object no pass has used yet is in its initial access.
    pub fn last_access(&self, target: impl Into<Target>) -> Vec<AccessType> {
        let target = target.into();
        let Some(id) = self.known(&target) else {
            return match target {
                Target::Object(t) => vec![t.initial],
                Target::Id(_) => unreachable!("ids are known"),
            };
        };
        let r = &self.resources[id.0];
        match r.handle {
            Handle::Image(..) => r.last.clone(),
            Handle::Buffer(_) if r.reads.is_empty() => r.last_write.clone(),
            Handle::Buffer(_) => r.reads.clone(),
        }
    }

    /// Starts a frame: clears the pass log (resources keep their last access) and forgets the
    /// tracked objects dropped since the last frame.
    pub fn begin_frame(&mut self) {
        self.log.clear();
        let resources = &self.resources;
        self.tracked.retain(|_, id| {
            resources[id.0]
                .alive
                .as_ref()
                .is_some_and(|w| w.strong_count() > 0)
        });
    }

    /// The resource `target` names, registered on an object's first use.
    fn resolve(&mut self, target: &Target) -> ResourceId {
        match target {
            Target::Id(id) => *id,
            Target::Object(t) => {
                if let Some(id) = self.tracked.get(&t.serial) {
                    return *id;
                }
                let mut r = Resource::new(&t.name, t.handle, t.initial);
                r.alive = Some(t.alive.clone());
                self.resources.push(r);
                let id = ResourceId(self.resources.len() - 1);
                self.tracked.insert(t.serial, id);
                id
            }
        }
    }

    /// How many passes have written `target` so far (0 for one no pass has used): a pass
    /// that reads it compares this with what it last saw, in place of counters of its own.
    pub fn version(&self, target: impl Into<Target>) -> u64 {
        self.known(&target.into())
            .map_or(0, |id| self.resources[id.0].version)
    }

    /// The resource `target` names, if the graph knows it yet.
    fn known(&self, target: &Target) -> Option<ResourceId> {
        match target {
            Target::Id(id) => Some(*id),
            Target::Object(t) => self.tracked.get(&t.serial).copied(),
        }
    }

    /// Points a registered buffer at a new handle (the old one was replaced, e.g. a pass rebuilt
    /// its state buffers), whose last access so far was `last`. Keeps the id and the name.
    pub fn rebind_buffer(&mut self, id: ResourceId, buffer: vk::Buffer, last: AccessType) {
        let r = &mut self.resources[id.0];
        *r = Resource::new(&r.name.clone(), Handle::Buffer(buffer), last);
    }

    /// Points a registered image at a new handle and range (the old image was replaced, e.g.
    /// tables of another size), whose last access so far was `last`. Keeps the id and the name.
    pub fn rebind_image(
        &mut self,
        id: ResourceId,
        image: vk::Image,
        range: vk::ImageSubresourceRange,
        last: AccessType,
    ) {
        let r = &mut self.resources[id.0];
        *r = Resource::new(&r.name.clone(), Handle::Image(image, range), last);
    }

    /// The barriers `uses` need, as Vulkan structs, and updates each resource's state.
    fn derive(
        &mut self,
        uses: &[Use],
    ) -> (
        Vec<vk::BufferMemoryBarrier2<'static>>,
        Vec<vk::ImageMemoryBarrier2<'static>>,
        Vec<String>,
    ) {
        let mut buffers = Vec::new();
        let mut images = Vec::new();
        let mut text = Vec::new();
        // Group uses of the same resource (a pass may read a buffer in two stages).
        let ids: Vec<ResourceId> = uses.iter().map(|u| self.resolve(&u.target)).collect();
        let mut seen: Vec<ResourceId> = Vec::new();
        for &id in &ids {
            if seen.contains(&id) {
                continue;
            }
            seen.push(id);
            let of_id = || uses.iter().zip(&ids).filter(|(_, x)| **x == id).map(|(u, _)| u);
            let next: Vec<AccessType> = of_id().map(|x| x.access).collect();
            let discard = of_id().any(|x| x.discard);
            let r = &mut self.resources[id.0];
            if next.iter().any(|&a| is_write(a)) {
                r.version += 1;
            }
            let prev = r.last.clone();
            match r.handle {
                Handle::Buffer(b) => {
                    // Buffers keep the last write and the reads made visible since then, so a
                    // new kind of read still waits for the write, and a write waits for all.
                    let writes_next = next.iter().any(|&a| is_write(a));
                    let (from, to): (Vec<AccessType>, Vec<AccessType>) = if writes_next {
                        let mut from = r.last_write.clone();
                        from.extend(r.reads.iter().copied());
                        (from, next.clone())
                    } else {
                        let new_reads: Vec<AccessType> =
                            next.iter().copied().filter(|a| !r.reads.contains(a)).collect();
                        (
                            if new_reads.is_empty() {
                                Vec::new()
                            } else {
                                r.last_write.clone()
                            },
                            new_reads,
                        )
                    };
                    if !from.is_empty() && !to.is_empty() {
                        if let Some(bar) = buffer_barrier(b, &from, &to) {
                            text.push(format!("{}: {:?} -> {:?}", r.name, from, to));
                            buffers.push(bar);
                        }
                    }
                    if writes_next {
                        r.last_write = next.iter().copied().filter(|&a| is_write(a)).collect();
                        r.reads.clear();
                    } else {
                        for a in next {
                            if !r.reads.contains(&a) {
                                r.reads.push(a);
                            }
                        }
                    }
                    continue;
                }
                Handle::Image(i, range) => {
                    if let Some(bar) = image_barrier(i, range, &prev, &next, discard) {
                        text.push(format!(
                            "{}: {:?} -> {:?} ({:?} -> {:?})",
                            r.name, prev, next, bar.old_layout, bar.new_layout
                        ));
                        images.push(bar);
                    } else if let Some(bar) = new_reader_barrier(i, range, &prev, &next) {
                        // Read after read in the same layout, by a stage the last barrier did
                        // not reach: the layout transition (or write) before the earlier reads
                        // must be ordered before this stage too, through them.
                        text.push(format!("{}: {:?} -> {:?} (new reader)", r.name, prev, next));
                        images.push(bar);
                    }
                }
            }
            r.last = next;
        }
        (buffers, images, text)
    }

    /// Records a pass: derives and records the barriers for `uses`, then runs `record` inside
    /// a debug label and (when given) a timestamp scope named `name`. A pass of several steps
    /// orders each step after the ones before through its [`PassScope::sync`].
    pub fn pass(
        &mut self,
        ctx: &Context,
        cmd: vk::CommandBuffer,
        profiler: Option<&mut GpuProfiler>,
        name: &str,
        uses: &[Use],
        record: impl FnOnce(&mut PassScope<'_>),
    ) {
        let (buffers, images, barriers) = self.derive(uses);
        crate::access::cmd_barriers(ctx, cmd, &buffers, &images);
        let uses_text = uses
            .iter()
            .map(|u| {
                let id = self.known(&u.target).expect("derive registered every use");
                format!("{}: {:?}", self.resources[id.0].name, u.access)
            })
            .collect();
        self.log.push(PassLog {
            name: name.into(),
            status: PassStatus::Ran,
            uses: uses_text,
            barriers,
            why: None,
        });
        let mut scope = PassScope {
            graph: self,
            ctx,
            cmd,
            name,
            declared: uses.iter().map(|u| u.target.key()).collect(),
        };
        match profiler {
            Some(p) => p.scope(cmd, name, || record(&mut scope)),
            None => {
                ctx.cmd_begin_label(cmd, name);
                record(&mut scope);
                ctx.cmd_end_label(cmd);
            }
        }
    }

    /// Notes that a pass was skipped this frame, and why.
    pub fn skip(&mut self, name: &str, reason: &str) {
        self.log.push(PassLog {
            name: name.into(),
            status: PassStatus::Skipped(reason.into()),
            uses: Vec::new(),
            barriers: Vec::new(),
            why: None,
        });
    }

    /// Notes why the pass logged last (normally the one just recorded) had to run this frame.
    pub fn explain(&mut self, why: &str) {
        if let Some(p) = self.log.last_mut() {
            p.why = Some(why.into());
        }
    }

    /// This frame's log entry of the pass `name`, if it was recorded or skipped.
    pub fn entry(&self, name: &str) -> Option<&PassLog> {
        self.log.iter().find(|p| p.name == name)
    }

    /// Names of the passes skipped this frame, with the reasons.
    pub fn skipped(&self) -> Vec<(&str, &str)> {
        self.log
            .iter()
            .filter_map(|p| match &p.status {
                PassStatus::Skipped(why) => Some((p.name.as_str(), why.as_str())),
                PassStatus::Ran => None,
            })
            .collect()
    }

    /// This frame's log.
    pub fn log(&self) -> &[PassLog] {
        &self.log
    }

    /// Names of the passes that ran this frame.
    pub fn ran(&self) -> Vec<&str> {
        self.log
            .iter()
            .filter(|p| p.status == PassStatus::Ran)
            .map(|p| p.name.as_str())
            .collect()
    }

    /// The log as text: passes in order, their uses, barriers, and skips with reasons.
    pub fn describe(&self) -> String {
        let mut s = String::new();
        for (i, p) in self.log.iter().enumerate() {
            match &p.status {
                PassStatus::Ran => {
                    match &p.why {
                        Some(why) => {
                            let _ = writeln!(s, "{i:2}. {} (ran: {why})", p.name);
                        }
                        None => {
                            let _ = writeln!(s, "{i:2}. {} (ran)", p.name);
                        }
                    }
                    for b in &p.barriers {
                        let _ = writeln!(s, "      barrier  {b}");
                    }
                    for u in &p.uses {
                        let _ = writeln!(s, "      uses     {u}");
                    }
                }
                PassStatus::Skipped(why) => {
                    let _ = writeln!(s, "{i:2}. {} (skipped: {why})", p.name);
                }
            }
        }
        s
    }
}

/// For `prev` -> `next`, both only reads in one layout (the caller checked: no transition, no
/// write): an execution dependency from `prev`'s
/// stages to the stages of the reads in `next` that `prev` lacks (with their access made
/// visible), so those readers are ordered after whatever preceded `prev`; `None` when every
/// reader in `next` was in `prev`.
fn new_reader_barrier(
    image: vk::Image,
    range: vk::ImageSubresourceRange,
    prev: &[AccessType],
    next: &[AccessType],
) -> Option<vk::ImageMemoryBarrier2<'static>> {
    let new: Vec<AccessType> = next.iter().copied().filter(|a| !prev.contains(a)).collect();
    if new.is_empty() || prev.iter().all(|&a| a == AccessType::Nothing) {
        return None;
    }
    let (p, n) = (
        prev.iter()
            .map(|&a| crate::access::access_info(a))
            .collect::<Vec<_>>(),
        new.iter()
            .map(|&a| crate::access::access_info(a))
            .collect::<Vec<_>>(),
    );
    let src_stage = p.iter().fold(vk::PipelineStageFlags2::NONE, |s, i| s | i.stage);
    let dst_stage = n.iter().fold(vk::PipelineStageFlags2::NONE, |s, i| s | i.stage);
    let dst_access = n.iter().fold(vk::AccessFlags2::NONE, |s, i| s | i.access);
    let layout = n.first()?.layout;
    Some(
        vk::ImageMemoryBarrier2::default()
            .src_stage_mask(src_stage)
            .dst_stage_mask(dst_stage)
            .dst_access_mask(dst_access)
            .old_layout(layout)
            .new_layout(layout)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .image(image)
            .subresource_range(range),
    )
}

#[cfg(test)]
mod tests;
