"""Collision-free reconfiguration (docs/model.md, "Collision-free reconfiguration"): one
switch of N UAVs planned so that every pair, and every UAV and the leader, stay at least
``safety_distance`` apart at every instant, by prioritized planning in space-time with waits,
slower plans, detours and side steps to holding points."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._reprs import deconfliction_text
from .track import Track, deconfliction_track
from ._html import HtmlReport
from . import _core
from ._validate import boolean, choice, finite_array, integer, optional_real, positive_float, real, speeds
from .errors import SdfastError
from .flight import HEADINGS, WORDS


@dataclass(frozen=True, eq=False, repr=False)
class Deconfliction(HtmlReport):
    """A switch planned without collisions (:func:`sdfast.deconflict`).

    Attributes
    ----------
    start, target : ndarray, shape (N, D)
        Leader-frame start and target of each UAV.
    delay : ndarray, shape (N,)
        Departure delay (s): how long each UAV waits in its slot (at the leader's velocity)
        before it flies its plan.
    time : ndarray, shape (N,)
        Flight time after the delay (s); ``arrival = delay + time``.
    segments : ndarray, shape (N, S, 4) or None
        The aircraft model's pieces of each plan after its delay (turn rate, speed change,
        climb rate, duration, as :func:`sdfast.plan_switch`), zero-padded; None for the
        thesis' straight lines (each UAV flies its line in ``time`` seconds).
    word : tuple of str or None
        Each plan's word (aircraft model).
    max_speed : ndarray, shape (N,)
        The top speed each plan was made with: ``max_speed`` unless a slower plan was needed
        to clear a start or a target no wait clears.
    via : tuple of (ndarray, shape (D,), or None)
        Per UAV the point a detour passes through, or the holding point of a side step; None
        for a direct flight.
    route : tuple of ndarray, shape (L, D + 1)
        Per UAV its flight after the delay, leg by leg: each leg's end point and duration (s);
        a hold repeats its point (a UAV that stepped aside waits there, still in the leader
        frame). Durations sum to ``time``; a direct flight is one leg.
    names : tuple of str
        The UAVs' names: ``names`` as given, else "UAV 1", "UAV 2", ... (row 0 is "UAV 1",
        as in mission files and the command line; errors name UAVs the same way).
    waited_for : tuple
        For each UAV, the UAV (its name) or ``"leader"`` whose conflict set its delay last,
        or None when it left at once.
    makespan, free_makespan : float
        When the last UAV arrives (s), with avoidance and with every UAV leaving at once on
        its least-time plan (without avoidance).
    lower_bound : float
        No plan arrives before it: the largest of the UAVs' own least times (with fixed slots
        it is ``free_makespan``).
    min_separation : float
        The least distance between any two UAVs (and the leader) over the switch: a certified
        lower bound, within 1e-6 m of the attained closest approach.
    closest_pair : tuple
        The pair at the least separation (names, or "leader").
    closest_time : float
        When it occurs (s after the command).
    safety_distance : float
    tracking_margin : float
        How far a flight may stray from its plan (m): the plans keep ``safety_distance + 2
        tracking_margin``, so flights within the margin of their plans keep
        ``safety_distance``. The aircraft model's default covers sdfast's plan tracking
        (:func:`sdfast.simulate_switch` with ``guidance="plan"``), which strays by under 1 mm.
    model : str
        "aircraft" or "thesis" (straight lines).

    Examples
    --------
    >>> import sdfast
    >>> plan = sdfast.deconflict([[-20.0, 0.0], [0.0, -20.0]], [[20.0, 0.0], [0.0, 20.0]],
    ...                          safety_distance=10.0, leader=False, leader_speed=5.0, max_speed=20.0)
    >>> plan.delay.round(2).tolist(), plan.waited_for, bool(plan.min_separation >= 10.0)
    ([0.0, 1.15], (None, 'UAV 1'), True)
    """

    start: np.ndarray
    target: np.ndarray
    delay: np.ndarray
    time: np.ndarray
    segments: np.ndarray | None
    word: tuple[str, ...] | None
    max_speed: np.ndarray
    via: tuple[np.ndarray | None, ...]
    route: tuple[np.ndarray, ...]
    waited_for: tuple[str | None, ...]
    makespan: float
    free_makespan: float
    lower_bound: float
    min_separation: float
    closest_pair: tuple[str, str]
    closest_time: float
    safety_distance: float
    model: str
    leader_speed: float
    top_speed: float
    start_speed: float
    acceleration: float | None
    names: tuple[str, ...]
    omega_max: float | None = None
    tracking_margin: float = 0.0

    def __repr__(self) -> str:
        return deconfliction_text(self)

    def track(self, times: Any, frame: str = "leader") -> Track:
        """Every UAV sampled at ``times`` (T,) seconds after the command (ascending, >= 0):
        positions (N, T, D) in the ``frame`` ("leader" or "earth"), headings (rad) and Earth
        speeds (m/s) (N, T), along the flights the separation was certified on."""
        return deconfliction_track(self, times, frame)

    @property
    def arrival(self) -> np.ndarray:
        """When each UAV arrives (s): ``delay + time``."""
        return self.delay + self.time

    def positions(self, times: Any) -> np.ndarray:
        """Leader-frame positions (N, T, D) of every UAV at ``times`` (T,) seconds after the
        command: the flights the separation was certified on (waiting, then the plan, then
        holding the target)."""
        t = finite_array(times, "times").reshape(-1)
        n, dim = self.start.shape
        start = np.zeros((n, 3))
        start[:, :dim] = self.start
        legs = max(len(r) for r in self.route)
        route = np.full((n, legs, 4), np.nan)
        for i, r in enumerate(self.route):
            route[i, : len(r), :dim] = r[:, :dim]
            route[i, : len(r), dim:3] = 0.0
            route[i, : len(r), 3] = r[:, dim]
        seg = np.zeros((n, 1, 4)) if self.segments is None else self.segments
        p = _core.safe_path_points(start, route, np.ascontiguousarray(self.delay), np.ascontiguousarray(seg),
                                   self.leader_speed, self.start_speed, self.acceleration, self.segments is None,
                                   np.ascontiguousarray(t))  # fmt: skip
        return p[..., :dim]

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: ``{"makespan", "free_makespan", "min_separation", "safety_distance",
        "tracking_margin", "uavs": [{"name", "start",
        "target", "via", "delay", "time", "segments"}]}`` (segments without padding; None for
        straight lines; ``via`` None for a direct flight)."""
        uavs = []
        for i in range(self.start.shape[0]):
            seg = None if self.segments is None else [list(map(float, r)) for r in self.segments[i] if np.any(r != 0)]
            point = self.via[i]
            via = None if point is None else point.tolist()
            route = [{"to": r[:-1].tolist(), "duration": float(r[-1])} for r in self.route[i]]
            uavs.append({"name": self.names[i], "start": self.start[i].tolist(), "target": self.target[i].tolist(), "via": via,
                         "route": route,
                         "delay": float(self.delay[i]), "time": float(self.time[i]), "segments": seg})  # fmt: skip
        return {"makespan": self.makespan, "free_makespan": self.free_makespan, "lower_bound": self.lower_bound,
                "min_separation": self.min_separation if math.isfinite(self.min_separation) else None,
                "safety_distance": self.safety_distance, "tracking_margin": self.tracking_margin,
                "uavs": uavs}  # fmt: skip


