"""The UAV kinematic model with actuator delay (thesis eq. 2.1; docs/model.md, "Kinematics"):
open-loop flights and guided switches between leader-frame slots."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from . import _core
from ._result import OptimizeResult
from ._validate import as_float_array, choice, finite_array, integer, positive_float, real, representable
from .errors import SdfastError
from .motion import move_time


GUIDANCES = ("pursuit", "plan")


def uav_model(
    dt: Any, delay: Any, omega_max: Any, v_min: Any, v_max: Any, accel_max: Any
) -> tuple[float, float, float, float, float, float]:
    """The UAV model's numbers for the core, which checks their values."""
    return (
        real(dt, "dt"),
        real(delay, "delay"),
        real(omega_max, "omega_max", allow_inf=True),
        real(v_min, "v_min"),
        real(v_max, "v_max", allow_inf=True),
        real(accel_max, "accel_max", allow_inf=True),
    )


def integrate(
    state0: Any,
    u: Any,
    *,
    dt: float,
    speed: Any,
    delay: float = 0.0,
    omega_max: float = math.inf,
    v_min: float = 0.0,
    v_max: float = math.inf,
    accel_max: float = math.inf,
    speed0: Any = None,
    history: Any = None,
    keep: str | int = "all",
    times: Any = None,
    out: np.ndarray | None = None,
) -> np.ndarray:
    """Fly the unicycle model ``x' = V cos psi, y' = V sin psi, psi' = u(t - delay)`` open loop.

    A sampled autopilot holds each command for one step of ``dt`` (zero-order hold). The turn
    rate command is clipped to ``omega_max``; the speed follows its command (clipped to
    ``[v_min, v_max]``) at up to ``accel_max``. The integration is exact for this model: steps
    are split where the delayed command switches and where the speed reaches its command.

    Parameters
    ----------
    state0 : array_like, shape (..., 3)
        Initial ``(x, y, psi)`` in the Earth frame (m, m, rad); leading dimensions are UAVs.
    u : array_like, shape (..., n)
        Turn-rate commands (rad/s), one per step.
    dt : float, keyword-only
        Step of the autopilot (s), > 0.
    speed : float or array_like, shape (..., n), keyword-only
        Speed commands (m/s): one for the whole flight, or one per step.
    delay : float, keyword-only
        Actuator delay ``T_d`` >= 0 (s), any value (not only multiples of ``dt``).
    omega_max, v_min, v_max, accel_max : float, keyword-only
        Turn-rate limit (rad/s), speed limits (m/s) and acceleration limit (m/s^2).
    speed0 : float or array_like, shape (...), optional, keyword-only
        Initial speed; default the first speed command.
    history : array_like, shape (..., h), optional, keyword-only
        Turn-rate commands before t = 0, most recent last (default: zero).
    keep : {"all", "last"} or int, keyword-only
        Which states to return: every step boundary (``"all"``, n + 1 states), the end
        (``"last"``, 1), or every k-th step for an int k >= 1 (steps 0, k, 2k, ... up to n:
        ``n // k + 1`` states). The flight is the same whatever is kept.
    times : array_like, shape (T,), optional, keyword-only
        Instead of ``keep``: the states at these times (s, ascending, in ``[0, n dt]``), each
        flown exactly from the start of its step.
    out : ndarray, optional, keyword-only
        A float64, C-contiguous, writeable array of the result's shape to write into and
        return (reused between calls, its pages are not faulted in again).

    Returns
    -------
    ndarray, shape (..., T, 3)
        ``(x, y, psi)`` at the kept states: T = n + 1 for ``keep="all"``, starting with
        ``state0``.

    Raises
    ------
    TypeError
        Non-numeric input.
    SdfastError (a ValueError)
        Wrong shapes, NaN or infinite states or commands, a non-positive ``dt``, negative
        delay or limits, more than 10^8 steps.

    Examples
    --------
    One UAV heading along x at 10 m/s, a turn-rate command of 0.1 rad/s for one second:

    >>> import numpy as np
    >>> import sdfast
    >>> path = sdfast.integrate([0.0, 0.0, 0.0], np.full(100, 0.1), dt=0.01, speed=10.0)
    >>> path.shape, path[-1].round(4).tolist()
    ((101, 3), [9.9833, 0.4996, 0.1])
    """
    s0 = as_float_array(state0, "state0")
    if s0.ndim < 1 or s0.shape[-1] != 3:
        raise SdfastError(f"state0: expected shape (..., 3) for (x, y, psi), got {s0.shape}")
    cmd = as_float_array(u, "u")
    if cmd.ndim < 1:
        raise SdfastError("u: expected shape (..., n) of turn-rate commands")
    try:
        batch = np.broadcast_shapes(s0.shape[:-1], cmd.shape[:-1])
    except ValueError:
        raise SdfastError(f"u: shape {cmd.shape} does not broadcast against state0's {s0.shape} (leading dimensions are UAVs)") from None
    n = cmd.shape[-1]
    vc = as_float_array(speed, "speed")
    # One speed per UAV stays (..., 1): the core reads it for every step without a copy per step.
    per_step = vc.ndim >= 1 and vc.shape[-1] == n and n != 1
    try:
        vc = np.broadcast_to(vc if per_step else vc[..., None], batch + ((n,) if per_step else (1,)))
    except ValueError:
        raise SdfastError(f"speed: expected a number or shape (..., {n}), got {np.shape(speed)}") from None
    try:
        if speed0 is None:
            # No commands: the flight is its initial state, whatever the speed.
            v0 = vc[..., 0] if vc.shape[-1] else np.zeros(batch)
        else:
            v0 = np.broadcast_to(as_float_array(speed0, "speed0"), batch)
    except ValueError:
        raise SdfastError(f"speed0: expected a number or shape {batch}, got {np.shape(speed0)}") from None
    hist = np.zeros(batch + (0,)) if history is None else as_float_array(history, "history")
    try:
        hist = np.broadcast_to(hist, batch + hist.shape[-1:])
    except ValueError:
        raise SdfastError(f"history: expected shape (..., h), got {hist.shape}") from None
    # The turn-rate commands (the large input) are checked by the core as it flies them.
    for name, arr in (("state0", s0), ("speed", vc), ("speed0", v0), ("history", hist)):
        if not np.all(np.isfinite(arr)):
            raise SdfastError(f"{name}: contains NaN or infinity")
    if np.any(vc < 0) or np.any(v0 < 0):
        raise SdfastError("speed: speeds must be >= 0")
    b = int(np.prod(batch))
    starts = np.concatenate([np.broadcast_to(s0, batch + (3,)), np.asarray(v0)[..., None]], axis=-1).reshape(b, 4)
    model = uav_model(dt, delay, omega_max, v_min, v_max, accel_max)
    args = (
        np.ascontiguousarray(starts),
        np.ascontiguousarray(np.broadcast_to(cmd, batch + (n,))).reshape(b, n),
        np.ascontiguousarray(vc).reshape(b, vc.shape[-1]),
        np.ascontiguousarray(hist).reshape(b, hist.shape[-1]),
    )
    steps, into = kept_states(keep, times, n, model[0])
    what = "position (the flight's length for this dt and speed)"
    if steps is None and out is None:
        return representable(_core.integrate_batch(model, *args), "dt", what).reshape(batch + (n + 1, 3))
    if steps is None or into is None:
        steps, into = np.arange(n + 1, dtype=np.uint64), np.zeros(n + 1)
    result = output_buffer(out, batch + (len(steps), 3))
    _core.integrate_kept_batch(model, *args, steps, into, result.reshape(b, len(steps), 3))
    representable(result, "dt", what)
    return result


