//! The renderer's debug switches in one struct ([`DebugOptions`]): every pass every frame (the
//! reference the frame skipping is checked against), and the debug views drawn over the frame
//! (passes whose [`super::passes::FramePass::debug_view`] is true).

use super::*;

/// What the renderer does besides drawing the scene with only the work it needs.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct DebugOptions {
    /// Run every pass every frame, without culling (`false`, the default: only what the scene
    /// needs). The forced frame is the reference the skipping is checked against.
    pub force_all: bool,
    /// The debug views drawn over the frame, by name ([`Renderer::debug_views`] lists them).
    pub views: Vec<String>,
}

impl Renderer {
    /// The debug switches in force.
    pub fn debug_options(&self) -> &DebugOptions {
        &self.frame.debug
    }

    /// Replaces the debug switches from the next frame (which redraws when the views change);
    /// a view that is not one of [`Self::debug_views`] is refused and nothing changes.
    pub fn set_debug_options(&mut self, options: DebugOptions) -> EngineResult<()> {
        let known = passes::debug_views();
        if let Some(bad) = options.views.iter().find(|v| !known.contains(&v.as_str())) {
            return Err(crate::error::EngineError::Usage(anyhow::anyhow!(
                "no debug view named {bad:?} (there are: {})",
                known.join(", ")
            )));
        }
        if options.views != self.frame.debug.views {
            // The image in the target was drawn without (or with) them.
            self.main.drawn = None;
        }
        self.frame.debug = options;
        Ok(())
    }

    /// [`Self::set_debug_options`] with only [`DebugOptions::force_all`] changed.
    pub fn set_force_all(&mut self, force: bool) {
        self.frame.debug.force_all = force;
    }

    /// [`Self::set_debug_options`] with the view `name` switched on or off.
    pub fn set_debug_view(&mut self, name: &str, on: bool) -> EngineResult<()> {
        let mut options = self.frame.debug.clone();
        options.views.retain(|v| v != name);
        if on {
            options.views.push(name.to_string());
        }
        self.set_debug_options(options)
    }

    /// Every debug view a frame can draw, by name.
    pub fn debug_views() -> Vec<&'static str> {
        passes::debug_views()
    }

    /// Whether the debug view `name` is switched on.
    pub(super) fn debug_view_on(&self, name: &str) -> bool {
        self.frame.debug.views.iter().any(|v| v == name)
    }
}