def _model(leader_speed: Any, max_speed: Any, min_speed: Any, acceleration: Any, omega_max: Any, delay: Any,
           climb_rate: Any, heading: Any) -> dict[str, Any]:  # fmt: skip
    vl, vm, accel = speeds(leader_speed, max_speed, acceleration)
    return {"leader_speed": vl, "max_speed": vm, "min_speed": optional_real(min_speed, "min_speed"),
            "acceleration": accel, "omega_max": None if omega_max is None else positive_float(omega_max, "omega_max"),
            "delay": real(delay, "delay", low=0.0), "climb_rate": optional_real(climb_rate, "climb_rate"),
            "matched": choice(heading, "heading", HEADINGS) == "matched"}  # fmt: skip


def _order(priority: Any, n: int) -> list[int] | None:
    if priority is None:
        return None
    if isinstance(priority, (str, bytes)) or not hasattr(priority, "__len__"):
        raise TypeError(f"priority: expected a sequence of UAV indices, got {type(priority).__name__}")
    order = [integer(v, f"priority[{i}]") for i, v in enumerate(priority)]
    if sorted(order) != list(range(n)):
        raise SdfastError(f"priority: expected each UAV index 0..{n - 1} once, got {order}")
    return order


def _route(legs: np.ndarray, dim: int) -> np.ndarray:
    """A UAV's legs (L, 4) from the core, NaN rows dropped, as (L, D + 1)."""
    legs = legs[np.all(np.isfinite(legs), axis=1)]
    return np.concatenate([legs[:, :dim], legs[:, 3:]], axis=1)


