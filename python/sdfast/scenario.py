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

import concurrent.futures
import functools
import hashlib
import math
from collections import Counter
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, fields
from typing import Any, TypedDict

import numpy as np

from ._html import HtmlReport
from . import _core
from .checkpoint import Checkpoint
from ._validate import (
    as_float_array,
    callback,
    representable,
    finite_array,
    formations,
    integer,
    json_value,
    real,
    workers_count,
)
from .errors import SdfastError

#: The most histogram bins (8 bytes each per cost set and per task).
MAX_BINS = 10_000_000
#: The memory a run's histograms may take (bytes), and what each bin of each cost set takes
#: at most (measured: 40-220 bytes for 10^6-10^7 bins, one to three sets, one or two threads:
#: a histogram per set in each running task and in the chunk's tasks waiting to be folded).
HISTOGRAM_BUDGET = 2 * 2**30
BYTES_PER_BIN = 220


def check_histogram_memory(bins: int, sets: int) -> None:
    """Refuse histograms whose memory would exceed the budget, with the figure they need."""
    per_bin = BYTES_PER_BIN
    need = (bins + 2) * sets * per_bin
    if need > HISTOGRAM_BUDGET:
        raise SdfastError(
            f"bins: {bins:,} bins x {sets} cost sets need about {need / 2**30:.1f} GiB (about {per_bin:,} bytes "
            f"per bin and set), over the {HISTOGRAM_BUDGET / 2**30:g} GiB budget; use fewer bins"
        )


#: Exhaustive runs above this many scenarios are refused unless ``max_scenarios`` is raised.
DEFAULT_MAX_SCENARIOS = 2_000_000_000


def count_text(n: int) -> str:
    """A scenario count for people: exact up to 10^15, else ``about 4.3e429`` (from the
    count's bits: a count of any size, without converting it to decimal)."""
    if n <= 10**15:
        return str(n)
    shift = max(0, n.bit_length() - 64)
    exponent10 = math.log10(n >> shift) + shift * math.log10(2)
    digits = math.floor(exponent10)
    return f"about {10 ** (exponent10 - digits):.1f}e{digits}"


class EngineOptions(TypedDict, total=False):
    """The scenario engine's keyword options, as :func:`evaluate_scenarios` takes them; the
    analyses that enumerate scenarios pass them on."""

    max_scenarios: int
    sample: int | None
    seed: int
    bins: int
    hist_range: tuple[float, float]
    workers: int | None
    progress: Callable[[int, int], object] | None
    executor: Any
    tasks: int | None
    checkpoint: Any


def count_scenarios(commands: Sequence[int], starts: Sequence[int] | None = None, *, n_formations: int | None = None) -> int:
    """Exact number of scenarios ``N_s = M_s * L! / prod_j n_j!`` (thesis Appendix A).

    Parameters
    ----------
    commands : sequence of int
        The command multiset H, formations numbered from 1.
    starts : sequence of int, optional
        Allowed start formations; default every formation (``n_formations`` of them, or the
        largest formation in ``commands``).

    Returns
    -------
    int
        A Python int of any size.

    Raises
    ------
    TypeError
        Non-integer commands or starts.
    SdfastError (a ValueError)
        Formations below 1, an empty command list, or integers beyond 64 bits.

    Examples
    --------
    The thesis' Example 4: H = (1, 1, 2, 3) from any of its 3 formations, or from formation 1.

    >>> import sdfast
    >>> sdfast.count_scenarios([1, 1, 2, 3]), sdfast.count_scenarios([1, 1, 2, 3], [1])
    (36, 12)
    """
    if n_formations is not None:
        n_formations = integer(n_formations, "n_formations", low=1)
    h = formations(commands, "commands", n_formations)
    m = n_formations if n_formations is not None else max(h) + 1
    count = m if starts is None else len(set(formations(starts, "starts", m)))
    return count * _multinomial(h)


