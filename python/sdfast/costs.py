"""The cost model: a mission turned into the scenario engine's inputs.

For each UAV, and for the formation (ready when its last UAV arrives: the maximum over UAVs
of each switch), the cost sets of both approaches: Approach 1's transition costs
``C[a, b]`` (command b after formation a, from slot to slot) and Approach 2's standby costs
``c0[b]`` (from the standby point) or, when its cost depends on the formation before the
command (finite idle time, energy), transition costs ``C0[a, b]`` of its own. Analyses take a
:class:`CostModel`; a new kind of cost is one more function here that returns one.

Everything that times a flight for a mission goes through :func:`move_times`, and everything
that places the standby points through :func:`standby_points`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, TypedDict

import numpy as np

from . import _core
from .assign import AssignResult, assign, assign_times
from .energy import optimal_return_speed
from ._validate import finite_array, renamed
from .errors import MissionError, SdfastError
from .median import geometric_median
from .mission import Mission
from .motion import times_of
from .stats import ScenarioStats
from .standby import formation_standby, standby_point
from .flight import aircraft_standby, plan_energy, plan_switch, position_at
from .kinematics import FLOWN_ARRIVAL, in_hold
from .turn import turn_path, turn_standby, turn_time


class SwitchSpeeds(TypedDict):
    """The keywords that time a switch."""

    leader_speed: float
    max_speed: float
    acceleration: float | None


def switch_speeds(mission: Mission) -> SwitchSpeeds:
    """The mission's ``leader_speed``, ``max_speed`` and ``acceleration``, as keywords."""
    return {"leader_speed": mission.leader_speed, "max_speed": mission.max_speed, "acceleration": mission.acceleration}


def aircraft_model(mission: Mission, *, speed: float | None = None) -> dict[str, Any]:
    """The keywords of :func:`sdfast.plan_switch` for the mission's aircraft; ``speed`` (a
    return speed) caps the envelope below ``max_speed``."""
    top = mission.max_speed if speed is None else speed
    low = mission.leader_speed if mission.min_speed is None else mission.min_speed
    return {"leader_speed": mission.leader_speed, "max_speed": top, "min_speed": min(low, top),
            "acceleration": mission.acceleration, "omega_max": mission.omega_max, "delay": mission.delay,
            "climb_rate": mission.climb_rate, "heading": mission.heading}  # fmt: skip


def plan_times(mission: Mission, *, reach: float | None = None) -> Any:
    """A plan map for an optimizer's many nearby aircraft switches (``_core.PlanTimes``):
    each time a flyable plan's, the full planner's on nearly every switch; what it returns
    is priced again by :func:`move_times` before a user sees it."""
    kw = aircraft_model(mission)
    args = (kw["leader_speed"], kw["max_speed"], kw["min_speed"], kw["acceleration"], kw["omega_max"], kw["delay"],
            kw["climb_rate"], kw["heading"] == "matched")  # fmt: skip
    return _core.PlanTimes(*args) if reach is None else _core.PlanTimes(*args, reach=reach)


def move_times(mission: Mission, d: np.ndarray, *, speed: float | None = None, timer: Any = None) -> np.ndarray:
    """Seconds to fly leader-frame displacements ``d`` (..., D): at ``max_speed`` with the
    mission's acceleration profile, or at Earth speed ``speed`` (return flights), constant.
    With the mission's ``omega_max``: turn-aware times at that speed (:func:`sdfast.turn_time`,
    from and to formation heading, the mission's ``heading`` and ``delay``). With ``model =
    "aircraft"``: the plan times of :func:`sdfast.plan_switch` (``speed`` caps the envelope),
    or of the plan map ``timer`` (:func:`plan_times`)."""
    if mission.model == "aircraft":
        d = np.asarray(d, dtype=float)
        if timer is not None and speed is None:
            flat = np.ascontiguousarray(d.reshape(-1, d.shape[-1]))
            return np.asarray(timer.times(flat), dtype=float).reshape(d.shape[:-1])
        plan = plan_switch(np.zeros(d.shape[-1]), d, **aircraft_model(mission, speed=speed))
        return np.asarray(plan.time, dtype=float)
    if mission.omega_max is not None:
        with renamed(target="slots"):
            turn = turn_time(np.zeros(2), d, leader_speed=mission.leader_speed,
                             max_speed=mission.max_speed if speed is None else speed,
                             omega_max=mission.omega_max, heading=mission.heading, delay=mission.delay)  # fmt: skip
        return np.asarray(turn.time, dtype=float)
    if speed is not None:
        return times_of(d, "slots", leader_speed=mission.leader_speed, max_speed=speed)
    return times_of(d, "slots", **switch_speeds(mission))


