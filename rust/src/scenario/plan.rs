//! A run cut into pieces that any executor can run (threads here, processes, a cluster): the
//! pieces depend on the problem alone, each runs on its own from the problem's inputs, and
//! the run's statistics are the pieces' folded in piece order. The local run uses the same
//! pieces and the same fold, so every executor gives the same bits.

use super::columns::Kernel;
use super::costs::Costs;
use super::enumerate::{evaluate_range, plan_tasks, Shared};
use super::problem::Problem;
use super::sampling::{sample_range, Draws, CHUNK};
use super::stats::{HistSpec, Stats};
use crate::error::{fail, Result};
use crate::parallel::Run;

/// Scenarios (or draws) per piece unless asked otherwise: a few seconds of one core.
pub const PIECE_SCENARIOS: u64 = 100_000_000;

/// What a run computes: every scenario, or a seeded Monte Carlo sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mode {
    Exhaustive,
    Sampled(Draws),
}

/// One piece: tasks `first..last` of [`plan_tasks`] (exhaustive), or seeded chunks
/// `first..last` of [`CHUNK`] draws (sampled).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Piece {
    pub first: usize,
    pub last: usize,
}

/// The pieces of a run, in order, each of about `per_piece` scenarios (draws) or more: whole
/// tasks (chunks) grouped in order until they reach it.
pub fn plan_pieces(p: &Problem, mode: Mode, per_piece: u64) -> Result<Vec<Piece>> {
    if per_piece == 0 {
        return fail("scenarios_per_task", "must be at least 1");
    }
    let sizes: Vec<u128> = match mode {
        Mode::Exhaustive => plan_tasks(p).iter().map(|t| p.count_task(t)).collect(),
        // Every chunk but the last is full, so the pieces are arithmetic: no list of chunks
        // (10^14 draws are 6 * 10^9 chunks).
        Mode::Sampled(d) => return sampled_pieces(d.samples, per_piece),
    };
    let mut pieces = Vec::new();
    let (mut first, mut acc) = (0, 0u128);
    for (i, &n) in sizes.iter().enumerate() {
        acc = acc.saturating_add(n);
        if acc >= per_piece as u128 || i + 1 == sizes.len() {
            pieces.push(Piece { first, last: i + 1 });
            (first, acc) = (i + 1, 0);
        }
    }
    Ok(pieces)
}

/// Most pieces a plan may have: its list stays under 256 MiB.
pub const MAX_PIECES: u64 = 1 << 24;

/// The pieces of `samples` draws in chunks of [`CHUNK`]: `ceil(per_piece / CHUNK)` chunks
/// each, the last piece the rest (what grouping the chunks one by one gives).
fn sampled_pieces(samples: u64, per_piece: u64) -> Result<Vec<Piece>> {
    let chunks = samples.div_ceil(CHUNK);
    let per = per_piece.div_ceil(CHUNK);
    let count = chunks.div_ceil(per);
    if count > MAX_PIECES {
        return fail(
            "tasks",
            format!(
                "{samples} draws in pieces of {per_piece} make {count} pieces, more than the \
                 {MAX_PIECES} a plan may hold (ask for fewer tasks)"
            ),
        );
    }
    Ok((0..count)
        .map(|k| Piece {
            first: (k * per) as usize,
            last: ((k + 1) * per).min(chunks) as usize,
        })
        .collect())
}

/// One piece's statistics, one `Stats` per cost set, folded in order from fresh ones; its
/// progress `(done, piece's total)` after each chunk.
pub fn run_piece(
    p: &Problem,
    c: &Costs,
    h: &HistSpec,
    mode: Mode,
    piece: Piece,
    mut run: Run,
) -> Result<Vec<Stats>> {
    let threads = Run::threads(run.workers);
    let total = piece_size(p, mode, piece)?;
    let mut done = 0u64;
    let mut on_chunk = |n: u64| {
        done += n;
        run.report(done, total)
    };
    run_piece_with(p, c, h, mode, piece, &threads, &mut on_chunk, None)
}

