//! The simulator flies the plan (docs/model.md, "The aircraft model", "Flying a plan"): a
//! guidance that tracks a plan's reference flight through the kinematic model's delay line
//! and zero-order hold, and an arrival that means holding the slot.
//!
//! Each step's turn command is the plan's own turn rate one delay later, averaged over the
//! step (so that the heading follows the reference exactly when nothing disturbs it), plus
//! feedback on the heading predicted one delay ahead and on the cross-track error; the speed
//! command is the reference speed at the step's end plus feedback on the along-track error,
//! within the envelope. After the plan's end the reference is the slot.

use super::aircraft::Segment;
use crate::error::{Error, Result};
use crate::kinematics::{
    advance, advance_toward, check_steps, wrap_angle, Model, Sample, State, Switch, MAX_RECORDED,
    MAX_STEPS,
};
use crate::parallel::{interrupted, Stop, POLL_STEPS};
use std::collections::VecDeque;

/// When a tracked switch has arrived: within `radius` (m) of the slot and, for a matched
/// plan, within `speed_tol` (m/s) of the slot speed and `heading_tol` (rad) of the leader's
/// heading, continuously for `hold` seconds; the arrival time is the start of that hold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arrival {
    pub radius: f64,
    pub speed_tol: f64,
    pub heading_tol: f64,
    pub hold: f64,
    pub matched: bool,
}

/// Feedback gains of the tracking guidance.
const HEADING_GAIN: f64 = 2.0; // 1/s per rad of predicted heading error
const CROSS_GAIN: f64 = 0.05; // rad of heading per m of cross-track error
const CROSS_LIMIT: f64 = 0.5; // rad
const ALONG_GAIN: f64 = 0.5; // (m/s) per m of along-track error

/// A plan's reference flight in the Earth frame: the state at the start of each piece.
struct Reference {
    starts: Vec<State>,
    times: Vec<f64>,
    pieces: Vec<Segment>,
    end: f64,
}

impl Reference {
    fn new(segments: &[Segment], start: [f64; 2], speed: f64) -> Self {
        let mut st = State::new(start[0], start[1], 0.0, speed);
        let (mut starts, mut times, mut pieces) = (Vec::new(), Vec::new(), Vec::new());
        let mut t = 0.0;
        for &p in segments {
            if p[3] == 0.0 {
                st = State::new(st.x, st.y, st.psi, st.v + p[1]);
                continue;
            }
            starts.push(st);
            times.push(t);
            pieces.push(p);
            st = advance(&st, p[0], p[1], p[3]);
            t += p[3];
        }
        starts.push(st);
        times.push(t);
        Reference {
            starts,
            times,
            pieces,
            end: t,
        }
    }

    /// The reference state at `t` (the last one after the end).
    fn at(&self, t: f64) -> State {
        let k = self.times.partition_point(|&s| s <= t).saturating_sub(1);
        match self.pieces.get(k) {
            Some(p) if t < self.end => advance(&self.starts[k], p[0], p[1], t - self.times[k]),
            _ => *self.starts.last().expect("at least the start"),
        }
    }

    /// The mean reference turn rate over `[a, b]` (0 after the end).
    fn mean_turn(&self, a: f64, b: f64) -> f64 {
        if !(b > a) {
            return 0.0;
        }
        let mut sum = 0.0;
        for (k, p) in self.pieces.iter().enumerate() {
            let (s, e) = (self.times[k].max(a), (self.times[k] + p[3]).min(b));
            if e > s {
                sum += p[0] * (e - s);
            }
        }
        sum / (b - a)
    }
}

