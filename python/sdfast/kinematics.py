"""The UAV kinematic model with actuator delay (SPEC section 6, thesis eq. 2.1), open loop."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from . import _core
from ._validate import as_float_array


def _real(value: Any, name: str, *, allow_inf: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name}: expected a real number, got {type(value).__name__}")
    v = float(value)
    if math.isnan(v) or (math.isinf(v) and not allow_inf):
        raise ValueError(f"{name}: must be a finite number, got {value!r}")
    return v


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

    Returns
    -------
    ndarray, shape (..., n + 1, 3)
        ``(x, y, psi)`` at every step boundary, starting with ``state0``.
    """
    s0 = as_float_array(state0, "state0")
    if s0.ndim < 1 or s0.shape[-1] != 3:
        raise ValueError(f"state0: expected shape (..., 3) for (x, y, psi), got {s0.shape}")
    cmd = as_float_array(u, "u")
    if cmd.ndim < 1:
        raise ValueError("u: expected shape (..., n) of turn-rate commands")
    batch = np.broadcast_shapes(s0.shape[:-1], cmd.shape[:-1])
    n = cmd.shape[-1]
    vc = as_float_array(speed, "speed")
    # One speed per UAV stays (..., 1): the core reads it for every step without a copy per step.
    per_step = vc.ndim >= 1 and vc.shape[-1] == n and n != 1
    try:
        vc = np.broadcast_to(vc if per_step else vc[..., None], batch + ((n,) if per_step else (1,)))
    except ValueError:
        raise ValueError(f"speed: expected a number or shape (..., {n}), got {np.shape(speed)}") from None
    v0 = vc[..., 0] if speed0 is None else np.broadcast_to(as_float_array(speed0, "speed0"), batch)
    hist = np.zeros(batch + (0,)) if history is None else as_float_array(history, "history")
    try:
        hist = np.broadcast_to(hist, batch + hist.shape[-1:])
    except ValueError:
        raise ValueError(f"history: expected shape (..., h), got {hist.shape}") from None
    for name, arr in (("state0", s0), ("u", cmd), ("speed", vc), ("speed0", v0), ("history", hist)):
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name}: contains NaN or infinity")
    if np.any(vc < 0) or np.any(v0 < 0):
        raise ValueError("speed: speeds must be >= 0")
    b = int(np.prod(batch))
    starts = np.concatenate([np.broadcast_to(s0, batch + (3,)), np.asarray(v0)[..., None]], axis=-1).reshape(b, 4)
    out = _core.integrate_batch(
        np.ascontiguousarray(starts),
        np.ascontiguousarray(np.broadcast_to(cmd, batch + (n,))).reshape(b, n),
        np.ascontiguousarray(vc).reshape(b, vc.shape[-1]),
        np.ascontiguousarray(hist).reshape(b, hist.shape[-1]),
        _real(dt, "dt"),
        _real(delay, "delay"),
        _real(omega_max, "omega_max", allow_inf=True),
        _real(v_min, "v_min"),
        _real(v_max, "v_max", allow_inf=True),
        _real(accel_max, "accel_max", allow_inf=True),
    )
    return out.reshape(batch + (n + 1, 3))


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
) -> dict[str, Any]:
    """Fly a follower from one leader-frame slot to another under a guidance law.

    The leader flies along +x at ``leader_speed``; the target slot moves with it. The follower
    starts in formation (heading 0, at the leader's speed) and pursues the slot: turn-rate
    command ``heading_gain * heading error`` (pure pursuit), speed command ``leader_speed +
    speed_gain * distance``, both through the delayed, limited model of :func:`integrate`. It
    has arrived when it is within ``arrival_radius`` of the slot.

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

    Returns
    -------
    dict
        ``arrived`` and ``arrival_time`` (seconds; inf where the time limit came first), and
        for a single switch the time series ``t``, ``earth`` (n, 2), ``leader`` (n, 2: the
        leader-frame path), ``heading``, ``speed`` and ``turn_rate``.
    """
    from .motion import move_time

    a = as_float_array(start, "start")
    b = as_float_array(target, "target")
    if a.shape[-1:] != (2,) or b.shape[-1:] != (2,):
        raise ValueError(f"start, target: expected shape (..., 2), got {a.shape} and {b.shape}")
    batch = np.broadcast_shapes(a.shape[:-1], b.shape[:-1])
    for name, arr in (("start", a), ("target", b)):
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name}: contains NaN or infinity")
    vl, vm = _real(leader_speed, "leader_speed"), _real(max_speed, "max_speed")
    ideal = move_time(b - a, leader_speed=vl, max_speed=vm)
    limit = float(10 * np.max(ideal) + 60) if time_limit is None else _real(time_limit, "time_limit")
    if not limit > 0:
        raise ValueError(f"time_limit: must be > 0, got {time_limit!r}")
    radius = _real(arrival_radius, "arrival_radius")
    if not radius > 0:
        raise ValueError(f"arrival_radius: must be > 0, got {arrival_radius!r}")
    lo = vl if v_min is None else _real(v_min, "v_min")
    n = int(np.prod(batch))
    arrived, times, series = _core.simulate_switch_batch(
        np.ascontiguousarray(np.broadcast_to(a, batch + (2,))).reshape(n, 2),
        np.ascontiguousarray(np.broadcast_to(b, batch + (2,))).reshape(n, 2),
        _real(dt, "dt"),
        _real(delay, "delay"),
        _real(omega_max, "omega_max", allow_inf=True),
        lo,
        vm,
        _real(accel_max, "accel_max", allow_inf=True),
        vl,
        _real(heading_gain, "heading_gain"),
        _real(speed_gain, "speed_gain"),
        radius,
        limit,
        batch == (),
    )
    out: dict[str, Any] = {"arrived": arrived.reshape(batch), "arrival_time": times.reshape(batch), "ideal_time": ideal}
    if batch == ():
        s = series[0]
        t = s[:, 0]
        out.update(
            arrived=bool(arrived[0]),
            arrival_time=float(times[0]),
            ideal_time=float(ideal),
            t=t,
            earth=s[:, 1:3],
            leader=np.c_[s[:, 1] - vl * t, s[:, 2]],
            heading=s[:, 3],
            speed=s[:, 4],
            turn_rate=s[:, 5],
        )
    return out
