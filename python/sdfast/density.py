"""Slots drawn from a continuous set (docs/model.md, "Slot densities"): a uniform box or
polygon, a Gaussian truncated to a box, or weighted nodes (the finite case), and the standby
point of such a density, by deterministic cubature feeding the weighted median solvers.

Examples
--------
>>> import sdfast
>>> sector = sdfast.density.polygon([[0, 0], [400, -100], [400, 100]])
>>> sd = sdfast.standby_for(sector)        # the spatial median, E|X - x| least
>>> sd.x.round(1).tolist()
[275.4, -0.0]
"""

from __future__ import annotations

from dataclasses import dataclass
from collections.abc import Callable
from typing import Any

import numpy as np

from . import _core
from ._result import OptimizeResult
from ._validate import MAX_COUNT32, choice, finite_array, integer, positive_float, speeds
from .errors import SdfastError
from .motion import move_time
from .standby import formation_standby, standby_point

OBJECTIVES = ("distance", "time")
#: Most Gauss-Legendre points per parameter of :meth:`Family.cubature`.
MAX_RULE = 256


@dataclass(frozen=True, eq=False)
class Density:
    """A probability density of one UAV's slot; make one with :func:`box`, :func:`polygon`,
    :func:`gaussian` or :func:`nodes`."""

    kind: str
    parts: tuple[np.ndarray, ...]
    dim: int

    def cubature(self, level: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Nodes ``(n, dim)`` and weights ``(n,)`` summing to 1 of cubature level ``level``:
        boxes and Gaussians split each axis into ``2**level`` cells with 3 Gauss-Legendre
        points each, polygons cut each triangle into ``4**level`` with 9 points each; nodes
        are themselves at every level."""
        level = integer(level, "level", low=0, high=MAX_COUNT32)
        r = _core.density_cubature(self.kind, self._lists(), self.dim, min(level, 2**31))
        return r["points"], r["weights"]

    def _lists(self) -> list[list[float]]:
        return [p.ravel().tolist() for p in self.parts]


# The constructor's argument that a fault of the density as a whole comes from.
_CULPRIT = {"gaussian": "sd", "box": "lo", "polygon": "vertices", "nodes": "weights"}


def _made(kind: str, parts: tuple[np.ndarray, ...], dim: int) -> Density:
    """The density, checked by the core (level 0 is cheap); a fault of the whole density is
    named by the constructor's argument it comes from."""
    density = Density(kind, parts, dim)
    try:
        density.cubature(0)
    except SdfastError as exc:
        head, _, rest = str(exc).partition(": ")
        if head != "density":
            raise
        raise SdfastError(f"{_CULPRIT[kind]}: the {kind} density: {rest}") from None
    return density


def _vector(value: Any, name: str) -> np.ndarray:
    arr = finite_array(value, name)
    if arr.ndim != 1 or arr.size == 0:
        raise SdfastError(f"{name}: expected a 1-D array of at least one number, got shape {arr.shape}")
    return arr


def box(lo: Any, hi: Any) -> Density:
    """Uniform over the box ``lo <= x <= hi`` (each axis; any dimension)."""
    a, b = _vector(lo, "lo"), _vector(hi, "hi")
    return _made("box", (a, b), a.size)


def polygon(vertices: Any) -> Density:
    """Uniform over a simple polygon, ``vertices`` (n, 2) in order (either orientation)."""
    v = finite_array(vertices, "vertices")
    if v.ndim != 2 or v.shape[1] != 2:
        raise SdfastError(f"vertices: expected shape (n, 2), got {v.shape}")
    return _made("polygon", (v,), 2)


def gaussian(mean: Any, sd: Any, *, lo: Any, hi: Any) -> Density:
    """Independent normal axes with ``mean`` and standard deviations ``sd``, truncated to the
    box ``lo <= x <= hi``."""
    parts = tuple(_vector(x, n) for x, n in ((mean, "mean"), (sd, "sd"), (lo, "lo"), (hi, "hi")))
    return _made("gaussian", parts, parts[2].size)


def nodes(points: Any, weights: Any = None) -> Density:
    """Point masses: ``points`` (n, D) with ``weights`` (n,) (default equal; any positive
    total): the finite model of the thesis."""
    p = finite_array(points, "points")
    if p.ndim != 2 or p.shape[0] == 0 or p.shape[1] == 0:
        raise SdfastError(f"points: expected shape (n, D) with n, D >= 1, got {p.shape}")
    w = np.ones(p.shape[0]) if weights is None else finite_array(weights, "weights")
    if w.shape != (p.shape[0],):
        raise SdfastError(f"weights: expected shape ({p.shape[0]},) (one per point), got {w.shape}")
    return _made("nodes", (p, w), p.shape[1])


class DensityStandbyResult(OptimizeResult):
    """Result of :func:`sdfast.standby_for`.

    Attributes
    ----------
    x : ndarray, shape (D,)
        The standby point.
    fun : float
        The objective there on the finest level's nodes: ``E |X - x|`` (m) or
        ``E tau(X - x)`` (s).
    gap : float
        The solver's certified gap on those nodes (the discrete problem).
    cubature_error : float
        ``|fun - fun of the level before|``, the estimate of the cubature's error (0 for
        nodes).
    level, nodes : int
        The finest cubature level taken and its number of nodes (0 and 0 for a uniform
        polygon's distance objective, which is solved in closed form).
    converged : bool
        Whether two levels agreed to ``tol`` before ``max_level`` or the node cap (closed
        form: whether the certified gap is within ``tol``).

    Examples
    --------
    >>> import sdfast
    >>> sector = sdfast.density.polygon([[0, 0], [400, -100], [400, 100]])
    >>> r = sdfast.standby_for(sector)
    >>> round(r.fun, 2), r.converged
    (91.27, True)
    """


def standby_for(
    density: Density,
    *,
    objective: str = "distance",
    leader_speed: float | None = None,
    max_speed: float | None = None,
    tol: float = 1e-6,
    max_level: int = 12,
) -> DensityStandbyResult:
    """The standby point of a slot density.

    ``objective="distance"``: the point of least expected distance ``E |X - x|`` (the
    spatial median of the density); ``"time"``: of least expected straight-line switch time
    ``E tau(X - x)`` (needs ``leader_speed`` and ``max_speed``). Cubature levels 0, 1, ...
    are solved until the objective of two in a row agrees to ``tol`` (relative), up to
    ``max_level`` (at least 1: two levels give the error estimate) or about 4 x 10^6 nodes.

    A uniform polygon's expected distance has a closed form (sums over its edges), so its
    spatial median is found by Newton's method on the exact objective instead: ``fun`` is
    exact, ``gap`` certified (``|grad| x`` the distance to the farthest vertex; the objective
    is convex) and ``cubature_error`` 0.

    Parameters
    ----------
    density : Density
        From :mod:`sdfast.density` (``box``, ``polygon``, ``gaussian``, ``nodes``).
    objective : {"distance", "time"}, keyword-only
    leader_speed, max_speed : float, optional, keyword-only
        Needed for the time objective.
    tol : float, keyword-only
        Relative agreement of two cubature levels.
    max_level : int, keyword-only
        The finest cubature level.

    Returns
    -------
    DensityStandbyResult

    Raises
    ------
    TypeError
        A density that is not an :class:`sdfast.density.Density`.
    SdfastError (a ValueError)
        Missing or bad speeds for the time objective, a non-positive ``tol``, a level out of
        range.

    Examples
    --------
    >>> import sdfast
    >>> sector = sdfast.density.polygon([[0, 0], [400, -100], [400, 100]])
    >>> sdfast.standby_for(sector).x.round(1).tolist()
    [275.4, -0.0]
    >>> sdfast.standby_for(sector, objective="time", leader_speed=5.0, max_speed=20.0).x.round(1).tolist()
    [311.7, 0.0]
    """
    if not isinstance(density, Density):
        raise TypeError(f"density: expected an sdfast.density.Density, got {type(density).__name__}")
    objective = choice(objective, "objective", OBJECTIVES)
    tol = positive_float(tol, "tol")
    max_level = integer(max_level, "max_level", low=1, high=MAX_COUNT32)
    pair = None
    if objective == "time":
        if leader_speed is None or max_speed is None:
            raise SdfastError("leader_speed: objective 'time' needs leader_speed and max_speed")
        vl, vm, _ = speeds(leader_speed, max_speed)
        pair = (vl, vm)
    r = _core.density_standby(density.kind, density._lists(), density.dim, objective, pair, tol, min(max_level, 64))
    return DensityStandbyResult(r)


def _run_size(horizon: Any, samples: Any, seed: Any, max_draws: Any, *, uavs: int, min_samples: int) -> tuple[int, int, int]:
    """A Monte Carlo's horizon, scenarios and seed, checked: at most ``max_draws`` drawn slots
    (``samples * horizon * uavs``), a seed below 2^64."""
    horizon = integer(horizon, "horizon", low=1)
    samples = integer(samples, "samples", low=min_samples)
    seed = integer(seed, "seed", low=0)
    max_draws = integer(max_draws, "max_draws", low=0)
    if samples * horizon * uavs > max_draws:
        raise SdfastError(
            f"samples: {samples} scenarios of {horizon} commands for {uavs} UAV(s) are "
            f"{samples * horizon * uavs} draws, more than max_draws = {max_draws}"
        )
    if seed >= 2**64:
        raise SdfastError(f"seed: must be below 2^64, got {seed}")
    return horizon, samples, seed


class DensitySavingsResult(OptimizeResult):
    """Result of :func:`sdfast.evaluate_density`.

    Attributes
    ----------
    standby : ndarray, shape (D,)
        Where Approach 2 waits.
    t0_mean, tp_mean : float
        Exact expectations by cubature: ``E t_0 = L E tau(X - SD)`` and
        ``E t_p = E tau(X - start) + (L - 1) E tau(X' - X)`` (X, X' independent draws).
    t0_error, tp_error : float
        Their changes from the next coarser cubature levels: the error estimates (0 for
        nodes).
    delta_avg, delta_avg_se : float
        Monte Carlo mean of ``Delta = 1 - t_0 / t_p`` and its standard error (NaN when every
        scenario has ``t_p = 0``).
    faster_share, faster_share_se : float
        Share of scenarios where Approach 2 is faster, and its standard error.
    mc_t0_mean, mc_t0_se, mc_tp_mean, mc_tp_se : float
        The Monte Carlo means of ``t_0`` and ``t_p`` with standard errors (a check of the
        exact ones).
    samples, pathological : int
        Scenarios drawn, and those with ``t_p = 0`` (left out of Delta).
    delta_hist, delta_edges, delta_below : ndarray, ndarray, int
        The Monte Carlo's Delta histogram: counts on 100 bins between the edges -1 ... 1, and
        the count of scenarios with Delta below -1.
    level, pair_level : int
        The cubature levels of the single and the pair expectations.

    Examples
    --------
    >>> import sdfast
    >>> sector = sdfast.density.polygon([[0, 0], [400, -100], [400, 100]])
    >>> r = sdfast.evaluate_density(sector, start=[0.0, 0.0], horizon=3, samples=2000, seed=1, leader_speed=5.0, max_speed=20.0)
    >>> r.delta_hist.shape, bool(r.faster_share > 0.5)
    ((100,), True)
    """


def evaluate_density(
    density: Density,
    *,
    start: Any,
    horizon: int,
    leader_speed: float,
    max_speed: float,
    standby: Any = None,
    samples: int = 100_000,
    seed: int = 0,
    max_draws: int = 10**8,
) -> DensitySavingsResult:
    """Approach 1 (stay) against Approach 2 (wait at the standby point) when each of
    ``horizon`` commands sends the UAV to a slot drawn independently from ``density`` (the
    continuous analogue of the shuffled command multiset), from the leader-frame point
    ``start``.

    ``standby`` defaults to the density's time-optimal standby point
    (:func:`sdfast.standby_for` with ``objective="time"``). The expected times are exact by
    cubature; Delta and the share where Approach 2 is faster come from a seeded, parallel
    Monte Carlo of ``samples`` scenarios (the same result for any thread count). Runs of
    more than ``max_draws`` drawn slots (``samples * horizon``, several seconds) are refused
    unless it is raised.

    Parameters
    ----------
    density : Density
    start : array_like, shape (D,), keyword-only
        Where the UAV is before the first command.
    horizon : int, keyword-only
        Commands per scenario.
    leader_speed, max_speed : float, keyword-only
    standby : array_like, shape (D,), optional, keyword-only
        Default the time-optimal point of the density.
    samples, seed, max_draws : int, keyword-only

    Returns
    -------
    DensitySavingsResult

    Raises
    ------
    TypeError, SdfastError
        Bad density, shapes, speeds or run sizes (``samples * horizon`` above ``max_draws``).

    Examples
    --------
    >>> import sdfast
    >>> sector = sdfast.density.polygon([[0, 0], [400, -100], [400, 100]])
    >>> r = sdfast.evaluate_density(sector, start=[0.0, 0.0], horizon=3, samples=2000, seed=1, leader_speed=5.0, max_speed=20.0)
    >>> round(r.t0_mean, 2), round(r.tp_mean, 2), round(r.delta_avg, 4)
    (13.41, 31.2, 0.5504)
    """
    if not isinstance(density, Density):
        raise TypeError(f"density: expected an sdfast.density.Density, got {type(density).__name__}")
    vl, vm, _ = speeds(leader_speed, max_speed)
    s = _vector(start, "start")
    if s.size != density.dim:
        raise SdfastError(f"start: expected {density.dim} coordinates (the density's dimension), got {s.size}")
    horizon, samples, seed = _run_size(horizon, samples, seed, max_draws, uavs=1, min_samples=0)
    if standby is None:
        sd = standby_for(density, objective="time", leader_speed=vl, max_speed=vm).x
    else:
        sd = _vector(standby, "standby")
        if sd.size != density.dim:
            raise SdfastError(f"standby: expected {density.dim} coordinates, got {sd.size}")
    r = _core.density_savings(density.kind, density._lists(), density.dim, s.tolist(), sd.tolist(), horizon, (vl, vm), samples, seed)
    r["standby"] = np.asarray(sd, dtype=float)
    return DensitySavingsResult(r)


@dataclass(frozen=True, eq=False)
class Family:
    """A formation drawn at random: the base formation's slots (N, D) scaled by
    ``s ~ U[scale]`` and turned by ``theta ~ U[rotation]`` (radians, counter-clockwise in
    the x-y plane, about the leader); make one with :func:`family`."""

    base: np.ndarray
    scale: tuple[float, float]
    rotation: tuple[float, float]

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` formations, (n, N, D)."""
        s = rng.uniform(*self.scale, size=n) if self.scale[0] < self.scale[1] else np.full(n, self.scale[0])
        t = rng.uniform(*self.rotation, size=n) if self.rotation[0] < self.rotation[1] else np.full(n, self.rotation[0])
        return self.at(s, t)

    def at(self, s: np.ndarray, t: np.ndarray) -> np.ndarray:
        """The formations (n, N, D) at scales ``s`` and turns ``t`` (n,)."""
        out = self.base[None] * np.asarray(s, dtype=float)[:, None, None]
        x, y = out[..., 0].copy(), out[..., 1].copy()
        c, si = np.cos(t)[:, None], np.sin(t)[:, None]
        out[..., 0], out[..., 1] = c * x - si * y, si * x + c * y
        return out

    def cubature(self, scales: int = 3, turns: int = 6) -> tuple[np.ndarray, np.ndarray]:
        """Formations (K, N, D) and weights (K,) summing to 1: the tensor Gauss-Legendre rule
        with ``scales`` points on the scale's range and ``turns`` on the rotation's (one
        point on a range of zero width), each from 1 to MAX_RULE."""
        scales = integer(scales, "scales", low=1, high=MAX_RULE)
        turns = integer(turns, "turns", low=1, high=MAX_RULE)

        def rule(lo: float, hi: float, k: int) -> tuple[np.ndarray, np.ndarray]:
            if lo == hi:
                return np.array([lo]), np.array([1.0])
            x, w = np.polynomial.legendre.leggauss(k)
            return lo + (hi - lo) * (x + 1) / 2, w / 2

        (s, ws), (t, wt) = rule(*self.scale, scales), rule(*self.rotation, turns)
        ss, tt = np.meshgrid(s, t, indexing="ij")
        return self.at(ss.ravel(), tt.ravel()), np.outer(ws, wt).ravel()


def _interval(value: Any, name: str) -> tuple[float, float]:
    arr = finite_array(value, name)
    if arr.shape != (2,) or not arr[0] <= arr[1]:
        raise SdfastError(f"{name}: expected (low, high) with low <= high, got {value!r}")
    return float(arr[0]), float(arr[1])


def family(base: Any, *, scale: Any = (1.0, 1.0), rotation: Any = (0.0, 0.0)) -> Family:
    """A formation family: ``base`` (N, D >= 2) scaled uniformly within ``scale`` and turned
    uniformly within ``rotation`` (radians) about the leader.

    Parameters
    ----------
    base : array_like, shape (N, D)
        The formation's slots (leader frame), D >= 2.
    scale : (float, float), keyword-only
        The uniform scale's range, > 0.
    rotation : (float, float), keyword-only
        The rotation's range (radians).

    Returns
    -------
    Family

    Raises
    ------
    TypeError
        Non-numeric input.
    SdfastError (a ValueError)
        Wrong shapes, NaN or infinite values, an empty or reversed range, a non-positive scale.

    Examples
    --------
    >>> import sdfast
    >>> fam = sdfast.family([[0, 100], [0, -100]], scale=(0.5, 1.5), rotation=(-0.2, 0.2))
    >>> fam.base.shape
    (2, 2)
    """
    b = finite_array(base, "base")
    if b.ndim != 2 or b.shape[0] == 0 or b.shape[1] < 2:
        raise SdfastError(f"base: expected shape (N, D) with N >= 1 slots and D >= 2, got {b.shape}")
    sc, rot = _interval(scale, "scale"), _interval(rotation, "rotation")
    if sc[0] < 0:
        raise SdfastError(f"scale: a scale must be >= 0, got {sc}")
    if rot[1] - rot[0] > 2 * np.pi:
        raise SdfastError(f"rotation: the range spans more than a full turn (2 pi), got {rot}")
    return Family(b, sc, rot)


class FamilyStandbyResult(OptimizeResult):
    """Result of :func:`sdfast.standby_for_family`: sample-average approximations.

    Attributes
    ----------
    x : ndarray, shape (N, D)
        Each UAV's standby point for ``objective`` on the sampled formations.
    fun, fun_se : ndarray, shape (N,)
        Its objective (mean distance, m, or mean switch time, s) on the samples, and the
        standard error of that mean.
    formation_x : ndarray, shape (N, D), or None
        The standby points of the whole formation (least expected time until the last UAV
        arrives, :func:`sdfast.formation_standby` on the first ``formation_samples``
        formations); None unless asked for.
    formation_time, formation_time_se : float or None
        That expected time on all the samples, and its standard error.
    samples : int

    Examples
    --------
    >>> import sdfast
    >>> fam = sdfast.family([[0, 100], [0, -100]], scale=(0.5, 1.5), rotation=(-0.2, 0.2))
    >>> r = sdfast.standby_for_family(fam, objective="time", samples=2000, seed=1, leader_speed=5.0, max_speed=20.0)
    >>> r.samples, r.formation_x is None
    (2000, True)
    """


def standby_for_family(
    formations: Family | Callable[[np.random.Generator, int], Any],
    *,
    objective: str = "distance",
    leader_speed: float | None = None,
    max_speed: float | None = None,
    samples: int = 100_000,
    seed: int = 0,
    formation_samples: int = 0,
) -> FamilyStandbyResult:
    """Standby points for formations drawn at random: a :func:`family`, or any sampler
    ``f(rng, n) -> (n, N, D)``, by the sample-average approximation over ``samples``
    formations from ``seed``, per UAV for ``objective`` ("distance" or "time").

    With ``formation_samples > 0`` (and speeds) also the whole formation's standby points,
    fitted on that many of the formations (the formation-level solver takes about 5 ms per
    formation) and timed on all of them; the per-UAV points replace them where they do
    better on all the samples, so they are never worse there.

    Parameters
    ----------
    formations : Family or callable
        A :func:`sdfast.family`, or ``draw(rng, n)`` returning n formations (n, N, D).
    objective : {"distance", "time"}, keyword-only
    leader_speed, max_speed : float, optional, keyword-only
    samples, seed : int, keyword-only
        The formations drawn.
    formation_samples : int, keyword-only
        With > 0, also the formation-level points fitted on that many formations.

    Returns
    -------
    FamilyStandbyResult

    Raises
    ------
    TypeError, SdfastError
        A bad family or callable result, bad speeds or sample counts.

    Examples
    --------
    >>> import sdfast
    >>> fam = sdfast.family([[0, 100], [0, -100]], scale=(0.5, 1.5), rotation=(-0.2, 0.2))
    >>> r = sdfast.standby_for_family(fam, objective="time", samples=2000, seed=1, leader_speed=5.0, max_speed=20.0)
    >>> r.x.round(1).tolist()
    [[8.0, 98.1], [7.1, -98.1]]
    """
    objective = choice(objective, "objective", OBJECTIVES)
    samples = integer(samples, "samples", low=1)
    formation_samples = min(integer(formation_samples, "formation_samples", low=0), samples)
    seed = integer(seed, "seed", low=0)
    if samples > 10**7:
        raise SdfastError(f"samples: at most 10^7 formations, got {samples}")
    has_speeds = leader_speed is not None and max_speed is not None
    if objective == "time" and not has_speeds:
        raise SdfastError("leader_speed: objective 'time' needs leader_speed and max_speed")
    rng = np.random.default_rng(seed)
    if isinstance(formations, Family):
        drawn = formations.sample(rng, samples)
    elif callable(formations):
        drawn = finite_array(formations(rng, samples), "formations")
        if drawn.ndim != 3 or drawn.shape[0] != samples or 0 in drawn.shape:
            raise SdfastError(f"formations: the sampler must return ({samples}, N, D), got shape {drawn.shape}")
    else:
        raise TypeError(f"formations: expected an sdfast.density.Family or a sampler f(rng, n), got {type(formations).__name__}")
    per_uav = np.ascontiguousarray(np.transpose(drawn, (1, 0, 2)))  # (N, n, D)
    v = speeds(leader_speed, max_speed) if has_speeds else (0.0, 1.0, None)
    kw = {"leader_speed": v[0], "max_speed": v[1]}
    x = standby_point(per_uav, objective=objective, leader_speed=v[0], max_speed=v[1]).x
    cost = np.linalg.norm(per_uav - x[:, None, :], axis=-1) if objective == "distance" else move_time(per_uav - x[:, None, :], **kw)
    out = FamilyStandbyResult(
        x=x, fun=cost.mean(axis=1), fun_se=cost.std(axis=1) / np.sqrt(samples),
        formation_x=None, formation_time=None, formation_time_se=None, samples=samples,
    )
    if formation_samples > 0:
        if not has_speeds:
            raise SdfastError("leader_speed: formation standby points need leader_speed and max_speed")
        fit = np.ascontiguousarray(per_uav[:, :formation_samples])
        f = formation_standby(fit, np.full(formation_samples, 1.0 / formation_samples), leader_speed=v[0], max_speed=v[1])
        # Fitted on a part, judged on all: the per-UAV points when they do better there.
        lasts = [move_time(per_uav - p[:, None, :], **kw).max(axis=0) for p in (f.x, x)]
        best = int(np.argmin([t.mean() for t in lasts]))
        last = lasts[best]
        out.update(formation_x=(f.x, x)[best], formation_time=float(last.mean()), formation_time_se=float(last.std() / np.sqrt(samples)))
    return out


class FormationDensityResult(OptimizeResult):
    """Result of :func:`sdfast.evaluate_formation_density` (Monte Carlo estimates).

    Attributes
    ----------
    standby : ndarray, shape (N, D)
        Where each UAV waits.
    t0_mean, t0_se, tp_mean, tp_se : float
        The formation's mission times (each command lasts until its last UAV arrives) and
        their standard errors.
    delta_avg, delta_avg_se, faster_share, faster_share_se : float
        Delta_avgT and the share where waiting at the standby points is faster, with
        standard errors.
    samples, pathological : int
    delta_hist, delta_edges, delta_below : ndarray, ndarray, int
        The Delta histogram, as in :class:`DensitySavingsResult`.

    Examples
    --------
    >>> import sdfast
    >>> fam = sdfast.family([[0, 100], [0, -100]], scale=(0.5, 1.5), rotation=(-0.2, 0.2))
    >>> r = sdfast.evaluate_family(fam, horizon=3, samples=2000, seed=1, leader_speed=5.0, max_speed=20.0)
    >>> r.standby.shape, r.pathological
    ((2, 2), 0)
    """


def evaluate_formation_density(
    densities: Any,
    *,
    start: Any,
    horizon: int,
    leader_speed: float,
    max_speed: float,
    standby: Any = None,
    samples: int = 100_000,
    seed: int = 0,
    max_draws: int = 10**8,
) -> FormationDensityResult:
    """:func:`evaluate_density` for a formation: UAV i's slots drawn independently from
    ``densities[i]``, starting from ``start[i]`` and waiting at ``standby[i]`` (default: each
    density's time-optimal standby point); each command lasts until the last UAV arrives. A
    seeded, parallel Monte Carlo of ``samples`` scenarios; ``max_draws`` bounds
    ``samples * horizon * N``.

    Parameters
    ----------
    densities : sequence of Density
        One per UAV.
    start : array_like, shape (N, D), keyword-only
    horizon : int, keyword-only
    leader_speed, max_speed : float, keyword-only
    standby : array_like, shape (N, D), optional, keyword-only
    samples, seed, max_draws : int, keyword-only

    Returns
    -------
    FormationDensityResult

    Raises
    ------
    TypeError, SdfastError
        Bad densities, shapes, speeds or run sizes.

    Examples
    --------
    >>> import sdfast
    >>> sector = sdfast.density.polygon([[0, 0], [400, -100], [400, 100]])
    >>> r = sdfast.evaluate_formation_density([sector, sdfast.density.box([0, 0], [100, 100])],
    ...                                       start=[[0.0, 0.0], [10.0, 10.0]], horizon=2,
    ...                                       samples=1000, seed=1, leader_speed=5.0, max_speed=20.0)
    >>> round(r.delta_avg, 4), r.samples
    (0.5991, 1000)
    """
    ds = list(densities) if isinstance(densities, (list, tuple)) else None
    if not ds or not all(isinstance(d, Density) for d in ds):
        raise TypeError("densities: expected a non-empty list of sdfast.density.Density, one per UAV")
    dim = ds[0].dim
    if any(d.dim != dim for d in ds):
        raise SdfastError(f"densities: every UAV's density needs the same dimension, got {[d.dim for d in ds]}")
    vl, vm, _ = speeds(leader_speed, max_speed)
    s = finite_array(start, "start")
    if s.shape != (len(ds), dim):
        raise SdfastError(f"start: expected shape ({len(ds)}, {dim}) (one point per UAV), got {s.shape}")
    horizon, samples, seed = _run_size(horizon, samples, seed, max_draws, uavs=len(ds), min_samples=1)
    if standby is None:
        sd = np.array([standby_for(d, objective="time", leader_speed=vl, max_speed=vm).x for d in ds])
    else:
        sd = finite_array(standby, "standby")
        if sd.shape != s.shape:
            raise SdfastError(f"standby: expected shape {s.shape} (one point per UAV), got {sd.shape}")
    uavs = [(d.kind, d._lists(), d.dim) for d in ds]
    r = _core.density_formation(uavs, s.ravel().tolist(), sd.ravel().tolist(), horizon, (vl, vm), samples, seed)
    r["standby"] = sd
    return FormationDensityResult(r)


def evaluate_family(
    formations: Family,
    *,
    horizon: int,
    leader_speed: float,
    max_speed: float,
    start: Any = None,
    standby: Any = None,
    samples: int = 100_000,
    seed: int = 0,
    max_draws: int = 10**8,
) -> FormationDensityResult:
    """:func:`evaluate_formation_density` for a :func:`family`: every command draws one
    scale and one rotation for the whole formation. ``start`` defaults to the base
    formation, ``standby`` to the per-UAV time-optimal points of
    :func:`standby_for_family` (``samples`` formations from ``seed``).

    Parameters
    ----------
    formations : Family
    horizon : int, keyword-only
    leader_speed, max_speed : float, keyword-only
    start, standby : array_like, shape (N, D), optional, keyword-only
    samples, seed, max_draws : int, keyword-only

    Returns
    -------
    FormationDensityResult

    Raises
    ------
    TypeError, SdfastError
        A bad family, shapes, speeds or run sizes.

    Examples
    --------
    >>> import sdfast
    >>> fam = sdfast.family([[0, 100], [0, -100]], scale=(0.5, 1.5), rotation=(-0.2, 0.2))
    >>> r = sdfast.evaluate_family(fam, horizon=3, samples=2000, seed=1, leader_speed=5.0, max_speed=20.0)
    >>> round(r.delta_avg, 4), r.samples
    (0.2036, 2000)
    """
    if not isinstance(formations, Family):
        raise TypeError(f"formations: expected an sdfast.density.Family, got {type(formations).__name__}")
    vl, vm, _ = speeds(leader_speed, max_speed)
    shape = formations.base.shape
    s = formations.base if start is None else finite_array(start, "start")
    if s.shape != shape:
        raise SdfastError(f"start: expected shape {shape} (one point per UAV), got {s.shape}")
    horizon, samples, seed = _run_size(horizon, samples, seed, max_draws, uavs=shape[0], min_samples=1)
    if standby is None:
        sd = standby_for_family(formations, objective="time", leader_speed=vl, max_speed=vm, samples=min(samples, 10**5), seed=seed).x
    else:
        sd = finite_array(standby, "standby")
        if sd.shape != shape:
            raise SdfastError(f"standby: expected shape {shape} (one point per UAV), got {sd.shape}")
    r = _core.density_family(
        formations.base.ravel().tolist(), shape[1], formations.scale, formations.rotation,
        s.ravel().tolist(), sd.ravel().tolist(), horizon, (vl, vm), samples, seed,
    )  # fmt: skip
    r["standby"] = sd
    return FormationDensityResult(r)
