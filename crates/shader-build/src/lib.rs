//! shader-build
