"""Standby points chosen for time, not distance (docs/model.md, "The time-optimal standby
point"), per UAV and for a formation."""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _core
from ._result import OptimizeResult
from ._validate import (
    as_float_array,
    choice,
    MAX_COUNT32,
    integer,
    positive_float,
    representable,
    speeds,
    workers_count,
)
from .errors import SdfastError
from .median import PER_SET_FIELDS, batch_fields, batch_shape, core_sets, geometric_median, result_arrays
from .motion import move_time

OBJECTIVES = ("distance", "time")


class StandbyResult(OptimizeResult):
    """Result of :func:`sdfast.standby_point`.

    Attributes
    ----------
    x : ndarray, shape (..., D)
        The standby point.
    time : float or ndarray
        Expected switch time from it, ``sum_j q_j T(P_j - x)`` with ``q`` the normalized
        weights and T the move time (the acceleration profile when one is given).
    gap : float, ndarray or None
        Certified bound on the objective's optimality gap, in its units (metres for
        "distance", seconds for "time"); None with an acceleration (non-convex: the result is
        the best local optimum among the candidates).
    objective : str
        "distance" or "time".
    nit, vertex, success, status, message
        As in :class:`sdfast.MedianResult` (``vertex`` is -1 with an acceleration).

    Examples
    --------
    >>> import sdfast
    >>> r = sdfast.standby_point([[0, 1000], [1000, 1000], [1000, 0]], [0.5, 0.25, 0.25],
    ...                          objective="time", leader_speed=5.0, max_speed=20.0)
    >>> r.x.round(1).tolist(), round(r.time, 2), r.success
    ([828.9, 852.8], 32.26, True)
    """


def standby_point(
    points: Any,
    weights: Any = None,
    *,
    leader_speed: float,
    max_speed: float,
    objective: str = "distance",
    acceleration: float | None = None,
    tol: float = 1e-12,
    max_iter: int = 1000,
    workers: int | None = None,
) -> StandbyResult:
    """Standby (SD) point of one or many slot sets, for distance or for time.

    ``objective="distance"`` is the thesis' choice, the weighted geometric median.
    ``objective="time"`` minimizes the expected switch time ``sum_j q_j tau(P_j - x)``: with the
    leader moving, flying back is faster than flying ahead, so this point lies ahead of the
    median (leader frame, x along the leader's velocity). It reduces to a Fermat–Weber problem
    with a linear term, solved with its own vertex test and certificate. With an
    ``acceleration`` the objective is not convex: the data points and the constant-speed optimum
    are refined locally and the best local optimum is returned (no certificate).

    Parameters
    ----------
    points : array_like, shape (..., M, D)
        Slots in the leader frame; leading dimensions are a batch.
    weights : array_like, shape (..., M), optional
        How often each slot is commanded (normalized internally); default equal.
    leader_speed, max_speed : float, keyword-only
        Earth-frame speeds, ``0 <= leader_speed < max_speed``.
    objective : {"distance", "time"}, keyword-only
    acceleration : float, optional, keyword-only
        Leader-frame acceleration for the time objective and the reported times.
    tol, max_iter, workers : keyword-only
        As in :func:`sdfast.geometric_median`.

    Returns
    -------
    StandbyResult

    Raises
    ------
    TypeError
        Non-numeric points or weights, or options of the wrong type.
    SdfastError (a ValueError)
        Bad shapes or values (as :func:`sdfast.geometric_median`), speeds outside
        ``0 <= leader_speed < max_speed``, an unknown objective, a non-positive acceleration,
        or move times beyond the float range.

    Examples
    --------
    UAV 2 of the thesis' Example 4: for distance its first slot (half the weight); for time a
    point ahead, between the slots.

    >>> import sdfast
    >>> slots, q = [[0, 1000], [1000, 1000], [1000, 0]], [0.5, 0.25, 0.25]
    >>> sdfast.standby_point(slots, q, leader_speed=5.0, max_speed=20.0).x.tolist()
    [0.0, 1000.0]
    >>> fast = sdfast.standby_point(slots, q, objective="time", leader_speed=5.0, max_speed=20.0)
    >>> fast.x.round(1).tolist(), round(fast.time, 2)
    ([828.9, 852.8], 32.26)
    """
    objective = choice(objective, "objective", OBJECTIVES)
    vl, vm, a = speeds(leader_speed, max_speed, acceleration)
    move_time(np.zeros(1), leader_speed=vl, max_speed=vm, acceleration=a)  # validates the speeds
    pts = as_float_array(points, "points")
    if pts.ndim < 2:
        raise SdfastError(f"points: expected shape (..., M, D), got an array of shape {pts.shape}")
    m, d = pts.shape[-2:]
    w = None if weights is None else as_float_array(weights, "weights")
    batch = batch_shape(pts, w)
    n_workers = workers_count(workers)
    if objective == "distance":
        med = geometric_median(pts, w, tol=tol, max_iter=max_iter, workers=workers)
        p3, q2 = core_sets(pts, w, batch)
        x2 = np.ascontiguousarray(med.x).reshape(-1, d)
        t = representable(_core.expected_time_batch(p3, q2, x2, (vl, vm, a), n_workers), "points", "move time")
        return StandbyResult(
            x=med.x,
            time=_scalar(t.reshape(batch)),
            gap=med.gap,
            objective="distance",
            nit=med.nit,
            vertex=med.vertex,
            success=med.success,
            status=med.status,
            message=med.message,
        )
    options = (positive_float(tol, "tol"), integer(max_iter, "max_iter", low=1, high=MAX_COUNT32), True)
    p3, q2 = core_sets(pts, w, batch)
    r = result_arrays(p3.shape[0], d, ("x",) + PER_SET_FIELDS)
    _core.standby_time_batch(p3, q2, (vl, vm, a), options, n_workers, (r["x"], tuple(r[k] for k in PER_SET_FIELDS)))
    representable(np.asarray(r["fun"]), "points", "move time")
    f = batch_fields(r, batch)
    return StandbyResult(
        x=r["x"].reshape(batch + (d,)),
        time=_scalar(f["fun"]),
        gap=None if a is not None else _scalar(f["gap"]),
        objective="time",
        **{k: _scalar(f[k]) for k in ("nit", "vertex", "success", "status", "message")},
    )


