//! Validation-layer messages: the debug-utils messenger writes every warning and error into a
//! [`ValidationLog`], which tests check after each run (and after the device is destroyed,
//! so leaked-object reports count too).

use ash::vk;
use std::ffi::CStr;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Messages recorded by every context of this process so far (allowlisted ones not counted).
static PROCESS_MESSAGES: AtomicUsize = AtomicUsize::new(0);

/// How many validation messages every [`crate::Context`] of this process has recorded so far,
/// printed or not (`NALU_VALIDATION_PRINT`): what a tool's exit status rests on.
pub fn process_message_count() -> usize {
    PROCESS_MESSAGES.load(Ordering::Relaxed)
}

/// One message from the validation layer (or the loader/driver through debug utils).
#[derive(Debug, Clone)]
pub struct ValidationMessage {
    /// Warning or error.
    pub severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    /// The VUID or message name, e.g. `SYNC-HAZARD-WRITE-AFTER-WRITE`.
    pub id_name: String,
    /// The full message text.
    pub text: String,
}

/// A message the project has decided to tolerate. Each entry names the VUID, the layer version
/// it was seen with and why it is not a bug of ours. The list is empty today.
#[derive(Debug, Clone, Copy)]
pub struct AllowedMessage {
    /// The message id name (VUID).
    pub vuid: &'static str,
    /// Validation layer version it applies to, e.g. `1.3.239`.
    pub layer_version: &'static str,
    /// Why it is allowed.
    pub reason: &'static str,
}

/// Messages the harness does not fail on. Keep this empty unless a layer bug forces an entry.
pub const ALLOWLIST: &[AllowedMessage] = &[];

/// The record of validation messages for one [`crate::Context`].
#[derive(Debug, Default)]
pub struct ValidationLog {
    messages: Mutex<Vec<ValidationMessage>>,
}

impl ValidationLog {
    /// Records a message unless it is allowlisted.
    pub fn push(&self, message: ValidationMessage) {
        if ALLOWLIST.iter().any(|a| a.vuid == message.id_name) {
            return;
        }
        PROCESS_MESSAGES.fetch_add(1, Ordering::Relaxed);
        self.lock().push(message);
    }

    /// Copies out every recorded message.
    pub fn messages(&self) -> Vec<ValidationMessage> {
        self.lock().clone()
    }

    /// Removes and returns every recorded message.
    pub fn take(&self) -> Vec<ValidationMessage> {
        std::mem::take(&mut *self.lock())
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Vec<ValidationMessage>> {
        // A poisoned lock only means a test panicked while holding it; the data is still valid.
        self.messages.lock().unwrap_or_else(|p| p.into_inner())
    }
}

/// The debug-utils callback. `user_data` is a `*const ValidationLog` owned by the context,
/// which destroys the messenger before releasing the log.
///
/// # Safety
/// Called by the Vulkan loader with valid pointers as the spec guarantees; `user_data` must be
/// null or point to a live `ValidationLog`.
pub(crate) unsafe extern "system" fn debug_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user_data: *mut std::ffi::c_void,
) -> vk::Bool32 {
    if data.is_null() || user_data.is_null() {
        return vk::FALSE;
    }
    // SAFETY: the loader passes a valid callback-data struct for the duration of the call.
    let data = unsafe { &*data };
    let cstr = |p: *const std::ffi::c_char| {
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: non-null strings in the callback data are NUL-terminated per the spec.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    let message = ValidationMessage {
        severity,
        id_name: cstr(data.p_message_id_name),
        text: cstr(data.p_message),
    };
    if std::env::var_os("NALU_VALIDATION_PRINT").is_some() {
        eprintln!("[vulkan {:?}] {}: {}", severity, message.id_name, message.text);
    }
    // SAFETY: the context set user_data to a ValidationLog that outlives the messenger.
    let log = unsafe { &*(user_data as *const ValidationLog) };
    log.push(message);
    vk::FALSE
}
