//! Every flight formula of sdfast, in one place (docs/model.md): the thesis' straight-line
//! move times and leader-frame acceleration profile (`straight`, also `crate::motion`), its
//! turn-aware Dubins words against a moving slot (`turn`, also `crate::turn`), and the
//! aircraft model: bang-bang speed profiles (`speed`), the words of least-time plans (`word`),
//! switch plans with a certified lower bound (`aircraft`, `bound`), the flight of a plan's pieces (`fly`) and the guidance that
//! tracks a plan through the kinematic model (`track`). The integrator's primitives live in
//! `crate::kinematics`; the cost model prices every flight through this module.

pub mod aircraft;
pub mod bound;
mod chain;
mod extremal;
pub mod fly;
mod guesses;
mod loops;
pub mod map;
mod pinned;
pub mod speed;
pub mod straight;
pub mod tight;
pub mod track;
pub mod turn;
pub mod word;

pub use aircraft::{Aircraft, Plan, Segment, StartState, MAX_PIECES, WORD_NAMES};
pub use fly::{fly_segments, fly_segments_from, points_at, Flown};
pub use map::PlanMap;

/// The fixed-wing envelope of the tests (leader 15 m/s, 12-25 m/s, 2 m/s^2, 0.5 rad/s, 0.2 s).
#[cfg(test)]
pub(crate) fn fixed_wing() -> Aircraft {
    fixed_wing_climbing(None)
}

/// The same envelope with a climb rate (None: altitude changes at once).
#[cfg(test)]
pub(crate) fn fixed_wing_climbing(climb_rate: Option<f64>) -> Aircraft {
    Aircraft::new(
        15.0,
        25.0,
        Some(12.0),
        Some(2.0),
        0.5,
        0.2,
        climb_rate,
        crate::turn::Heading::Matched,
    )
    .expect("a valid envelope")
}
