//! Monte Carlo: uniform scenarios and Markov command chains, in seeded chunks.

use super::costs::Costs;
use super::problem::Problem;
use super::stats::{check_hist, HistSpec, Stats, StatsSink};
use crate::error::{fail, Result};
use crate::parallel::Run;
use rand::rngs::StdRng;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use std::ops::Range;

/// Monte Carlo statistics from `samples` uniform scenarios (uniform start, uniform shuffle of
/// H), reproducible from `seed` whatever the thread count or executor (see `plan`).
pub fn monte_carlo(
    p: &Problem,
    c: &Costs,
    h: &HistSpec,
    draws: Draws,
    run: Run,
) -> Result<Vec<Stats>> {
    super::plan::run_all(p, c, h, super::plan::Mode::Sampled(draws), run)
}

/// The uniform Monte Carlo's seeded chunks `chunks` (of [`CHUNK`] draws), folded in order.
pub(super) fn sample_range(
    p: &Problem,
    c: &Costs,
    h: &HistSpec,
    draws: Draws,
    chunks: Range<u64>,
    threads: &Run,
    on_chunk: &mut dyn FnMut(u64) -> Result<()>,
) -> Result<Vec<Stats>> {
    seeded_chunks(
        draws,
        chunks,
        h,
        || c.fresh_stats(p, h),
        |rng, n, sink| {
            let mut seq = p.sorted.clone();
            let mut tp = vec![0.0; c.width];
            for _ in 0..n {
                let start = p.starts[rng.random_range(0..p.starts.len())];
                seq.shuffle(rng);
                tp.iter_mut().for_each(|t| *t = 0.0);
                let mut prev = start;
                for &x in &seq {
                    tp.iter_mut().zip(c.tr(prev, x)).for_each(|(t, s)| *t += s);
                    prev = x;
                }
                sink.record(&tp);
            }
        },
        threads,
        on_chunk,
    )
}

/// How many draws, and the seed they come from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Draws {
    pub samples: u64,
    pub seed: u64,
}

/// Draws per seeded chunk, and chunks between two calls of the progress callback.
pub(super) const CHUNK: u64 = 1 << 14;
const CHUNKS_PER_STEP: u64 = 256;
/// Most commands a Markov Monte Carlo draws (samples x steps).
const MAX_CHAIN_COMMANDS: f64 = 1e10;

/// Monte Carlo chunks `chunks` of 2^14 draws, chunk i with an RNG seeded from `seed` and i,
/// merged in chunk order: reproducible whatever the thread count. `draw(rng, n, sink)`
/// records `n` samples. `on_chunk(draws)` runs after every 256 chunks (2^22 draws).
#[allow(clippy::too_many_arguments)]
fn seeded_chunks(
    draws: Draws,
    chunks: Range<u64>,
    h: &HistSpec,
    fresh: impl Fn() -> Vec<Stats> + Sync,
    draw: impl Fn(&mut StdRng, u64, &mut StatsSink) + Sync,
    threads: &Run,
    on_chunk: &mut dyn FnMut(u64) -> Result<()>,
) -> Result<Vec<Stats>> {
    check_hist(h)?;
    let Draws { samples, seed } = draws;
    let size = |chunk: u64| CHUNK.min(samples - chunk * CHUNK);
    let one = |chunk: u64| {
        let mut rng = StdRng::seed_from_u64(seed ^ chunk.wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let mut sink = StatsSink(fresh());
        draw(&mut rng, size(chunk), &mut sink);
        sink.0
    };
    let mut total = fresh();
    let mut first = chunks.start;
    while first < chunks.end {
        let last = (first + CHUNKS_PER_STEP).min(chunks.end);
        let per_chunk = threads.map_indices(first as usize..last as usize, |k| one(k as u64))?;
        for stats in &per_chunk {
            total.iter_mut().zip(stats).for_each(|(a, b)| a.merge(b));
        }
        on_chunk((first..last).map(size).sum())?;
        first = last;
    }
    Ok(total)
}

/// Check a row-stochastic `m x m` matrix (row-major): entries finite and >= 0, rows summing to 1.
pub fn check_transition(t: &[f64], m: usize) -> Result<()> {
    if t.len() != m * m {
        return fail(
            "transition",
            format!("expected ({m}, {m}) probabilities, got {} values", t.len()),
        );
    }
    for (a, row) in t.chunks(m).enumerate() {
        if let Some(b) = row.iter().position(|p| !(p.is_finite() && *p >= 0.0)) {
            return fail(
                format!("transition[{a}][{b}]"),
                format!("a probability must be finite and >= 0, got {}", row[b]),
            );
        }
        let sum: f64 = row.iter().sum();
        if (sum - 1.0).abs() > 1e-9 {
            return fail(
                format!("transition[{a}]"),
                format!("the row must sum to 1, got {sum}"),
            );
        }
    }
    Ok(())
}

/// A Markov command model: `transition` (M x M, row-major, rows summing to 1), and chains of
/// `steps` commands from formation `start` (0-based).
#[derive(Clone, Copy, Debug)]
pub struct Chain<'a> {
    pub transition: &'a [f64],
    pub start: usize,
    pub steps: usize,
}

