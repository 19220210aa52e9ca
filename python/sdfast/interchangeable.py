"""The cost model of interchangeable UAVs (docs/model.md, "Interchangeable UAVs"): each
formation's slots taken by the assignment's objective, the standby set for the least expected
makespan, and the one cost set of the formation's mission time."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _core
from ._validate import finite_array
from .assign import AssignResult
from .costs import CostModel, _check_mission, assigned, plan_times, points_for, return_flights
from .errors import MissionError, SdfastError
from .mission import Mission
from .standby import formation_standby


def _interchangeable(mission: Mission) -> None:
    if mission.assignment == "fixed":
        raise MissionError("assignment: the mission keeps fixed slots; set assignment to bottleneck, sum or capt")


def formation_points(mission: Mission) -> np.ndarray:
    """(M, N, D): each formation's set of slots (with interchangeable UAVs a formation is its
    points, not who holds which)."""
    return np.ascontiguousarray(mission.slots.transpose(1, 0, 2))


def switch_assignments(mission: Mission) -> AssignResult:
    """The assignment of every switch a -> b (from formation a's slots to b's): ``perm``
    (M, M, N), ``makespan`` (M, M)."""
    forms = formation_points(mission)
    m = len(forms)
    return assigned(mission, np.repeat(forms[:, None], m, axis=1), np.repeat(forms[None], m, axis=0))


def expected_makespan(mission: Mission, standby: np.ndarray, *, timer: Any = None) -> tuple[float, np.ndarray]:
    """``sum_b q_b A(S -> slots_b)`` for the standby set ``standby`` (N, D), and each
    formation's assignment ``perm`` (M, N); aircraft switches timed by ``timer`` if given."""
    forms = formation_points(mission)
    r = assigned(mission, np.broadcast_to(standby, forms.shape), forms, timer=timer)
    return float(mission.weights @ r.makespan), r.perm


@dataclass(frozen=True, eq=False)
class StandbySet:
    """The N standby points of interchangeable UAVs (``points``), their expected makespan
    ``sum_b q_b A(S -> slots_b)`` (``objective``, s), and that of every start the local search
    tried (``starts``: name -> objective, after the search from it). Under the aircraft model
    the search prices switches by a plan map, and ``objective`` by the full planner."""

    points: np.ndarray
    objective: float
    starts: dict[str, float]


def standby_set(mission: Mission, *, max_rounds: int = 20) -> StandbySet:
    """Standby points for interchangeable UAVs, for the least expected makespan. A local
    method: from each start (the fixed assignment's distance and formation-level points, and
    every formation's slots) it alternates between the assignments for fixed points and the
    points for fixed assignments (the formation-level standby problem, at constant speed),
    keeping a step only when the exact objective improves; the best end point wins. With the
    bottleneck objective it is never worse than the fixed assignment's points.

    Parameters
    ----------
    mission : Mission
        With interchangeable UAVs (``assignment`` other than "fixed").
    max_rounds : int, keyword-only
        Alternations per start at most.

    Returns
    -------
    StandbySet
        ``points`` (N, D), ``objective`` (the expected makespan, s), ``starts``.

    Raises
    ------
    MissionError (a ValueError)
        A mission whose UAVs keep their slots.

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("shapes"))
    >>> chosen = sdfast.standby_set(mission)
    >>> chosen.points.shape, chosen.objective <= min(chosen.starts.values()) + 1e-9
    ((2, 2), True)
    """
    _interchangeable(mission)
    q = mission.weights
    slots = mission.slots
    starts = {
        "distance": points_for(mission, q, "distance"),
        "formation": points_for(mission, q, "formation"),
    }
    for j, name in enumerate(mission.formation_names):
        starts[f"slots of {name}"] = slots[:, j]
    ends: dict[str, float] = {}
    best: tuple[float, np.ndarray] | None = None
    n = mission.n_uavs
    # The aircraft model's many nearby switches from one plan map; the chosen set is priced
    # by the full planner below.
    # The search accepts a step only when the map's objective improves and the chosen set is
    # priced again: anchors that reach as far as a screening map's (the same set on the
    # fixed-wing mission, a quarter less CPU time).
    timer = plan_times(mission, reach=_core.PLAN_MAP_SCREEN_REACH) if mission.model == "aircraft" else None
    for name, start in starts.items():
        points = np.array(start, dtype=float)
        value, perms = expected_makespan(mission, points, timer=timer)
        for _ in range(max_rounds):
            # UAV i waits at points[i] and takes slot perms[b, i] of formation b.
            relabelled = slots[perms.T, np.arange(mission.n_formations)[None, :]]
            trial = formation_standby(relabelled, q, leader_speed=mission.leader_speed, max_speed=mission.max_speed).x
            trial_value, trial_perms = expected_makespan(mission, trial, timer=timer)
            if not trial_value < value * (1 - 1e-12):
                break
            points, value, perms = trial, trial_value, trial_perms
        ends[name] = value
        if best is None or value < best[0]:
            best = (value, points.reshape(n, -1))
    assert best is not None
    if timer is not None:
        best = (expected_makespan(mission, best[1])[0], best[1])
    return StandbySet(best[1], best[0], ends)