def assigned(mission: Mission, start: np.ndarray, target: np.ndarray, *, timer: Any = None) -> AssignResult:
    """The mission's assignment (its ``assignment`` objective) of UAVs at ``start`` to the
    slots ``target``, (..., N, D) each, timed like every switch (acceleration included; with
    ``model = "aircraft"`` by its plan times, or the plan map ``timer``)."""
    if mission.model == "aircraft":
        start, target = np.asarray(start, dtype=float), np.asarray(target, dtype=float)
        d = target[..., None, :, :] - start[..., :, None, :]  # UAV i to slot j
        times = move_times(mission, d, timer=timer)
        return assign_times(times, objective=mission.assignment, squared=np.sum(d * d, axis=-1))
    return assign(start, target, objective=mission.assignment, **switch_speeds(mission))


def points_for(mission: Mission, weights: np.ndarray, objective: str) -> np.ndarray:
    """Standby points (N, D) for formation probabilities ``weights`` (M,): "distance" (the
    weighted geometric median), "time" (least expected switch time, with the mission's
    acceleration, or turn-aware with its ``omega_max``: a local optimum) or "formation" (all
    UAVs together, constant speed, straight lines)."""
    vl, vm = mission.leader_speed, mission.max_speed
    if objective == "distance":
        return geometric_median(mission.slots, weights).x
    if mission.model == "aircraft":
        return _aircraft_points(mission, weights, objective)
    if objective == "time":
        if mission.omega_max is not None:  # then refined for the turn-aware expected time
            with renamed(points="slots"):
                return turn_standby(mission.slots, weights, leader_speed=vl, max_speed=vm, omega_max=mission.omega_max,
                                    heading=mission.heading, delay=mission.delay).x  # fmt: skip
        return standby_point(
            mission.slots, weights, leader_speed=vl, max_speed=vm, objective="time", acceleration=mission.acceleration
        ).x
    return formation_standby(mission.slots, weights, leader_speed=vl, max_speed=vm).x


def _aircraft_points(mission: Mission, weights: np.ndarray, objective: str) -> np.ndarray:
    """Standby points optimized for the aircraft model that prices them. "time": each UAV's
    expected plan time, refined by compass search from the straight-line time-optimal point.
    "formation": the best, by the formation's expected time ``sum_b q_b max_i T_i`` under the
    model, of the straight-line formation points, the distance points and the "time" points
    (so never worse than the distance points)."""
    vl, vm, n = mission.leader_speed, mission.max_speed, mission.n_uavs
    start = standby_point(mission.slots, weights, leader_speed=vl, max_speed=vm, objective="time").x
    q = np.broadcast_to(weights, mission.slots.shape[:2])
    timed, _ = aircraft_standby(mission.slots, q, start, **aircraft_model(mission))
    if objective == "time":
        return timed
    candidates = [formation_standby(mission.slots, weights, leader_speed=vl, max_speed=vm).x,
                  geometric_median(mission.slots, weights).x, timed]  # fmt: skip

    def formation_time(points: np.ndarray) -> float:
        return float(weights @ standby_costs(mission, points).max(axis=0)) if n else 0.0

    return min(candidates, key=formation_time)