def _scalar(v: Any) -> Any:
    """Python scalars for one set, arrays for a batch."""
    if isinstance(v, np.generic) or (isinstance(v, np.ndarray) and v.ndim == 0):
        return v.item()
    return v


class FormationStandbyResult(OptimizeResult):
    """Result of :func:`sdfast.formation_standby`.

    Attributes
    ----------
    x : ndarray, shape (N, D)
        Every UAV's standby point.
    time : float
        The expected formation switch time from them, ``sum_b q_b max_i tau_i(P_ib - x_i)``
        (evaluated exactly at ``x``).
    gap : float
        Certified bound on ``time`` minus the optimum (s): ``time`` minus ``lower_bound``.
    lower_bound : float
        A lower bound of every standby points' time (s): the solver's duals, projected into
        their cones, less what their residual could be worth at an optimum (bounded from
        ``time``), so it holds whatever the solver's accuracy.
    success : bool
        Whether the solver reached its tolerance ("solved" or "almost solved").
    status : str
        The solver's status in words.
    nit : int
        Interior-point iterations.
    method : str
        "conic", or, when the solver stopped short, the per-UAV choice ("distance", "time")
        that did better.

    Examples
    --------
    >>> import sdfast
    >>> slots = [[[0, 1000], [1000, 1000], [1000, 0]], [[0, -1000], [1000, -1000], [-1000, 0]]]
    >>> r = sdfast.formation_standby(slots, [0.5, 0.25, 0.25], leader_speed=5.0, max_speed=20.0)
    >>> r.x.round(1).tolist(), round(r.time, 2), r.method, r.status, bool(r.gap <= 1e-6 * r.time)
    ([[336.8, 902.5], [336.8, -902.5]], 35.06, 'conic', 'solved', True)
    """


