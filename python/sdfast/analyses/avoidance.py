"""Collision-free reconfiguration of a whole mission (docs/model.md, "Collision-free
reconfiguration"): every switch a scenario contains, for both approaches, planned with
:func:`sdfast.deconflict`, and the mission's statistics with the safe flights' times beside
those without avoidance."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._html import HtmlReport
from ..avoid import Deconfliction, deconflict_many, default_margin
from ..costs import (CostModel, aircraft_model, assigned, move_times, named_for_the_mission, occurring_pairs, plan_times,
                     standby_points, time_costs)
from ..interchangeable import assignment_costs, formation_points, standby_set
from ..errors import MissionError
from ..mission import Mission
from ..scenario import evaluate_scenarios
from ..stats import ScenarioStats
from .collisions import _positive
from .summary import stats_keys


@dataclass(frozen=True, eq=False, repr=False)
class AvoidedSwitch(HtmlReport):
    """One switch planned without collisions: from formation ``origin`` to ``target``
    (numbered from 1; 0 is the standby points) in ``approach`` 1 or 2 (2: the flights to the
    standby points, and the switches from them).

    Attributes
    ----------
    origin, target, approach : int
    plan : Deconfliction

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("example4"))
    >>> first = sdfast.avoidance_report(mission, 500.0).switches[0]
    >>> first.origin, first.target, first.approach, round(first.plan.makespan, 2)
    (1, 2, 1, 66.67)
    """

    origin: int
    target: int
    approach: int
    plan: Deconfliction

    def as_dict(self) -> dict[str, Any]:
        return {"from": self.origin, "to": self.target, "approach": self.approach, **self.plan.as_dict()}


@dataclass(frozen=True, eq=False, repr=False)
class AvoidanceReport(HtmlReport):
    """Every switch's safe plan, the least separation over the mission, and the formation's
    statistics with avoidance (``safe``) and without (``free``: every UAV leaving at once).

    Attributes
    ----------
    safety_distance : float
    model : str
    switches : list of AvoidedSwitch
        Each with its plan; a plan's ``tracking_margin`` says how far flights may stray from
        it and still keep the safety distance.
    min_separation : float
    safe, free : ScenarioStats
        The formation's statistics with and without avoidance.
    standby : ndarray, shape (N, D)
        The standby points (kept the safety distance apart).

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("example4"))
    >>> report = sdfast.avoidance_report(mission, 500.0)
    >>> bool(report.min_separation >= 500.0), round(report.safe.delta_avg, 4)
    (True, 0.363)
    """

    safety_distance: float
    model: str
    switches: list[AvoidedSwitch]
    min_separation: float
    safe: ScenarioStats
    free: ScenarioStats
    standby: np.ndarray

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: ``safety_distance``, ``model``, ``min_separation``, ``formation``
        (``{"avoidance": ..., "free": ...}``, each with the keys of ``--json``'s formation) and
        ``switches``."""
        least = self.min_separation if math.isfinite(self.min_separation) else None
        return {"safety_distance": self.safety_distance, "model": self.model, "min_separation": least,
                "standby": self.standby.tolist(),
                "formation": {"avoidance": stats_keys(self.safe), "free": stats_keys(self.free)},
                "switches": [s.as_dict() for s in self.switches]}  # fmt: skip


def _margin(mission: Mission, model: dict[str, Any]) -> float:
    """The mission's tracking margin, else the model's default."""
    return default_margin(model) if mission.tracking_margin is None else mission.tracking_margin


def _model(mission: Mission) -> dict[str, Any]:
    """The deconfliction keywords of the mission's flights."""
    if mission.model == "aircraft":
        kw = aircraft_model(mission)
        return {**kw, "matched": kw.pop("heading") == "matched"}
    if mission.omega_max is not None:
        raise MissionError(
            'omega_max: avoidance flies the thesis\' straight lines or the aircraft model; set model = "aircraft" '
            "to avoid collisions with turns"
        )
    return {"leader_speed": mission.leader_speed, "max_speed": mission.max_speed, "min_speed": None,
            "acceleration": mission.acceleration, "omega_max": None, "delay": 0.0, "climb_rate": None,
            "matched": True}  # fmt: skip


#: Points closer than this share of the safety distance count as coincident.
TOUCHING = 1e-6


