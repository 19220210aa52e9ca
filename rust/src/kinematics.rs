//! UAV kinematics with actuator delay (docs/model.md, "Kinematics"; thesis eq. 2.1):
//! `x' = V cos psi, y' = V sin psi, psi' = omega, omega(t) = u(t - T_d)`, `|u| <= omega_max`,
//! `V_min <= V <= V_max`, the speed following its command at a bounded acceleration.
//!
//! A sampled autopilot holds each command for one step (zero-order hold). Over any interval
//! where the turn rate and the acceleration are constant the motion has a closed form, so the
//! integrator is exact for its model: a step is split where the delayed command switches (the
//! delay need not be a multiple of the step) and where the speed reaches its command.

use crate::error::{number, Error, Result};
use crate::parallel::{interrupted, Stop, POLL_STEPS};
use rayon::prelude::*;

mod kept;
pub use kept::{fly_kept_batch, Kept, LANES};

/// The most steps a flight may take (its delay line, or a simulated switch), and the most
/// recorded samples: beyond them the memory or the time would be out of proportion, and the
/// request is refused with the count it asked for.
pub(crate) const MAX_STEPS: f64 = 1e8;
pub(crate) const MAX_RECORDED: f64 = 1e7;

/// `what` in steps of `dt`, refused beyond `limit` steps.
pub(crate) fn check_steps(
    name: &str,
    what: &str,
    duration: f64,
    dt: f64,
    limit: f64,
) -> Result<()> {
    let steps = duration / dt;
    if steps > limit {
        return Err(Error::new(
            name,
            format!(
                "{what} of {} s in steps of {} s would take {steps:.3e} steps (at most \
                 {limit:.0e}): use a larger dt",
                number(duration),
                number(dt)
            ),
        ));
    }
    Ok(())
}

/// The UAV's limits and the autopilot's timing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Model {
    pub dt: f64,
    pub delay: f64,
    pub omega_max: f64,
    pub v_min: f64,
    pub v_max: f64,
    /// Largest rate of change of the speed (m/s^2).
    pub accel_max: f64,
}

impl Model {
    pub fn check(&self) -> Result<()> {
        let bad = |name: &str, cond: &str, v: f64| {
            Err(Error::new(name, format!("must be {cond}, got {v}")))
        };
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return bad("dt", "finite and > 0", self.dt);
        }
        if !(self.delay.is_finite() && self.delay >= 0.0) {
            return bad("delay", "finite and >= 0", self.delay);
        }
        check_steps("delay", "a delay", self.delay, self.dt, MAX_STEPS)?;
        if !(self.omega_max > 0.0) {
            return bad("omega_max", "> 0 (inf for no limit)", self.omega_max);
        }
        if !(self.v_min.is_finite() && self.v_min >= 0.0) {
            return bad("v_min", "finite and >= 0", self.v_min);
        }
        if !(self.v_max >= self.v_min) {
            return Err(Error::new(
                "v_max",
                format!("must be >= v_min, got {} < {}", self.v_max, self.v_min),
            ));
        }
        if !(self.accel_max > 0.0) {
            return bad(
                "accel_max",
                "> 0 (inf for instant speed changes)",
                self.accel_max,
            );
        }
        Ok(())
    }

    /// The delay in whole steps and the remainder: `delay = whole * dt + frac * dt`.
    pub(crate) fn delay_split(&self) -> (usize, f64) {
        let steps = self.delay / self.dt;
        let whole = (steps + 1e-12).floor();
        let frac = (steps - whole).max(0.0);
        (whole as usize, if frac < 1e-12 { 0.0 } else { frac })
    }
}

/// State of one UAV in the Earth frame; `(c, s)` is the unit heading `(cos psi, sin psi)`,
/// advanced by rotation so that a step needs no trigonometry when `|omega h|` is small.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    pub x: f64,
    pub y: f64,
    pub psi: f64,
    pub v: f64,
    c: f64,
    s: f64,
}

