//! hair-engine: the nalu-rs frame as a library. A [`Renderer`] owns one view of a hair scene:
//! the guide simulation (hair-sim), tessellation and interpolation into render hairs
//! (hair-geom), the Marschner tables, the opacity shadow maps and the main pass (hair-render),
//! planned on the CPU each frame so that a pass runs only when its inputs changed, and recorded
//! through one frame graph (vk-core) that places every barrier from the accesses each pass
//! declares. A [`Scene`] (TOML, every key checked before any device work) describes what is
//! drawn.
//!
//! The `nalu` binary (tools/nalu) is a thin shell over this crate: its CLI, viewer, export and
//! bench presentation. The measuring tools over the public API (the image metric, the tracer's
//! copy of a scene, the settled hair read back, the lighting benchmark) live in `nalu-lab`
//! (tools/lab), the viewer's camera and light controls in the binary.

#[cfg(feature = "bench")]
pub mod bench;
mod error;
pub mod renderer;
pub mod scene;
pub mod scene_keys;

pub use error::{EngineError, EngineResult};
pub use renderer::{DebugOptions, FrameTargets, PassReport, RecordedFrame, Renderer, SettleOutcome};
pub use scene::Scene;