def _repair(points: np.ndarray, limit: float, keep_off: list[np.ndarray], rounds: int = 200) -> tuple[np.ndarray, bool]:
    """``points`` (N, D) moved until every pair and every point and its fixed obstacles
    (``keep_off[i]``, (K, D)) are at least ``limit`` apart: each violating pair pushed apart
    symmetrically along the line joining it, a point too close to an obstacle pushed away from
    it (radially), to 1e-9 beyond the limit; and whether anything moved."""
    p = np.array(points, dtype=float)
    goal = limit * (1 + 1e-9)
    moved_any = False
    for _ in range(rounds):
        moved = False
        for i in range(len(p)):
            for c in keep_off[i]:
                d = p[i] - c
                r = float(np.linalg.norm(d))
                if r < limit:
                    # On (or within a micrometre of) the obstacle the direction is noise: a
                    # fixed one (behind it) keeps the result from flipping.
                    u = d / r if r > TOUCHING * limit else -np.eye(p.shape[1])[0]
                    p[i] = c + u * goal
                    moved = True
            for j in range(i + 1, len(p)):
                d = p[j] - p[i]
                r = float(np.linalg.norm(d))
                if r < limit:
                    u = d / r if r > TOUCHING * limit else np.eye(p.shape[1])[1]
                    mid = 0.5 * (p[i] + p[j])
                    p[i], p[j] = mid - 0.5 * goal * u, mid + 0.5 * goal * u
                    moved = True
        moved_any |= moved
        if not moved:
            return p, moved_any
    raise MissionError(f"safety_distance: the standby points cannot be moved {limit:g} m apart in {rounds} sweeps")


def _clear(p: np.ndarray, i: int, x: np.ndarray, limit: float, keep_off: list[np.ndarray]) -> bool:
    """Whether point i at ``x`` keeps ``limit`` from the other points and its obstacles."""
    others = np.delete(p, i, axis=0)
    near = np.concatenate([others, keep_off[i]]) if len(keep_off[i]) else others
    return bool(len(near) == 0 or np.min(np.linalg.norm(near - x, axis=1)) >= limit)