/// Monte Carlo statistics of Markov command chains (`draws.samples` of them): each command
/// drawn from the current formation's row of the transition matrix.
/// Reproducible from `seed` whatever the thread count.
pub fn markov_monte_carlo(
    c: &Costs,
    chain: &Chain,
    h: &HistSpec,
    draws: Draws,
    mut run: Run,
) -> Result<Vec<Stats>> {
    let Chain {
        transition,
        start,
        steps,
    } = *chain;
    let m = c.m;
    check_transition(transition, m)?;
    if start >= m {
        return fail(
            "start",
            format!("formation {} does not exist (there are {m})", start + 1),
        );
    }
    if steps == 0 {
        return fail("steps", "at least one command is needed");
    }
    let commands = draws.samples as f64 * steps as f64;
    if commands > MAX_CHAIN_COMMANDS {
        return fail(
            "steps",
            format!(
                "{} chains of {steps} commands are {commands:.3e} commands to draw, more than \
                 {MAX_CHAIN_COMMANDS:e} (about a minute); take fewer samples or steps",
                draws.samples
            ),
        );
    }
    if !c.is_paired() {
        // t_0 = sum c0[h_k] varies with the chain: Approach 2 needs its transition matrix.
        return fail(
            "costs",
            "a Markov chain needs transition costs for both approaches",
        );
    }
    // Cumulative rows, infinite from the last positive entry on: a draw at the rounding
    // limit of the row sum still lands on a formation of positive probability.
    let mut cum = vec![0.0; m * m];
    for a in 0..m {
        let row = &transition[a * m..(a + 1) * m];
        let last = row.iter().rposition(|&p| p > 0.0).unwrap_or(m - 1);
        let mut acc = 0.0;
        for b in 0..m {
            acc += row[b];
            cum[a * m + b] = if b >= last { f64::INFINITY } else { acc };
        }
    }
    let fresh = || {
        (0..c.sets)
            .map(|_| Stats::new_paired(h))
            .collect::<Vec<_>>()
    };
    let threads = Run::threads(run.workers);
    let mut done = 0u64;
    let mut on_chunk = |n: u64| {
        done += n;
        run.report(done, draws.samples)
    };
    seeded_chunks(
        draws,
        0..draws.samples.div_ceil(CHUNK),
        h,
        fresh,
        |rng, n, sink| {
            let mut vals = vec![0.0; c.width];
            for _ in 0..n {
                vals.iter_mut().for_each(|v| *v = 0.0);
                let mut prev = start;
                for _ in 0..steps {
                    let u: f64 = rng.random();
                    let row = &cum[prev * m..(prev + 1) * m];
                    let next = row.iter().position(|&q| u < q).unwrap_or(m - 1);
                    vals.iter_mut()
                        .zip(c.tr(prev as u8, next as u8))
                        .for_each(|(v, s)| *v += s);
                    prev = next;
                }
                sink.record(&vals);
            }
        },
        &threads,
        &mut on_chunk,
    )
}