def kept_states(keep: Any, times: Any, n: int, dt: float) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The step indices and the seconds into them of the states :func:`integrate` keeps
    (None for every step boundary, ``keep="all"`` without ``times``)."""
    if times is not None:
        t = as_float_array(times, "times").reshape(-1)
        if not np.all(np.isfinite(t)) or np.any(t < 0) or np.any(np.diff(t) < 0):
            raise SdfastError("times: expected finite times >= 0 in ascending order (s)")
        end = n * dt
        if t.size and t[-1] > end * (1 + 1e-12):
            raise SdfastError(f"times: {t[-1]:g} s is after the flight's end, {n} steps of {dt:g} s = {end:g} s")
        k = np.minimum(np.floor(t / dt), n)
        into = np.clip(t - k * dt, 0.0, np.nextafter(dt, 0.0))
        into[k == n] = 0.0
        return np.ascontiguousarray(k, dtype=np.uint64), np.ascontiguousarray(into)
    if isinstance(keep, str):
        choice(keep, "keep", ("all", "last"))
        if keep == "all":
            return None, None
        return np.array([n], dtype=np.uint64), np.zeros(1)
    every = integer(keep, "keep", low=1)
    steps = np.arange(0, n + 1, min(every, n + 1), dtype=np.uint64)
    return steps, np.zeros(len(steps))


def output_buffer(out: Any, shape: tuple[int, ...]) -> np.ndarray:
    """``out`` checked as the result's buffer (float64, C-contiguous, writeable, of ``shape``),
    or a new one."""
    if out is None:
        return np.empty(shape)
    if not isinstance(out, np.ndarray):
        raise TypeError(f"out: expected a numpy array, got {type(out).__name__}")
    if out.dtype != np.float64 or out.shape != shape:
        raise SdfastError(f"out: expected a float64 array of shape {shape}, got {out.dtype} {out.shape}")
    if not (out.flags.c_contiguous and out.flags.writeable):
        raise SdfastError("out: must be C-contiguous and writeable")
    return out


class SwitchResult(OptimizeResult):
    """Result of :func:`sdfast.simulate_switch`: always the same keys.

    Attributes
    ----------
    arrived : bool or ndarray
        Whether the follower came within ``arrival_radius`` before the time limit.
    arrival_time : float or ndarray
        Seconds; inf where the time limit came first.
    ideal_time : float or ndarray
        The straight-line time ``tau(target - start)``.
    plan_time : float, ndarray or None
        With ``guidance="plan"``: the time of the plan flown (else None).
    t, earth, leader, heading, speed, turn_rate : ndarray, list of ndarray, or None
        The recorded flight (``record=True``; by default for a single switch): times (n,),
        Earth-frame positions (n, 2), the leader-frame path (n, 2), heading, speed and turn
        rate (n,); for a batch, lists with one array per switch (batch order, flattened).

    Examples
    --------
    >>> import sdfast
    >>> r = sdfast.simulate_switch([0, 0], [-50, 30], leader_speed=15.0, max_speed=25.0, omega_max=0.5)
    >>> r.leader[0].tolist(), r.leader.shape[1]
    ([0.0, 0.0], 2)
    """


def default_time_limit(ideal: Any) -> float:
    """How long :func:`simulate_switch` flies before it gives up, by default: 10 x the
    (largest) straight-line time ``ideal`` + 60 s."""
    return float(10 * np.max(ideal) + 60)


def simulate_switch(
    start: Any,
    target: Any,
    *,
    leader_speed: float,
    max_speed: float,
    omega_max: float,
    delay: float = 0.0,
    dt: float = 0.01,
    arrival_radius: float = 5.0,
    v_min: float | None = None,
    accel_max: float = math.inf,
    heading_gain: float = 2.0,
    speed_gain: float = 0.5,
    time_limit: float | None = None,
    record: bool | None = None,
    guidance: str = "pursuit",
    heading: str = "matched",
    speed_tolerance: float = 0.5,
    heading_tolerance: float = 0.1,
    hold_time: float = 1.0,
) -> SwitchResult:
    """Fly a follower from one leader-frame slot to another under a guidance law.

    The leader flies along +x at ``leader_speed``; the target slot moves with it. The follower
    starts in formation (heading 0, at the leader's speed) and pursues the slot: turn-rate
    command ``heading_gain * heading error`` (pure pursuit), speed command ``leader_speed +
    speed_gain * distance``, both through the delayed, limited model of :func:`integrate`. It
    has arrived when it is within ``arrival_radius`` of the slot.

    With ``guidance="plan"`` it flies the aircraft model's plan of :func:`sdfast.plan_switch`
    for the same limits (``v_min`` its ``min_speed``, ``accel_max`` its ``acceleration``):
    each step's turn command is the plan's turn rate one delay later, with feedback on the
    heading, cross-track and along-track errors against the plan's reference flight, and the
    slot after it. It has arrived when it *holds* the slot: within ``arrival_radius``, within
    ``speed_tolerance`` of the slot speed and ``heading_tolerance`` of the leader's heading
    (matched heading), continuously for ``hold_time`` seconds; the arrival time is the start
    of that hold.

    Parameters
    ----------
    start, target : array_like, shape (..., 2)
        Leader-frame slots (m); leading dimensions are a batch of switches.
    leader_speed, max_speed, omega_max, delay, dt : float, keyword-only
        The leader's speed, the follower's limits (m/s, rad/s), actuator delay and step (s).
    arrival_radius : float, keyword-only
        Arrival distance (m), > 0.
    v_min : float, optional, keyword-only
        Lowest speed (default: the leader's speed, so the follower never falls back faster).
    accel_max, heading_gain, speed_gain : float, keyword-only
        Speed-change limit (m/s^2) and the two gains of the guidance law (1/s).
    time_limit : float, optional, keyword-only
        Give up after this long (default: 10 x the straight-line time + 60 s).
    record : bool, optional, keyword-only
        Keep the time series (default: for a single switch only).
    guidance : {"pursuit", "plan"}, keyword-only
        Pure pursuit (default) or tracking the aircraft model's plan.
    heading : {"matched", "free"}, keyword-only
        With ``guidance="plan"``: the plan's heading at arrival; free heading arrives when
        within the radius.
    speed_tolerance, heading_tolerance, hold_time : float, keyword-only
        With ``guidance="plan"``: what holding the slot means (m/s, rad, s).

    Returns
    -------
    SwitchResult

    Raises
    ------
    TypeError
        Non-numeric input, or options of the wrong type.
    SdfastError (a ValueError)
        NaN or infinite positions, bad speeds or limits, an unknown guidance or heading, a
        flight of more than 10^8 steps.

    Examples
    --------
    >>> import sdfast
    >>> r = sdfast.simulate_switch([0, 0], [-50, 30], leader_speed=15.0, max_speed=25.0, omega_max=0.5)
    >>> bool(r.arrived), round(float(r.arrival_time), 2)
    (True, 27.29)
    """
    a = finite_array(start, "start")
    b = finite_array(target, "target")
    if a.shape[-1:] != (2,) or b.shape[-1:] != (2,):
        raise SdfastError(f"start, target: expected shape (..., 2), got {a.shape} and {b.shape}")
    try:
        batch = np.broadcast_shapes(a.shape[:-1], b.shape[:-1])
    except ValueError:
        raise SdfastError(f"target: shape {b.shape} does not broadcast against start's {a.shape}") from None
    vl, vm = real(leader_speed, "leader_speed"), real(max_speed, "max_speed")
    ideal = move_time(b - a, leader_speed=vl, max_speed=vm)
    limit = default_time_limit(ideal) if time_limit is None else positive_float(time_limit, "time_limit")
    radius = positive_float(arrival_radius, "arrival_radius")
    lo = vl if v_min is None else real(v_min, "v_min")
    keep = batch == () if record is None else bool(record)
    n = int(np.prod(batch))
    mode = choice(guidance, "guidance", GUIDANCES)
    if mode == "plan":
        from .flight import plan_switch  # the flight module builds on this one's model

        accel = real(accel_max, "accel_max", allow_inf=True)
        plan = plan_switch(a, b, leader_speed=vl, max_speed=vm, min_speed=lo, omega_max=omega_max,
                           acceleration=None if math.isinf(accel) else accel, delay=delay, heading=heading)  # fmt: skip
        plan_time = np.asarray(plan.time, dtype=float).reshape(-1)
        limits = (np.full(n, positive_float(time_limit, "time_limit")) if time_limit is not None
                  else 3 * np.broadcast_to(plan_time, (n,)) + 30.0)  # fmt: skip
        arrival = (radius, positive_float(speed_tolerance, "speed_tolerance"),
                   positive_float(heading_tolerance, "heading_tolerance"), real(hold_time, "hold_time", low=0.0),
                   heading == "matched")  # fmt: skip
        r = _core.track_plan_batch(
            np.ascontiguousarray(np.broadcast_to(a, batch + (2,))).reshape(n, 2),
            np.ascontiguousarray(np.broadcast_to(b, batch + (2,))).reshape(n, 2),
            np.ascontiguousarray(plan.segments).reshape(n, -1, 4),
            uav_model(dt, delay, omega_max, lo, vm, accel_max), vl, arrival, np.ascontiguousarray(limits), keep,
        )  # fmt: skip
        return _switch_result(r, batch, ideal, vl, keep, plan_time=plan_time)
    pursuit = (vl, real(heading_gain, "heading_gain"), real(speed_gain, "speed_gain"), radius, limit)
    r = _core.simulate_switch_batch(
        pursuit,
        uav_model(dt, delay, omega_max, lo, vm, accel_max),
        np.ascontiguousarray(np.broadcast_to(a, batch + (2,))).reshape(n, 2),
        np.ascontiguousarray(np.broadcast_to(b, batch + (2,))).reshape(n, 2),
        keep,
    )
    return _switch_result(r, batch, ideal, vl, keep)


def _switch_result(r: dict[str, Any], batch: tuple[int, ...], ideal: Any, vl: float, keep: bool,
                   plan_time: np.ndarray | None = None) -> SwitchResult:  # fmt: skip
    """The :class:`SwitchResult` of the core's dict ``r``."""
    single = batch == ()
    out = SwitchResult(
        arrived=bool(r["arrived"][0]) if single else r["arrived"].reshape(batch),
        arrival_time=float(r["arrival_time"][0]) if single else r["arrival_time"].reshape(batch),
        ideal_time=float(ideal) if single else ideal,
        plan_time=None if plan_time is None else (float(plan_time[0]) if single else plan_time.reshape(batch)),
        t=None,
        earth=None,
        leader=None,
        heading=None,
        speed=None,
        turn_rate=None,
    )
    if keep:
        series: dict[str, list[np.ndarray]] = {k: [] for k in ("t", "earth", "leader", "heading", "speed", "turn_rate")}
        for s in r["samples"]:
            t = s[:, 0]
            series["t"].append(t)
            series["earth"].append(s[:, 1:3])
            series["leader"].append(np.c_[s[:, 1] - vl * t, s[:, 2]])
            series["heading"].append(s[:, 3])
            series["speed"].append(s[:, 4])
            series["turn_rate"].append(s[:, 5])
        out.update({k: v[0] if single else v for k, v in series.items()})
    return out


#: When a flight holds its slot, for the flown costs and the 6-DOF flights alike: within the
#: radius (m), speed (m/s) and heading (rad) tolerances of the slot state for hold_time (s).
FLOWN_ARRIVAL = {"arrival_radius": 1.0, "speed_tolerance": 0.5, "heading_tolerance": 0.1, "hold_time": 1.0}


def in_hold(gap: np.ndarray, speed: np.ndarray, heading: np.ndarray, slot_speed: float, matched: bool) -> np.ndarray:
    """Where a flight meets :data:`FLOWN_ARRIVAL`'s criterion: within its radius of the slot
    (``gap``, m) and, for a matched heading, within its speed and heading tolerances of the
    slot state (heading from the leader's, rad)."""
    ok = gap <= FLOWN_ARRIVAL["arrival_radius"]
    if matched:
        ok &= np.abs(speed - slot_speed) <= FLOWN_ARRIVAL["speed_tolerance"]
        ok &= np.abs(np.remainder(heading + np.pi, 2 * np.pi) - np.pi) <= FLOWN_ARRIVAL["heading_tolerance"]
    return ok
