"""Flying one scenario with the UAV model (turn-rate limit, actuator delay, guidance) for both
approaches, beside the straight-line times the scenario engine prices (docs/model.md,
"Kinematics")."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from .._html import HtmlReport
from .._validate import formations, renamed
from ..costs import move_times, return_flights, standby_points
from ..errors import MissionError
from ..kinematics import default_time_limit, simulate_switch
from ..mission import Mission
from ..flight import plan_switch
from ..turn import turn_time


@dataclass(frozen=True, eq=False, repr=False)
class SwitchReport(HtmlReport):
    """One simulated switch of one UAV: where from and to (formation numbers, 0 = the SD point),
    the cost model's time ``ideal``, the turn-aware time ``turn`` at the simulation's turn
    limit and delay (:func:`sdfast.turn_time`, matched heading), the simulated ``simulated``
    time (inf if it did not arrive within the time limit), whether it counts in mission time,
    and its leader-frame path.

    Attributes
    ----------
    uav : str
    approach : int
        1 or 2.
    origin, target : int
        Formation numbers; 0 is the SD point.
    ideal, turn, simulated : float
        Seconds: the cost model's, the turn-aware, and the flown time.
    arrived, counts : bool
    path : ndarray, shape (n, 2)

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("example4"))
    >>> leg = sdfast.simulate_scenario(mission, 1, [2, 3], omega_max=0.5)[0]
    >>> (leg.origin, leg.target, leg.arrived, leg.counts), leg.path.shape[1]
    ((1, 2, True, True), 2)
    """

    uav: str
    approach: int
    origin: int
    target: int
    ideal: float
    turn: float
    simulated: float
    arrived: bool
    counts: bool
    path: np.ndarray

    def as_dict(self) -> dict[str, Any]:
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        out.update(path=self.path.tolist(), simulated=self.simulated if math.isfinite(self.simulated) else None)
        return out


def simulate_scenario(
    mission: Mission,
    start: int,
    sequence: Sequence[int],
    *,
    omega_max: float,
    delay: float = 0.0,
    dt: float = 0.01,
    arrival_radius: float = 5.0,
    accel_max: float | None = None,
    heading_gain: float = 2.0,
    speed_gain: float = 0.5,
    guidance: str | None = None,
) -> list[SwitchReport]:
    """Fly one scenario for every UAV with both approaches: Approach 1 switches from
    slot to slot; Approach 2 flies back to the SD point in the idle time before each command
    (reported, not counted) and then from there to the commanded slot. The return flights fly
    at the mission's ``return_speed`` and, with an ``idle_time``, stop when it runs out: the
    switch then starts where the UAV is (``arrived=False`` on that return, which is expected;
    each leg starts, as every simulated switch does, in formation: heading 0 at the leader's
    speed). Zero-length switches take no time. 2-D missions only.

    ``ideal`` is the cost model's time of each leg: a switch as the scenario engine prices it
    (with the mission's acceleration), a return flight at its constant return speed; so the
    ideal sums of a scenario are its ``t_p`` and (long idle) ``t_0`` in :func:`sdfast.scenario_rows`.

    ``guidance``: "pursuit", or "plan" (the default for ``model = "aircraft"``): every leg
    flies the aircraft model's plan (:func:`sdfast.simulate_switch` with ``guidance="plan"``,
    the mission's ``min_speed`` and heading), and ``turn`` is the plan's time.

    Parameters
    ----------
    mission : Mission
        2-D slots.
    start : int
        The start formation (from 1).
    sequence : sequence of int
        The commands, in order.
    omega_max : float, keyword-only
        Turn-rate limit (rad/s).
    delay, dt, arrival_radius, accel_max, heading_gain, speed_gain : keyword-only
        As in :func:`sdfast.simulate_switch`.
    guidance : {"pursuit", "plan"}, optional, keyword-only

    Returns
    -------
    list of SwitchReport
        Every leg of every UAV, Approach 1's first.

    Raises
    ------
    MissionError (a ValueError)
        3-D slots, or formations outside the mission.
    SdfastError (a ValueError)
        Bad simulation options (as :func:`sdfast.simulate_switch`).

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("example4"))
    >>> legs = sdfast.simulate_scenario(mission, 1, [2, 3], omega_max=0.5)
    >>> len(legs), legs[0].uav, legs[0].approach, round(legs[0].ideal, 2), round(legs[0].simulated, 2)
    (12, 'UAV 2', 1, 66.67, 68.25)
    """
    if mission.slots.shape[2] != 2:
        raise MissionError("slots: flight simulation needs 2-D slots")
    m = mission.n_formations
    seq = [x + 1 for x in formations([start], "start", m) + formations(sequence, "sequence", m)]
    sd = standby_points(mission)
    back_speed = return_flights(mission, sd, mission.idle_time).speed  # (N, M)
    accel = (mission.acceleration or math.inf) if accel_max is None else accel_max
    mode = guidance if guidance is not None else ("plan" if mission.model == "aircraft" else "pursuit")
    low = mission.leader_speed if mission.min_speed is None else mission.min_speed
    common: dict[str, Any] = {
        "guidance": mode,
        "leader_speed": mission.leader_speed,
        "omega_max": omega_max,
        "delay": delay,
        "dt": dt,
        "arrival_radius": arrival_radius,
        "accel_max": accel,
        "heading_gain": heading_gain,
        "speed_gain": speed_gain,
    }

    def fly(i: int, approach: int, a: int, b: int, counts: bool, p0: np.ndarray, p1: np.ndarray,
            speed: float, limit: float | None) -> SwitchReport:
        # The cost model's time: switches as the scenario engine prices them (acceleration
        # included), return flights at their own constant speed.
        ideal = float(move_times(mission, p1 - p0) if counts else move_times(mission, p1 - p0, speed=speed))
        if mode == "plan":
            turn = plan_switch(p0, p1, leader_speed=mission.leader_speed, max_speed=speed, min_speed=min(low, speed),
                               acceleration=None if math.isinf(accel) else accel, omega_max=omega_max, delay=delay,
                               heading=mission.heading).time  # fmt: skip
            extra: dict[str, Any] = {"v_min": min(low, speed), "heading": mission.heading}
        else:
            with renamed(target="slots"):
                turn = turn_time(p0, p1, leader_speed=mission.leader_speed, max_speed=speed, omega_max=omega_max,
                                 delay=delay).time  # fmt: skip
            extra = {}
        if limit is not None and limit <= 0:  # no idle time: the UAV stays
            return SwitchReport(mission.names[i], approach, a, b, ideal, turn, 0.0, ideal == 0.0, counts, np.array([p0]))
        if np.linalg.norm(p1 - p0) <= arrival_radius:
            return SwitchReport(mission.names[i], approach, a, b, ideal, turn, 0.0, True, counts, np.array([p0]))
        # A return flight stops when the idle time runs out, or (a long idle time) when the
        # switch would have given up on its own.
        if limit is not None:
            limit = min(limit, default_time_limit(ideal))
        r = simulate_switch(p0, p1, max_speed=speed, time_limit=limit, **common, **extra)
        sim = r.arrival_time if r.arrived or limit is None else float(limit)
        return SwitchReport(mission.names[i], approach, a, b, ideal, turn, sim, bool(r.arrived), counts, r.leader)

    reports = []
    vm = mission.max_speed
    for i in range(mission.n_uavs):
        p = mission.slots[i]
        for a, b in zip(seq, seq[1:]):
            reports.append(fly(i, 1, a, b, True, p[a - 1], p[b - 1], vm, None))
            back = fly(i, 2, a, 0, False, p[a - 1], sd[i], float(back_speed[i, a - 1]), mission.idle_time)
            reports.append(back)
            # With a finite idle time the return may end short of the SD point.
            here = sd[i] if back.arrived else back.path[-1]
            reports.append(fly(i, 2, 0, b, True, here, p[b - 1], vm, None))
    return reports
