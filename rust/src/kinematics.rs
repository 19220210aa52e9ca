//! UAV kinematics with actuator delay (SPEC section 6, thesis eq. 2.1):
//! `x' = V cos psi, y' = V sin psi, psi' = omega, omega(t) = u(t - T_d)`, `|u| <= omega_max`,
//! `V_min <= V <= V_max`, the speed following its command at a bounded acceleration.
//!
//! A sampled autopilot holds each command for one step (zero-order hold). Over any interval
//! where the turn rate and the acceleration are constant the motion has a closed form, so the
//! integrator is exact for its model: a step is split where the delayed command switches (the
//! delay need not be a multiple of the step) and where the speed reaches its command.

use rayon::prelude::*;
use std::fmt;

#[derive(Clone, Debug, PartialEq)]
pub struct KinematicsError(pub String);

impl fmt::Display for KinematicsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for KinematicsError {}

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
    pub fn check(&self) -> Result<(), KinematicsError> {
        let bad = |name: &str, cond: &str, v: f64| {
            Err(KinematicsError(format!("{name}: must be {cond}, got {v}")))
        };
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return bad("dt", "finite and > 0", self.dt);
        }
        if !(self.delay.is_finite() && self.delay >= 0.0) {
            return bad("delay", "finite and >= 0", self.delay);
        }
        if !(self.omega_max > 0.0) {
            return bad("omega_max", "> 0 (inf for no limit)", self.omega_max);
        }
        if !(self.v_min.is_finite() && self.v_min >= 0.0) {
            return bad("v_min", "finite and >= 0", self.v_min);
        }
        if !(self.v_max >= self.v_min) {
            return Err(KinematicsError(format!(
                "v_max: must be >= v_min, got {} < {}",
                self.v_max, self.v_min
            )));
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
    fn delay_split(&self) -> (usize, f64) {
        let steps = self.delay / self.dt;
        let whole = (steps + 1e-12).floor();
        let frac = (steps - whole).max(0.0);
        (whole as usize, if frac < 1e-12 { 0.0 } else { frac })
    }
}

/// State of one UAV in the Earth frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    pub x: f64,
    pub y: f64,
    pub psi: f64,
    pub v: f64,
}

/// `sin(t)/t`, exact to rounding for small `t`.
fn sinc(t: f64) -> f64 {
    if t.abs() < 1e-4 {
        1.0 - t * t / 6.0
    } else {
        t.sin() / t
    }
}

/// `(t - sin t) / t^2`, exact to rounding for small `t` (the direct form cancels there).
fn t_minus_sin_over_t2(t: f64) -> f64 {
    if t.abs() < 0.1 {
        let t2 = t * t;
        // t/6 - t^3/120 + t^5/5040 - t^7/362880
        t * (1.0 / 6.0 - t2 * (1.0 / 120.0 - t2 * (1.0 / 5040.0 - t2 / 362_880.0)))
    } else {
        (t - t.sin()) / (t * t)
    }
}

/// Exact motion over `h` at constant turn rate `w` and acceleration `a` (`t = w h`):
/// `int_0^h (v + a s) e^{i(psi + w s)} ds = e^{i psi} h (v phi1 + a h psi2)` with
/// `phi1 = int_0^1 e^{i t s} ds = e^{i t/2} sinc(t/2)` and
/// `psi2 = int_0^1 s e^{i t s} ds = [sinc t - sinc(t/2)^2/2] + i [t sinc(t/2)^2/2 - (t - sin t)/t^2]`:
/// no division by `w` or `w^2`, and series where a direct form would cancel.
pub fn advance(s: &State, w: f64, a: f64, h: f64) -> State {
    let t = w * h;
    let half = sinc(0.5 * t);
    let (sm, cm) = (s.psi + 0.5 * t).sin_cos();
    let (s0, c0) = s.psi.sin_cos();
    // v part: v h sinc(t/2) e^{i(psi + t/2)}
    let (mut dx, mut dy) = (s.v * h * half * cm, s.v * h * half * sm);
    if a != 0.0 {
        let (re, im) = (
            sinc(t) - 0.5 * half * half,
            0.5 * t * half * half - t_minus_sin_over_t2(t),
        );
        let k = a * h * h;
        dx += k * (re * c0 - im * s0);
        dy += k * (re * s0 + im * c0);
    }
    State {
        x: s.x + dx,
        y: s.y + dy,
        psi: s.psi + t,
        v: s.v + a * h,
    }
}

/// Advance over `h` at turn rate `w` while the speed goes toward `v_cmd` at `accel_max`,
/// splitting where it arrives.
fn advance_toward(s: &State, w: f64, v_cmd: f64, accel_max: f64, h: f64) -> State {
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
/// speed commands `v_cmd` (one per step, clipped to [v_min, v_max]), commands before t = 0 in
/// `history` (most recent last; missing ones are 0). Writes `n + 1` states to `out`.
pub fn fly(
    model: &Model,
    start: State,
    u: &[f64],
    v_cmd: &[f64],
    history: &[f64],
    out: &mut [State],
) {
    let (whole, frac) = model.delay_split();
    let clip = |c: f64| c.clamp(-model.omega_max, model.omega_max);
    // Command in force at step index k (may be negative: the history).
    let command = |k: isize| -> f64 {
        if k >= 0 {
            clip(u[k as usize])
        } else {
            let back = (-k) as usize;
            if back <= history.len() {
                clip(history[history.len() - back])
            } else {
                0.0
            }
        }
    };
    let mut s = start;
    out[0] = s;
    for k in 0..u.len() {
        let vc = v_cmd[k].clamp(model.v_min, model.v_max);
        // During step k the UAV turns at u[k - whole - 1] for frac * dt, then at u[k - whole].
        let late = command(k as isize - whole as isize);
        if frac > 0.0 {
            let early = command(k as isize - whole as isize - 1);
            s = advance_toward(&s, early, vc, model.accel_max, frac * model.dt);
            s = advance_toward(&s, late, vc, model.accel_max, (1.0 - frac) * model.dt);
        } else {
            s = advance_toward(&s, late, vc, model.accel_max, model.dt);
        }
        out[k + 1] = s;
    }
}

/// A batch of open-loop flights: `starts` (B states), `u` and `v_cmd` (B x n, row-major),
/// `history` (B x h, may be empty). Writes (B x (n + 1)) states. Parallel over UAVs.
pub fn fly_batch(
    model: &Model,
    starts: &[State],
    u: &[f64],
    v_cmd: &[f64],
    history: &[f64],
    out: &mut [State],
) -> Result<(), KinematicsError> {
    model.check()?;
    let b = starts.len();
    if b == 0 {
        return Ok(());
    }
    let n = u.len() / b;
    let h = history.len() / b;
    if u.len() != b * n
        || v_cmd.len() != b * n
        || history.len() != b * h
        || out.len() != b * (n + 1)
    {
        return Err(KinematicsError(
            "u: buffer sizes do not match the batch".into(),
        ));
    }
    if !u.iter().chain(v_cmd).chain(history).all(|v| v.is_finite()) {
        return Err(KinematicsError("u: commands must be finite".into()));
    }
    let run = |(i, o): (usize, &mut [State])| {
        fly(
            model,
            starts[i],
            &u[i * n..(i + 1) * n],
            &v_cmd[i * n..(i + 1) * n],
            &history[i * h..(i + 1) * h],
            o,
        )
    };
    if b > 1 {
        out.par_chunks_mut(n + 1)
            .enumerate()
            .with_min_len(4)
            .for_each(run);
    } else {
        out.chunks_mut(n + 1).enumerate().for_each(run);
    }
    Ok(())
}