/// Fly the plan `segments` from leader-frame `start` to `target` (2-D) through `model`, the
/// leader along +x at `leader_speed`, starting in the slot state (heading 0 at the slot
/// speed). Gives up after `time_limit` s.
#[allow(clippy::too_many_arguments)]
pub fn track_plan(
    model: &Model,
    leader_speed: f64,
    segments: &[Segment],
    start: [f64; 2],
    target: [f64; 2],
    arrival: &Arrival,
    time_limit: f64,
    record: bool,
    stop: &Stop,
) -> Result<Switch> {
    let slot_speed = leader_speed.clamp(model.v_min, model.v_max);
    let reference = Reference::new(segments, start, slot_speed);
    let (whole, frac) = model.delay_split();
    let mut past = VecDeque::from(vec![0.0; whole + 1]);
    let mut s = State::new(start[0], start[1], 0.0, slot_speed);
    let dt = model.dt;
    let steps = (time_limit / dt).ceil() as usize;
    let mut samples = Vec::new();
    let mut omega = 0.0;
    let sample = |s: &State, t: f64, omega: f64| Sample {
        t,
        x: s.x,
        y: s.y,
        psi: s.psi,
        v: s.v,
        omega,
    };
    if record {
        samples.push(sample(&s, 0.0, omega));
    }
    let mut held_since: Option<f64> = None;
    for k in 0..=steps {
        if k % POLL_STEPS == POLL_STEPS - 1 && stop.requested() {
            return Err(interrupted());
        }
        let t = k as f64 * dt;
        // Holding the slot?
        let (tx, ty) = (target[0] + leader_speed * t, target[1]);
        let near = (tx - s.x).hypot(ty - s.y) <= arrival.radius;
        let settled = !arrival.matched
            || ((s.v - slot_speed).abs() <= arrival.speed_tol
                && wrap_angle(s.psi).abs() <= arrival.heading_tol);
        if near && settled {
            let since = *held_since.get_or_insert(t);
            if t - since >= arrival.hold - 1e-9 * dt {
                return Ok(Switch {
                    arrival: Some(since),
                    samples,
                });
            }
        } else {
            held_since = None;
        }
        if k == steps {
            break;
        }
        // The reference: the plan, then the slot.
        let slot = |t: f64| State::new(target[0] + leader_speed * t, target[1], 0.0, slot_speed);
        let ref_at = |t: f64| {
            if t < reference.end {
                reference.at(t)
            } else {
                slot(t)
            }
        };
        let r_now = ref_at(t);
        let (c, sn) = (r_now.psi.cos(), r_now.psi.sin());
        let (ex, ey) = (r_now.x - s.x, r_now.y - s.y);
        let along = ex * c + ey * sn;
        let cross = -ex * sn + ey * c; // > 0: the reference is to the UAV's left
                                       // Heading one delay ahead from the commands already in the delay line: the oldest
                                       // acts for `frac` of this step, each later one for a whole step.
        let in_flight: f64 = past.iter().skip(1).sum::<f64>() * dt + past[0] * frac * dt;
        let predicted = s.psi + in_flight;
        let ahead = t + model.delay;
        let r_ahead = ref_at(ahead);
        let wanted = r_ahead.psi + (CROSS_GAIN * cross).clamp(-CROSS_LIMIT, CROSS_LIMIT);
        let u = (reference.mean_turn(ahead, ahead + dt)
            + HEADING_GAIN * wrap_angle(wanted - predicted))
        .clamp(-model.omega_max, model.omega_max);
        let v_cmd = (ref_at(t + dt).v + ALONG_GAIN * along).clamp(model.v_min, model.v_max);
        past.push_back(u);
        let (early, late) = (past[0], past[1]);
        if frac > 0.0 {
            s = advance_toward(&s, early, v_cmd, model.accel_max, frac * dt);
            s = advance_toward(&s, late, v_cmd, model.accel_max, (1.0 - frac) * dt);
        } else {
            s = advance_toward(&s, late, v_cmd, model.accel_max, dt);
        }
        omega = late;
        past.pop_front();
        if record {
            samples.push(sample(&s, t + dt, omega));
        }
    }
    Ok(Switch {
        arrival: None,
        samples,
    })
}

/// Checks of a tracked flight's settings, by the user's names.
pub fn check_tracking(
    model: &Model,
    arrival: &Arrival,
    time_limit: f64,
    record: bool,
) -> Result<()> {
    model.check()?;
    let positive = |name: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(Error::new(name, format!("must be finite and > 0, got {v}")))
        }
    };
    positive("arrival_radius", arrival.radius)?;
    positive("speed_tolerance", arrival.speed_tol)?;
    positive("heading_tolerance", arrival.heading_tol)?;
    positive("time_limit", time_limit)?;
    if !(arrival.hold.is_finite() && arrival.hold >= 0.0) {
        return Err(Error::new(
            "hold_time",
            format!("must be finite and >= 0, got {}", arrival.hold),
        ));
    }
    check_steps("dt", "a switch", time_limit, model.dt, MAX_STEPS)?;
    if record {
        check_steps(
            "dt",
            "a recorded switch",
            time_limit,
            model.dt,
            MAX_RECORDED,
        )?;
    }
    Ok(())
}