def standby_points(mission: Mission) -> np.ndarray:
    """Each UAV's standby (SD) point, (N, D), by the mission's ``standby`` choice.

    Parameters
    ----------
    mission : Mission

    Returns
    -------
    ndarray, shape (N, D)

    Raises
    ------
    SdfastError (a ValueError)
        Move times beyond the float range (for the time objectives).

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("example4"))
    >>> sdfast.standby_points(mission).tolist()
    [[0.0, 1000.0], [0.0, -1000.0]]
    """
    return points_for(mission, mission.weights, mission.standby)


def named_for_the_mission() -> Any:
    """The engine's errors on a mission's cost sets name the mission's slots: its user gave
    slots and speeds, not cost matrices."""
    return renamed(transition_costs="slots", standby_costs="slots")


def transition_costs(mission: Mission) -> np.ndarray:
    """(N, M, M): ``C[i, a, b]``, seconds for UAV i to switch from formation a+1 to b+1."""
    return move_times(mission, mission.slots[:, None, :, :] - mission.slots[:, :, None, :])


def standby_costs(mission: Mission, standby: np.ndarray) -> np.ndarray:
    """(N, M): seconds for each UAV to fly from its SD point ``standby`` (N, D) to each slot."""
    return move_times(mission, mission.slots - standby[:, None, :])


def from_points(mission: Mission, points: np.ndarray) -> np.ndarray:
    """(N, M, M): seconds for command b after formation a when each UAV then starts from
    ``points[i, a]`` (N, M, D) instead of its slot."""
    return move_times(mission, mission.slots[:, None, :, :] - points[:, :, None, :])


@dataclass(frozen=True, eq=False)
class ReturnFlights:
    """Each UAV's flight from each slot back toward its SD point in the idle time:
    ``speed``, ``time`` (the whole flight) and ``flown`` (at most the idle time), (N, M);
    ``reach`` (N, M, D), where the UAV is when the next command comes."""

    speed: np.ndarray
    time: np.ndarray
    flown: np.ndarray
    reach: np.ndarray


def return_flights(mission: Mission, standby: np.ndarray, idle_time: float | None) -> ReturnFlights:
    """Return flights from every slot to the SD points ``standby`` (N, D) at the mission's
    ``return_speed``; ``idle_time`` None means long enough for every flight."""
    slots, vl, vm = mission.slots, mission.leader_speed, mission.max_speed
    d = standby[:, None, :] - slots
    idle = math.inf if idle_time is None else idle_time
    if mission.return_speed == "optimal":
        assert mission.aircraft is not None  # the mission checks it
        speed = optimal_return_speed(d, leader_speed=vl, max_speed=vm, idle_time=idle, aircraft=mission.aircraft)
    else:
        speed = np.full(d.shape[:2], vm if mission.return_speed is None else float(mission.return_speed))
    time = np.empty(d.shape[:2])
    for v in np.unique(speed):
        sel = speed == v
        time[sel] = move_times(mission, d[sel], speed=float(v))
    flown = np.minimum(time, idle)
    with np.errstate(invalid="ignore", divide="ignore"):
        share = np.where(time > 0, flown / np.where(time > 0, time, 1.0), 1.0)
    reach = slots + share[..., None] * d
    if mission.model == "aircraft":
        for i, j in zip(*np.nonzero(time > idle)):
            kw = aircraft_model(mission, speed=float(speed[i, j]))
            plan = plan_switch(slots[i, j], standby[i], **kw)
            at = position_at(plan.segments, idle, leader_speed=vl, start_speed=plan.start_speed)
            reach[i, j] = slots[i, j] + at[: slots.shape[-1]]
    elif mission.omega_max is not None:
        for i, j in zip(*np.nonzero(time > idle)):
            reach[i, j] = _along_turns(mission, slots[i, j], standby[i], float(speed[i, j]), idle)
    return ReturnFlights(speed, time, flown, reach)