fn piece_size(p: &Problem, mode: Mode, piece: Piece) -> Result<u64> {
    match mode {
        Mode::Exhaustive => {
            let n: u128 = piece_tasks(p, piece)?.iter().map(|t| p.count_task(t)).sum();
            Ok(u64::try_from(n).unwrap_or(u64::MAX))
        }
        Mode::Sampled(d) => {
            let (a, b) = (piece.first as u64 * CHUNK, piece.last as u64 * CHUNK);
            Ok(b.min(d.samples).saturating_sub(a))
        }
    }
}

/// The command-prefix tasks of an exhaustive piece.
fn piece_tasks(p: &Problem, piece: Piece) -> Result<Vec<super::enumerate::Task>> {
    let mut tasks = plan_tasks(p);
    if piece.first > piece.last || piece.last > tasks.len() {
        return fail(
            "task",
            format!(
                "no tasks {}..{} in this plan of {}",
                piece.first,
                piece.last,
                tasks.len()
            ),
        );
    }
    tasks.truncate(piece.last);
    Ok(tasks.split_off(piece.first))
}

/// `shared`: the run's tables for an exhaustive piece, if built already.
#[allow(clippy::too_many_arguments)]
fn run_piece_with(
    p: &Problem,
    c: &Costs,
    h: &HistSpec,
    mode: Mode,
    piece: Piece,
    threads: &Run,
    on_chunk: &mut dyn FnMut(u64) -> Result<()>,
    shared: Option<&Shared>,
) -> Result<Vec<Stats>> {
    if piece.first > piece.last {
        return fail(
            "task",
            format!("an empty range {}..{}", piece.first, piece.last),
        );
    }
    match mode {
        Mode::Exhaustive => {
            let tasks = piece_tasks(p, piece)?;
            evaluate_range(p, c, h, &tasks, threads, on_chunk, shared)
        }
        Mode::Sampled(d) => {
            let chunks = d.samples.div_ceil(CHUNK) as usize;
            if piece.last > chunks {
                return fail(
                    "task",
                    format!("no chunks {}..{} in this plan", piece.first, piece.last),
                );
            }
            sample_range(
                p,
                c,
                h,
                d,
                piece.first as u64..piece.last as u64,
                threads,
                on_chunk,
            )
        }
    }
}

/// Fold pieces' statistics in piece order (the run's statistics).
pub fn fold_pieces(parts: &[Vec<Stats>]) -> Result<Vec<Stats>> {
    let Some((first, rest)) = parts.split_first() else {
        return fail("partials", "no pieces to merge");
    };
    let mut total = first.clone();
    for part in rest {
        if part.len() != total.len() {
            return fail(
                "partials",
                "pieces of different runs: cost-set counts differ",
            );
        }
        total.iter_mut().zip(part).for_each(|(a, b)| a.merge(b));
    }
    Ok(total)
}

/// A whole run on this machine: every piece of `plan_pieces(p, mode, PIECE_SCENARIOS)` in
/// order, folded; progress `(done, total)` over the run.
pub fn run_all(
    p: &Problem,
    c: &Costs,
    h: &HistSpec,
    mode: Mode,
    mut run: Run,
) -> Result<Vec<Stats>> {
    let pieces = plan_pieces(p, mode, PIECE_SCENARIOS)?;
    let threads = Run::threads(run.workers);
    let total = match mode {
        Mode::Exhaustive => u64::try_from(p.count().unwrap_or(u128::MAX)).unwrap_or(u64::MAX),
        Mode::Sampled(d) => d.samples,
    };
    let mut done = 0u64;
    let mut on_chunk = |n: u64| {
        done += n;
        run.report(done, total)
    };
    // The tail table and the bins' levels once for every piece.
    let shared = match mode {
        Mode::Exhaustive => {
            super::stats::check_hist(h)?;
            Some(Shared::new(p, c, h, Kernel::from_env()))
        }
        Mode::Sampled(_) => None,
    };
    let mut parts = Vec::with_capacity(pieces.len());
    for &piece in &pieces {
        parts.push(run_piece_with(
            p,
            c,
            h,
            mode,
            piece,
            &threads,
            &mut on_chunk,
            shared.as_ref(),
        )?);
    }
    fold_pieces(&parts)
}
