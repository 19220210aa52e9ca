//! sdfast core: pure-Rust numerics for two-stage UAV formation reconfiguration.
//!
//! ```
//! use sdfast::median::{geometric_median, Options};
//!
//! // UAV 2 of the thesis' Example 4: one slot per formation, formation 1 commanded half the
//! // time, so its slot is the weighted geometric median (a weight of 1/2 or more wins).
//! let slots = [0.0, 1000.0, 1000.0, 1000.0, 1000.0, 0.0];
//! let weights = [0.5, 0.25, 0.25];
//! let (x, _segment, solution) = geometric_median(&slots, Some(&weights), 2, &Options::default()).unwrap();
//! assert_eq!(x, vec![0.0, 1000.0]);
//! assert_eq!(solution.vertex, 0);
//! assert_eq!(solution.gap, 0.0);
//! ```
// Checks such as `!(x > 0.0)` are meant to reject NaN too.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// The Rust tests of tests/ are modules of the library's own test binary, written against the
// public API as `sdfast::...` (one build of the crate for `cargo test`).
#[cfg(test)]
extern crate self as sdfast;
pub mod assign;
pub mod avoid;
pub mod collision;
pub mod conic;
pub mod density;
pub mod energy;
pub mod error;
pub mod flight;
#[cfg(test)]
#[path = "../../tests/integration.rs"]
mod integration;
// The thesis' straight-line and turn-aware models, under the names they have always had.
pub use flight::straight as motion;
pub use flight::turn;
pub mod kinematics;
pub mod median;
pub mod parallel;
pub mod scenario;
pub mod standby;

#[cfg(feature = "python")]
mod python;
