//! sdfast core: pure-Rust numerics for two-stage UAV formation reconfiguration.
pub mod median;

#[cfg(feature = "python")]
mod python;