def formation_standby(slots: Any, weights: Any, *, leader_speed: float, max_speed: float) -> FormationStandbyResult:
    """Standby points of all UAVs together, minimizing the expected formation switch time
    ``sum_b q_b max_i tau_i(P_ib - x_i)`` (the formation is ready when its last UAV arrives).

    Convex at constant speed, and a second-order cone program: one cone per (UAV, formation)
    pair, ``k t_b - V_l d_x >= |(V_max d_x, sqrt(k) d_lat)|`` with ``d = P_ib - x_i``, and
    an epigraph variable ``t_b`` per formation. Solved by Clarabel's interior-point method;
    the dual objective certifies the gap, a bound for every point's time: the result is never
    worse than any other standby points (the per-UAV choices among them) by more than
    ``gap``. Should the solver stop short of its tolerance (its status says so), the better
    per-UAV choice is returned if it is better. Constant speed (no acceleration).

    Parameters
    ----------
    slots : array_like, shape (N, M, D)
        Every UAV's slot in every formation (leader frame).
    weights : array_like, shape (M,)
        How often each formation is commanded (normalized internally).
    leader_speed, max_speed : float, keyword-only
        Earth-frame speeds, ``0 <= leader_speed < max_speed``.

    Returns
    -------
    FormationStandbyResult
        ``x`` (N, D), ``time`` (s), the certified ``gap``, the solver's ``status``.

    Raises
    ------
    TypeError
        Non-numeric slots or weights.
    SdfastError (a ValueError)
        Wrong shapes, NaN or infinite values, negative or all-zero weights, bad speeds.

    Examples
    --------
    Example 4's two UAVs: both points move ahead of their first slots, towards the others.

    >>> import sdfast
    >>> slots = [[[0, 1000], [1000, 1000], [1000, 0]], [[0, -1000], [1000, -1000], [-1000, 0]]]
    >>> r = sdfast.formation_standby(slots, [0.5, 0.25, 0.25], leader_speed=5.0, max_speed=20.0)
    >>> r.x.round(1).tolist()
    [[336.8, 902.5], [336.8, -902.5]]
    """
    s, q = _formation_inputs(slots, weights)
    vl, vm, _ = speeds(leader_speed, max_speed)
    r = _core.standby_formation_conic(s, q, (vl, vm))
    candidates = {"conic": (r["x"], float(r["fun"]))}
    if not r["solved"]:
        # No certificate: at least the better per-UAV choice (the dual bound is still valid
        # as far as the solver got, and the gap says how far that is).
        for o in OBJECTIVES:
            x = standby_point(s, q, leader_speed=vl, max_speed=vm, objective=o).x
            candidates[o] = (x, formation_time(s, q, x, leader_speed=vl, max_speed=vm))
    method = min(candidates, key=lambda k: candidates[k][1])
    x, time = candidates[method]
    if not np.isfinite(time):
        raise SdfastError("slots: a formation switch time beyond the float range for these slots and speeds")
    bound = float(r["dual"])
    return FormationStandbyResult(
        x=x, time=time, gap=max(time - bound, 0.0), lower_bound=bound, success=bool(r["solved"]),
        status=r["status"], nit=int(r["iterations"]), method=method,
    )


def _formation_inputs(slots: Any, weights: Any) -> tuple[np.ndarray, np.ndarray]:
    """Slots (N, M, D) and normalized weights (M,) of a formation-level standby problem."""
    s = np.ascontiguousarray(as_float_array(slots, "slots"))
    if s.ndim != 3 or 0 in s.shape:
        raise SdfastError(f"slots: expected shape (N, M, D), got {s.shape}")
    if not np.all(np.isfinite(s)):
        raise SdfastError("slots: contain NaN or infinity")
    q = as_float_array(weights, "weights")
    if q.shape != (s.shape[1],) or not np.all(np.isfinite(q)) or np.any(q < 0) or q.sum() <= 0:
        raise SdfastError(f"weights: expected {s.shape[1]} finite weights >= 0, not all zero")
    return s, np.ascontiguousarray(q / q.sum())


def formation_time(slots: Any, weights: Any, x: Any, *, leader_speed: float, max_speed: float) -> float:
    """The expected formation switch time ``sum_b q_b max_i tau_i(P_ib - x_i)`` at standby
    points ``x`` (N, D).

    Parameters
    ----------
    slots : array_like, shape (N, M, D)
        Every UAV's slot in every formation (leader frame).
    weights : array_like, shape (M,)
        How often each formation is commanded (normalized internally).
    x : array_like, shape (N, D)
        One standby point per UAV.
    leader_speed, max_speed : float, keyword-only
        Earth-frame speeds, ``0 <= leader_speed < max_speed``.

    Returns
    -------
    float
        Seconds: the time until the formation's last UAV holds its slot, in expectation.

    Raises
    ------
    TypeError
        Non-numeric input.
    SdfastError (a ValueError)
        Wrong shapes, NaN or infinite values, bad weights or speeds.

    Examples
    --------
    >>> import sdfast
    >>> slots = [[[0, 1000], [1000, 1000], [1000, 0]], [[0, -1000], [1000, -1000], [-1000, 0]]]
    >>> t = sdfast.formation_time(slots, [0.5, 0.25, 0.25], [[0, 1000], [0, -1000]],
    ...                           leader_speed=5.0, max_speed=20.0)
    >>> round(t, 2)
    38.56
    """
    s, q = _formation_inputs(slots, weights)
    vl, vm, _ = speeds(leader_speed, max_speed)
    pts = np.ascontiguousarray(as_float_array(x, "x"))
    if pts.shape != (s.shape[0], s.shape[2]):
        raise SdfastError(f"x: expected one point (D,) per UAV of slots (N, M, D): {(s.shape[0], s.shape[2])}, got {pts.shape}")
    return float(_core.standby_formation(s, q, (vl, vm), pts, False)["fun"])