def assignment_costs(mission: Mission, *, standby: np.ndarray | None = None, idle_time: float | None = None) -> CostModel:
    """The formation's mission time with interchangeable UAVs (one cost set, K = 1): every
    switch a -> b the assignment's makespan from a's slots to b's; Approach 2 the makespan from
    the standby set (default :func:`standby_set`) to b's slots, or, with ``idle_time``, from
    where the assigned return flights (a's slots to the standby set, cut at the idle time)
    end.

    Parameters
    ----------
    mission : Mission
        With interchangeable UAVs.
    standby : ndarray, shape (N, D), optional, keyword-only
        The standby set; default :func:`sdfast.standby_set`.
    idle_time : float, optional, keyword-only
        Seconds between commands; default the long-idle model.

    Returns
    -------
    CostModel
        One cost set (the formation), seconds.

    Raises
    ------
    MissionError (a ValueError)
        A mission whose UAVs keep their slots.

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("shapes"))
    >>> model = sdfast.assignment_costs(mission)
    >>> model.transition.shape, model.transition[0, 0].round(2).tolist()
    ((1, 3, 3), [0.0, 66.67, 87.57])
    """
    _check_mission(mission)
    _interchangeable(mission)
    if standby is None:
        sd = standby_set(mission).points
    else:
        sd = finite_array(standby, "standby")
        if sd.shape != (mission.n_uavs, mission.slots.shape[2]):
            raise SdfastError(f"standby: expected {mission.n_uavs} points of D = {mission.slots.shape[2]}, got shape {sd.shape}")
    c = switch_assignments(mission).makespan[None]
    forms = formation_points(mission)
    if idle_time is None:
        c0 = assigned(mission, np.broadcast_to(sd, forms.shape), forms).makespan[None]
    else:
        back = assigned(mission, forms, np.broadcast_to(sd, forms.shape))  # (M,): slots of a -> S
        # Slot k of formation a flies to standby point back.perm[a, k]; reorder so that row i
        # of each formation's points heads for standby point i, as return_flights expects.
        order = np.argsort(back.perm, axis=1)
        starts = np.take_along_axis(forms, order[:, :, None], axis=1).transpose(1, 0, 2)  # (N, M, D)
        moved = dataclasses.replace(mission, slots=starts)
        reach = return_flights(moved, sd, idle_time).reach.transpose(1, 0, 2)  # (M, N, D)
        m = len(forms)
        c0 = assigned(mission, np.repeat(reach[:, None], m, axis=1), np.repeat(forms[None], m, axis=0)).makespan[None]
    return CostModel((), c, c0, sd)
