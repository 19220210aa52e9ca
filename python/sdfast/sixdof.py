"""sdfast's plans flown by a 6-DOF flight dynamics model: JSBSim aircraft (the optional extra
``sdfast[jsbsim]``), each trimmed in its slot state, tracking its plan with a cascaded
autopilot, then holding the slot; the leader flies its straight line with the same autopilot
and every aircraft is stepped together (docs/guides/sixdof.md).

Examples
--------
Two J3Cubs of the j3cub mission's envelope, from the V to the echelon (leader frame, m):

>>> import sdfast.sixdof as sixdof
>>> cub = dict(leader_speed=30, min_speed=26, max_speed=35, acceleration=0.2, omega_max=0.12, delay=0.6)
>>> r = sixdof.fly_switch([[-50, 50], [-50, -50]], [[-50, -50], [-100, -100]], **cub)
>>> r.word.tolist(), r.plan_time.round(2).tolist(), r.arrival_time.round(2).tolist()
(['RSL', 'LRL'], [15.56, 19.45], [14.95, 18.72])
>>> r.tracking_error.round(2).tolist(), round(r.separation, 2)   # m: to the plans, between the two
([0.43, 0.58], 14.35)
"""

from __future__ import annotations

import math
import time as _time
from typing import Any

import numpy as np

from . import _core
from ._jsbsim import Craft, check_airframe, wrap
from ._result import OptimizeResult
from ._validate import boolean, finite_array, positive_float
from .errors import SdfastError
from .kinematics import FLOWN_ARRIVAL, in_hold
from .flight import MAX_PIECES, plan_switch

#: The plan tracker's gains: heading (1/s), cross-track (rad/s per m, times the speed: 1/s^2),
#: along-track (1/s), and the preview of the plan's turn rate and speed (s).
TRACKER = {"k_psi": 1.6, "k_cross": 0.7, "k_along": 0.4, "k_along_rate": 0.8, "preview_turn": 0.55, "preview_speed": 0.4}
#: Holding the slot: within this radius (m), slot speed and leader's heading within these
#: tolerances (m/s, rad), for this long (s): the kinematic flown costs' arrival.
HOLD = FLOWN_ARRIVAL  # the flown costs' rule: one definition of holding the slot


class FlownSwitch(OptimizeResult):
    """Result of :func:`fly_switch`: K followers and the leader flown together.

    Attributes
    ----------
    arrival_time : ndarray, shape (K,)
        Seconds until each UAV holds its slot (the start of the hold; inf: not in the time
        limit of 3 x its plan time + 30 s). The hold is horizontal (:data:`HOLD`); in 3-D the
        altitude follows the plan's climb, its error is ``altitude_error``. Free heading:
        when it first comes within the arrival radius (it then settles into the slot).
    plan_time : ndarray, shape (K,)
        The plans' times (:func:`sdfast.plan_switch`).
    planned_hold : ndarray, shape (K,)
        When each plan's own reference flight starts holding the slot by the same criterion
        (it may come before the plan's end: the plan's last metre is slow).
    tracking_error : ndarray, shape (K,)
        Largest horizontal distance (m) between each UAV and its plan's reference flight,
        from the command to the plan's end.
    altitude_error : ndarray, shape (K,)
        Largest distance (m) from the reference altitude over the same time.
    separation : float
        Least 3-D distance (m) between two followers over the flight (inf for one follower).
    leader_separation : ndarray, shape (K,)
        Least 3-D distance (m) of each follower to the (6-DOF) leader.
    word : ndarray of str, shape (K,)
        The plans' words.
    wall_time : float
        Seconds of wall time the flight took.
    times, paths, leader_path, reference : ndarray
        With ``record=True``: the step times (n,), the Earth-frame paths ``(K, n, 3)`` (x
        along the leader's heading, y left, z up, from the leader's start), the leader's
        ``(n, 3)`` and the plans' reference flights ``(K, n, 3)``.
    """