def separated_standby(points: np.ndarray, limit: float, *, leader: bool = True, keep_off: list[np.ndarray] | None = None,
                      cost: Any = None, joint: Any = None, max_evaluations: int = 2000) -> np.ndarray:  # fmt: skip
    """Standby points (N, D) that keep ``limit`` metres from each other, from the leader (the
    origin, with ``leader``) and from each point's obstacles ``keep_off[i]`` ((K, D): the
    slots other UAVs fly to while it waits). Points already clear are returned unchanged.
    Otherwise they are repaired (:func:`_repair`) and then improved by a compass search that
    keeps every constraint: for ``cost(i, x)`` (UAV i's objective at ``x``), or for
    ``joint(points)`` (one objective of all the points, as the formation's expected time):
    a local optimum under the constraint, never worse than the repair."""
    p = np.array(points, dtype=float)
    n, dim = p.shape
    extra = [np.zeros((0, dim)) for _ in range(n)] if keep_off is None else [np.asarray(k, dtype=float).reshape(-1, dim) for k in keep_off]
    if leader:
        extra = [np.concatenate([k, np.zeros((1, dim))]) for k in extra]
    p, moved = _repair(p, limit, extra)
    if not moved or (cost is None and joint is None):
        return p

    def moved_to(i: int, x: np.ndarray) -> np.ndarray:
        q = p.copy()
        q[i] = x
        return q

    # Per UAV its own objective, or (joint) the one objective in every slot.
    best = [float(cost(i, p[i])) for i in range(n)] if joint is None else [float(joint(p))] * n
    step, evaluations = 0.5 * limit, 0
    while step > 1e-3 * limit and evaluations < max_evaluations:
        improved = False
        for i in range(n):
            for k in range(2 * dim):
                x = p[i].copy()
                x[k // 2] += step if k % 2 == 0 else -step
                if not _clear(p, i, x, limit * (1 + 1e-9), extra):
                    continue
                c = float(cost(i, x)) if joint is None else float(joint(moved_to(i, x)))
                evaluations += 1
                if c < best[i]:
                    p[i], improved = x, True
                    best = [c] * n if joint is not None else [*best[:i], c, *best[i + 1:]]
        if not improved:
            step *= 0.5
    return p


def mission_standby(mission: Mission, points: np.ndarray, limit: float, *, leader: bool = True) -> np.ndarray:
    """The mission's standby points (N, D) made safe for avoidance (:func:`separated_standby`):
    apart from each other and the leader, and (fixed slots) from the slots of the other UAVs;
    improved under that constraint for the mission's objective: each UAV's expected distance
    ("distance") or time ("time") to its slots, or the formation's expected time
    ("formation", its last UAV's per formation)."""
    slots, weights = mission.slots, mission.weights
    free_slots = mission.assignment != "fixed"
    n = len(points)
    keep_off = None if free_slots else [np.concatenate([slots[j] for j in range(n) if j != i]) for i in range(n)]

    # The aircraft model's many nearby switches: one plan map for the search.
    timer = plan_times(mission) if mission.model == "aircraft" else None

    def cost(i: int, x: np.ndarray) -> float:
        d = slots[i] - x if not free_slots else formation_points(mission).reshape(-1, x.shape[0]) - x
        if mission.standby == "distance":
            w = weights if not free_slots else np.repeat(weights, n) / n
            return float(w @ np.linalg.norm(d, axis=1))
        w = weights if not free_slots else np.repeat(weights, n) / n
        return float(w @ move_times(mission, d, timer=timer))

    def formation_time(p: np.ndarray) -> float:
        # The formation's expected switch time from the points: its last UAV's, per formation.
        return float(weights @ move_times(mission, slots - p[:, None, :], timer=timer).max(axis=0))

    if mission.standby == "formation" and not free_slots:
        return separated_standby(points, limit, leader=leader, keep_off=keep_off, joint=formation_time)
    return separated_standby(points, limit, leader=leader, keep_off=keep_off, cost=cost)


def avoidance_report(mission: Mission, safety_distance: float | None = None, *, leader: bool = True) -> AvoidanceReport:
    """Plan every switch of the mission without collisions and price the mission with the
    safe flights.

    Every switch some scenario contains is planned with :func:`sdfast.deconflict`: Approach
    1's switches from slot to slot, Approach 2's flights from each formation to the standby
    points (cut at the idle time when one is set) and its switches from there. The standby
    points are first made safe (:func:`mission_standby`: apart from each other, the leader and
    the other UAVs' slots, then improved under that constraint). Mission times then take each
    UAV's arrival (departure delay plus flight) and the formation's makespan.

    Parameters
    ----------
    mission : Mission
        The thesis' straight lines, or ``model = "aircraft"``. With interchangeable UAVs
        (``assignment``) every switch flies the assignment's choice of slots (CAPT's, say),
        from the standby set or, with a finite ``idle_time``, from where the safe return
        flights to it are when the command comes.
    safety_distance : float, optional
        Default the mission's ``safety_distance``.
    leader : bool, optional
        Keep the distance from the leader too (default True).

    Returns
    -------
    AvoidanceReport

    Raises
    ------
    MissionError
        No safety distance, turns without the aircraft model, or a switch that cannot be
        planned (the message names the switch and the UAVs).

    Examples
    --------
    At the thesis' scale (1 km spacing) a 500 m safety distance changes Approach 1 more than
    Approach 2: the two-stage strategy gains.

    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("example4"))
    >>> report = sdfast.avoidance_report(mission, 500.0)
    >>> round(report.free.delta_avg, 4), round(report.safe.delta_avg, 4)
    (0.3562, 0.363)
    """
    limit = _positive(mission.safety_distance if safety_distance is None else safety_distance, "safety_distance")
    free_slots = mission.assignment != "fixed"
    model = _model(mission)
    margin = _margin(mission, model)
    slots, names = mission.slots, mission.names
    forms = formation_points(mission)  # (M, N, D): formation a's slots

    def src(a: int) -> np.ndarray:
        """Where the UAVs are in formation a (row i: UAV i, or the UAV in slot i)."""
        return forms[a] if free_slots else slots[:, a]

    def toward(start: np.ndarray, b: int | None) -> np.ndarray:
        """Where the UAVs at ``start`` fly to: formation b's slots, or the standby points."""
        goal = sd if b is None else (forms[b] if free_slots else slots[:, b])
        return goal[assigned(mission, start, goal).perm] if free_slots else goal

    # The standby points keep what the plans keep: the distance and twice the margin.
    sd = mission_standby(mission, standby_set(mission).points if free_slots else standby_points(mission),
                         limit + 2 * margin, leader=leader)  # fmt: skip
    if free_slots:
        base = assignment_costs(mission, standby=sd, idle_time=mission.idle_time)
        free_costs = assignment_costs(mission, idle_time=mission.idle_time)
    else:
        base = time_costs(mission, standby=sd, idle_time=mission.idle_time)
        free_costs = time_costs(mission, idle_time=mission.idle_time)
    pairs = occurring_pairs(mission)
    one = [(a, b) for a, b in pairs if a != b]
    before = sorted({a for a, _ in pairs})
    after = sorted({b for _, b in pairs})

    def plan(starts: list[np.ndarray], labels: list[tuple[int, int, int]]) -> list[AvoidedSwitch]:
        if not labels:
            return []
        targets = [toward(p, t - 1 if t else None) for p, (_, t, _) in zip(starts, labels)]
        runs = deconflict_many(np.stack(starts), np.stack(targets), limit, leader=leader, order=None, model=model,
                               names=None if free_slots else tuple(names), margin=margin)  # fmt: skip
        out = []
        for (o, t, approach), r in zip(labels, runs):
            if isinstance(r, str):
                where = f"{'standby points' if o == 0 else f'formation {o}'} -> {'standby points' if t == 0 else f'formation {t}'}"
                msg = r.split(": ", 1)[-1]
                raise MissionError(f"safety_distance: approach {approach}, {where}: {msg}")
            out.append(AvoidedSwitch(o, t, approach, r))
        return out

    switches = plan([src(a) for a, _ in one], [(a + 1, b + 1, 1) for a, b in one])
    back = plan([src(a) for a in before], [(a + 1, 0, 2) for a in before])
    c, c0 = np.array(base.transition), np.array(base.standby)

    def price(cost: np.ndarray, at: tuple[Any, ...], s: AvoidedSwitch) -> None:
        # Per UAV its arrival, the formation its makespan; interchangeable UAVs: the makespan.
        if free_slots:
            cost[(0, *at)] = s.plan.makespan
        else:
            cost[(slice(len(names)), *at)] = s.plan.arrival
            if cost.shape[0] > len(names):
                cost[(-1, *at)] = s.plan.makespan

    for s in switches:
        price(c, (s.origin - 1, s.target - 1), s)
    if mission.idle_time is None:
        out = plan([sd for _ in after], [(0, b + 1, 2) for b in after])
        for s in out:
            price(c0, (s.target - 1,), s)
    else:
        # Where each UAV is when the command comes: along its safe return flight (with
        # interchangeable UAVs the assignment then picks the slots from there).
        reach = {s.origin - 1: s.plan.positions([mission.idle_time])[:, 0] for s in back}
        out = plan([reach[a] for a, _ in pairs], [(a + 1, b + 1, 2) for a, b in pairs])
        for s in out:
            price(c0, (s.origin - 1, s.target - 1), s)
    switches += back + out
    safe = _formation(mission, dataclasses.replace(base, transition=c, standby=c0))
    free = _formation(mission, free_costs)
    least = min((s.plan.min_separation for s in switches), default=math.inf)
    return AvoidanceReport(limit, mission.model, switches, least, safe, free, sd)


def avoid_scenario(mission: Mission, start: int, commands: list[int], safety_distance: float | None = None, *,
                   leader: bool = True) -> list[AvoidedSwitch]:  # fmt: skip
    """The safe plans of one scenario (fixed slots): from formation ``start`` through
    ``commands`` (numbered from 1), Approach 1 slot to slot and Approach 2 via the standby
    points (moved apart where they are too close), in flight order."""
    limit = _positive(mission.safety_distance if safety_distance is None else safety_distance, "safety_distance")
    model = _model(mission)
    margin = _margin(mission, model)
    slots = mission.slots
    sd = mission_standby(mission, standby_points(mission), limit + 2 * margin, leader=leader)
    legs: list[tuple[int, int, int, np.ndarray, np.ndarray]] = []
    here = start
    for b in commands:
        if b != here:
            legs.append((here, b, 1, slots[:, here - 1], slots[:, b - 1]))
        here = b
    here = start
    for b in commands:
        legs += [(here, 0, 2, slots[:, here - 1], sd), (0, b, 2, sd, slots[:, b - 1])]
        here = b
    runs = deconflict_many(np.stack([leg[3] for leg in legs]), np.stack([leg[4] for leg in legs]), limit,
                           leader=leader, order=None, model=model, names=tuple(mission.names),
                           margin=margin)  # fmt: skip
    out = []
    for (o, t, approach, _, _), r in zip(legs, runs):
        if isinstance(r, str):
            raise MissionError(f"safety_distance: approach {approach}, {o or 'SD'} -> {t or 'SD'}: {r.split(': ', 1)[-1]}")
        out.append(AvoidedSwitch(o, t, approach, r))
    return out


def _formation(mission: Mission, costs: CostModel) -> ScenarioStats:
    with named_for_the_mission():
        stats = evaluate_scenarios(costs.transition, costs.standby, mission.commands, mission.starts)
    per_uav, formation = costs.split(stats)
    return per_uav[0] if formation is None else formation


__all__ = ["AvoidanceReport", "AvoidedSwitch", "avoid_scenario", "avoidance_report", "mission_standby", "separated_standby"]