impl State {
    pub fn new(x: f64, y: f64, psi: f64, v: f64) -> Self {
        Self::with_sin_cos(x, y, psi, v, psi.sin_cos())
    }

    /// The same with `psi.sin_cos()` given (computed once for many flights from one start).
    pub fn with_sin_cos(x: f64, y: f64, psi: f64, v: f64, (s, c): (f64, f64)) -> Self {
        State { x, y, psi, v, c, s }
    }
}

/// Below this half-angle the series are exact to rounding (next term below 1e-18).
const SERIES_MAX: f64 = 0.05;

/// `(cos u, sin u, sin(u)/u)` of a half-angle `u`: series when small, else the library.
#[inline]
fn half_turn(u: f64) -> (f64, f64, f64) {
    if u.abs() < SERIES_MAX {
        let u2 = u * u;
        let sinc = 1.0 - u2 / 6.0 * (1.0 - u2 / 20.0 * (1.0 - u2 / 42.0 * (1.0 - u2 / 72.0)));
        let cos = 1.0 - u2 / 2.0 * (1.0 - u2 / 12.0 * (1.0 - u2 / 30.0 * (1.0 - u2 / 56.0)));
        (cos, u * sinc, sinc)
    } else {
        let (sn, cs) = u.sin_cos();
        (cs, sn, sn / u)
    }
}

/// `(t - sin t) / t^2`, exact to rounding for small `t` (the direct form cancels there).
fn t_minus_sin_over_t2(t: f64, sin_t: f64) -> f64 {
    if t.abs() < 0.1 {
        let t2 = t * t;
        // t/6 - t^3/120 + t^5/5040 - t^7/362880
        t * (1.0 / 6.0 - t2 * (1.0 / 120.0 - t2 * (1.0 / 5040.0 - t2 / 362_880.0)))
    } else {
        (t - sin_t) / (t * t)
    }
}

/// Exact motion over `h` at constant turn rate `w` and acceleration `a` (`t = w h`):
/// `int_0^h (v + a s) e^{i(psi + w s)} ds = e^{i psi} h (v phi1 + a h psi2)` with
/// `phi1 = int_0^1 e^{i t s} ds = e^{i t/2} sinc(t/2)` and
/// `psi2 = int_0^1 s e^{i t s} ds = [sinc t - sinc(t/2)^2/2] + i [t sinc(t/2)^2/2 - (t - sin t)/t^2]`:
/// no division by `w` or `w^2`, and series where a direct form would cancel. The heading
/// turns by rotating the unit vector twice by the half angle.
#[inline]
pub fn advance(st: &State, w: f64, a: f64, h: f64) -> State {
    let t = w * h;
    if t == 0.0 {
        return straight(st, a, h);
    }
    let (ch, sh, half) = half_turn(0.5 * t);
    // Unit vector at psi + t/2.
    let (mc, ms) = (st.c * ch - st.s * sh, st.s * ch + st.c * sh);
    let k = st.v * h * half;
    let (mut dx, mut dy) = (k * mc, k * ms);
    if a != 0.0 {
        let sinc_t = half * ch;
        let sin_t = 2.0 * sh * ch;
        let (re, im) = (
            sinc_t - 0.5 * half * half,
            0.5 * t * half * half - t_minus_sin_over_t2(t, sin_t),
        );
        let ka = a * h * h;
        dx += ka * (re * st.c - im * st.s);
        dy += ka * (re * st.s + im * st.c);
    }
    let (nc, ns) = (mc * ch - ms * sh, ms * ch + mc * sh);
    // One Newton step back to unit length: rounding never accumulates.
    let fix = 1.5 - 0.5 * (nc * nc + ns * ns);
    State {
        x: st.x + dx,
        y: st.y + dy,
        psi: st.psi + t,
        v: st.v + a * h,
        c: nc * fix,
        s: ns * fix,
    }
}

