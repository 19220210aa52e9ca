"""Every command scenario: Approach 1 (stay) against Approach 2 (standby); see docs/model.md,
"Scenarios".

A scenario is a start formation followed by one distinct permutation of the command multiset
H. The functions here work on any transition-cost matrix ``C`` (``C[a, b]``: the time to
switch from formation a to b) and standby-cost vector ``c0`` (``c0[b]``: the time from the
standby point to formation b), or on K such pairs at once (one per UAV, plus the formation).
Approach 2 may also have a transition matrix ``C0`` of its own (``C0[a, b]``: the time of
command b after formation a; finite idle time, energy): ``t_0`` then varies by scenario.
Formations are numbered from 1, as in the thesis and the mission file.

A run is a plan of independent tasks (:func:`plan_scenarios`; docs/model.md, "Runs in
pieces"): they depend on the problem alone (by default about 10^8 scenarios each, or a number
of seeded Monte Carlo chunks), each carries everything it needs and a digest of its problem,
and running one (:func:`run_task`) is pure and releases the GIL. The statistics are the
tasks' folded in task order, here or through any executor: the same bits either way.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from . import _core
from ._validate import as_float_array, callback, finite_array, integer, real, representable, workers_count
from .errors import SdfastError

from .stats import (
    DEFAULT_MAX_SCENARIOS,
    _DELTA_BEYOND_RANGE,
    ScenarioStats,
    _problem,
    _within_limit,
    bin_edges,
    check_costs,
    check_histogram_memory,
    histogram_spec,
    stats_from_core,
)
from .tasks import plan_scenarios

def evaluate_scenarios(
    transition_costs: Any,
    standby_costs: Any,
    commands: Sequence[int],
    starts: Sequence[int] | None = None,
    *,
    max_scenarios: int = DEFAULT_MAX_SCENARIOS,
    sample: int | None = None,
    seed: int = 0,
    bins: int = 40,
    hist_range: tuple[float, float] = (-1.0, 1.0),
    workers: int | None = None,
    progress: Callable[[int, int], object] | None = None,
    executor: Any = None,
    tasks: int | None = None,
    checkpoint: Any = None,
) -> ScenarioStats:
    """Statistics of Approach 1 against Approach 2 over every scenario (or a sample).

    Parameters
    ----------
    transition_costs : array_like, shape (M, M) or (K, M, M)
        ``C[a, b]``, seconds to switch from formation a+1 to b+1 (Approach 1).
    standby_costs : array_like, shape (M,) or (K, M), or the shape of ``transition_costs``
        ``c0[b]``, seconds from the standby point to formation b+1 (Approach 2); or
        ``C0[a, b]``, Approach 2's seconds for command b+1 after formation a+1.
    commands : sequence of int
        The command multiset H (formations from 1).
    starts : sequence of int, optional
        Allowed start formations; default all.
    max_scenarios : int, keyword-only
        Exhaustive runs above this count raise ``SdfastError`` (with the count): sample instead.
    sample : int, optional, keyword-only
        Monte Carlo with this many uniform scenarios instead of the exhaustive run
        (reproducible from ``seed``); the result carries standard errors.
    bins, hist_range : keyword-only
        Histogram of Delta_time (plus underflow and overflow counts).
    workers : int, optional, keyword-only
        Threads (None or -1: every core). The result is bit-identical for any value.
    progress : callable, optional, keyword-only
        ``progress(done, total)`` between chunks of a long run (with an executor: tasks done).
    executor : optional, keyword-only
        Run the tasks of :func:`sdfast.plan_scenarios` through this object's order-preserving
        ``map`` (a ``concurrent.futures`` executor, ``distributed.Client.get_executor()``):
        the same bits as without one.
    tasks : int, optional, keyword-only
        With an executor or a checkpoint: about this many tasks (default: about 10^8
        scenarios or draws each). The same counts, histograms and extremes for any value.
    checkpoint : str or os.PathLike, optional, keyword-only
        A directory that keeps every finished task (created if missing; see
        :mod:`sdfast.checkpoint`): a run killed at any moment and started again with it skips
        the finished tasks, and gives the same bits as an uninterrupted run.

    Returns
    -------
    ScenarioStats
        For (K, M, M) costs every per-set field is an array of K; ``.select(k)`` gives set k.

    Raises
    ------
    TypeError
        Non-numeric costs, non-integer commands, a callback or executor of the wrong kind.
    SdfastError (a ValueError)
        Wrong shapes, negative or non-finite costs, an exhaustive run above ``max_scenarios``,
        a histogram over the memory budget, a checkpoint directory of another run.

    Examples
    --------
    >>> import sdfast
    >>> C = [[0, 2.0, 3.0], [2.0, 0, 1.0], [3.0, 1.0, 0]]   # seconds between formations
    >>> c0 = [1.0, 1.5, 2.0]                                  # seconds from the SD point
    >>> s = sdfast.evaluate_scenarios(C, c0, [1, 2, 3])
    >>> s.scenarios, round(s.delta_avg, 4), round(s.faster_share, 4)
    (18, 0.0932, 0.7222)
    >>> mc = sdfast.evaluate_scenarios(C, c0, [1, 2, 3], sample=10_000, seed=1)
    >>> mc.exact, mc.scenarios
    (False, 10000)
    """
    if executor is not None or checkpoint is not None or tasks is not None:
        plan = plan_scenarios(
            transition_costs, standby_costs, commands, starts,
            max_scenarios=max_scenarios, sample=sample, seed=seed, bins=bins, hist_range=hist_range, tasks=tasks,
        )  # fmt: skip
        return plan.run(executor, workers=workers, progress=progress, checkpoint=checkpoint)
    c, c0, single = check_costs(transition_costs, standby_costs)
    m = c.shape[1]
    h, s = _problem(commands, starts, m)
    hist = histogram_spec(bins, hist_range)
    edges = bin_edges(hist)
    n_workers = workers_count(workers)
    check_histogram_memory(hist[2], c.shape[0])
    progress = callback(progress, "progress")
    seed = integer(seed, "seed")
    if sample is not None:
        sample = integer(sample, "sample")
        if sample < 1:
            raise SdfastError(f"sample: expected a positive number of scenarios, got {sample}")
        raw = _core.scenario_stats((m, h, s), (c, c0), hist, sample, seed % 2**64, n_workers, progress)
        out = stats_from_core(raw, edges, exact=False)
    else:
        _within_limit(h, s, max_scenarios, "max_scenarios")
        raw = _core.scenario_stats((m, h, s), (c, c0), hist, None, 0, n_workers, progress)
        out = stats_from_core(raw, edges, exact=True)
    return out.select(0) if single else out


def scenario_table(
    transition_costs: Any,
    standby_costs: Any,
    commands: Sequence[int],
    starts: Sequence[int] | None = None,
    *,
    max_rows: int = 1_000_000,
) -> dict[str, np.ndarray]:
    """One row per scenario, in order (start ascending, then the permutations of H in
    lexicographic order): ``start`` (N,), ``sequence`` (N, L), ``tp`` and ``delta`` (N,) or
    (N, K), and ``t0`` (scalar or (K,); per row, like ``tp``, when Approach 2 has transition
    costs); formations numbered from 1. ``delta`` is NaN (undefined) in the pathological
    rows, where ``tp`` is 0 or below the smallest normal float, as the statistics leave them
    out.

    Parameters
    ----------
    transition_costs, standby_costs, commands, starts
        As in :func:`sdfast.evaluate_scenarios`.
    max_rows : int, keyword-only
        More scenarios than this are refused (the table is held in memory).

    Returns
    -------
    dict of ndarray
        ``start``, ``sequence``, ``tp``, ``delta``, ``t0``.

    Raises
    ------
    TypeError
        Non-numeric costs or non-integer commands.
    SdfastError (a ValueError)
        Wrong shapes or values, more than ``max_rows`` scenarios, a Delta beyond the float range.

    Examples
    --------
    >>> import sdfast
    >>> C = [[0, 2.0, 3.0], [2.0, 0, 1.0], [3.0, 1.0, 0]]   # seconds between formations
    >>> c0 = [1.0, 1.5, 2.0]                                  # seconds from the SD point
    >>> rows = sdfast.scenario_table(C, c0, [1, 2, 3])
    >>> rows["sequence"][0].tolist(), rows["tp"][:2].tolist(), rows["delta"][:2].tolist()
    ([1, 2, 3], [3.0, 4.0], [-0.5, -0.125])
    """
    c, c0, single = check_costs(transition_costs, standby_costs)
    m = c.shape[1]
    h, s = _problem(commands, starts, m)
    _within_limit(h, s, max_rows, "max_rows")
    rows = _core.scenario_rows((m, h, s), (c, c0))
    k = c.shape[0]
    tp = representable(rows["values"][:, :k], "transition_costs", "mission time")
    with np.errstate(over="ignore", invalid="ignore"):
        t0 = rows["values"][:, k:] if c0.ndim == 3 else c0 @ np.bincount(h, minlength=m)
    representable(t0, "standby_costs", "mission time")
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        regular = tp >= np.finfo(float).tiny  # as the engine: subnormal t_p counts as 0
        delta = np.where(regular, (tp - t0) / np.where(regular, tp, 1.0), np.nan)
    if not np.all(np.isfinite(delta[regular])):
        raise SdfastError(_DELTA_BEYOND_RANGE)
    out = {
        "start": rows["start"].astype(int) + 1,
        "sequence": rows["sequence"].astype(int) + 1,
        "tp": tp,
        "delta": delta,
        "t0": t0,
    }
    if single:
        out.update(tp=tp[:, 0], delta=delta[:, 0], t0=t0[:, 0] if t0.ndim == 2 else t0[0])
    return out


def mean_tp(transition_costs: Any, commands: Sequence[int], starts: Sequence[int] | None = None) -> Any:
    """Exact mean of Approach 1's time over every scenario, without enumerating them (see
    docs/model.md, "Scenarios"): a float for (M, M) costs, (K,) for (K, M, M).

    Parameters
    ----------
    transition_costs : array_like, shape (M, M) or (K, M, M)
        Approach 1's seconds between formations.
    commands : sequence of int
        The command multiset H (formations from 1).
    starts : sequence of int, optional
        Allowed start formations; default all.

    Returns
    -------
    float or ndarray, shape (K,)
        The mean of ``t_p`` over the scenarios, seconds.

    Raises
    ------
    TypeError
        Non-numeric costs or non-integer commands.
    SdfastError (a ValueError)
        Wrong shapes, negative or non-finite costs, bad formations.

    Examples
    --------
    >>> import sdfast
    >>> C = [[0, 2.0, 3.0], [2.0, 0, 1.0], [3.0, 1.0, 0]]   # seconds between formations
    >>> c0 = [1.0, 1.5, 2.0]                                  # seconds from the SD point
    >>> round(sdfast.mean_tp(C, [1, 2, 3]), 4)
    5.3333
    """
    c = as_float_array(transition_costs, "transition_costs")
    c, _, single = check_costs(c, np.zeros(c.shape[:-1]) if c.ndim >= 2 else np.zeros(0))
    h, s = _problem(commands, starts, c.shape[1])
    out = _core.scenario_mean_tp((c.shape[1], h, s), c)
    return float(out[0]) if single else out


def sufficient_speed(d_p: Any, d_0: Any, *, leader_speed: float) -> np.ndarray:
    """Thesis 3.19: Approach 2 is faster (``t_0 < t_p``) whenever
    ``max_speed > (d_p + d_0) / (d_p - d_0) * leader_speed``, with the distance sums ``d_p``
    (Approach 1) and ``d_0`` (Approach 2). Returns that bound; infinite when ``d_p <= d_0``
    (no speed guarantees it).

    Parameters
    ----------
    d_p, d_0 : array_like
        Distance sums of Approach 1 and Approach 2, metres (broadcast together).
    leader_speed : float, keyword-only
        The leader's speed, >= 0.

    Returns
    -------
    ndarray
        The follower speed above which Approach 2 is faster, m/s.

    Raises
    ------
    TypeError
        Non-numeric input.
    SdfastError (a ValueError)
        Negative, NaN or infinite distances or speed.

    Examples
    --------
    >>> import sdfast
    >>> sdfast.sufficient_speed([2.0, 1.0], [1.0, 1.0], leader_speed=5.0).tolist()
    [15.0, inf]
    """
    dp, d0 = finite_array(d_p, "d_p"), finite_array(d_0, "d_0")
    for name, v in (("d_p", dp), ("d_0", d0)):
        if np.any(v < 0):
            raise SdfastError(f"{name}: distances must be finite and >= 0")
    vl = real(leader_speed, "leader_speed", low=0.0)
    some = dp > d0
    # (d_p + d_0) / (d_p - d_0) as (1 + r) / (1 - r), r = d_0 / d_p < 1: no overflowing sum.
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        r = np.where(some, d0 / np.where(some, dp, 1.0), 0.0)
        bound = np.where(some, (1.0 + r) / (1.0 - r) * vl, np.inf)
    if np.any(some & ~np.isfinite(bound)):
        raise SdfastError("leader_speed: the bound is beyond the float range (d_0 within rounding of d_p)")
    return bound


#: Scenarios (or Monte Carlo draws) per task unless ``tasks=`` asks otherwise.