def _along_turns(mission: Mission, start: np.ndarray, target: np.ndarray, speed: float, t: float) -> np.ndarray:
    """Where a turn-aware flight from ``start`` toward ``target`` at ``speed`` is after ``t``
    seconds (leader frame)."""
    assert mission.omega_max is not None  # only called for turning missions
    with renamed(target="slots"):
        return turn_path(start, target, [t], leader_speed=mission.leader_speed, max_speed=speed,
                         omega_max=mission.omega_max, heading=mission.heading, delay=mission.delay)[0]  # fmt: skip


def occurring_pairs(mission: Mission) -> list[tuple[int, int]]:
    """The (before, command) formation pairs, 0-based, that some scenario contains."""
    m = mission.n_formations
    starts = range(m) if mission.starts is None else [s - 1 for s in mission.starts]
    counts = np.bincount(np.asarray(mission.commands) - 1, minlength=m)
    h = [b for b in range(m) if counts[b]]
    pairs = {(s, b) for s in starts for b in h}
    if len(mission.commands) >= 2:
        pairs |= {(a, b) for a in h for b in h if a != b or counts[a] >= 2}
    return sorted(pairs)


def formations_before(mission: Mission) -> list[int]:
    """Formations a UAV can be in when a command comes (0-based)."""
    return sorted({a for a, _ in occurring_pairs(mission)})


def with_formation(costs: np.ndarray) -> np.ndarray:
    """Per-UAV costs (N, ...) followed by the formation's (N + 1, ...), the maximum over UAVs;
    one UAV is its own formation (1, ...)."""
    if costs.shape[0] == 1:
        return costs
    return np.concatenate([costs, costs.max(axis=0)[None]])


@dataclass(frozen=True, eq=False)
class CostModel:
    """The engine's inputs for a mission: K cost sets, the UAVs' (N) and, when ``formation``,
    the formation's last (with one UAV its set is the formation's: K = 1).

    Attributes
    ----------
    names : tuple of str
        The UAVs' names (N).
    transition : ndarray, shape (K, M, M)
        Approach 1's costs of command b after formation a.
    standby : ndarray, shape (K, M) or (K, M, M)
        Approach 2's costs: from the standby point to b, or of command b after formation a.
    points : ndarray, shape (N, D)
        The standby points the costs were computed for.
    unit : str
        "s" (times) or "J" (energies).
    formation : bool
        Whether the formation's cost set is included.

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("example4"))
    >>> model = sdfast.time_costs(mission)
    >>> model.transition.shape, model.standby.shape, model.names, model.unit
    ((3, 3, 3), (3, 3), ('UAV 2', 'UAV 3'), 's')
    """

    names: tuple[str, ...]
    transition: np.ndarray
    standby: np.ndarray
    points: np.ndarray
    unit: str = "s"
    formation: bool = True

    def split(self, stats: ScenarioStats) -> tuple[list[ScenarioStats], ScenarioStats | None]:
        """The engine's statistics of these K sets as one per UAV and the formation's (None
        without a formation set; with one UAV, the UAV's own)."""
        per_set = stats.per_set()
        if not self.formation:
            return per_set, None
        return per_set[: len(self.names)], per_set[-1]

    def per_uav_and_formation(self, values: np.ndarray) -> np.ndarray:
        """Values of the K sets (K, ...) as every UAV's then the formation's (N + 1, ...; with
        one UAV its values twice), or the UAVs' alone without a formation set."""
        if not self.formation or len(values) == len(self.names) + 1:
            return values
        return np.concatenate([values, values[-1:]])


