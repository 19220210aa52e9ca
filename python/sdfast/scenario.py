"""Every command scenario: Approach 1 (stay) against Approach 2 (standby), SPEC section 3.

A scenario is a start formation followed by one distinct permutation of the command multiset
H. The functions here work on any transition-cost matrix ``C`` (``C[a, b]``: the time to
switch from formation a to b) and standby-cost vector ``c0`` (``c0[b]``: the time from the
standby point to formation b), or on K such pairs at once (one per UAV, plus the formation).
Approach 2 may also have a transition matrix ``C0`` of its own (``C0[a, b]``: the time of
command b after formation a; finite idle time, energy): ``t_0`` then varies by scenario.
Formations are numbered from 1, as in the thesis and the mission file.
"""

from __future__ import annotations

import math
import operator
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from . import _core
from ._validate import as_float_array

#: Exhaustive runs above this many scenarios are refused unless ``max_scenarios`` is raised.
DEFAULT_MAX_SCENARIOS = 2_000_000_000


def with_formation(costs: np.ndarray) -> np.ndarray:
    """Per-UAV costs (N, ...) followed by the formation's (N + 1, ...): the formation is ready
    when its last UAV arrives, so its cost is the maximum over UAVs."""
    return np.concatenate([costs, costs.max(axis=0)[None]])