def _plan_reference(seg: np.ndarray, start: np.ndarray, v0: float, vl: float, times: np.ndarray,
                    plan_time: float, target: np.ndarray, slot_speed: float | None = None) -> dict[str, np.ndarray]:  # fmt: skip
    """A plan's reference flight at ``times`` from speed ``v0``: Earth position (x, y, z
    offset), heading, speed, turn rate, rate of speed, climb rate; after its end, the slot
    state (``slot_speed``, default ``v0``)."""
    slot_speed = v0 if slot_speed is None else slot_speed
    rel = _core.plan_points_batch(np.ascontiguousarray(seg[None]), np.array([v0]), np.array([0.0]), vl,
                                  np.ascontiguousarray(times))[0]  # fmt: skip
    ends = np.cumsum(seg[:, 3])
    jumps = np.where(seg[:, 3] == 0.0, seg[:, 1], 0.0)
    k = np.minimum(np.searchsorted(ends, times, side="right"), len(seg) - 1)
    inside = times < plan_time
    begin = ends[k] - seg[k, 3]
    s = np.clip(times - begin, 0.0, seg[k, 3])
    psi0 = np.concatenate([[0.0], np.cumsum(seg[:, 0] * seg[:, 3])])[k]
    v_start = v0 + np.concatenate([[0.0], np.cumsum(seg[:, 1] * seg[:, 3] + jumps)])[k]
    omega = np.where(inside, seg[k, 0], 0.0)
    accel = np.where(inside & (seg[k, 3] > 0), seg[k, 1], 0.0)
    climb = np.where(inside & (seg[k, 3] > 0), seg[k, 2], 0.0)
    dim = len(start)
    pos = np.zeros((len(times), 3))
    pos[:, :dim] = start + rel[:, :dim]
    pos[~inside, :dim] = target
    pos[:, 0] += vl * times
    # After the plan: the slot state (a free-heading plan ends on any heading and speed).
    turned = float(np.sum(seg[:, 0] * seg[:, 3]))
    return {
        "pos": pos,
        "psi": np.where(inside, psi0 + seg[k, 0] * s, 2.0 * math.pi * round(turned / (2.0 * math.pi))),
        "v": np.where(inside, v_start + seg[k, 1] * np.where(seg[k, 3] > 0, s, 0.0), slot_speed),
        "omega": omega, "accel": accel, "climb": climb,
    }  # fmt: skip


def _reference_hold(ref: dict[str, np.ndarray], target: np.ndarray, vl: float, slot_speed: float,
                    times: np.ndarray, matched: bool = True) -> float:  # fmt: skip
    """When the reference flight enters, for good, the hold criterion of :data:`HOLD` (free
    heading: first comes within its radius)."""
    d = np.hypot(ref["pos"][:, 0] - target[0] - vl * times, ref["pos"][:, 1] - target[1])
    ok = in_hold(d, ref["v"], ref["psi"], slot_speed, matched)
    if not matched:
        return float(times[np.argmax(ok)])
    bad = np.nonzero(~ok)[0]
    return 0.0 if bad.size == 0 else float(times[min(bad[-1] + 1, len(times) - 1)])


def _track(craft: Craft, ref: dict[str, np.ndarray], i: int, lead: tuple[int, int], altitude: float,
           vmin: float, vmax: float) -> None:  # fmt: skip
    """One step of the plan tracker: the plan's turn rate and speed fed forward with preview,
    feedback on heading, cross-track and along-track error."""
    k = TRACKER
    x, y, z = ref["pos"][i]
    psi_r = ref["psi"][i]
    dx, dy = x - craft.x, y - craft.y
    c, s = math.cos(psi_r), math.sin(psi_r)
    along, cross = c * dx + s * dy, -s * dx + c * dy
    v = max(craft.v, 1.0)
    omega = ref["omega"][lead[0]] + k["k_psi"] * wrap(psi_r - craft.psi) + k["k_cross"] / v * cross
    speed = ref["v"][lead[1]] + k["k_along"] * along + k["k_along_rate"] * (ref["v"][i] - craft.v)
    speed = min(max(speed, vmin), vmax)
    craft.step(omega, speed, ref["accel"][lead[1]], altitude + z, ref["climb"][i])