/// `advance` without a turn, the same to the last bit: its series are exactly 1 and 0 there.
#[inline]
fn straight(st: &State, a: f64, h: f64) -> State {
    let k = st.v * h;
    let (mut dx, mut dy) = (k * st.c, k * st.s);
    if a != 0.0 {
        let ka = a * h * h;
        dx += ka * (0.5 * st.c);
        dy += ka * (0.5 * st.s);
    }
    let fix = 1.5 - 0.5 * (st.c * st.c + st.s * st.s);
    State {
        x: st.x + dx,
        y: st.y + dy,
        psi: st.psi,
        v: st.v + a * h,
        c: st.c * fix,
        s: st.s * fix,
    }
}

/// Advance over `h` at turn rate `w` while the speed goes toward `v_cmd` at `accel_max`,
/// splitting where it arrives.
pub(crate) fn advance_toward(s: &State, w: f64, v_cmd: f64, accel_max: f64, h: f64) -> State {
    let gap = v_cmd - s.v;
    if gap == 0.0 {
        return advance(s, w, 0.0, h);
    }
    let a = accel_max.copysign(gap);
    let reach = gap / a; // time to reach the command (inf accel gives 0)
    if reach >= h {
        return advance(s, w, a, h);
    }
    let mid = if reach > 0.0 {
        advance(s, w, a, reach)
    } else {
        *s
    };
    let mid = State { v: v_cmd, ..mid };
    advance(&mid, w, 0.0, h - reach)
}

/// Open-loop flight of one UAV: `n` steps of turn-rate commands `u` (clipped to omega_max),
/// speed commands `v_cmd` (one per step, or one for the whole flight; clipped to
/// [v_min, v_max]), commands before t = 0 in
/// `history` (most recent last; missing ones are 0). Writes `n + 1` rows `(x, y, psi)` to `out`
/// and returns the final state; stops early with [`interrupted`] when `stop` is requested.
pub fn fly(
    model: &Model,
    start: State,
    u: &[f64],
    v_cmd: &[f64],
    history: &[f64],
    out: &mut [f64],
    stop: &Stop,
) -> Result<State> {
    let steps = Steps::new(model, u, v_cmd, history);
    let mut s = start;
    out[..3].copy_from_slice(&[s.x, s.y, s.psi]);
    for k in 0..u.len() {
        if k % POLL_STEPS == POLL_STEPS - 1 && stop.requested() {
            return Err(interrupted());
        }
        s = steps.advance(&s, k, model.dt);
        out[3 * (k + 1)..3 * (k + 2)].copy_from_slice(&[s.x, s.y, s.psi]);
    }
    Ok(s)
}

/// The commands of one open-loop flight, and the flight of any part of one of its steps.
pub(crate) struct Steps<'a> {
    model: &'a Model,
    u: &'a [f64],
    v_cmd: &'a [f64],
    history: &'a [f64],
    whole: usize,
    frac: f64,
}

impl<'a> Steps<'a> {
    pub(crate) fn new(
        model: &'a Model,
        u: &'a [f64],
        v_cmd: &'a [f64],
        history: &'a [f64],
    ) -> Self {
        let (whole, frac) = model.delay_split();
        Steps {
            model,
            u,
            v_cmd,
            history,
            whole,
            frac,
        }
    }

    /// The turn-rate command in force at step index `k` (negative: the history), clipped.
    fn command(&self, k: isize) -> f64 {
        let c = if k >= 0 {
            self.u[k as usize]
        } else {
            let back = (-k) as usize;
            if back <= self.history.len() {
                self.history[self.history.len() - back]
            } else {
                0.0
            }
        };
        c.clamp(-self.model.omega_max, self.model.omega_max)
    }