def time_costs(mission: Mission, *, standby: np.ndarray | None = None, idle_time: float | None = None) -> CostModel:
    """Mission time of both approaches, per UAV and for the formation. ``standby``: the SD
    points (default :func:`standby_points`). With ``idle_time``, the return flights are cut
    at it and Approach 2 gets transition costs (the next switch starts where the UAV is).

    Parameters
    ----------
    mission : Mission
    standby : ndarray, shape (N, D), optional, keyword-only
        The SD points; default :func:`sdfast.standby_points`.
    idle_time : float, optional, keyword-only
        Seconds between commands; default the long-idle model.

    Returns
    -------
    CostModel
        K = N + 1 sets (every UAV, then the formation: the last to arrive), seconds.

    Raises
    ------
    SdfastError (a ValueError)
        Standby points of the wrong shape, or times beyond the float range (named by the
        mission's argument).

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("example4"))
    >>> model = sdfast.time_costs(mission)
    >>> model.transition[2, 0].round(2).tolist()    # the formation, from formation 1
    [0.0, 66.67, 87.57]
    """
    _check_mission(mission)
    sd = standby_points(mission) if standby is None else standby
    c = with_formation(transition_costs(mission))
    if idle_time is None:
        c0 = with_formation(standby_costs(mission, sd))
    else:
        c0 = with_formation(from_points(mission, return_flights(mission, sd, idle_time).reach))
    return CostModel(mission.names, c, c0, sd)


#: How a flown switch arrives: within this radius (m), slot speed and heading within these
#: tolerances (m/s, rad), held this long (s), in steps of FLOWN_DT (s).
FLOWN_DT = 0.01


def _check_mission(mission: Any) -> None:
    """A cost model's ``mission`` argument, or a TypeError naming it."""
    if not isinstance(mission, Mission):
        raise TypeError(f"mission: expected an sdfast.Mission, got {type(mission).__name__}")


def flown_times(mission: Mission, d: np.ndarray, flight_model: Any = None) -> np.ndarray:
    """Seconds to fly leader-frame displacements ``d`` (..., D) in the simulator, tracking the
    aircraft model's plan until the UAV holds its slot (:func:`sdfast.simulate_switch` with
    ``guidance="plan"``, :data:`FLOWN_ARRIVAL`). In 3-D the horizontal flight is flown and the
    vertical channel (decoupled, at the plan's constant climb rate) adds nothing beyond the
    climb time ``|dz| / climb_rate``. ``flight_model``: None (the kinematic simulator) or a
    6-DOF :class:`sdfast.sixdof.FlightModel`."""
    from .kinematics import simulate_switch  # the simulator builds on the cost model's plans

    if mission.model != "aircraft":
        raise MissionError('model: flown costs fly the aircraft model\'s plans; set model = "aircraft"')
    kw = aircraft_model(mission)
    d = np.asarray(d, dtype=float)
    flat = d[..., :2].reshape(-1, 2)
    if flight_model is not None:
        times = flight_model.flown_times(flat, **{k: v for k, v in kw.items() if v is not None}).reshape(d.shape[:-1])
        if not np.all(np.isfinite(times)):
            raise MissionError(f"a switch flown on the {flight_model.airframe} did not hold its slot in its time limit "
                               "(3 x its plan time + 30 s): is the mission inside the airframe's envelope?")  # fmt: skip
        if d.shape[-1] == 3 and mission.climb_rate is not None:
            times = np.maximum(times, np.abs(d[..., 2]) / mission.climb_rate)
        return times
    accel = math.inf if kw["acceleration"] is None else kw["acceleration"]
    run = simulate_switch(np.zeros(2), flat, leader_speed=kw["leader_speed"], max_speed=kw["max_speed"],
                          v_min=kw["min_speed"], accel_max=accel, omega_max=kw["omega_max"], delay=kw["delay"],
                          heading=kw["heading"], guidance="plan", dt=FLOWN_DT, record=False,
                          **FLOWN_ARRIVAL)  # fmt: skip
    times = np.asarray(run.arrival_time, dtype=float).reshape(d.shape[:-1])
    if not np.all(np.isfinite(times)):
        raise MissionError("a flown switch did not arrive in its time limit (3 x its plan time + 30 s)")
    if d.shape[-1] == 3 and mission.climb_rate is not None:
        times = np.maximum(times, np.abs(d[..., 2]) / mission.climb_rate)
    return times