def fly_switch(
    start: Any,
    target: Any,
    *,
    airframe: str = "J3Cub",
    altitude: float = 300.0,
    record: bool = False,
    **model: Any,
) -> FlownSwitch:
    """Fly the aircraft-model plans from leader-frame ``start`` to ``target`` slots on JSBSim
    aircraft: every follower and the leader trimmed in the slot state, stepped together.

    Parameters
    ----------
    start, target : array_like, shape (D,) or (K, D)
        Leader-frame slots (m) of K followers, D = 2 or 3 (z up, from ``altitude``).
    airframe : str, optional
        A JSBSim aircraft shipped with the installed JSBSim (default "J3Cub"); its envelope
        (:func:`sdfast.envelope.identify`) should contain the model's.
    altitude : float, optional
        The leader's altitude (m above sea level), > 0.
    record : bool, optional
        Also return the paths and the reference flights.
    **model
        The aircraft model's keywords of :func:`sdfast.plan_switch` (``leader_speed``,
        ``max_speed``, ``omega_max`` required; ``min_speed``, ``acceleration``, ``delay``,
        ``climb_rate``, ``heading``).

    Returns
    -------
    FlownSwitch

    Raises
    ------
    TypeError
        A non-string airframe, non-numeric slots.
    SdfastError (a ValueError)
        An unknown airframe, a slot speed the airframe cannot be trimmed at, slots of
        mismatched shapes, or the model errors of :func:`sdfast.plan_switch`.
    """
    name = check_airframe(airframe)
    h0 = positive_float(altitude, "altitude")
    record = boolean(record, "record")
    a, b = finite_array(start, "start"), finite_array(target, "target")
    if a.ndim not in (1, 2) or a.shape[-1] not in (2, 3) or a.shape != b.shape:
        raise SdfastError(f"target: expected start and target of one shape (D,) or (K, D), D = 2 or 3; got {a.shape} and {b.shape}")
    a, b = a.reshape(-1, a.shape[-1]), b.reshape(-1, b.shape[-1])
    if "start_heading" in model or "start_speed" in model:
        raise SdfastError("model: 6-DOF flights start in the slot state (no start_heading or start_speed)")
    plans = plan_switch(a, b, **model)
    vl = float(model["leader_speed"])
    slot_speed = float(plans.start_speed[0])
    vmin = slot_speed if model.get("min_speed") is None else float(model["min_speed"])
    plan_t = np.asarray(plans.time, dtype=float).reshape(-1)
    dt = Craft.step_seconds()
    times = np.arange(int(math.ceil((3.0 * float(np.max(plan_t)) + 30.0) / dt)) + 1) * dt
    seg = np.asarray(plans.segments).reshape(len(a), MAX_PIECES, 4)
    refs = [_plan_reference(seg[j], a[j], slot_speed, vl, times, float(plan_t[j]), b[j]) for j in range(len(a))]
    matched = model.get("heading", "matched") == "matched"
    out = _fly(name, h0, a, b, refs, plan_t, times, vl=vl, slot_speed=slot_speed, speeds=(vmin, float(model["max_speed"])),
               record=record, matched=matched)  # fmt: skip
    out["word"] = np.asarray(plans.word, dtype=object).reshape(-1)
    return FlownSwitch(**out)


def _path_reference(points: np.ndarray, times: np.ndarray, vl: float) -> dict[str, np.ndarray]:
    """The reference flight of leader-frame ``points`` (n, D) sampled at ``times``: its Earth
    positions, and heading, speed, turn rate, rate of speed and climb rate by differences."""
    dim = points.shape[1]
    pos = np.zeros((len(times), 3))
    pos[:, :dim] = points
    pos[:, 0] += vl * times
    vel = np.asarray(np.gradient(pos, times, axis=0))
    v = np.hypot(vel[:, 0], vel[:, 1])
    psi = np.unwrap(np.arctan2(vel[:, 1], vel[:, 0]))
    return {"pos": pos, "psi": psi, "v": v, "omega": np.gradient(psi, times), "accel": np.gradient(v, times),
            "climb": vel[:, 2]}  # fmt: skip


def fly_deconfliction(plan: Any, *, airframe: str = "J3Cub", altitude: float = 300.0, record: bool = False,
                      min_speed: float | None = None) -> FlownSwitch:  # fmt: skip
    """Fly a collision-free switch (:func:`sdfast.deconflict`, aircraft model) on JSBSim
    aircraft: each UAV waits in its slot for its delay, then tracks its certified flight
    (:meth:`sdfast.Deconfliction.positions`) and holds its slot; ``separation`` and
    ``leader_separation`` are what the 6-DOF aircraft keep.

    Parameters
    ----------
    plan : Deconfliction
        A plan of the aircraft model (made with ``omega_max``).
    airframe, altitude, record
        As :func:`fly_switch`.
    min_speed : float, optional
        The slowest speed the tracker may command (m/s): the envelope's ``min_speed`` the
        plan was made with (a Deconfliction does not keep it); default the slowest speed of
        the certified flights.

    Returns
    -------
    FlownSwitch
        ``plan_time`` is each UAV's arrival (delay + flight), ``word`` the plans' words.

    Raises
    ------
    TypeError
        Not a Deconfliction, a non-string airframe.
    SdfastError (a ValueError)
        A plan of the thesis' straight lines, an unknown airframe, a slot speed the airframe
        cannot be trimmed at.
    """
    from .avoid import Deconfliction

    if not isinstance(plan, Deconfliction):
        raise TypeError(f"plan: expected a Deconfliction (sdfast.deconflict), got {type(plan).__name__}")
    if plan.model != "aircraft":
        raise SdfastError("plan: 6-DOF flights fly the aircraft model's plans; deconflict with omega_max")
    name = check_airframe(airframe)
    h0 = positive_float(altitude, "altitude")
    record = boolean(record, "record")
    arrival = np.asarray(plan.arrival, dtype=float)
    dt = Craft.step_seconds()
    times = np.arange(int(math.ceil((3.0 * float(np.max(arrival)) + 30.0) / dt)) + 1) * dt
    paths = plan.positions(times)
    refs = [_path_reference(paths[j], times, plan.leader_speed) for j in range(len(paths))]
    slowest = min(float(np.min(r["v"])) for r in refs)
    vmin = slowest if min_speed is None else positive_float(min_speed, "min_speed")
    out = _fly(name, h0, plan.start, plan.target, refs, arrival, times, vl=plan.leader_speed, slot_speed=plan.start_speed,
               speeds=(vmin, plan.top_speed), record=record)  # fmt: skip
    out["word"] = np.asarray(plan.word, dtype=object)
    return FlownSwitch(**out)


