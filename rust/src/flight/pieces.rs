//! A plan's pieces as they are written: ramps and holds in flight order, instant jumps where
//! the model has no limit, and the actuator delay split off as a piece of its own.

use super::aircraft::Segment;
use super::profile::Profile;

/// A plan's pieces as they are written: the speed they leave the UAV at, and without an
/// acceleration limit the jumps (zero-duration pieces) between speeds.
pub(super) struct Pieces {
    pub(super) out: Vec<Segment>,
    pub(super) speed: f64,
    pub(super) accel: Option<f64>,
    pub(super) climb: f64,
}

impl Pieces {
    /// Straight on, the speed going to `to` over `dur` (at once without a limit).
    pub(super) fn ramp(&mut self, to: f64, dur: f64) {
        match self.accel {
            Some(a) if dur > 0.0 => {
                let dir = if to > self.speed { 1.0 } else { -1.0 };
                self.out.push([0.0, dir * a, self.climb, dur]);
            }
            None if to != self.speed => self.out.push([0.0, to - self.speed, 0.0, 0.0]),
            _ => {}
        }
        self.speed = to;
    }

    /// At the current speed, turning at `turn` for `dur`.
    pub(super) fn hold(&mut self, turn: f64, dur: f64) {
        if dur > 0.0 {
            self.out.push([turn, 0.0, self.climb, dur]);
        }
    }

    /// A straight speed profile in relative speeds (`V_l` added back) ending at `end`.
    pub(super) fn profile(&mut self, p: &Profile, vl: f64, end: f64) {
        self.ramp(p.peak + vl, p.t1);
        self.hold(0.0, p.hold);
        self.ramp(end, p.t2);
    }
}

/// `pieces` with the piece that spans `delay` split there (the delay a piece of its own).
pub(super) fn split_at(pieces: Vec<Segment>, delay: f64) -> Vec<Segment> {
    if delay <= 0.0 {
        return pieces;
    }
    let mut out = Vec::with_capacity(pieces.len() + 1);
    let mut t = 0.0;
    for p in pieces {
        let first = delay - t;
        // Both parts flown for a positive time: a piece of zero duration is a jump.
        if first > 0.0 && p[3] - first > 0.0 {
            out.push([p[0], p[1], p[2], first]);
            out.push([p[0], p[1], p[2], p[3] - first]);
        } else {
            out.push(p);
        }
        t += p[3];
    }
    out
}
