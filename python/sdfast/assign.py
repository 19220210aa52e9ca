"""Slot assignment: interchangeable UAVs take the slots of a formation, UAV i slot ``perm[i]``,
timed by the cost model's switch time (docs/model.md, "Slot assignment")."""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _core
from ._result import OptimizeResult
from ._validate import as_float_array, choice, finite_array, speeds, workers_count
from .errors import SdfastError

OBJECTIVES = ("bottleneck", "sum", "capt")

# The one-problem call, looked up once: it is a few microseconds.
_assign_one = _core.assign_one


class AssignResult(OptimizeResult):
    """Result of :func:`sdfast.assign`.

    Attributes
    ----------
    perm : ndarray of int, shape (..., N)
        UAV i takes slot ``perm[i]``.
    times : ndarray, shape (..., N)
        Each UAV's switch time to its slot (s).
    makespan : float or ndarray
        The formation's switch time: the last UAV's arrival, ``max_i times[i]``.
    total : float or ndarray
        ``sum_i times[i]``.
    unique : bool or ndarray
        Whether no other assignment has the same objective values.
    objective : str

    Examples
    --------
    >>> import sdfast
    >>> r = sdfast.assign([[0, 0], [100, 0]], [[100, 10], [0, 10]], leader_speed=5.0, max_speed=20.0)
    >>> r.perm.tolist(), round(r.makespan, 2), r.unique
    ([1, 0], 0.52, True)
    """


def assign(
    start: Any,
    target: Any,
    *,
    leader_speed: float,
    max_speed: float,
    acceleration: float | None = None,
    objective: str = "bottleneck",
    workers: int | None = None,
) -> AssignResult:
    """The optimal assignment of N UAVs to the N slots of a formation.

    UAV i at leader-frame point ``start[i]`` flies to slot ``target[perm[i]]`` in
    ``tau(target[perm[i]] - start[i])``, the move time of :func:`sdfast.move_time` (with
    ``acceleration``: the trapezoidal profile).

    Parameters
    ----------
    start, target : array_like, shape (..., N, D)
        The UAVs' points and the formation's slots; leading dimensions are a batch.
    leader_speed, max_speed, acceleration : float, keyword-only
        As in :func:`sdfast.move_time`.
    objective : {"bottleneck", "sum", "capt"}, keyword-only
        "bottleneck": least makespan, ties broken by the least sum; "sum": least total time;
        "capt": least sum of squared leader-frame distances (straight paths that do not cross
        when flown in the same time).
    workers : int, optional, keyword-only
        Threads for a batch (None or -1: every core).

    Returns
    -------
    AssignResult
        ``perm``, ``times``, ``makespan``, ``total``, ``unique``: arrays of the batch's shape,
        scalars for one problem.

    Raises
    ------
    TypeError
        Non-numeric positions.
    SdfastError (a ValueError)
        Start and target sets of different shapes, NaN or infinite values, bad speeds, an
        unknown objective.

    Examples
    --------
    Two UAVs side by side swap to the slots just ahead of each other's:

    >>> import sdfast
    >>> r = sdfast.assign([[0, 0], [100, 0]], [[100, 10], [0, 10]], leader_speed=5.0, max_speed=20.0)
    >>> r.perm.tolist(), round(r.total, 2)
    ([1, 0], 1.03)
    """
    if type(leader_speed) is float and type(max_speed) is float and acceleration is None and type(objective) is str and objective in OBJECTIVES:
        # One problem of float64 arrays, the common small call: the core takes it as it is
        # (None when it needs converting or checking here first).
        found = _assign_one(start, target, leader_speed, max_speed, None, objective, AssignResult)
        if found is not None:
            return found
    a = as_float_array(start, "start")  # the core refuses NaN and infinity
    b = as_float_array(target, "target")
    if not (isinstance(objective, str) and objective in OBJECTIVES):
        objective = choice(objective, "objective", OBJECTIVES)
    if a.ndim < 2:
        raise SdfastError(f"start: expected shape (..., N, D), got {a.shape}")
    if b.shape[-2:] != a.shape[-2:]:
        raise SdfastError(f"target: expected N = {a.shape[-2]} slots of D = {a.shape[-1]} (one per UAV), got shape {b.shape}")
    v = speeds(leader_speed, max_speed, acceleration)
    threads = None if workers is None else workers_count(workers)
    if a.ndim == 2 and b.ndim == 2:
        one = _assign_one(np.ascontiguousarray(a), np.ascontiguousarray(b), *v, objective, AssignResult)
        assert one is not None  # converted: float64, contiguous, one shape
        return one
    n, d = a.shape[-2:]
    try:
        batch = np.broadcast_shapes(a.shape[:-2], b.shape[:-2])
    except ValueError:
        raise SdfastError(f"target: batch shape {b.shape[:-2]} does not broadcast against start's {a.shape[:-2]}") from None
    k = int(np.prod(batch))
    flat = [np.ascontiguousarray(np.broadcast_to(x, batch + (n, d))).reshape(k, n, d) for x in (a, b)]
    r = _core.assign_batch(flat[0], flat[1], v, objective, threads)
    return AssignResult(
        perm=r["perm"].reshape(batch + (n,)),
        times=r["times"].reshape(batch + (n,)),
        makespan=r["makespan"].reshape(batch),
        total=r["total"].reshape(batch),
        unique=r["unique"].reshape(batch),
        objective=objective,
    )


def assign_times(costs: Any, *, objective: str = "bottleneck", squared: Any = None) -> AssignResult:
    """Optimal assignments for given switch times: ``costs`` (..., N, N), ``costs[i, j]`` the
    time for UAV i to reach slot j (any model, as the aircraft model's plan times), with the
    objectives of :func:`assign` (``squared``: the squared distances CAPT minimizes, needed
    for ``objective="capt"``)."""
    c = finite_array(costs, "costs")
    if c.ndim < 2 or c.shape[-1] != c.shape[-2] or c.shape[-1] == 0:
        raise SdfastError(f"costs: expected shape (..., N, N) with N >= 1, got {c.shape}")
    objective = choice(objective, "objective", OBJECTIVES)
    if objective == "capt" and squared is None:
        raise SdfastError('squared: objective "capt" needs the squared distances')
    q = c if squared is None else finite_array(squared, "squared")
    if q.shape != c.shape:
        raise SdfastError(f"squared: expected the shape of costs {c.shape}, got {q.shape}")
    batch, n = c.shape[:-2], c.shape[-1]
    k = int(np.prod(batch))
    r = _core.assign_cost_batch(np.ascontiguousarray(c).reshape(k, n, n), np.ascontiguousarray(q).reshape(k, n, n),
                                objective)  # fmt: skip
    single = batch == ()
    shaped = (lambda x, tail=(): x.reshape(tail) if single else x.reshape(batch + tail))  # noqa: E731
    return AssignResult(
        perm=shaped(r["perm"], (n,)),
        times=shaped(r["times"], (n,)),
        makespan=float(r["makespan"][0]) if single else r["makespan"].reshape(batch),
        total=float(r["total"][0]) if single else r["total"].reshape(batch),
        unique=bool(r["unique"][0]) if single else r["unique"].reshape(batch),
        objective=objective,
    )