def uav_names(names: Any, n: int) -> tuple[str, ...]:
    """``names`` of N UAVs checked (distinct strings), or "UAV 1", ..., "UAV N"."""
    if names is None:
        return tuple(f"UAV {i + 1}" for i in range(n))
    if isinstance(names, (str, bytes)) or not hasattr(names, "__len__"):
        raise TypeError(f"names: expected a sequence of {n} strings, got {type(names).__name__}")
    out = tuple(names)
    if len(out) != n or not all(isinstance(v, str) for v in out):
        raise SdfastError(f"names: expected {n} strings, one per UAV, got {out!r:.200}")
    if len(set(out)) != n or "leader" in out:
        raise SdfastError("names: the names must be distinct, and none of them 'leader'")
    return out


def named_uavs(message: str, names: tuple[str, ...]) -> str:
    """The core's message with "UAV k" (numbered from 1) replaced by the k-th name, in one
    pass (a name may itself read "UAV 2")."""
    return re.sub(r"\bUAV (\d+)\b", lambda m: names[int(m.group(1)) - 1] if 0 < int(m.group(1)) <= len(names) else m.group(0),
                  message)  # fmt: skip


#: The aircraft model's default tracking margin (m): sdfast's plan tracking at dt = 0.01 s
#: strays from the plans of the hard-switch suite by at most 0.8 mm (swaps, rings, columns,
#: lines; tests/test_avoid_tracked.py flies them all); a centimetre is over ten times that.
TRACKING_MARGIN = 0.01


def default_margin(model: dict[str, Any]) -> float:
    """The default tracking margin: :data:`TRACKING_MARGIN` for the aircraft model, 0 for
    the thesis' straight lines (which no tracker flies)."""
    return 0.0 if model["omega_max"] is None else TRACKING_MARGIN


def deconflict_many(start: np.ndarray, target: np.ndarray, safety_distance: float, *, leader: bool,
                    order: list[int] | None, model: dict[str, Any], names: tuple[str, ...] | None = None,
                    margin: float | None = None) -> list[Deconfliction | str]:  # fmt: skip
    """Safe plans of B switches, ``start``, ``target`` (B, N, D) validated: a
    :class:`Deconfliction` each, or the message of a switch that cannot be planned (its UAVs
    named by ``names``, default "UAV 1", ...). ``margin``: the tracking margin (default
    :func:`default_margin` of the model)."""
    margin = default_margin(model) if margin is None else margin
    r = _core.deconflict_batch(np.ascontiguousarray(start, dtype=float), np.ascontiguousarray(target, dtype=float),
                               safety_distance + 2 * margin, leader, order, model["leader_speed"], model["max_speed"],
                               model["min_speed"], model["acceleration"], model["omega_max"], model["delay"],
                               model["climb_rate"], model["matched"])  # fmt: skip
    n = start.shape[1]
    vl = model["leader_speed"]
    low = vl if model["min_speed"] is None else model["min_speed"]
    slot_speed = min(max(vl, low), model["max_speed"])
    lines = model["omega_max"] is None
    words = np.array(WORDS, dtype=object)

    names = uav_names(None, n) if names is None else names

    def name(j: int) -> str:
        return "leader" if j == n else names[j]

    out: list[Deconfliction | str] = []
    for k, err in enumerate(r["error"]):
        if err:
            out.append(named_uavs(err, names))
            continue
        waited = tuple(None if j < 0 else name(int(j)) for j in r["waited_for"][k])
        out.append(Deconfliction(
            start=start[k].copy(), target=target[k].copy(), delay=r["delay"][k], time=r["time"][k],
            segments=None if lines else r["segments"][k], word=None if lines else tuple(words[r["word"][k]]),
            max_speed=r["max_speed"][k], via=tuple(v[: start.shape[2]].copy() if np.all(np.isfinite(v)) else None for v in r["via"][k]),
            route=tuple(_route(legs, start.shape[2]) for legs in r["route"][k]),
            waited_for=waited, makespan=float(r["makespan"][k]),
            free_makespan=float(r["free_makespan"][k]), lower_bound=float(r["free_makespan"][k]), min_separation=float(r["min_separation"][k]),
            closest_pair=(name(int(r["pair"][k, 0])), name(int(r["pair"][k, 1]))),
            closest_time=float(r["closest_time"][k]), safety_distance=safety_distance,
            model="thesis" if lines else "aircraft", leader_speed=vl, top_speed=model["max_speed"], start_speed=slot_speed,
            acceleration=model["acceleration"], names=names, omega_max=model["omega_max"], tracking_margin=margin,
        ))  # fmt: skip
    return out