def _fly(name: str, h0: float, a: np.ndarray, b: np.ndarray, refs: list[dict[str, np.ndarray]], plan_t: np.ndarray,
         times: np.ndarray, *, vl: float, slot_speed: float, speeds: tuple[float, float], record: bool,
         matched: bool = True) -> dict[str, Any]:  # fmt: skip
    """Fly K followers on their reference flights ``refs`` and the leader on its line, all
    stepped together, until every follower holds its slot ``b`` (K, D) or ``times`` end."""
    wall = _time.perf_counter()
    leader = Craft(name, x=0.0, y=0.0, psi=0.0, speed=vl, altitude=h0)
    crafts = [Craft(name, x=float(p[0]), y=float(p[1]), psi=0.0, speed=slot_speed,
                    altitude=h0 + (float(p[2]) if len(p) == 3 else 0.0)) for p in a]  # fmt: skip
    dt = leader.dt
    n = len(times)
    lead_ref = _plan_reference(np.zeros((1, 4)), np.zeros(a.shape[1]), vl, vl, times, 0.0, np.zeros(a.shape[1]))
    pt, ps = int(round(TRACKER["preview_turn"] / dt)), int(round(TRACKER["preview_speed"] / dt))
    k_all = len(crafts)
    track = np.zeros(k_all)
    alt_err = np.zeros(k_all)
    lead_sep = np.full(k_all, np.inf)
    sep = math.inf
    arrival = np.full(k_all, np.inf)
    held_since = np.full(k_all, np.nan)
    paths = np.zeros((k_all, n if record else 1, 3))
    lead_path = np.zeros((n if record else 1, 3))
    hold = HOLD
    pairs = np.triu_indices(k_all, 1)
    last = n - 1
    for i in range(n):
        now = times[i]
        pos = np.array([[c.x, c.y, c.h - h0] for c in crafts])
        lpos = np.array([leader.x, leader.y, leader.h - h0])
        if record:
            paths[:, i] = pos
            lead_path[i] = lpos
        lead_sep = np.minimum(lead_sep, np.sqrt(np.sum((pos - lpos) ** 2, axis=1)))
        if k_all > 1:
            diff = pos[pairs[0]] - pos[pairs[1]]
            sep = min(sep, float(np.sqrt(np.min(np.sum(diff * diff, axis=1)))))
        for j, c in enumerate(crafts):
            r = refs[j]["pos"][i]
            if now <= plan_t[j]:
                track[j] = max(track[j], math.hypot(c.x - r[0], c.y - r[1]))
                alt_err[j] = max(alt_err[j], abs(c.h - h0 - r[2]))
            if math.isinf(arrival[j]):
                near = math.hypot(c.x - b[j, 0] - vl * now, c.y - b[j, 1]) <= hold["arrival_radius"]
                if near and not matched:  # free heading: at the slot's position
                    arrival[j] = now
                    continue
                holds = (near and abs(c.v - slot_speed) <= hold["speed_tolerance"]
                         and abs(wrap(c.psi)) <= hold["heading_tolerance"])  # fmt: skip
                if not holds:
                    held_since[j] = np.nan
                elif np.isnan(held_since[j]):
                    held_since[j] = now
                if holds and now - held_since[j] >= hold["hold_time"] - 1e-9:
                    arrival[j] = held_since[j]
        if (np.all(np.isfinite(arrival)) and now >= float(np.max(plan_t))) or i == n - 1:
            last = i
            break
        ip, iv = min(i + pt, n - 1), min(i + ps, n - 1)
        for j, c in enumerate(crafts):
            _track(c, refs[j], i, (ip, iv), h0, speeds[0], speeds[1])
        _track(leader, lead_ref, i, (ip, iv), h0, vl, vl)
    planned_hold = np.array([_reference_hold(r, b[j], vl, slot_speed, times, matched) for j, r in enumerate(refs)])
    out = dict(
        arrival_time=arrival, plan_time=plan_t, planned_hold=planned_hold, tracking_error=track, altitude_error=alt_err,
        separation=sep, leader_separation=lead_sep, wall_time=_time.perf_counter() - wall,
    )  # fmt: skip
    if record:
        out.update(times=times[: last + 1], paths=paths[:, : last + 1], leader_path=lead_path[: last + 1],
                   reference=np.stack([r["pos"][: last + 1] for r in refs]))  # fmt: skip
    return out


