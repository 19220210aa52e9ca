//! The flight of a plan's pieces: the exact closed-form motion of the kinematic model over
//! each piece of constant turn rate, acceleration and climb rate (`kinematics::advance`).

use super::aircraft::Segment;
use crate::kinematics::{advance, State};

/// Where a flight of pieces ends, in the leader frame relative to its start, and what it
/// did on the way.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Flown {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    /// Heading at the end (rad, from the leader's; not wrapped).
    pub psi: f64,
    pub speed: f64,
    pub time: f64,
    /// The least and the largest speed on the way (speeds are linear within a piece).
    pub min_speed: f64,
    pub max_speed: f64,
    /// The largest |turn rate| and |climb rate| flown for a positive time, and the time of
    /// the first turn.
    pub max_turn: f64,
    pub max_climb: f64,
    pub first_turn: f64,
}

/// Fly `segments` from the slot state: heading 0 at `speed`, the leader along +x at
/// `leader_speed`. Zero-duration pieces are instant changes of speed and altitude.
pub fn fly_segments(segments: &[Segment], leader_speed: f64, speed: f64) -> Flown {
    fly_segments_from(segments, leader_speed, speed, 0.0)
}

/// [`fly_segments`] from heading `heading` (rad, from the leader's; `Flown::psi` is then
/// the heading at the end, not the change).
pub fn fly_segments_from(
    segments: &[Segment],
    leader_speed: f64,
    speed: f64,
    heading: f64,
) -> Flown {
    let mut st = State::new(0.0, 0.0, heading, speed);
    let (mut z, mut t) = (0.0, 0.0);
    let mut out = Flown {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        psi: heading,
        speed,
        time: 0.0,
        min_speed: speed,
        max_speed: speed,
        max_turn: 0.0,
        max_climb: 0.0,
        first_turn: f64::INFINITY,
    };
    for &[turn, accel, climb, dur] in segments {
        if dur == 0.0 {
            st = State::new(st.x, st.y, st.psi, st.v + accel);
            z += climb;
        } else {
            if turn != 0.0 && t < out.first_turn {
                out.first_turn = t;
            }
            st = advance(&st, turn, accel, dur);
            z += climb * dur;
            t += dur;
            out.max_turn = out.max_turn.max(turn.abs());
            out.max_climb = out.max_climb.max(climb.abs());
        }
        out.min_speed = out.min_speed.min(st.v);
        out.max_speed = out.max_speed.max(st.v);
    }
    Flown {
        x: st.x - leader_speed * t,
        y: st.y,
        z,
        psi: st.psi,
        speed: st.v,
        time: t,
        ..out
    }
}

/// Leader-frame points (relative to the start, `(x, y, z)`) of the flight of `segments` from
/// `heading` and `speed` at each of `times` (s after the command, ascending); after the
/// flight's end the UAV holds the point it reached (the slot, which moves with the leader).
pub fn points_at(
    segments: &[Segment],
    leader_speed: f64,
    speed: f64,
    heading: f64,
    times: &[f64],
) -> Vec<[f64; 3]> {
    let mut out = Vec::with_capacity(times.len());
    let mut st = State::new(0.0, 0.0, heading, speed);
    let (mut z, mut t0) = (0.0, 0.0);
    let mut pieces = segments.iter().peekable();
    for &t in times {
        // Whole pieces that end by t.
        while let Some(&&[turn, accel, climb, dur]) = pieces.peek() {
            if t0 + dur > t {
                break;
            }
            if dur == 0.0 {
                st = State::new(st.x, st.y, st.psi, st.v + accel);
                z += climb;
            } else {
                st = advance(&st, turn, accel, dur);
                z += climb * dur;
                t0 += dur;
            }
            pieces.next();
        }
        let (p, zz, at) = match pieces.peek() {
            Some(&&[turn, accel, climb, _]) if t > t0 => {
                let h = t - t0;
                (advance(&st, turn, accel, h), z + climb * h, t)
            }
            _ => (st, z, t0),
        };
        // Holding the end point: in the leader frame it stays where the flight ended.
        out.push([p.x - leader_speed * at, p.y, zz]);
    }
    out
}