    /// State `s` at the start of step `k` flown for `h` seconds of that step (`h <= dt`):
    /// during step k the UAV turns at u[k - whole - 1] for `frac * dt`, then at u[k - whole].
    pub(crate) fn advance(&self, s: &State, k: usize, h: f64) -> State {
        let m = self.model;
        let vc = self.v_cmd[if self.v_cmd.len() > 1 { k } else { 0 }].clamp(m.v_min, m.v_max);
        let late = self.command(k as isize - self.whole as isize);
        let split = self.frac * m.dt;
        if self.frac > 0.0 {
            let early = self.command(k as isize - self.whole as isize - 1);
            let first = advance_toward(s, early, vc, m.accel_max, split.min(h));
            if h <= split {
                return first;
            }
            // The rest of the step: exactly (1 - frac) dt for a whole step.
            let rest = if h == m.dt {
                (1.0 - self.frac) * m.dt
            } else {
                h - split
            };
            advance_toward(&first, late, vc, m.accel_max, rest)
        } else {
            advance_toward(s, late, vc, m.accel_max, h)
        }
    }
}

/// A batch of open-loop flights: `starts` (B states), `u` (B x n, row-major), `v_cmd` (B x n,
/// or B: one speed command per UAV),
/// `history` (B x h, may be empty). Writes (B x (n + 1) x 3) rows `(x, y, psi)`: every state
/// of [`fly_kept_batch`]. Parallel over UAVs; `stop` as in [`fly`].
pub fn fly_batch(
    model: &Model,
    starts: &[State],
    u: &[f64],
    v_cmd: &[f64],
    history: &[f64],
    out: &mut [f64],
    stop: &Stop,
) -> Result<()> {
    let n = if starts.is_empty() {
        0
    } else {
        u.len() / starts.len()
    };
    let steps: Vec<usize> = (0..=n).collect();
    let into = vec![0.0; n + 1];
    let kept = Kept {
        steps: &steps,
        into: &into,
    };
    fly_kept_batch(model, starts, u, v_cmd, history, &kept, out, stop)
}

/// Guidance of a follower from one slot of the leader frame to another: pursuit of the target
/// slot (which moves with the leader along +x at `leader_speed`) along the leader-frame line of
/// sight, and a speed law on the distance to it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Guidance {
    pub leader_speed: f64,
    /// Turn-rate command per radian of heading error (1/s).
    pub heading_gain: f64,
    /// Speed command `leader_speed + speed_gain * distance` (1/s), within the model's limits.
    pub speed_gain: f64,
    /// Arrival: within this distance of the target slot (m).
    pub arrival_radius: f64,
    /// Give up after this long (s).
    pub time_limit: f64,
}

/// One recorded sample of a simulated switch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub x: f64,
    pub y: f64,
    pub psi: f64,
    pub v: f64,
    /// Turn rate in force at the end of the step (the delayed, clipped command).
    pub omega: f64,
}

/// Outcome of a simulated switch: the arrival time (None if the time limit came first).
#[derive(Clone, Debug, PartialEq)]
pub struct Switch {
    pub arrival: Option<f64>,
    pub samples: Vec<Sample>,
}

pub(crate) fn wrap_angle(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    a - two_pi * ((a + std::f64::consts::PI) / two_pi).floor()
}