class FlightModel:
    """The 6-DOF flight model that :func:`sdfast.flown_costs` (``flight_model=``), ``sdfast
    run --flown --flight-model jsbsim:AIRFRAME`` and ``sdfast simulate --flight-model ...``
    fly switches with: JSBSim's ``airframe`` at ``altitude`` (m above sea level).

    Examples
    --------
    >>> import sdfast.sixdof as sixdof
    >>> model = sixdof.FlightModel("J3Cub")
    >>> model
    FlightModel('J3Cub', altitude=300.0)
    >>> model.flown_times([[0, 0], [0, 50]], leader_speed=30, min_speed=26, max_speed=35, acceleration=0.2,
    ...                   omega_max=0.12, delay=0.6).round(2).tolist()
    [0.0, 9.37]
    """

    def __init__(self, airframe: str = "J3Cub", *, altitude: float = 300.0) -> None:
        self.airframe = check_airframe(airframe)
        self.altitude = positive_float(altitude, "altitude")

    def __repr__(self) -> str:
        return f"FlightModel({self.airframe!r}, altitude={self.altitude!r})"

    def fly(self, start: Any, target: Any, *, record: bool = False, **model: Any) -> FlownSwitch:
        """:func:`fly_switch` on this airframe and altitude."""
        return fly_switch(start, target, airframe=self.airframe, altitude=self.altitude, record=record, **model)

    def flown_times(self, d: Any, **model: Any) -> np.ndarray:
        """Seconds until a UAV holds its slot, for leader-frame displacements ``d`` (M, 2)
        flown from the origin (each with the leader; zero displacements take 0 s)."""
        disp = finite_array(d, "d").reshape(-1, 2)
        out = np.zeros(len(disp))
        moving = np.nonzero(np.any(disp != 0.0, axis=1))[0]
        for chunk in np.array_split(moving, max(1, math.ceil(len(moving) / 32))):
            if chunk.size:
                out[chunk] = self.fly(np.zeros((chunk.size, 2)), disp[chunk], **model).arrival_time
        return out


def flight_model(spec: Any) -> FlightModel | None:
    """A flight model from ``spec``: None or "kinematic" (sdfast's kinematic simulator, None),
    "jsbsim" (the J3Cub), "jsbsim:AIRFRAME", or a :class:`FlightModel`."""
    if spec is None or isinstance(spec, FlightModel):
        return spec
    if not isinstance(spec, str):
        raise TypeError(f"flight_model: expected 'kinematic', 'jsbsim[:AIRFRAME]' or a FlightModel, got {type(spec).__name__}")
    if spec == "kinematic":
        return None
    kind, _, airframe = spec.partition(":")
    if kind != "jsbsim":
        raise SdfastError(f"flight_model: expected 'kinematic' or 'jsbsim[:AIRFRAME]', got {spec!r}")
    return FlightModel(airframe or "J3Cub")


def fly_scenario(slots: np.ndarray, standby: np.ndarray, start: int, sequence: list[int], model: FlightModel,
                 **plan_model: Any) -> list[dict[str, Any]]:  # fmt: skip
    """Every formation switch of a scenario flown on ``model``, both approaches: from the
    previous formation's slots (approach 1) and from the ``standby`` points (N, D) (approach
    2), all UAVs together with the leader; ``slots`` (N, M, D) as :attr:`sdfast.Mission.slots`,
    formations numbered from 1, ``plan_model`` the keywords of :func:`sdfast.plan_switch`.
    One row per switch and approach: ``approach``, ``origin`` and ``target`` (0: the SD
    points) and the :class:`FlownSwitch` as ``flight``."""
    rows = []
    prev = start
    for nxt in sequence:
        for approach, origin, points in ((1, prev, slots[:, prev - 1]), (2, 0, standby)):
            rows.append({"approach": approach, "origin": origin, "target": nxt,
                         "flight": model.fly(points, slots[:, nxt - 1], **plan_model)})  # fmt: skip
        prev = nxt
    return rows
