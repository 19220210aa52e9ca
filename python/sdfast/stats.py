"""The statistics of a scenario run and the checks every run shares: what the engine returns
(:class:`ScenarioStats`, from the core's sums), the validation of cost sets, commands and
histograms, exact scenario counts, and the memory budget of histograms (docs/model.md,
"Scenarios")."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields
from typing import Any, TypedDict

import numpy as np

from ._html import HtmlReport
from ._validate import as_float_array, formations, integer, json_value, real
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


@dataclass(frozen=True, eq=False, repr=False)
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


#: The most formations the engine takes (a formation is a byte in its permutations).
MAX_FORMATIONS = 255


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
    if c.shape[1] > MAX_FORMATIONS:
        raise SdfastError(f"transition_costs: at most {MAX_FORMATIONS} formations (M), got M = {c.shape[1]}")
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