def flown_costs(mission: Mission, *, standby: np.ndarray | None = None, flight_model: Any = None) -> CostModel:
    """:func:`time_costs` with every switch priced by flying it (:func:`flown_times`): the
    transitions and the flights from the standby points, or with the mission's finite idle
    time from where the (planned) return flights are when the command comes. By default the
    kinematic simulator flies them; ``flight_model="jsbsim:J3Cub"`` (or a
    :class:`sdfast.sixdof.FlightModel`) a JSBSim 6-DOF aircraft (``sdfast[jsbsim]``).

    Parameters
    ----------
    mission : Mission
        With ``model = "aircraft"`` (its plans are what the simulator tracks).
    standby : ndarray, shape (N, D), optional, keyword-only
        The SD points; default :func:`sdfast.standby_points`.
    flight_model : str or FlightModel, optional, keyword-only
        "kinematic" (default), "jsbsim" (the J3Cub), "jsbsim:AIRFRAME" or a
        :class:`sdfast.sixdof.FlightModel`.

    Returns
    -------
    CostModel
        As :func:`sdfast.time_costs`, from flown switches.

    Raises
    ------
    MissionError (a ValueError)
        A mission without the aircraft model, or 3-D slots the simulator cannot fly.
    SdfastError (a ValueError)
        An unknown flight model or airframe, a slot speed the airframe cannot be trimmed at,
        a switch the 6-DOF aircraft does not hold in its time limit.

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("fixed_wing"))
    >>> sdfast.flown_costs(mission).transition.shape
    (5, 5, 5)
    """
    _check_mission(mission)
    from .sixdof import flight_model as _flight_model

    fm = _flight_model(flight_model)
    return _switch_costs(mission, standby, lambda d: flown_times(mission, d, fm))


def hold_costs(mission: Mission, *, standby: np.ndarray | None = None) -> CostModel:
    """:func:`time_costs` with every switch priced when its plan holds the slot by the rule
    of :func:`flown_costs` (within 1 m, 0.5 m/s and 0.1 rad of the slot state, for good): the
    plan flown without tracking error. A plan holds its slot before its end (its last metre
    is slow), so these are the planned times that flown times compare with.

    Parameters
    ----------
    mission : Mission
        With ``model = "aircraft"``.
    standby : ndarray, shape (N, D), optional, keyword-only
        The SD points; default :func:`sdfast.standby_points`.

    Returns
    -------
    CostModel

    Raises
    ------
    MissionError (a ValueError)
        A mission without the aircraft model.

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("fixed_wing"))
    >>> hold, plan = sdfast.hold_costs(mission), sdfast.time_costs(mission)
    >>> bool((hold.transition <= plan.transition + 1e-9).all())
    True
    """
    _check_mission(mission)
    if mission.model != "aircraft":
        raise MissionError('model: hold costs sample the aircraft model\'s plans; set model = "aircraft"')
    return _switch_costs(mission, standby, lambda d: hold_times(mission, d))


def _switch_costs(mission: Mission, standby: np.ndarray | None, times: Any) -> CostModel:
    """The cost model of switch ``times`` (a function of leader-frame displacements
    (..., D)): transitions, and the flights from the standby points or, with a finite idle
    time, from where the planned return flights are."""
    sd = standby_points(mission) if standby is None else standby
    slots = mission.slots
    c = with_formation(times(slots[:, None, :, :] - slots[:, :, None, :]))
    if mission.idle_time is None:
        c0 = with_formation(times(slots - sd[:, None, :]))
    else:
        reach = return_flights(mission, sd, mission.idle_time).reach
        c0 = with_formation(times(slots[:, None, :, :] - reach[:, :, None, :]))
    return CostModel(mission.names, c, c0, sd)


#: Switches sampled together by :func:`hold_times` (each a few thousand samples).
HOLD_CHUNK = 256


