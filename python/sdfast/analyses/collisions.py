"""Collision screening: the least separation of every pair of UAVs in every switch that some
scenario contains, for both approaches, exact for straight-line flights and for simulated
paths joined by segments (docs/model.md, "Collision screening")."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._html import HtmlReport
from .._validate import positive_float
from ..collision import min_separation, straight_separation
from ..costs import aircraft_model, assigned, move_times, occurring_pairs, return_flights, standby_points
from ..interchangeable import standby_set
from ..errors import MissionError, SdfastError
from ..mission import Mission
from ..flight import plan_path
from ..turn import turn_path
from .simulate import SwitchReport


def _positive(value: Any, name: str) -> float:
    if value is None:
        raise MissionError(f"{name}: not set (give it in the mission or as an argument)")
    try:
        return positive_float(value, name)
    except SdfastError as exc:
        raise MissionError(str(exc)) from None


@dataclass(frozen=True, repr=False)
class Conflict(HtmlReport):
    """Two UAVs closer than the safety distance during a leg from formation ``origin`` to
    ``target`` (numbered from 1; 0 is the standby points) with ``approach`` 1 or 2. Approach
    2's legs are the return flight to the SD points (``a -> 0``) and the switch from there
    (``0 -> b``), each listed once, as the avoidance report lists them.

    Attributes
    ----------
    uavs : tuple of str
        The pair (a UAV's name, or "leader").
    origin, target, approach : int
    separation : float
        The least distance during the switch (m).

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("realism"))
    >>> c = sdfast.screen_collisions(mission).conflicts[0]
    >>> c.uavs, c.leg, c.approach, c.separation
    (('UAV 2', 'leader'), '1 -> SD', 2, 1000.0)
    """

    uavs: tuple[str, str]
    origin: int
    target: int
    approach: int
    separation: float

    @property
    def leg(self) -> str:
        """The leg in words: ``"2 -> 3"``, ``"2 -> SD"``, ``"SD -> 3"``."""
        return leg_label(self.origin, self.target)

    def as_dict(self) -> dict[str, Any]:
        return {
            "uavs": list(self.uavs),
            "from": self.origin,
            "to": self.target,
            "approach": self.approach,
            "separation": self.separation,
        }


@dataclass(frozen=True, repr=False)
class CollisionResult(HtmlReport):
    """The least separation over every screened switch, and every (pair, switch, approach)
    below ``safety_distance``.

    Attributes
    ----------
    safety_distance : float
    min_separation : float
    conflicts : list of Conflict
    switches : int
        Switches screened.
    by_objective : dict or None

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("realism"))
    >>> screen = sdfast.screen_collisions(mission)
    >>> round(screen.min_separation, 1), len(screen.conflicts)
    (447.2, 29)
    """

    safety_distance: float
    min_separation: float
    conflicts: list[Conflict]
    switches: int
    by_objective: dict[str, int] | None = None

    def as_dict(self) -> dict[str, Any]:
        return {
            "safety_distance": self.safety_distance,
            # None when there is no pair to separate (one UAV): JSON has no infinity.
            "min_separation": self.min_separation if math.isfinite(self.min_separation) else None,
            "switches": self.switches,
            "conflicts": [c.as_dict() for c in self.conflicts],
            **({"by_objective": self.by_objective} if self.by_objective is not None else {}),
        }


def leg_label(origin: int, target: int) -> str:
    """A leg between formations numbered from 1, 0 standing for the standby points (SD)."""
    return f"{origin or 'SD'} -> {target or 'SD'}"


def screen_collisions(mission: Mission, safety_distance: float | None = None) -> CollisionResult:
    """Check every switch that some scenario contains, for both approaches (Approach 2 with its
    return flights, cut at the idle time when one is set), every pair of UAVs and every UAV
    and the leader (named ``"leader"`` in the conflicts). Each UAV flies its straight line at
    its own constant leader-frame speed (``max_speed``; ``return_speed`` for return flights),
    all starting together; the separations are exact (piecewise-linear relative motion).

    With interchangeable UAVs (``assignment`` set) the screened flights are the assigned ones
    (UAV i is the one in slot i of the formation a switch starts from, the standby set holds
    the waiting UAVs), and ``by_objective`` also counts the conflicts under CAPT's choice.

    Parameters
    ----------
    mission : Mission
    safety_distance : float, optional
        Metres; default the mission's.

    Returns
    -------
    CollisionResult

    Raises
    ------
    MissionError (a ValueError)
        No safety distance given and none in the mission.
    SdfastError (a ValueError)
        A non-positive safety distance.

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("realism"))
    >>> sdfast.screen_collisions(mission, 100.0).conflicts
    []
    """
    limit = _positive(mission.safety_distance if safety_distance is None else safety_distance, "safety_distance")
    result = _screen(mission, limit)
    if mission.assignment not in ("fixed", "capt"):
        capt = _screen(dataclasses.replace(mission, assignment="capt"), limit)
        result = dataclasses.replace(
            result, by_objective={mission.assignment: len(result.conflicts), "capt": len(capt.conflicts)}
        )
    return result


def _targets(mission: Mission, start: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Where each UAV at ``start`` (N, D) flies among the slots ``target`` (N, D): its own
    (fixed slots) or the assigned one."""
    if mission.assignment == "fixed":
        return target
    return target[assigned(mission, start, target).perm]


