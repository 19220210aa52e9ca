"""The aircraft model's envelope measured on a JSBSim aircraft (the optional extra
``sdfast[jsbsim]``; docs/guides/sixdof.md): trims, full-throttle and idle flights, level
turns and a turn-rate step, and from them :func:`sdfast.plan_switch` keywords the airframe
can fly.

Examples
--------
>>> import sdfast.envelope as envelope
>>> env = envelope.identify("J3Cub", points=4)
>>> env.model["min_speed"], env.model["max_speed"], env.model["acceleration"], env.model["omega_max"]
(24.5, 38.0, (0.216, 0.215), 0.12)
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ._jsbsim import G, Craft, check_airframe
from ._result import OptimizeResult
from ._validate import positive_float
from .errors import SdfastError

#: The share of each measured limit the returned model uses (conservative), the bank of the
#: turns the gains and losses are measured in, the bank the model's turns may need at its top
#: speed (less: the roll-out of a plan's last turn must settle in the hold), and the share of
#: the best full-throttle gain in a turn that the speed band keeps.
MARGIN = {"speed": 0.7, "turn": 0.6, "bank": math.radians(30.0), "turn_bank": math.radians(25.0), "band": 0.75}


class Envelope(OptimizeResult):
    """Result of :func:`identify`.

    Attributes
    ----------
    airframe : str
    trim_range : (float, float)
        Slowest and fastest speed (m/s) trimmed in straight and level flight (throttle at
        most full).
    speeds : ndarray, shape (S,)
        The speeds measured (m/s), across the trim range.
    gain, loss : ndarray, shape (S,)
        Mean rate of speed (m/s^2) over 2 s at full throttle and at idle, level, straight.
    turn_gain, turn_loss : ndarray, shape (S,)
        The same in a level turn at ``MARGIN["bank"]``.
    sustained_turn : ndarray, shape (S,)
        Largest turn rate (rad/s) held level at full throttle without losing speed.
    climb : ndarray, shape (S,)
        Climb rate (m/s) the full-throttle excess power gives: ``V gain / g``.
    turn_response : dict
        A turn-rate step at the leader's speed: its times to 63 % and 90 % (s), the
        equivalent delay (s, the heading lost to the response against an instant turn over
        its first 3 s, over the commanded rate), the first-order ``lag`` (s) and ``lag_delay`` (s) whose
        step response fits it best; a reversal to the opposite rate after 4 s: its time to
        90 % (``reversal_t90``, s); the largest roll rate of the bank (``roll_rate``, rad/s,
        measured over the step and the reversal) and the turn-rate rate it
        allows, ``turn_onset = g roll_rate / V`` (rad/s^2, for a model whose turn rate ramps).
    model : dict
        :func:`sdfast.plan_switch` keywords the airframe flies: ``leader_speed``,
        ``min_speed``, ``max_speed``, ``acceleration`` (up, down), ``omega_max``, ``delay``,
        ``climb_rate``.
    """


def _fly(craft: Craft, seconds: float, **command: Any) -> tuple[np.ndarray, np.ndarray]:
    """Fly ``seconds`` with one command (of :meth:`Craft.step`): speeds and turn rates."""
    n = int(round(seconds / craft.dt))
    v, w = np.zeros(n), np.zeros(n)
    for i in range(n):
        craft.step(command.get("omega", 0.0), command.get("speed", craft.trim_speed), 0.0, command.get("altitude", craft.h0),
                   0.0, throttle=command.get("throttle"), bank=command.get("bank"))  # fmt: skip
        v[i], w[i] = craft.v, craft.omega
    return v, w


def _craft(airframe: str, speed: float, altitude: float) -> Craft | None:
    try:
        c = Craft(airframe, x=0.0, y=0.0, psi=0.0, speed=speed, altitude=altitude)
    except SdfastError:
        return None
    return c


def _trim_range(airframe: str, altitude: float) -> tuple[float, float]:
    """Slowest and fastest trimmed speed: a scan every 10 m/s from 5 to 295 m/s, then each
    edge bisected to 0.25 m/s (a failed trim costs several times a good one)."""

    def trims(v: float) -> bool:
        return _craft(airframe, v, altitude) is not None

    ok = [v for v in np.arange(5.0, 300.0, 10.0) if trims(float(v))]
    if not ok:
        raise SdfastError(f"airframe: the {airframe} trims at no speed between 5 and 300 m/s at {altitude:g} m")

    def edge(inside: float, outside: float) -> float:
        while abs(outside - inside) > 0.25:
            mid = 0.5 * (inside + outside)
            inside, outside = (mid, outside) if trims(mid) else (inside, mid)
        return inside

    low, high = float(min(ok)), float(max(ok))
    return edge(low, max(low - 10.0, 1.0)), edge(high, high + 10.0)


def _rate(airframe: str, v: float, altitude: float, throttle: float, bank: float) -> float:
    """Mean rate of speed (m/s^2) over 2 s after a 1 s roll-in at ``bank``, level."""
    c = _craft(airframe, v, altitude)
    if c is None:
        return math.nan
    _fly(c, 1.0, bank=bank)
    speeds, _ = _fly(c, 2.0, bank=bank, throttle=throttle)
    return float((speeds[-1] - speeds[0]) / 2.0 * len(speeds) / (len(speeds) - 1))


def _sustained(airframe: str, v: float, altitude: float) -> float:
    """Largest turn rate held level at full throttle without losing speed (bisection on the
    bank, up to 60 degrees)."""
    lo, hi = 0.0, math.radians(60.0)
    if _rate(airframe, v, altitude, 1.0, lo) < 0.0:
        return 0.0
    for _ in range(7):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _rate(airframe, v, altitude, 1.0, mid) >= 0.0 else (lo, mid)
    return G * math.tan(lo) / v


def _turn_response(airframe: str, v: float, altitude: float, omega: float) -> dict[str, float]:
    """A turn-rate step of ``omega`` at speed ``v`` (its first 3 s), and a reversal to
    ``-omega`` after 4 s."""
    c = _craft(airframe, v, altitude)
    if c is None:
        raise SdfastError(f"leader_speed: the {airframe} cannot be trimmed at {v:g} m/s")
    n = int(round(4.0 / c.dt))
    w, roll = np.zeros(2 * n), 0.0
    for i in range(2 * n):
        c.step(omega if i < n else -omega, v, 0.0, c.h0, 0.0)
        w[i], roll = c.omega, max(roll, abs(c.p))
    t = (np.arange(n) + 1) * c.dt
    frac = w[:n] / omega
    reversal = (w[n - 1] - w[n:]) / (2.0 * omega)
    window = t <= 3.0

    def first(x: np.ndarray, level: float) -> float:
        above = np.nonzero(x >= level)[0]
        return float(t[above[0]]) if above.size else math.inf

    lag, lag_delay = _lag_fit(t[window], frac[window])
    return {"t63": first(frac, 0.63), "t90": first(frac, 0.9), "delay": float(np.sum(1.0 - frac[window]) * c.dt),
            "lag": lag, "lag_delay": lag_delay, "reversal_t90": first(reversal, 0.9),
            "roll_rate": roll, "turn_onset": G * roll / v}  # fmt: skip


def _lag_fit(t: np.ndarray, frac: np.ndarray) -> tuple[float, float]:
    """The first-order lag ``tau`` and delay ``d`` whose step response ``1 - exp(-(t - d) /
    tau)`` is closest (least squares, on a 0.01 s grid) to ``frac`` at times ``t``."""
    tt, ff = t, frac
    best = (math.inf, 0.0, 0.0)
    for tau in np.arange(0.05, 1.5, 0.01):
        for d in np.arange(0.0, 0.8, 0.01):
            model = np.where(tt > d, 1.0 - np.exp(-(tt - d) / tau), 0.0)
            err = float(np.sum((model - ff) ** 2))
            if err < best[0]:
                best = (err, float(tau), float(d))
    return round(best[1], 2), round(best[2], 2)


def _band(speeds: np.ndarray, values: np.ndarray, floor: float) -> tuple[float, float]:
    """The speeds around the best of ``values`` where they stay at least ``floor``, the
    edges interpolated linearly between the speeds measured and rounded inwards to 0.5 m/s."""
    best = int(np.argmax(values))
    lo = best
    while lo > 0 and values[lo - 1] >= floor:
        lo -= 1
    hi = best
    while hi < len(values) - 1 and values[hi + 1] >= floor:
        hi += 1

    def edge(inner: int, outer: int) -> float:
        if outer == inner:
            return float(speeds[inner])
        f = (values[inner] - floor) / (values[inner] - values[outer])
        return float(speeds[inner] + f * (speeds[outer] - speeds[inner]))

    low = edge(lo, max(lo - 1, 0)) if lo > 0 else float(speeds[0])
    high = edge(hi, min(hi + 1, len(values) - 1)) if hi < len(values) - 1 else float(speeds[-1])
    return math.ceil(low * 2.0) / 2.0, math.floor(high * 2.0) / 2.0


def identify(airframe: str = "J3Cub", *, leader_speed: float | None = None, altitude: float = 300.0,
             points: int = 6) -> Envelope:  # fmt: skip
    """Measure ``airframe``'s envelope on its JSBSim model and return aircraft-model keywords
    it can fly (each limit a share of what it measures, :data:`MARGIN`).

    The trim range is found to 0.25 m/s. At ``points`` speeds across it: the rate of
    speed at full throttle and at idle, straight and in a level turn banked 30 degrees; the
    largest sustained level turn rate. The model's speed band is the speeds (at least 15 %
    over the slowest trim) around the best full-throttle gain in a turn where that gain stays
    at least ``MARGIN["band"]`` of the best (edges interpolated, rounded inwards to 0.5 m/s); its acceleration the smallest gain and loss in the band (turning for the gain)
    times ``MARGIN["speed"]``; its turn rate the smallest sustained rate in the band times
    ``MARGIN["turn"]``, at most a 25-degree bank at the top speed; its delay the turn
    response's equivalent delay.

    Parameters
    ----------
    airframe : str, optional
        A JSBSim aircraft (default "J3Cub").
    leader_speed : float, optional
        The leader's speed (m/s) for the model; default the middle of the band.
    altitude : float, optional
        Metres above sea level, > 0.
    points : int, optional
        Speeds measured across the trim range, >= 3.

    Returns
    -------
    Envelope

    Raises
    ------
    TypeError
        A non-string airframe, a non-integer ``points``.
    SdfastError (a ValueError)
        An unknown airframe, one that trims nowhere or has no speed band, a leader speed
        outside the band.
    """
    name = check_airframe(airframe)
    h = positive_float(altitude, "altitude")
    if not isinstance(points, int) or isinstance(points, bool):
        raise TypeError(f"points: expected an int, got {type(points).__name__}")
    if points < 3:
        raise SdfastError(f"points: expected at least 3 speeds, got {points}")
    v_lo, v_hi = _trim_range(name, h)
    speeds = np.linspace(1.15 * v_lo, v_hi, points)
    bank = MARGIN["bank"]
    gain = np.array([_rate(name, v, h, 1.0, 0.0) for v in speeds])
    loss = np.array([_rate(name, v, h, 0.0, 0.0) for v in speeds])
    turn_gain = np.array([_rate(name, v, h, 1.0, bank) for v in speeds])
    turn_loss = np.array([_rate(name, v, h, 0.0, bank) for v in speeds])
    sustained = np.array([_sustained(name, v, h) for v in speeds])
    climb = speeds * gain / G
    if np.max(turn_gain) <= 0.0:
        raise SdfastError(f"airframe: the {name} gains no speed in a 30-degree turn at full throttle at any speed")
    vmin, vmax = _band(speeds, turn_gain, MARGIN["band"] * float(np.max(turn_gain)))
    if vmax - vmin < 1.0:
        raise SdfastError(f"airframe: the {name}'s speed band is {vmin:g}-{vmax:g} m/s, too narrow to plan in")
    vl = 0.5 * (vmin + vmax) if leader_speed is None else positive_float(leader_speed, "leader_speed")
    if not vmin <= vl < vmax:
        raise SdfastError(f"leader_speed: {vl:g} m/s is outside the {name}'s band [{vmin:g}, {vmax:g}) m/s")

    def least(values: np.ndarray) -> float:
        """The smallest of ``values`` over the band (linear between the speeds measured)."""
        grid = np.concatenate([[vmin], speeds[(speeds > vmin) & (speeds < vmax)], [vmax]])
        return float(np.min(np.interp(grid, speeds, values)))

    omega = min(least(sustained) * MARGIN["turn"], G * math.tan(MARGIN["turn_bank"]) / vmax)
    response = _turn_response(name, vl, h, omega)
    model = {
        "leader_speed": round(vl, 2), "min_speed": round(vmin, 2), "max_speed": round(vmax, 2),
        "acceleration": (round(least(turn_gain) * MARGIN["speed"], 3), round(least(-loss) * MARGIN["speed"], 3)),
        "omega_max": round(omega, 3), "delay": round(math.ceil(response["delay"] * 20.0) / 20.0, 2),
        "climb_rate": round(least(climb) * MARGIN["speed"], 2),
    }  # fmt: skip
    return Envelope(airframe=name, trim_range=(v_lo, v_hi), speeds=speeds, gain=gain, loss=loss, turn_gain=turn_gain,
                    turn_loss=turn_loss, sustained_turn=sustained, climb=climb, turn_response=response, model=model)  # fmt: skip
