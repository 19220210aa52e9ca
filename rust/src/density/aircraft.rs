//! Savings under densities and families with every flight priced by the aircraft model
//! (docs/model.md, "Slot densities"): the scenarios of the straight-line Monte Carlo (the same
//! chunks, seeds and draws), each switch's time that of a plan from the slot state to the
//! slot state, from one plan map (`crate::flight::PlanMap`) for the whole run.

use super::savings::{check_flights, chunk_rng, chunk_size, Formations, Part};
use super::DensitySavings;
use crate::error::{Error, Result};
use crate::flight::PlanMap;
use crate::parallel::{interrupted, Stop};
use rayon::prelude::*;
use std::collections::HashMap;

/// Most switches (scenarios x commands x UAVs x 2) one run may plan: the displacements are
/// held in memory before they are priced.
pub const MAX_SWITCHES: u64 = 1 << 24;

/// Per UAV and for the formation (a command lasts until its last UAV arrives).
#[derive(Debug, Default)]
pub struct AircraftSavings {
    pub uavs: Vec<DensitySavings>,
    pub formation: DensitySavings,
    /// Distinct switches priced (repeated displacements are planned once).
    pub switches: usize,
}

/// `samples` scenarios of `horizon` commands from `seed`, every UAV starting at `starts`
/// (Approach 1: from its last slot) or waiting at `standbys` (Approach 2), both row-major
/// n x d; each flight timed by `map` (+inf where no plan reaches, which is refused).
pub fn aircraft_monte_carlo(
    formations: &Formations,
    (starts, standbys): (&[f64], &[f64]),
    horizon: usize,
    map: &PlanMap,
    (samples, seed): (u64, u64),
    stop: &Stop,
) -> Result<AircraftSavings> {
    check_flights(formations, starts, standbys, horizon)?;
    let (n, d) = (formations.uavs(), formations.dim());
    if !(2..=3).contains(&d) {
        return Err(Error::new(
            "density",
            format!("the aircraft model flies 2-D or 3-D slots, got {d} coordinates"),
        ));
    }
    let per_scenario = (horizon * n * 2) as u64;
    if samples.saturating_mul(per_scenario) > MAX_SWITCHES {
        return Err(Error::new(
            "samples",
            format!(
                "{samples} scenarios of {horizon} commands for {n} UAVs are {} planned switches; \
                 the aircraft model's Monte Carlo plans at most {MAX_SWITCHES}",
                samples as u128 * per_scenario as u128
            ),
        ));
    }
    // The displacements, chunk by chunk: per scenario, command and UAV, from the standby
    // point then from the last slot.
    let chunks = samples.div_ceil(super::savings::CHUNK);
    let drawn: Vec<Vec<f64>> = (0..chunks)
        .into_par_iter()
        .map(|c| -> Result<Vec<f64>> {
            if stop.requested() {
                return Err(interrupted());
            }
            draw_chunk(
                formations,
                (starts, standbys),
                horizon,
                chunk_size(samples, c),
                chunk_rng(seed, c),
            )
        })
        .collect::<Result<_>>()?;
    // Each distinct displacement planned once (nodes densities repeat them), in first-seen
    // order so that the map's answers do not depend on the threads.
    let mut index: HashMap<[u64; 3], u32> = HashMap::new();
    let mut unique: Vec<f64> = Vec::new();
    let slots: Vec<Vec<u32>> = drawn
        .iter()
        .map(|chunk| {
            chunk
                .chunks(d)
                .map(|p| {
                    let mut key = [0u64; 3];
                    for (k, v) in key.iter_mut().zip(p) {
                        *k = (v + 0.0).to_bits();
                    }
                    *index.entry(key).or_insert_with(|| {
                        unique.extend_from_slice(p);
                        (unique.len() / d - 1) as u32
                    })
                })
                .collect()
        })
        .collect();
    drop(drawn);
    let times = map
        .times(&unique, d, &|| stop.requested())
        .ok_or_else(interrupted)?;
    if let Some(k) = times.iter().position(|t| !t.is_finite()) {
        return Err(Error::new(
            "density",
            format!(
                "no plan reaches the drawn slot at leader-frame displacement {:?} from its last \
                 slot or standby point (under the aircraft model's climb and speed limits)",
                &unique[k * d..(k + 1) * d]
            ),
        ));
    }
    let parts: Vec<Vec<Part>> = slots
        .par_iter()
        .map(|chunk| tally(chunk, &times, n, horizon))
        .collect();
    let mut total: Vec<Part> = (0..=n).map(|_| Part::new(0)).collect();
    for chunk in &parts {
        for (t, p) in total.iter_mut().zip(chunk) {
            t.merge(p);
        }
    }
    let mut out = AircraftSavings {
        uavs: vec![DensitySavings::default(); n],
        formation: DensitySavings::default(),
        switches: unique.len() / d,
    };
    for (o, p) in out.uavs.iter_mut().zip(&total) {
        p.finish(o)?;
    }
    total[n].finish(&mut out.formation)?;
    Ok(out)
}

/// One chunk's `count` scenarios: the displacements of every flight, flat, d per flight.
fn draw_chunk(
    formations: &Formations,
    (starts, standbys): (&[f64], &[f64]),
    horizon: usize,
    count: u64,
    mut rng: rand::rngs::StdRng,
) -> Result<Vec<f64>> {
    let (n, d) = (formations.uavs(), formations.dim());
    let mut out = Vec::with_capacity(count as usize * horizon * n * 2 * d);
    // By axis, as the samplers write them: slot i of the last command, then the new one.
    let mut slots = vec![vec![0.0; 2 * n]; d];
    let mut point = vec![0.0; d];
    for _ in 0..count {
        for (i, p) in starts.chunks(d).enumerate() {
            for (axis, &v) in slots.iter_mut().zip(p) {
                axis[i] = v;
            }
        }
        for _ in 0..horizon {
            formations.draw(&mut rng, &mut slots, n, &mut point)?;
            for (i, sd) in standbys.chunks(d).enumerate() {
                out.extend(slots.iter().zip(sd).map(|(axis, s)| axis[n + i] - s));
                out.extend(slots.iter().map(|axis| axis[n + i] - axis[i]));
            }
            for axis in &mut slots {
                axis.copy_within(n..2 * n, 0);
            }
        }
    }
    Ok(out)
}

/// Per UAV and for the formation, the chunk's scenarios from the flights' times.
fn tally(chunk: &[u32], times: &[f64], n: usize, horizon: usize) -> Vec<Part> {
    let scenarios = chunk.len() / (horizon * n * 2).max(1);
    let mut parts: Vec<Part> = (0..=n).map(|_| Part::new(scenarios as u64)).collect();
    let mut sums = vec![(0.0, 0.0); n + 1];
    for scenario in chunk.chunks(horizon * n * 2) {
        sums.fill((0.0, 0.0));
        for command in scenario.chunks(n * 2) {
            let (mut last0, mut lastp) = (0.0f64, 0.0f64);
            for (i, pair) in command.chunks(2).enumerate() {
                let (t0, tp) = (times[pair[0] as usize], times[pair[1] as usize]);
                sums[i].0 += t0;
                sums[i].1 += tp;
                last0 = last0.max(t0);
                lastp = lastp.max(tp);
            }
            sums[n].0 += last0;
            sums[n].1 += lastp;
        }
        for (p, &(t0, tp)) in parts.iter_mut().zip(&sums) {
            p.add(t0, tp);
        }
    }
    parts
}
