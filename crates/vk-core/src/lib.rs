//! vk-core