def deconflict(
    start: Any,
    target: Any,
    *,
    safety_distance: float,
    leader: bool = True,
    leader_speed: float,
    max_speed: float,
    min_speed: float | None = None,
    acceleration: float | None = None,
    omega_max: float | None = None,
    delay: float = 0.0,
    climb_rate: float | None = None,
    heading: str = "matched",
    priority: Any = None,
    names: Any = None,
    tracking_margin: float | None = None,
) -> Deconfliction:
    """Plan one switch of N UAVs so that every pair, and with ``leader`` every UAV and the
    leader (at the leader-frame origin), stay at least ``safety_distance`` apart at every
    instant.

    Prioritized planning in space-time: in priority order (``priority``, default by index)
    each UAV takes its least-time plan and the earliest departure delay (waiting in its slot,
    to within 0.02 s) at which it keeps clear of the flights already planned, of the UAVs
    still waiting at their starts and of the leader; when no wait clears it, slower plans and
    detours are tried. Switches no wait clears (swaps, rotations, reversals, mirrors: a target
    on another UAV's start) are planned with side steps: some UAVs step aside to a holding
    point beside their path, wait there and go on once the way is clear. Of all of these the
    plan that arrives first is kept (docs/model.md, "Collision-free reconfiguration", gives the
    search budget, the conditions under which a plan is always found and the bound on its
    makespan). Starts and targets closer than ``safety_distance`` are refused first.

    Parameters
    ----------
    start, target : array_like, shape (N, D)
        Leader-frame points (m), D = 2 or 3.
    safety_distance : float
        Least distance to keep (m), > 0.
    leader : bool, optional
        Keep the distance from the leader too (default True).
    leader_speed, max_speed, min_speed, acceleration, omega_max, delay, climb_rate, heading
        The aircraft model's keywords (:func:`sdfast.plan_switch`); without ``omega_max`` the
        thesis' straight lines (at constant leader-frame speed, or the trapezoid of section
        3.3 with ``acceleration``).
    priority : sequence of int, optional
        The UAVs' indices in planning order (a permutation of ``0..N-1``: rows of ``start``).
    names : sequence of str, optional
        The UAVs' names in results and messages (default "UAV 1", ..., "UAV N": row 0 is
        "UAV 1").
    tracking_margin : float, optional
        How far a flight may stray from its plan (m, >= 0): the plans keep
        ``safety_distance + 2 tracking_margin`` apart, from each other and from the leader.
        Default 0.01 m for the aircraft model (sdfast's plan tracking strays by
        under 1 mm), 0 for straight lines.

    Returns
    -------
    Deconfliction

    Raises
    ------
    SdfastError
        Starts or targets closer than ``safety_distance`` (plus twice the tracking margin), or a switch no plan of the search
        clears (the message names the UAVs).

    Examples
    --------
    >>> import sdfast
    >>> crossing = sdfast.deconflict([[-20, 0], [0, -20]], [[20, 0], [0, 20]], safety_distance=10,
    ...                              leader=False, leader_speed=0, max_speed=10)
    >>> crossing.delay.round(2).tolist(), round(crossing.makespan, 2), crossing.waited_for
    ([0.0, 1.42], 5.42, (None, 'UAV 1'))
    """
    a, b = finite_array(start, "start"), finite_array(target, "target")
    if a.ndim != 2 or a.shape[1] not in (2, 3) or a.shape[0] == 0:
        raise SdfastError(f"start: expected shape (N UAVs, 2 or 3), got {a.shape}")
    if b.shape != a.shape:
        raise SdfastError(f"target: expected shape {a.shape}, like start, got {b.shape}")
    limit = positive_float(safety_distance, "safety_distance")
    model = _model(leader_speed, max_speed, min_speed, acceleration, omega_max, delay, climb_rate, heading)
    margin = None if tracking_margin is None else real(tracking_margin, "tracking_margin", low=0.0)
    r = deconflict_many(a[None], b[None], limit, leader=boolean(leader, "leader"), order=_order(priority, a.shape[0]),
                        model=model, names=uav_names(names, a.shape[0]), margin=margin)[0]  # fmt: skip
    if isinstance(r, str):
        raise SdfastError(r)
    return r
