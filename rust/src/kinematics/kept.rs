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

/// UAVs flown side by side in one thread: a step of one UAV is a chain of dependent
/// multiplications, and [`LANES`] independent chains keep the core's pipelines full.
pub const LANES: usize = 4;

/// [`super::fly`] of `L` UAVs at once, keeping the `kept` states (`flights[l]`: its commands; `out[l]`: its rows),
/// step by step; the same bits as one at a time.
fn fly_kept_lanes<const L: usize>(
    model: &Model,
    starts: [State; L],
    flights: [Steps; L],
    kept: &Kept,
    out: &mut [&mut [f64]; L],
    n: usize,
    stop: &Stop,
) -> Result<()> {
    let mut s = starts;
    let mut j = 0;
    let mut finite = true;
    for k in 0..n {
        if k % POLL_STEPS == POLL_STEPS - 1 && stop.requested() {
            return Err(interrupted());
        }
        for f in &flights {
            finite &= f.u[k].is_finite();
        }
        while j < kept.steps.len() && kept.steps[j] == k {
            let r = kept.into[j];
            for l in 0..L {
                let p = if r > 0.0 {
                    flights[l].advance(&s[l], k, r)
                } else {
                    s[l]
                };
                out[l][3 * j..3 * j + 3].copy_from_slice(&[p.x, p.y, p.psi]);
            }
            j += 1;
        }
        for l in 0..L {
            s[l] = flights[l].advance(&s[l], k, model.dt);
        }
    }
    if !finite {
        return Err(Error::new("u", "contains NaN or infinity"));
    }
    while j < kept.steps.len() {
        for l in 0..L {
            out[l][3 * j..3 * j + 3].copy_from_slice(&[s[l].x, s[l].y, s[l].psi]);
        }
        j += 1;
    }
    Ok(())
}

/// A batch as [`super::fly_batch`], each UAV keeping the `kept` states: `out` is (B x T x 3)
/// for T kept states. Parallel over groups of [`LANES`] UAVs flown side by side.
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
    // The turn-rate commands are checked as they are flown (one pass over them, not two).
    for (name, values) in [("v_cmd", v_cmd), ("history", history)] {
        if !values.iter().all(|v| v.is_finite()) {
            return Err(Error::new(name, "contains NaN or infinity"));
        }
    }
    if t == 0 {
        return Ok(());
    }
    let flight = |i: usize| {
        Steps::new(
            model,
            &u[i * n..(i + 1) * n],
            &v_cmd[i * nv..(i + 1) * nv],
            &history[i * h..(i + 1) * h],
        )
    };
    // A full group flies side by side; a short one (the batch's last) one UAV at a time.
    let group = |(g, o): (usize, &mut [f64])| {
        let first = g * LANES;
        if o.len() == 3 * t * LANES {
            let mut rows: [&mut [f64]; LANES] = o
                .chunks_exact_mut(3 * t)
                .collect::<Vec<_>>()
                .try_into()
                .unwrap_or_else(|_| unreachable!());
            let starts = std::array::from_fn(|l| starts[first + l]);
            let flights = std::array::from_fn(|l| flight(first + l));
            return fly_kept_lanes(model, starts, flights, kept, &mut rows, n, stop);
        }
        o.chunks_exact_mut(3 * t)
            .enumerate()
            .try_for_each(|(l, row)| {
                fly_kept_lanes(
                    model,
                    [starts[first + l]],
                    [flight(first + l)],
                    kept,
                    &mut [row],
                    n,
                    stop,
                )
            })
    };
    if b > LANES {
        out.par_chunks_mut(3 * t * LANES)
            .enumerate()
            .try_for_each(group)
    } else {
        out.chunks_mut(3 * t * LANES)
            .enumerate()
            .try_for_each(group)
    }
}