def hold_times(mission: Mission, d: np.ndarray) -> np.ndarray:
    """Seconds until the aircraft model's plans of leader-frame displacements ``d`` (..., D)
    enter for good the hold of :data:`FLOWN_ARRIVAL` (free heading: its radius), sampled
    every :data:`FLOWN_DT`; 3-D as :func:`flown_times` (the climb adds nothing beyond
    ``|dz| / climb_rate``)."""
    kw = aircraft_model(mission)
    horizontal = dict(kw)
    horizontal["climb_rate"] = None  # 2-D plans: the climb is priced beside them
    d = np.asarray(d, dtype=float)
    flat = d[..., :2].reshape(-1, 2)
    lo = kw["leader_speed"] if kw["min_speed"] is None else kw["min_speed"]
    slot_speed = min(max(kw["leader_speed"], lo), kw["max_speed"])
    out = np.empty(len(flat))
    for first in range(0, len(flat), HOLD_CHUNK):
        part = flat[first : first + HOLD_CHUNK]
        plan = plan_switch(np.zeros(2), part, **horizontal)
        end = float(np.max(plan.time, initial=0.0))
        t = np.arange(0.0, end + 2 * FLOWN_DT, FLOWN_DT)
        track = plan.track(t)  # after its time a plan holds its slot
        gap = np.linalg.norm(track.position - part[:, None, :], axis=-1)
        ok = in_hold(gap, track.speed, track.heading, slot_speed, kw["heading"] == "matched")
        # The first sample after the last one outside the hold (0 when none is).
        last_out = np.where(~ok, np.arange(t.size), -1).max(axis=1)
        out[first : first + len(part)] = t[np.minimum(last_out + 1, t.size - 1)]
    times = out.reshape(d.shape[:-1])
    if d.shape[-1] == 3 and mission.climb_rate is not None:
        times = np.maximum(times, np.abs(d[..., 2]) / mission.climb_rate)
    return times


def energy_idle_time(mission: Mission) -> float:
    """The idle time of a mission whose energy can be computed, or a MissionError naming
    what is missing."""
    if mission.aircraft is None:
        raise MissionError("aircraft: the energy needs the [aircraft] table (eq. 3.21's constants)")
    if mission.idle_time is None:
        raise MissionError("idle_time: the energy needs the idle time between commands")
    if mission.acceleration is not None:
        raise MissionError("acceleration: the power model (eq. 3.21) holds for unaccelerated flight; remove it for the energy")
    if mission.leader_speed <= 0:
        raise MissionError("leader_speed: the power model needs a positive speed")
    return mission.idle_time


def energy_costs(mission: Mission, *, standby: np.ndarray | None = None) -> CostModel:
    """Energy (J) of both approaches per UAV (no formation set: energies add up, they do not
    wait for the last UAV). Command b after formation a costs the idle period before it, then
    the switch: ``E1[a, b] = P(V_l) T_i + P(V_max) tau(P_b - P_a)`` and
    ``E2[a, b] = P(V_r) t_r + P(V_l) (T_i - t_r) + P(V_max) tau(P_b - X_a)``, with ``t_r`` the
    return flight's time (cut at ``T_i``) and ``X_a`` where it ends.

    Parameters
    ----------
    mission : Mission
        With an ``aircraft`` and an ``idle_time``.
    standby : ndarray, shape (N, D), optional, keyword-only
        The SD points; default :func:`sdfast.standby_points`.

    Returns
    -------
    CostModel
        N sets (no formation set: energies add up, they do not wait), joules.

    Raises
    ------
    MissionError (a ValueError)
        A mission without an aircraft or an idle time.

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("realism"))
    >>> model = sdfast.energy_costs(mission)
    >>> model.unit, model.transition.shape, model.formation
    ('J', (2, 3, 3), False)
    """
    _check_mission(mission)
    t_i = energy_idle_time(mission)
    assert mission.aircraft is not None  # energy_idle_time checks it
    sd = standby_points(mission) if standby is None else standby
    with renamed(speed="aircraft"):  # a power beyond the float range: the aircraft's constants
        return _energy_costs(mission, sd, t_i)


