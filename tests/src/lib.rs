//! The end-to-end test harness: every GPU test gets its context from [`gpu`], which always
//! turns on the validation layer with synchronization validation, and fails the test if any
//! warning or error was recorded, including those reported while the device is destroyed.

use std::ops::Deref;
use std::sync::Arc;
use vk_core::validation::{ValidationLog, ValidationMessage};
use vk_core::{Context, ContextOptions};

/// A validated context for one test. Dereferences to `Arc<Context>`.
pub struct Gpu {
    ctx: Option<Arc<Context>>,
    log: Arc<ValidationLog>,
}

/// Options every test uses: validation on, the device from `NALU_DEVICE` if set.
pub fn test_options() -> ContextOptions {
    let mut options = ContextOptions::from_env();
    options.validation = true;
    options
}

/// Creates the test context. Panics with the reason when no Vulkan device is usable (the
/// tests need lavapipe at least: run tools/setup.sh).
pub fn gpu() -> Gpu {
    let ctx = Context::new(&test_options()).unwrap_or_else(|e| panic!("cannot create a Vulkan context: {e}"));
    let log = ctx.validation_log();
    Gpu { ctx: Some(ctx), log }
}

impl Gpu {
    /// Destroys the context and returns every message recorded (for tests that expect some).
    /// The messages are consumed, so the drop check passes.
    pub fn finish(mut self) -> Vec<ValidationMessage> {
        drop(self.ctx.take());
        self.log.take()
    }

    /// Messages recorded so far, consumed (for tests that provoke a message on purpose).
    pub fn take_messages(&self) -> Vec<ValidationMessage> {
        self.log.take()
    }
}

impl Deref for Gpu {
    type Target = Arc<Context>;
    fn deref(&self) -> &Arc<Context> {
        self.ctx.as_ref().expect("context alive until finish")
    }
}

/// Formats messages one per line.
pub fn describe(messages: &[ValidationMessage]) -> String {
    messages
        .iter()
        .map(|m| format!("  [{:?}] {}: {}", m.severity, m.id_name, m.text))
        .collect::<Vec<_>>()
        .join("\n")
}

impl Drop for Gpu {
    fn drop(&mut self) {
        if let Some(ctx) = self.ctx.take() {
            // Other Arcs (resources still alive in the test) keep the device; they are gone by
            // the time the test function returns, so this usually destroys it.
            drop(ctx);
        }
        let messages = self.log.take();
        if !messages.is_empty() && !std::thread::panicking() {
            panic!(
                "validation reported {} message(s):\n{}",
                messages.len(),
                describe(&messages)
            );
        }
    }
}
