//! Guide-hair dynamics for nalu-rs: time-corrected Verlet integration, iterated distance
//! constraints, head collision and head-motion transfer, as GPU compute passes with an f64 CPU
//! reference of the same algorithm.