def _energy_costs(mission: Mission, sd: np.ndarray, t_i: float) -> CostModel:
    assert mission.aircraft is not None
    if mission.model == "aircraft":
        return _aircraft_energy_costs(mission, sd, t_i)
    flights = return_flights(mission, sd, t_i)
    p_hold, p_max = (float(p) for p in mission.aircraft.power(np.array([mission.leader_speed, mission.max_speed])))
    p_ret = mission.aircraft.power(flights.speed)
    e1 = p_hold * t_i + p_max * transition_costs(mission)
    idle = p_ret * flights.flown + p_hold * (t_i - flights.flown)  # (N, M), per formation before
    e2 = idle[:, :, None] + p_max * from_points(mission, flights.reach)
    return CostModel(mission.names, e1, e2, sd, unit="J", formation=False)


def flight_energy(mission: Mission, start: np.ndarray, target: np.ndarray, *, speed: float | None = None,
                  until: Any = None) -> np.ndarray:  # fmt: skip
    """Energy (J) of the aircraft model's plans from ``start`` to ``target`` (..., D), each
    capped at ``speed``, for at most ``until`` seconds: the power at each piece's speed times
    its duration (:func:`sdfast.flight.plan_energy`)."""
    assert mission.aircraft is not None
    plan = plan_switch(start, target, **aircraft_model(mission, speed=speed))
    return plan_energy(plan.segments, np.broadcast_to(plan.start_speed, np.shape(plan.time)), mission.aircraft.power,
                       until=until)  # fmt: skip


def _aircraft_energy_costs(mission: Mission, sd: np.ndarray, t_i: float) -> CostModel:
    """:func:`energy_costs` with every flight a plan of the aircraft model, its energy the
    power at each piece's speed times its duration. The optimal return speed is, per return
    flight, the best of 16 speed caps in (slot speed, max_speed]: the least idle-period energy
    among the caps that arrive within the idle time, ``max_speed`` when none does."""
    aircraft = mission.aircraft
    assert aircraft is not None
    slots, vl = mission.slots, mission.leader_speed
    p_hold = float(aircraft.power(np.array([vl]))[0])
    e1 = p_hold * t_i + flight_energy(mission, slots[:, :, None, :], slots[:, None, :, :])

    def returns(cap: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Idle-period energy, where the flight is when the command comes, and whether it
        arrived, for return flights capped at ``cap``."""
        plan = plan_switch(slots, np.broadcast_to(sd[:, None, :], slots.shape), **aircraft_model(mission, speed=cap))
        flown = np.minimum(plan.time, t_i)
        speed0 = np.broadcast_to(plan.start_speed, plan.time.shape)
        idle = plan_energy(plan.segments, speed0, aircraft.power, until=flown) + p_hold * (t_i - flown)
        reach = slots.copy()
        for i, j in zip(*np.nonzero(plan.time > t_i)):
            at = position_at(plan.segments[i, j], t_i, leader_speed=vl, start_speed=float(speed0[i, j]))
            reach[i, j] = slots[i, j] + at[: slots.shape[-1]]
        reach[plan.time <= t_i] = np.broadcast_to(sd[:, None, :], slots.shape)[plan.time <= t_i]
        return idle, reach, plan.time <= t_i

    if mission.return_speed == "optimal":
        low = max(vl, vl if mission.min_speed is None else mission.min_speed)
        caps = list(np.linspace(low, mission.max_speed, 17)[1:])
    else:
        caps = [mission.max_speed if mission.return_speed is None else float(mission.return_speed)]
    idle, reach, arrived = returns(float(caps[-1]))  # max_speed (or the given speed): the fallback
    score = np.where(arrived, idle, np.inf)
    for cap in caps[:-1]:
        i2, r2, a2 = returns(float(cap))
        better = np.where(a2, i2, np.inf) < score
        idle, score = np.where(better, i2, idle), np.where(better, i2, score)
        reach = np.where(better[..., None], r2, reach)
    e2 = idle[:, :, None] + flight_energy(mission, reach[:, :, None, :], slots[:, None, :, :])
    return CostModel(mission.names, e1, e2, sd, unit="J", formation=False)
