//! Open-loop flights that keep only some of their states: every k-th step, the last one, or
//! the states at given times (a part of a step flown from its start, exactly as the step
//! is), written into a caller's buffer. A flight of 1,000 UAVs for 10 minutes at 100 Hz is
//! 1.44 GB of states when all are kept; the integration is the same either way.

use super::{Model, State, Steps};
use crate::error::{Error, Result};
use crate::parallel::{interrupted, Stop, POLL_STEPS};
use rayon::prelude::*;

/// The states a flight keeps, ascending: state `j` is the flight at step `steps[j]` (0 is the
/// start, `n` the end) advanced by `into[j]` seconds into that step (`0 <= into[j] < dt`; 0
/// at `n`). The same for every UAV of a batch.
#[derive(Clone, Copy, Debug)]
pub struct Kept<'a> {
    pub steps: &'a [usize],
    pub into: &'a [f64],
}

impl Kept<'_> {
    /// Checked against a flight of `n` steps of `dt`.
    fn check(&self, n: usize, dt: f64) -> Result<()> {
        let bad = |what: &str| Err(Error::new("keep", what.to_string()));
        if self.steps.len() != self.into.len() {
            return bad("steps and offsets of different lengths");
        }
        let mut last = (0usize, -1.0f64);
        for (&k, &r) in self.steps.iter().zip(self.into) {
            if k > n || !(0.0..dt).contains(&r) || (k == n && r != 0.0) {
                return bad("a kept state outside the flight");
            }
            if (k, r) < last {
                return bad("kept states must be ascending");
            }
            last = (k, r);
        }
        Ok(())
    }
}

/// One UAV's flight as [`super::fly`], writing only the `kept` states `(x, y, psi)` to `out`
/// (3 per kept state); returns the final state.
#[allow(clippy::too_many_arguments)]
pub fn fly_kept(
    model: &Model,
    start: State,
    u: &[f64],
    v_cmd: &[f64],
    history: &[f64],
    kept: &Kept,
    out: &mut [f64],
    stop: &Stop,
) -> Result<State> {
    let steps = Steps::new(model, u, v_cmd, history);
    let mut s = start;
    let mut j = 0;
    let mut write = |j: usize, p: &State| out[3 * j..3 * j + 3].copy_from_slice(&[p.x, p.y, p.psi]);
    for k in 0..u.len() {
        if k % POLL_STEPS == POLL_STEPS - 1 && stop.requested() {
            return Err(interrupted());
        }
        while j < kept.steps.len() && kept.steps[j] == k {
            let r = kept.into[j];
            let p = if r > 0.0 { steps.advance(&s, k, r) } else { s };
            write(j, &p);
            j += 1;
        }
        s = steps.advance(&s, k, model.dt);
    }
    while j < kept.steps.len() {
        write(j, &s); // the end (step n)
        j += 1;
    }
    Ok(s)
}

/// A batch as [`super::fly_batch`], each UAV keeping the `kept` states: `out` is (B x T x 3)
/// for T kept states. Parallel over UAVs.
#[allow(clippy::too_many_arguments)]
pub fn fly_kept_batch(
    model: &Model,
    starts: &[State],
    u: &[f64],
    v_cmd: &[f64],
    history: &[f64],
    kept: &Kept,
    out: &mut [f64],
    stop: &Stop,
) -> Result<()> {
    model.check()?;
    let b = starts.len();
    if b == 0 {
        return Ok(());
    }
    let (n, h, t) = (u.len() / b, history.len() / b, kept.steps.len());
    let nv = if v_cmd.len() == b { 1 } else { n };
    if u.len() != b * n || v_cmd.len() != b * nv || history.len() != b * h || out.len() != 3 * b * t
    {
        return Err(Error::new("u", "buffer sizes do not match the batch"));
    }
    kept.check(n, model.dt)?;
    if !u.iter().chain(v_cmd).chain(history).all(|v| v.is_finite()) {
        return Err(Error::new("u", "commands must be finite"));
    }
    if t == 0 {
        return Ok(());
    }
    let run = |(i, o): (usize, &mut [f64])| {
        let (ui, vi, hi) = (
            &u[i * n..(i + 1) * n],
            &v_cmd[i * nv..(i + 1) * nv],
            &history[i * h..(i + 1) * h],
        );
        fly_kept(model, starts[i], ui, vi, hi, kept, o, stop).map(drop)
    };
    if b > 1 {
        out.par_chunks_mut(3 * t)
            .enumerate()
            .with_min_len(4)
            .try_for_each(run)
    } else {
        out.chunks_mut(3 * t).enumerate().try_for_each(run)
    }
}