@dataclass(frozen=True, eq=False)
class ScenarioStats(HtmlReport):
    """Statistics of the scenarios for one cost set (a UAV, or the formation), or for K cost
    sets at once: then every per-set field is an array of K (``histogram``: (K, bins + 2)),
    :meth:`select` gives one set's statistics and :meth:`per_set` all of them.

    ``delta_*`` leave out the pathological scenarios (``t_p = 0``, or below the smallest
    normal float, 2.2e-308, where ``1/t_p`` overflows) and are None (NaN in arrays) when every
    scenario is pathological. ``t0`` is Approach 2's time (its mean when it varies by scenario,
    between ``t0_min`` and ``t0_max``). ``exact`` is False for Monte Carlo estimates, which
    carry standard errors (None, NaN in arrays, below two samples or when the squared
    times are beyond the float range). ``histogram`` counts Delta_time in ``bin_edges``, with an underflow
    count first and an overflow count last.

    Attributes
    ----------
    scenarios : int
        Scenarios counted (or drawn).
    t0, tp_mean, tp_min, tp_max : float or ndarray
        Approach 2's time (its mean when it varies), Approach 1's mean and extremes, seconds.
    delta_avg, delta_min, delta_max : float, ndarray or None
        Mean and extremes of ``Delta_time = 1 - t0/tp`` over the regular scenarios.
    faster_share : float or ndarray
        Share of scenarios with ``t0 < tp``.
    pathological : int or ndarray
        Scenarios left out of the Delta statistics (``tp = 0``).
    histogram, bin_edges : ndarray
        Counts of Delta_time per bin, with underflow and overflow counts at the ends.
    exact : bool
        False for Monte Carlo estimates, which carry ``tp_mean_se`` and ``delta_avg_se``.

    Examples
    --------
    >>> import sdfast
    >>> C = [[0, 2.0, 3.0], [2.0, 0, 1.0], [3.0, 1.0, 0]]   # seconds between formations
    >>> c0 = [1.0, 1.5, 2.0]                                  # seconds from the SD point
    >>> s = sdfast.evaluate_scenarios(C, c0, [1, 2, 3])
    >>> s.scenarios, s.t0, round(s.tp_mean, 4), round(s.delta_avg, 4)
    (18, 4.5, 5.3333, 0.0932)
    """

    scenarios: int
    pathological: Any
    t0: Any
    tp_mean: Any
    tp_min: Any
    tp_max: Any
    delta_avg: Any
    delta_min: Any
    delta_max: Any
    faster_share: Any
    histogram: np.ndarray
    bin_edges: np.ndarray
    exact: bool = True
    tp_mean_se: Any = None
    delta_avg_se: Any = None
    t0_min: Any = None
    t0_max: Any = None

    @property
    def sets(self) -> int | None:
        """K for the statistics of K cost sets, None for one."""
        return None if self.histogram.ndim == 1 else self.histogram.shape[0]

    def select(self, k: int) -> ScenarioStats:
        """Cost set k's statistics (of K), with Python scalars and None where undefined."""
        if self.sets is None:
            raise SdfastError("k: these are the statistics of one cost set")
        k = integer(k, "k")
        if not -self.sets <= k < self.sets:
            raise SdfastError(f"k: expected a cost set in 0..{self.sets - 1}, got {k}")

        def one(v: Any) -> Any:
            if not isinstance(v, np.ndarray):
                return v
            x = v[k].item()
            return None if isinstance(x, float) and math.isnan(x) else x

        out = {f.name: one(getattr(self, f.name)) for f in fields(self) if f.name not in ("histogram", "bin_edges")}
        return ScenarioStats(**out, histogram=self.histogram[k], bin_edges=self.bin_edges)

    def per_set(self) -> list[ScenarioStats]:
        """Every cost set's statistics, :meth:`select` for k = 0..K-1."""
        if self.sets is None:
            raise SdfastError("k: these are the statistics of one cost set")
        return [self.select(k) for k in range(self.sets)]

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: lists for arrays, None for undefined values."""

        def plain(v: Any) -> Any:
            if isinstance(v, np.ndarray):
                return [plain(x) for x in v.tolist()] if v.ndim else plain(v.item())
            if isinstance(v, list):
                return [plain(x) for x in v]
            return json_value(v)

        return {f.name: plain(getattr(self, f.name)) for f in fields(self)}


_DELTA_BEYOND_RANGE = (
    "standby_costs: Delta_time = 1 - t0/tp (or its sums and squares over the scenarios) is beyond "
    "the float range: the two approaches' times differ by a factor near 1e154 or more"
)


def _se(sq_sum: np.ndarray, total: np.ndarray, n: np.ndarray) -> np.ndarray:
    """Standard errors of means from sums: NaN (None in one set's statistics) below two
    samples, and where the sum of squares is beyond the float range (values above ~1e150)."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        var = np.maximum(sq_sum / n - (total / n) ** 2, 0.0) * n / (n - 1)
        se = np.sqrt(var / n)
        return np.where((n >= 2) & np.isfinite(se), se, np.nan)


def stats_from_core(raw: dict[str, np.ndarray], edges: np.ndarray, exact: bool) -> ScenarioStats:
    """The statistics of K cost sets from the core's sums (arrays of K)."""
    for key, name in (("tp_sum", "transition_costs"), ("tp_max", "transition_costs"), ("t0", "standby_costs"), ("t0_max", "standby_costs")):
        if not np.all(np.isfinite(raw[key])):
            raise SdfastError(f"{name}: mission times (or their sums over the scenarios) beyond the float range (about 1.8e308)")
    n = raw["count"].astype(float)
    regular = n - raw["pathological"]
    ratios = [raw["delta_sum"], raw["delta_min"]] + ([] if exact else [raw["delta_sq_sum"]])
    if not all(np.all(np.isfinite(v[regular > 0])) for v in ratios):
        raise SdfastError(_DELTA_BEYOND_RANGE)
    with np.errstate(divide="ignore", invalid="ignore"):
        defined = regular > 0
        delta_avg = np.where(defined, raw["delta_sum"] / regular, np.nan)
    return ScenarioStats(
        scenarios=int(raw["count"][0]),
        pathological=raw["pathological"].astype(np.int64),
        t0=raw["t0"],
        tp_mean=raw["tp_sum"] / n,
        tp_min=raw["tp_min"],
        tp_max=raw["tp_max"],
        delta_avg=delta_avg,
        delta_min=np.where(defined, raw["delta_min"], np.nan),
        delta_max=np.where(defined, raw["delta_max"], np.nan),
        faster_share=raw["faster"] / n,
        histogram=raw["hist"].astype(np.int64),
        bin_edges=edges,
        exact=exact,
        tp_mean_se=None if exact else _se(raw["tp_sq_sum"], raw["tp_sum"], n),
        delta_avg_se=None if exact else _se(raw["delta_sq_sum"], raw["delta_sum"], regular),
        t0_min=raw["t0_min"],
        t0_max=raw["t0_max"],
    )


def check_costs(transition_costs: Any, standby_costs: Any) -> tuple[np.ndarray, np.ndarray, bool]:
    """Cost sets as the engine takes them: C (K, M, M), and c0 (K, M) or C0 (K, M, M); and
    whether one set (2-D ``transition_costs``) was given. The core checks the values."""
    c = as_float_array(transition_costs, "transition_costs")
    c0 = as_float_array(standby_costs, "standby_costs")
    single = c.ndim == 2
    # Approach 2 as a matrix: standby_costs has the dimensions of transition_costs.
    matrix = c0.ndim == c.ndim
    if single:
        c, c0 = c[None], c0[None]
    if c.ndim != 3 or c.shape[1] != c.shape[2] or c.shape[1] == 0 or c.shape[0] == 0:
        raise SdfastError(f"transition_costs: expected shape (M, M) or (K, M, M), got {np.shape(transition_costs)}")
    want = c.shape if matrix else c.shape[:2]
    if c0.shape != want:
        vec, mat = (c.shape[1:2], c.shape[1:]) if single else (c.shape[:2], c.shape)
        raise SdfastError(
            f"standby_costs: expected shape {vec} (a standby cost per formation) or {mat} "
            f"(Approach 2's transition costs), got {np.shape(standby_costs)}"
        )
    return np.ascontiguousarray(c), np.ascontiguousarray(c0), single


def _problem(commands: Any, starts: Any, m: int) -> tuple[list[int], list[int]]:
    h = formations(commands, "commands", m)
    s = list(range(m)) if starts is None else sorted(set(formations(starts, "starts", m)))
    return h, s


def _within_limit(h: list[int], s: list[int], limit: Any, name: str) -> int:
    """The exact scenario count of 0-based commands ``h`` and starts ``s``, refused above
    ``limit``; a long H far above it is refused from a logarithm alone (its exact count would
    take seconds)."""
    limit = integer(limit, name)
    log10_count = math.log10(len(s)) + (math.lgamma(len(h) + 1) - sum(math.lgamma(n + 1) for n in Counter(h).values())) / math.log(10)
    if len(h) > 10_000 and log10_count > math.log10(max(limit, 1)) + 1:
        exponent = math.floor(log10_count)
        shown = f"about {10 ** (log10_count - exponent):.1f}e{exponent}"
    else:
        n = len(s) * _multinomial(h)
        if n <= limit:
            return n
        shown = count_text(n)
    hint = "use evaluate_scenarios for statistics" if name == "max_rows" else "or pass sample=N for a Monte Carlo estimate"
    raise SdfastError(f"{name}: {shown} scenarios exceed {name}={limit}: raise {name}, {hint}")


def _multinomial(h: list[int]) -> int:
    """``L! / prod n_j!``, as a product of binomials (far faster than factorials for long H)."""
    count, placed = 1, 0
    for n in Counter(h).values():
        placed += n
        count *= math.comb(placed, n)
    return count


#: Largest |bound| of a Delta_time histogram (Delta_time = 1 - t0/tp is at most 1).
HIST_LIMIT = 1e12


def histogram_spec(bins: Any, hist_range: Any) -> tuple[float, float, int]:
    """``(lo, hi, bins)`` of a Delta_time histogram."""
    bins = integer(bins, "bins")
    if not 1 <= bins <= MAX_BINS:
        raise SdfastError(f"bins: expected 1..{MAX_BINS:,} bins, got {bins}")
    try:
        lo_, hi_ = hist_range
    except (TypeError, ValueError):
        raise TypeError(f"hist_range: expected (lo, hi), got {hist_range!r}") from None
    lo, hi = real(lo_, "hist_range[0]"), real(hi_, "hist_range[1]")
    if not lo < hi:
        raise SdfastError(f"hist_range: expected finite lo < hi, got {hist_range!r}")
    # Edges are rounded to 12 decimals (see bin_edges): they must stay distinct and finite.
    if max(abs(lo), abs(hi)) > HIST_LIMIT or (hi - lo) / bins < 1e-10:
        raise SdfastError(
            f"hist_range: expected bounds within +-{HIST_LIMIT:g} and bins at least 1e-10 wide "
            f"(Delta_time is at most 1), got {hist_range!r} with {bins} bins"
        )
    return lo, hi, bins


def bin_edges(hist: tuple[float, float, int]) -> np.ndarray:
    """The ``bins + 1`` edges of a ``(lo, hi, bins)`` histogram, rounded to 12 decimals so
    that they read as written (-0.65, not -0.6499999999999999)."""
    lo, hi, bins = hist
    return np.round(np.linspace(lo, hi, bins + 1), 12)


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
SCENARIOS_PER_TASK: int = _core.PIECE_SCENARIOS


@dataclass(frozen=True, eq=False)
class ScenarioTask:
    """One task of a :class:`ScenarioPlan`: picklable, run by :func:`run_task`.

    Attributes
    ----------
    index : int
        Its place in the plan.
    digest : str
        The plan's digest.
    problem, costs, hist, sample, piece
        Its inputs: the problem (M, H, starts), the cost sets, the histogram, the Monte Carlo
        size and seed (None: exhaustive), and its range of command-prefix tasks or chunks.

    Examples
    --------
    >>> import sdfast
    >>> C = [[0, 2.0, 3.0], [2.0, 0, 1.0], [3.0, 1.0, 0]]
    >>> plan = sdfast.plan_scenarios(C, [1.0, 1.5, 2.0], [1, 2, 3], tasks=2)
    >>> plan.tasks[0].index, plan.tasks[0].digest == plan.digest
    (0, True)
    """

    index: int
    digest: str
    problem: tuple[int, list[int], list[int]]
    costs: tuple[np.ndarray, np.ndarray]
    hist: tuple[float, float, int]
    sample: tuple[int, int] | None
    piece: tuple[int, int]


@dataclass(frozen=True)
class PartialStats:
    """A task's statistics (plain bytes), with the task's index and its plan's digest.

    Attributes
    ----------
    index : int
    digest : str
    stats : bytes
        Every sum, extreme, count and bin of every cost set (little-endian).

    Examples
    --------
    >>> import sdfast
    >>> C = [[0, 2.0, 3.0], [2.0, 0, 1.0], [3.0, 1.0, 0]]
    >>> plan = sdfast.plan_scenarios(C, [1.0, 1.5, 2.0], [1, 2, 3], tasks=2)
    >>> part = sdfast.run_task(plan.tasks[1])
    >>> part.index, part.digest == plan.digest, isinstance(part.stats, bytes)
    (1, True, True)
    """

    index: int
    digest: str
    stats: bytes


def run_task(task: ScenarioTask, workers: int | None = None, progress: Callable[[int, int], object] | None = None) -> PartialStats:
    """Run one task (GIL released; ``workers`` caps its threads, None: every core).

    Parameters
    ----------
    task : ScenarioTask
        One of :attr:`sdfast.ScenarioPlan.tasks`.
    workers : int, optional
        Threads (None or -1: every core).
    progress : callable, optional
        ``progress(done, total)`` within the task.

    Returns
    -------
    PartialStats
        The task's statistics as bytes, for :meth:`sdfast.ScenarioPlan.merge`.

    Raises
    ------
    TypeError
        Not a ScenarioTask.
    SdfastError (a ValueError)
        A task whose inputs do not hold together (named by its index).

    Examples
    --------
    >>> import sdfast
    >>> C = [[0, 2.0, 3.0], [2.0, 0, 1.0], [3.0, 1.0, 0]]   # seconds between formations
    >>> c0 = [1.0, 1.5, 2.0]                                  # seconds from the SD point
    >>> plan = sdfast.plan_scenarios(C, c0, [1, 2, 3], tasks=2)
    >>> parts = [sdfast.run_task(t) for t in plan.tasks]
    >>> round(plan.merge(parts).delta_avg, 4)
    0.0932
    """
    if not isinstance(task, ScenarioTask):
        raise TypeError(f"task: expected a ScenarioTask, got {type(task).__name__}")
    n = workers_count(workers)
    progress = callback(progress, "progress")
    # Arrays that travelled (pickled, or as a cluster's buffers) may arrive unaligned.
    c, c0 = (np.require(a, np.float64, ["C", "A"]) for a in task.costs)
    try:
        raw = _core.run_piece(task.problem, (c, c0), task.hist, task.sample, task.piece, n, progress)
    except SdfastError as exc:
        raise SdfastError(f"task {task.index}: {exc}") from None
    return PartialStats(task.index, task.digest, raw)


@dataclass(frozen=True, eq=False)
class ScenarioPlan:
    """The tasks of one run and how to fold their results.

    ``tasks`` run in any order anywhere (:func:`run_task`); :meth:`merge` checks that every
    task's result is there exactly once and from this plan, then folds them in task order.

    Attributes
    ----------
    digest : str
        BLAKE2b of everything that defines the run.
    tasks : tuple of ScenarioTask
    scenarios : int
        Scenarios (or draws) of the run.
    exact : bool
        False for a Monte Carlo run.
    single : bool
        True for one cost set (scalar statistics).

    Examples
    --------
    >>> import sdfast
    >>> C = [[0, 2.0, 3.0], [2.0, 0, 1.0], [3.0, 1.0, 0]]
    >>> plan = sdfast.plan_scenarios(C, [1.0, 1.5, 2.0], [1, 2, 3], tasks=2)
    >>> stats = plan.run()                      # here, one task after another
    >>> round(stats.delta_avg, 4)
    0.0932
    """

    digest: str
    tasks: tuple[ScenarioTask, ...]
    scenarios: int
    exact: bool
    single: bool

    def merge(self, partials: Iterable[PartialStats]) -> ScenarioStats:
        """The run's statistics from every task's :class:`PartialStats`, in any order."""
        by_index: dict[int, PartialStats] = {}
        for p in partials:
            if not isinstance(p, PartialStats):
                raise TypeError(f"partials: expected PartialStats, got {type(p).__name__}")
            if p.digest != self.digest:
                raise SdfastError(f"partials: task {p.index} belongs to another run (digest {p.digest[:12]}..., this plan's is {self.digest[:12]}...)")
            if p.index in by_index:
                raise SdfastError(f"partials: task {p.index} is there twice")
            if not 0 <= p.index < len(self.tasks):
                raise SdfastError(f"partials: task {p.index} is not in this plan of {len(self.tasks)} tasks")
            by_index[p.index] = p
        missing = [i for i in range(len(self.tasks)) if i not in by_index]
        if missing:
            shown = ", ".join(map(str, missing[:10])) + (", ..." if len(missing) > 10 else "")
            raise SdfastError(f"partials: {len(missing)} of {len(self.tasks)} tasks missing ({shown})")
        hist = self.tasks[0].hist
        raw = _core.merge_pieces(hist, [by_index[i].stats for i in range(len(self.tasks))])
        out = stats_from_core(raw, bin_edges(hist), exact=self.exact)
        return out.select(0) if self.single else out

    def run(
        self,
        executor: Any = None,
        *,
        workers: int | None = None,
        progress: Callable[[int, int], object] | None = None,
        checkpoint: Any = None,
    ) -> ScenarioStats:
        """Every task through ``executor`` (a ``concurrent.futures`` executor,
        ``distributed.Client.get_executor()``, or any object with an order-preserving
        ``map``), or here one after another when None, then :meth:`merge`.
        ``progress(tasks done, tasks)`` after each task's result arrives.

        ``checkpoint``: a directory that keeps each finished task (see
        :class:`sdfast.checkpoint.Checkpoint`); run again with it, the finished tasks are
        skipped (and counted by ``progress`` from the start) and the result is the same bits.
        """
        progress = callback(progress, "progress")
        store, partials = self.resume(checkpoint)
        todo = [t for t in self.tasks if t.index not in {p.index for p in partials}]
        if progress is not None and partials:
            progress(len(partials), len(self.tasks))
        for p in self._results(todo, executor, workers, ordered=store is None):
            partials.append(p)
            if store is not None:
                store.save(p.index, p.stats)
            if progress is not None:
                progress(len(partials), len(self.tasks))
        return self.merge(partials)

    def resume(self, checkpoint: Any) -> tuple[Checkpoint | None, list[PartialStats]]:
        """The checkpoint directory of this plan (None without one) and the tasks it holds."""
        if checkpoint is None:
            return None, []
        store = Checkpoint(checkpoint, self.digest, len(self.tasks))
        return store, [PartialStats(i, self.digest, b) for i, b in sorted(store.finished().items())]

    @staticmethod
    def _results(tasks: list[ScenarioTask], executor: Any, workers: int | None, ordered: bool) -> Iterator[PartialStats]:
        """The tasks' results, in task order, or (``ordered`` False, with an executor that
        submits) as they finish, so that a checkpoint keeps every finished task."""
        if executor is None:
            yield from (run_task(t, workers) for t in tasks)
            return
        job = functools.partial(run_task, workers=workers)
        submit, mapper = getattr(executor, "submit", None), getattr(executor, "map", None)
        if not callable(mapper) and not callable(submit):
            raise TypeError(f"executor: expected an object with an order-preserving map, got {type(executor).__name__}")
        _refuse_forking(executor)
        if ordered or not callable(submit):
            yield from mapper(job, tasks)  # type: ignore[misc]
            return
        futures = [submit(job, t) for t in tasks]
        try:
            for fut in concurrent.futures.as_completed(futures):
                yield fut.result()
        finally:
            for fut in futures:
                fut.cancel()


def _refuse_forking(executor: Any) -> None:
    """A process pool that forks: its children inherit a thread pool without its threads, and
    the first parallel call in them would wait forever."""
    context = getattr(executor, "_mp_context", None)
    if context is not None and context.get_start_method() == "fork":
        raise SdfastError(
            "executor: a process pool that forks would hang on sdfast's threads; create it with "
            "mp_context=multiprocessing.get_context('spawn') (or 'forkserver')"
        )


def _digest(problem: tuple[int, list[int], list[int]], c: np.ndarray, c0: np.ndarray, hist: tuple[float, float, int], sample: tuple[int, int] | None, per_task: int) -> str:
    h = hashlib.blake2b(digest_size=20)
    h.update(repr(("sdfast-plan-1", problem, hist, sample, per_task, c.shape, c0.shape)).encode())
    h.update(np.ascontiguousarray(c, dtype="<f8").tobytes())
    h.update(np.ascontiguousarray(c0, dtype="<f8").tobytes())
    return h.hexdigest()


def plan_scenarios(
    transition_costs: Any,
    standby_costs: Any,
    commands: Sequence[int],
    starts: Sequence[int] | None = None,
    *,
    tasks: int | None = None,
    max_scenarios: int = DEFAULT_MAX_SCENARIOS,
    sample: int | None = None,
    seed: int = 0,
    bins: int = 40,
    hist_range: tuple[float, float] = (-1.0, 1.0),
) -> ScenarioPlan:
    """The tasks of :func:`sdfast.evaluate_scenarios` with the same arguments (the others
    are as there).

    Parameters
    ----------
    tasks : int, optional, keyword-only
        About this many tasks (default: about 10^8 scenarios or draws each). Other task
        sizes give the same counts, histograms and extremes, and sums equal to rounding.

    Returns
    -------
    ScenarioPlan
        The tasks, in order, with the plan's digest.

    Raises
    ------
    TypeError, SdfastError
        As :func:`sdfast.evaluate_scenarios`; also a plan of more than 2^24 tasks.

    Examples
    --------
    >>> import sdfast
    >>> C = [[0, 2.0, 3.0], [2.0, 0, 1.0], [3.0, 1.0, 0]]   # seconds between formations
    >>> c0 = [1.0, 1.5, 2.0]                                  # seconds from the SD point
    >>> plan = sdfast.plan_scenarios(C, c0, [1, 2, 3], tasks=2)
    >>> len(plan.tasks), plan.scenarios, plan.exact
    (2, 18, True)
    """
    c, c0, single = check_costs(transition_costs, standby_costs)
    m = c.shape[1]
    h, s = _problem(commands, starts, m)
    hist = histogram_spec(bins, hist_range)
    check_histogram_memory(hist[2], c.shape[0])
    seed = integer(seed, "seed")
    if sample is not None:
        sample = integer(sample, "sample")
        if sample < 1:
            raise SdfastError(f"sample: expected a positive number of scenarios, got {sample}")
        total = sample
        mode: tuple[int, int] | None = (sample, seed % 2**64)
    else:
        total = _within_limit(h, s, max_scenarios, "max_scenarios")
        mode = None
    if tasks is None:
        per_task = SCENARIOS_PER_TASK
    else:
        wanted = integer(tasks, "tasks")
        if wanted < 1:
            raise SdfastError(f"tasks: expected a positive number of tasks, got {wanted}")
        per_task = max(1, math.ceil(total / wanted))
    problem = (m, h, s)
    pieces = _core.plan_pieces(problem, mode, min(per_task, 2**64 - 1))
    digest = _digest(problem, c, c0, hist, mode, per_task)
    return ScenarioPlan(
        digest=digest,
        tasks=tuple(ScenarioTask(i, digest, problem, (c, c0), hist, mode, piece) for i, piece in enumerate(pieces)),
        scenarios=total,
        exact=mode is None,
        single=single,
    )