/// Fly from leader-frame slot `start` to slot `target` (2-D), starting in formation: heading 0
/// at the leader's speed, no turn commands before t = 0. Records every step when `record`;
/// `stop` as in [`fly`].
pub fn simulate_switch(
    model: &Model,
    g: &Guidance,
    start: [f64; 2],
    target: [f64; 2],
    record: bool,
    stop: &Stop,
) -> Result<Switch> {
    let (whole, frac) = model.delay_split();
    let mut past = std::collections::VecDeque::from(vec![0.0; whole + 1]);
    let mut s = State::new(
        start[0],
        start[1],
        0.0,
        g.leader_speed.clamp(model.v_min, model.v_max),
    );
    let steps = (g.time_limit / model.dt).ceil() as usize;
    let mut samples = Vec::new();
    let mut omega = 0.0;
    if record {
        samples.push(Sample {
            t: 0.0,
            x: s.x,
            y: s.y,
            psi: s.psi,
            v: s.v,
            omega,
        });
    }
    for k in 0..steps {
        if k % POLL_STEPS == POLL_STEPS - 1 && stop.requested() {
            return Err(interrupted());
        }
        let t = k as f64 * model.dt;
        let (tx, ty) = (target[0] + g.leader_speed * t, target[1]);
        let (ex, ey) = (tx - s.x, ty - s.y);
        let dist = ex.hypot(ey);
        if dist <= g.arrival_radius {
            return Ok(Switch {
                arrival: Some(t),
                samples,
            });
        }
        let vc = (g.leader_speed + g.speed_gain * dist).clamp(model.v_min, model.v_max);
        // Pursuit in the leader frame: head where the Earth velocity s u + V_l e_x points, s the
        // leader-frame speed along the line of sight u at the commanded speed (so that the
        // relative path is the straight line); plain pursuit when too slow for that.
        let (ux, uy) = (ex / dist, ey / dist);
        let disc = vc * vc - g.leader_speed * g.leader_speed * (1.0 - ux * ux);
        let heading = if disc >= 0.0 {
            let rel = -g.leader_speed * ux + disc.sqrt();
            (rel * uy).atan2(rel * ux + g.leader_speed)
        } else {
            ey.atan2(ex)
        };
        let err = wrap_angle(heading - s.psi);
        let u = (g.heading_gain * err).clamp(-model.omega_max, model.omega_max);
        past.push_back(u);
        // past holds u[k - whole - 1 ..= k]; the oldest two are in force during this step.
        let (early, late) = (past[0], past[1]);
        if frac > 0.0 {
            s = advance_toward(&s, early, vc, model.accel_max, frac * model.dt);
            s = advance_toward(&s, late, vc, model.accel_max, (1.0 - frac) * model.dt);
        } else {
            s = advance_toward(&s, late, vc, model.accel_max, model.dt);
        }
        omega = late;
        past.pop_front();
        if record {
            samples.push(Sample {
                t: t + model.dt,
                x: s.x,
                y: s.y,
                psi: s.psi,
                v: s.v,
                omega,
            });
        }
    }
    let t_end = steps as f64 * model.dt;
    let (tx, ty) = (target[0] + g.leader_speed * t_end, target[1]);
    let arrival = ((tx - s.x).hypot(ty - s.y) <= g.arrival_radius).then_some(t_end);
    Ok(Switch { arrival, samples })
}

/// Simulated switches from `starts[i]` to `targets[i]` (leader-frame points, `2 n` numbers
/// each), in parallel; see [`simulate_switch`].
pub fn simulate_switches(
    model: &Model,
    guidance: &Guidance,
    starts: &[f64],
    targets: &[f64],
    record: bool,
    stop: &Stop,
) -> Result<Vec<Switch>> {
    model.check()?;
    if !(guidance.time_limit.is_finite() && guidance.time_limit > 0.0) {
        return Err(Error::new(
            "time_limit",
            format!("must be finite and > 0, got {}", guidance.time_limit),
        ));
    }
    if model.dt > guidance.time_limit {
        return Err(Error::new(
            "dt",
            format!(
                "a step of {} s is longer than the switch's time limit of {} s",
                number(model.dt),
                number(guidance.time_limit)
            ),
        ));
    }
    check_steps("dt", "a switch", guidance.time_limit, model.dt, MAX_STEPS)?;
    if record {
        check_steps(
            "dt",
            "a recorded switch",
            guidance.time_limit,
            model.dt,
            MAX_RECORDED,
        )?;
    }
    if starts.len() != targets.len() || !starts.len().is_multiple_of(2) {
        return Err(Error::new(
            "target",
            "expected one 2-D target per 2-D start",
        ));
    }
    starts
        .par_chunks(2)
        .zip(targets.par_chunks(2))
        .map(|(p, q)| simulate_switch(model, guidance, [p[0], p[1]], [q[0], q[1]], record, stop))
        .collect()
}