def _formations(values: Any, name: str, m: int | None) -> list[int]:
    """1-based formation numbers -> 0-based ints, checked against M when known."""
    if isinstance(values, (str, bytes)) or not isinstance(values, Sequence | np.ndarray):
        raise TypeError(f"{name}: expected a sequence of formation numbers, got {type(values).__name__}")
    out = []
    for i, v in enumerate(values):
        if isinstance(v, bool):
            raise TypeError(f"{name}[{i}]: expected a formation number, got bool")
        try:
            n = operator.index(v)
        except TypeError:
            raise TypeError(f"{name}[{i}]: expected a formation number, got {v!r}") from None
        if n < 1 or (m is not None and n > m):
            limit = f"1..{m}" if m is not None else ">= 1"
            raise ValueError(f"{name}[{i}]: formation {n} does not exist (formations are numbered {limit})")
        out.append(n - 1)
    if not out:
        raise ValueError(f"{name}: at least one formation is needed")
    return out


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
    """
    h = _formations(commands, "commands", n_formations)
    m = n_formations if n_formations is not None else max(h) + 1
    s = range(m) if starts is None else set(_formations(starts, "starts", m))
    count = math.factorial(len(h))
    for n in Counter(h).values():
        count //= math.factorial(n)
    return len(s) * count


@dataclass(frozen=True, eq=False)
class ScenarioStats:
    """Statistics of one cost set (a UAV, or the formation) over the scenarios.

    ``delta_*`` leave out the pathological scenarios (``t_p = 0``, or below the smallest
    normal float, 2.2e-308, where ``1/t_p`` overflows) and are None when every
    scenario is pathological. ``t0`` is Approach 2's time (its mean when it varies by
    scenario, between ``t0_min`` and ``t0_max``). ``exact`` is False for Monte Carlo estimates, which carry
    standard errors. ``histogram`` counts Delta_time in ``bin_edges``, with an underflow
    count first and an overflow count last.
    """

    scenarios: int
    pathological: int
    t0: float
    tp_mean: float
    tp_min: float
    tp_max: float
    delta_avg: float | None
    delta_min: float | None
    delta_max: float | None
    faster_share: float
    histogram: np.ndarray
    bin_edges: np.ndarray
    exact: bool = True
    tp_mean_se: float | None = None
    delta_avg_se: float | None = None
    t0_min: float | None = None
    t0_max: float | None = None

    def as_dict(self) -> dict[str, Any]:
        out = asdict(self)
        out["histogram"] = self.histogram.tolist()
        out["bin_edges"] = self.bin_edges.tolist()
        return out


def _se(sq_sum: float, total: float, n: int) -> float | None:
    if n < 2:
        return None
    var = max(sq_sum / n - (total / n) ** 2, 0.0) * n / (n - 1)
    return math.sqrt(var / n)


def _stats(raw: dict[str, Any], edges: np.ndarray, exact: bool) -> ScenarioStats:
    n, path = int(raw["count"]), int(raw["pathological"])
    regular = n - path
    return ScenarioStats(
        scenarios=n,
        pathological=path,
        t0=float(raw["t0"]),
        tp_mean=raw["tp_sum"] / n,
        tp_min=float(raw["tp_min"]),
        tp_max=float(raw["tp_max"]),
        delta_avg=raw["delta_sum"] / regular if regular else None,
        delta_min=float(raw["delta_min"]) if regular else None,
        delta_max=float(raw["delta_max"]) if regular else None,
        faster_share=raw["faster"] / n,
        histogram=np.asarray(raw["hist"]),
        bin_edges=edges,
        exact=exact,
        tp_mean_se=None if exact else _se(raw["tp_sq_sum"], raw["tp_sum"], n),
        delta_avg_se=None if exact else _se(raw["delta_sq_sum"], raw["delta_sum"], regular),
        t0_min=float(raw["t0_min"]),
        t0_max=float(raw["t0_max"]),
    )


def _costs(transition_costs: Any, standby_costs: Any) -> tuple[np.ndarray, np.ndarray, bool]:
    c = as_float_array(transition_costs, "transition_costs")
    c0 = as_float_array(standby_costs, "standby_costs")
    single = c.ndim == 2
    # Approach 2 as a matrix: standby_costs has the dimensions of transition_costs.
    matrix = c0.ndim == c.ndim
    if single:
        c, c0 = c[None], c0[None]
    if c.ndim != 3 or c.shape[1] != c.shape[2] or c.shape[1] == 0 or c.shape[0] == 0:
        raise ValueError(f"transition_costs: expected shape (M, M) or (K, M, M), got {np.shape(transition_costs)}")
    want = c.shape if matrix else c.shape[:2]
    if c0.shape != want:
        vec, mat = (c.shape[1:2], c.shape[1:]) if single else (c.shape[:2], c.shape)
        raise ValueError(
            f"standby_costs: expected shape {vec} (a standby cost per formation) or {mat} "
            f"(Approach 2's transition costs), got {np.shape(standby_costs)}"
        )
    for name, arr in (("transition_costs", c), ("standby_costs", c0)):
        if not np.all(np.isfinite(arr)) or np.any(arr < 0):
            raise ValueError(f"{name}: every cost must be finite and >= 0")
    return np.ascontiguousarray(c), np.ascontiguousarray(c0), single


def _problem(commands: Any, starts: Any, m: int) -> tuple[list[int], list[int]]:
    h = _formations(commands, "commands", m)
    s = list(range(m)) if starts is None else sorted(set(_formations(starts, "starts", m)))
    return h, s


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
    progress: Callable[[int, int], object] | None = None,
) -> ScenarioStats | list[ScenarioStats]:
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
        Exhaustive runs above this count raise ``ValueError`` (with the count): sample instead.
    sample : int, optional, keyword-only
        Monte Carlo with this many uniform scenarios instead of the exhaustive run
        (reproducible from ``seed``); the result carries standard errors.
    bins, hist_range : keyword-only
        Histogram of Delta_time (plus underflow and overflow counts).
    progress : callable, optional, keyword-only
        ``progress(done, total)`` between chunks of an exhaustive run.

    Returns
    -------
    ScenarioStats, or a list of K of them for (K, M, M) costs.
    """
    c, c0, single = _costs(transition_costs, standby_costs)
    m = c.shape[1]
    h, s = _problem(commands, starts, m)
    if isinstance(bins, bool) or not isinstance(bins, int) or bins < 1:
        raise ValueError(f"bins: expected a positive integer, got {bins!r}")
    lo, hi = (float(v) for v in hist_range)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"hist_range: expected finite lo < hi, got {hist_range!r}")
    edges = np.linspace(lo, hi, bins + 1)
    if sample is not None:
        if isinstance(sample, bool) or not isinstance(sample, int) or sample < 1:
            raise ValueError(f"sample: expected a positive number of scenarios, got {sample!r}")
        if isinstance(seed, bool) or not isinstance(seed, int):
            raise TypeError(f"seed: expected an integer, got {type(seed).__name__}")
        raw = _core.scenario_monte_carlo(m, h, s, c, c0, sample, seed % 2**64, lo, hi, bins)
        out = [_stats(r, edges, exact=False) for r in raw]
    else:
        n = count_scenarios([x + 1 for x in h], [x + 1 for x in s], n_formations=m)
        if n > max_scenarios:
            raise ValueError(
                f"{n} scenarios exceed max_scenarios={max_scenarios}: raise max_scenarios, or pass "
                f"sample=N for a Monte Carlo estimate (mean_tp gives the exact mean of t_p)"
            )
        raw = _core.scenario_stats(m, h, s, c, c0, lo, hi, bins, progress)
        out = [_stats(r, edges, exact=True) for r in raw]
    return out[0] if single else out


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
    costs); formations numbered from 1."""
    c, c0, single = _costs(transition_costs, standby_costs)
    m = c.shape[1]
    h, s = _problem(commands, starts, m)
    n = count_scenarios([x + 1 for x in h], [x + 1 for x in s], n_formations=m)
    if n > max_rows:
        raise ValueError(f"{n} scenarios exceed max_rows={max_rows}: use evaluate_scenarios for statistics")
    start, seq, tp = _core.scenario_rows(m, h, s, c, c0)
    k = c.shape[0]
    if c0.ndim == 3:
        tp, t0 = tp[:, :k], tp[:, k:]
    else:
        t0 = c0 @ np.bincount(h, minlength=m)
    with np.errstate(divide="ignore", invalid="ignore"):
        regular = tp >= np.finfo(float).tiny  # as the engine: subnormal t_p counts as 0
        delta = np.where(regular, (tp - t0) / np.where(regular, tp, 1.0), np.nan)
    out = {"start": start.astype(int) + 1, "sequence": seq.astype(int) + 1, "tp": tp, "delta": delta, "t0": t0}
    if single:
        out.update(tp=tp[:, 0], delta=delta[:, 0], t0=t0[:, 0] if t0.ndim == 2 else t0[0])
    return out


def mean_tp(transition_costs: Any, commands: Sequence[int], starts: Sequence[int] | None = None) -> float | np.ndarray:
    """Exact mean of Approach 1's time over every scenario, without enumerating them (SPEC 3)."""
    c = as_float_array(transition_costs, "transition_costs")
    c0 = np.zeros(c.shape[:-1]) if c.ndim >= 2 else np.zeros(0)
    c, c0, single = _costs(c, c0)
    h, s = _problem(commands, starts, c.shape[1])
    out = _core.scenario_mean_tp(c.shape[1], h, s, c, c0)
    return float(out[0]) if single else out


def sufficient_speed(d_p: Any, d_0: Any, *, leader_speed: float) -> np.ndarray:
    """Thesis 3.19: Approach 2 is faster (``t_0 < t_p``) whenever
    ``max_speed > (d_p + d_0) / (d_p - d_0) * leader_speed``, with the distance sums ``d_p``
    (Approach 1) and ``d_0`` (Approach 2). Returns that bound; infinite when ``d_p <= d_0``
    (no speed guarantees it)."""
    dp, d0 = as_float_array(d_p, "d_p"), as_float_array(d_0, "d_0")
    if not (np.all(np.isfinite(dp)) and np.all(np.isfinite(d0)) and np.all(dp >= 0) and np.all(d0 >= 0)):
        raise ValueError("d_p, d_0: distances must be finite and >= 0")
    vl = float(leader_speed)
    if not (math.isfinite(vl) and vl >= 0):
        raise ValueError(f"leader_speed: must be finite and >= 0, got {leader_speed!r}")
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = np.where(dp > d0, (dp + d0) / np.where(dp > d0, dp - d0, 1.0) * vl, np.inf)
    return bound