#: Sampling step (s) of turn-aware paths for screening: chords of arcs flown at V and omega
#: stray from them by at most V omega step^2 / 8 (3 mm at 20 m/s and 0.5 rad/s).
SAMPLE_STEP = 0.05
MAX_SAMPLES = 200_000


def _separation(mission: Mission, start: np.ndarray, end: np.ndarray, duration: np.ndarray,
                speed: np.ndarray) -> np.ndarray:  # fmt: skip
    """Least separation (N + 1, N + 1) of the UAVs flying from ``start`` toward ``end`` (N, D)
    for ``duration`` (N,) seconds at ``speed`` (N,), all from time 0, then staying, and the
    leader (last, at the leader-frame origin): straight lines (exact), or with the mission's
    ``omega_max`` its turn-aware paths, sampled every :data:`SAMPLE_STEP` seconds and joined
    by segments."""
    if mission.omega_max is None:
        origin = np.zeros((1, start.shape[1]))
        return straight_separation(np.vstack([start, origin]), np.vstack([end, origin]),
                                   np.append(duration, 0.0)).distance  # fmt: skip
    if mission.model == "aircraft":
        return _plan_separation(mission, start, end, duration, speed)
    horizon = float(np.max(duration, initial=0.0))
    times = np.linspace(0.0, horizon, min(MAX_SAMPLES, int(math.ceil(horizon / SAMPLE_STEP)) + 1))
    points = np.stack([
        turn_path(start[i], end[i], np.minimum(times, duration[i]), leader_speed=mission.leader_speed,
                  max_speed=float(speed[i]), omega_max=mission.omega_max, heading=mission.heading, delay=mission.delay)
        for i in range(len(start))
    ], axis=1)  # fmt: skip
    return _with_leader(points, times)


def _with_leader(points: np.ndarray, times: np.ndarray) -> np.ndarray:
    """:func:`min_separation` of sampled paths (T, N, D) and the leader, still at the origin."""
    leader = np.zeros(points.shape[:1] + (1,) + points.shape[2:])
    return min_separation(np.concatenate([points, leader], axis=1), times).distance


def _plan_separation(mission: Mission, start: np.ndarray, end: np.ndarray, duration: np.ndarray,
                     speed: np.ndarray) -> np.ndarray:  # fmt: skip
    """:func:`_separation` along the aircraft model's plans (each capped at its speed), the
    flights sampled every :data:`SAMPLE_STEP` seconds up to ``duration`` and then held."""
    horizon = float(np.max(duration, initial=0.0))
    times = np.linspace(0.0, horizon, min(MAX_SAMPLES, int(math.ceil(horizon / SAMPLE_STEP)) + 1))
    points = np.stack([
        plan_path(start[i], end[i], np.minimum(times, duration[i]), **aircraft_model(mission, speed=float(speed[i])))
        for i in range(len(start))
    ], axis=1)  # fmt: skip
    return _with_leader(points, times)


