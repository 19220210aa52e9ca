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
