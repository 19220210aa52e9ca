//! Flights of the aircraft model (docs/model.md, "The aircraft model"): switch plans with a
//! certified lower bound, the speed profiles they are made of, and the flight of a plan's
//! pieces. The straight-line model of the thesis lives in `crate::motion` and its
//! turn-aware words in `crate::turn`; the planner builds on both.

pub mod aircraft;
pub mod bound;
pub mod fly;
pub mod profile;
pub mod track;

pub use aircraft::{Aircraft, Plan, Segment, MAX_PIECES, WORD_NAMES};
pub use fly::{fly_segments, points_at, Flown};