def _screen(mission: Mission, limit: float) -> CollisionResult:
    slots = mission.slots
    free = mission.assignment != "fixed"
    sd = standby_set(mission).points if free else standby_points(mission)
    n = mission.n_uavs
    least = math.inf
    switches = 0

    full = np.full(n, mission.max_speed)

    def fly(start: np.ndarray, end: np.ndarray) -> np.ndarray:
        return move_times(mission, end - start, speed=mission.max_speed)

    who = (*mission.names, "leader")
    found: dict[tuple[int, int, int, int, int], float] = {}  # (i, j, origin, target, approach)

    def check(dist: np.ndarray, origin: int, target: int, approach: int) -> None:
        """Conflicts of one leg, formations numbered from 1 (0: the standby points); a leg
        met again (the return flight of every switch from one formation) is listed once,
        at its least separation."""
        nonlocal least
        least = min(least, float(dist.min()))
        for i in range(n + 1):
            for j in range(i + 1, n + 1):
                if dist[i, j] < limit:
                    key = (i, j, origin, target, approach)
                    found[key] = min(found.get(key, math.inf), float(dist[i, j]))

    back: dict[int, tuple[np.ndarray, np.ndarray]] = {}  # per formation a: separations, reach
    for a, b in occurring_pairs(mission):
        if a != b:
            switches += 1
            p0 = slots[:, a]
            p1 = _targets(mission, p0, slots[:, b])
            check(_separation(mission, p0, p1, fly(p0, p1), full), a + 1, b + 1, 1)
        if a not in back:
            # The return flights from a's slots to the standby points (assigned ones with
            # interchangeable UAVs), cut at the idle time.
            perm = assigned(mission, slots[:, a], sd).perm if free else np.arange(n)
            order = np.argsort(perm)  # row i: the UAV that returns to standby point i
            flights = return_flights(dataclasses.replace(mission, slots=slots[order]), sd, mission.idle_time)
            undo = np.argsort(order)  # back to the UAVs' order
            reach, flown = flights.reach[undo, a], flights.flown[undo, a]
            # Toward the standby points (the reach where the idle time cut a flight short).
            toward = reach if mission.omega_max is None else sd[undo]
            back[a] = (_separation(mission, slots[:, a], toward, flown, flights.speed[undo, a]), reach)
            check(back[a][0], a + 1, 0, 2)
        switches += 1
        x = back[a][1]
        to = _targets(mission, x, slots[:, b])
        check(_separation(mission, x, to, fly(x, to), full), 0, b + 1, 2)
    conflicts = [Conflict((who[i], who[j]), o, t, ap, d) for (i, j, o, t, ap), d in found.items()]
    return CollisionResult(limit, least, conflicts, switches)


def screen_flights(reports: Sequence[SwitchReport], dt: float, safety_distance: float) -> CollisionResult:
    """Screen the simulated flights of :func:`sdfast.simulate_scenario` (its reports, sampled
    every ``dt`` seconds) the same way: for each leg, every UAV's leader-frame path from the
    leg's common start, joined by segments (a UAV that has arrived stays at its slot), the
    exact least separation of every pair. Conflicts number the SD point 0.

    Parameters
    ----------
    reports : sequence of SwitchReport
        From :func:`sdfast.simulate_scenario`.
    dt : float
        Seconds between the samples of the paths, > 0.
    safety_distance : float
        Metres, > 0.

    Returns
    -------
    CollisionResult

    Raises
    ------
    SdfastError (a ValueError)
        A non-positive ``dt`` or safety distance, or reports of different missions.

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("example4"))
    >>> legs = sdfast.simulate_scenario(mission, 1, [2, 3], omega_max=0.5)
    >>> screen = sdfast.screen_flights(legs, 0.5, 100.0)
    >>> round(screen.min_separation, 1), screen.conflicts
    (1108.7, [])
    """
    limit = _positive(safety_distance, "safety_distance")
    dt = _positive(dt, "dt")
    names = list(dict.fromkeys(r.uav for r in reports))
    n = len(names)
    if n == 0 or len(reports) % n:
        raise MissionError("reports: expected the reports of simulate_scenario (the same legs for every UAV)")
    per = len(reports) // n
    conflicts: list[Conflict] = []
    least = math.inf
    for k in range(per):
        group = [reports[i * per + k] for i in range(n)]
        length = max(len(r.path) for r in group)
        paths = np.stack([np.vstack([r.path, np.repeat(r.path[-1:], length - len(r.path), 0)]) for r in group], 1)
        sep = min_separation(paths, dt * np.arange(length))
        least = min(least, sep.min)
        for i in range(n):
            for j in range(i + 1, n):
                if sep.distance[i, j] < limit:
                    g = group[0]
                    conflicts.append(Conflict((names[i], names[j]), g.origin, g.target, g.approach, float(sep.distance[i, j])))
    return CollisionResult(limit, least, conflicts, per)
