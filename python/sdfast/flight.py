"""Switch plans of the aircraft model (docs/model.md, "The aircraft model"): a UAV whose
Earth speed stays in ``[min_speed, max_speed]`` and changes at most at ``acceleration``, that
turns at most at ``omega_max`` through an actuator delay and climbs at most at
``climb_rate``, flies from its slot state to a slot that moves with the leader."""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _core
from ._reprs import plan_text
from ._result import OptimizeResult
from .track import Track, plan_track
from ._validate import choice, finite_array, optional_real, positive_float, real, speeds
from .errors import SdfastError

HEADINGS = ("matched", "free")
#: Plan words by code: "S" (speed changes only), the Dubins words of the turning phase
#: (matched), and the words to a point of free heading.
WORDS: tuple[str, ...] = tuple(_core.PLAN_WORDS)
#: Rows of a plan's ``segments``.
MAX_PIECES: int = _core.MAX_PIECES


class PlanResult(OptimizeResult):
    """Result of :func:`sdfast.plan_switch`.

    Attributes
    ----------
    time : float or ndarray
        Seconds from the command until the UAV holds the slot (matched heading: at the slot's
        position with the leader's heading and the slot speed; free: at the position).
    bound : float or ndarray
        A certified lower bound on the least time of the model (no flyable plan is faster).
    gap : float or ndarray
        ``time - bound`` (s).
    word : str or ndarray of str
        The plan's shape, its turns in order: "S" for speed changes only; for matched heading
        "LSL", "RSR", "LSR", "RSL" (turn, straight, turn back to the leader's heading) or
        "LRL", "RLR" (three turns, a weave), "LR", "RL" (two turns), "LRLR", "RLRL" (four
        turns, where the speed change alone sets the time); for free heading "LS", "RS" (turn,
        then straight to the slot), "SL", "SR" (straight, then a turn onto the slot), "LR",
        "RL" or "L", "R" (turns ending on the slot). L turns left at ``omega_max``, R right;
        the speed changes while the UAV turns.
    segments : ndarray, shape (..., S, 4)
        Per piece in flight order: turn rate (rad/s, + left), rate of change of the speed
        (m/s^2), climb rate (m/s), duration (s), flown from the slot state. The first piece
        is the delay (no turn). Unused rows are zero. Without an acceleration limit a speed
        change is a piece of zero duration whose second column is the jump in m/s. The climb
        is spread over the whole flight: every piece climbs at ``dz / time``, with a
        ``climb_rate`` or without.
    start_speed : float or ndarray
        The speed the flight starts from: ``start_speed`` as given, else the slot speed (the
        leader's, clamped into the envelope).
    start_heading : float or ndarray
        The heading the flight starts from (rad, from the leader's).
    start, target : ndarray, shape (..., D)
        The leader-frame points the plans join (broadcast against the batch).
    leader_speed, omega_max : float
        The leader's speed (m/s) and the turn-rate limit (rad/s) the plans were made with.

    Methods
    -------
    track(times, frame="leader")
        Positions, headings and speeds at ``times`` (a :class:`sdfast.Track`).

    Examples
    --------
    >>> import sdfast
    >>> p = sdfast.plan_switch([0, 0], [-40, 30], leader_speed=15, max_speed=25, min_speed=12,
    ...                        acceleration=2, omega_max=0.5, delay=0.2)
    >>> round(p.time, 2), p.word, p.segments.shape, p.start_speed
    (8.03, 'LRL', (16, 4), 15.0)
    """

    def __repr__(self) -> str:
        return plan_text(self)

    def track(self, times: Any, frame: str = "leader") -> Track:
        """The plans sampled at ``times`` (T,) seconds after the command (ascending, >= 0):
        positions (..., T, D) in the ``frame`` ("leader" or "earth"), headings (rad) and
        Earth speeds (m/s) (..., T); after its time a UAV holds its slot."""
        return plan_track(self, times, frame)


class FlownEnd(OptimizeResult):
    """Result of :func:`sdfast.fly_segments`: where a flight of pieces ends.

    Attributes
    ----------
    displacement : ndarray, shape (3,)
        From the start point to the end, leader frame (m): x along the leader's velocity,
        y to its left, z up. A plan from ``start`` ends at ``start + displacement``.
    heading : float
        Heading at the end (rad, from the leader's, + left).
    speed : float
        Earth speed at the end (m/s).
    time : float
        Seconds flown (the pieces' durations).

    Examples
    --------
    >>> import sdfast
    >>> p = sdfast.plan_switch([-80, 80], [-120, -120], leader_speed=15, max_speed=25, omega_max=0.5)
    >>> end = sdfast.fly_segments(p.segments, leader_speed=15, start_speed=p.start_speed)
    >>> end.displacement.round(3).tolist(), round(end.time, 3) == round(p.time, 3)
    ([-40.0, -200.0, 0.0], True)
    """

    def __repr__(self) -> str:
        d = ", ".join(f"{v:.3f}" for v in self.displacement)
        return (f"FlownEnd: displacement ({d}) m from the start (leader frame) after {self.time:.3f} s; "
                f"heading {self.heading:.3f} rad, speed {self.speed:.3f} m/s")  # fmt: skip


def plan_switch(
    start: Any,
    target: Any,
    *,
    leader_speed: float,
    max_speed: float,
    min_speed: float | None = None,
    acceleration: float | None = None,
    omega_max: float,
    delay: float = 0.0,
    climb_rate: float | None = None,
    heading: str = "matched",
    start_heading: Any = 0.0,
    start_speed: Any = None,
    bound: str = "fast",
) -> PlanResult:
    """Plan the switch from leader-frame point ``start`` to slot ``target`` under the aircraft
    model, with a certified lower bound on its least time.

    The UAV starts in its slot state (the leader's heading, the slot speed) unless
    ``start_heading`` and ``start_speed`` say otherwise (a switch replanned while it is
    flown), and must end in the slot state at the moving slot (``heading="matched"``) or
    reach the slot's position on any heading and speed (``"free"``). Plans are flyable:
    their pieces, flown by the kinematic model, stay in the envelope, turn only after the
    delay, and reach the slot to 1e-6 m.

    Parameters
    ----------
    start, target : array_like, shape (..., D)
        Leader-frame points (m), D = 2 or 3 (z up); leading dimensions are a batch
        (broadcast).
    leader_speed, max_speed : float, keyword-only
        ``0 <= leader_speed < max_speed`` (m/s, Earth frame).
    min_speed : float, optional
        Slowest Earth speed (stall), ``0 <= min_speed <= max_speed``; default the leader's
        speed (the UAV can always hold its slot).
    acceleration : float or (float, float), optional
        Largest rate of change of the speed (m/s^2), or a pair: speeding up, slowing down (a
        light aircraft gains speed faster at full throttle than it loses it at idle); None:
        speed changes at once.
    omega_max : float, keyword-only
        Largest turn rate (rad/s), finite and > 0.
    delay : float, optional
        Actuator delay of the turn command (s), in [0, 1e9].
    climb_rate : float, optional
        Largest climb or sink rate (m/s) for 3-D slots; None: no limit (the plan still
        climbs evenly over its whole time, at ``dz / time``).
    heading : {"matched", "free"}, optional
    start_heading : float or array_like, optional
        Heading at the command (rad, from the leader's, + left); default 0. Broadcast
        against the batch.
    start_speed : float or array_like, optional
        Earth speed at the command, in ``[min_speed, max_speed]``; default the slot speed.
    bound : {"fast", "tight"}, optional
        How the certified lower bound is found. ``"fast"`` (default) tests reachable headings
        and speeds along a fan of directions; it is within about 1 % of the least time for
        slots ahead, and loose (10-30 %) for slots behind, where the fastest flight weaves.
        ``"tight"`` adds a branch and bound over the heading at interior times (within about
        2 % for slots behind, 4 % at p90 from random states), at 10-100 times the plan's cost.

    Returns
    -------
    PlanResult

    Raises
    ------
    TypeError
        Non-numeric positions.
    SdfastError (a ValueError)
        NaN or infinite positions, an envelope that is not ``0 <= leader_speed < max_speed``
        with ``0 <= min_speed <= max_speed``, a non-positive acceleration or climb rate, a turn
        rate below 2 pi / 1e9 rad/s, a delay outside [0, 1e9] s, an unknown heading, a start
        speed outside the envelope, or a plan beyond the float range.

    Examples
    --------
    >>> import sdfast
    >>> p = sdfast.plan_switch([0, 0], [5, 0], leader_speed=15, max_speed=25, min_speed=12,
    ...                        acceleration=2, omega_max=0.5, delay=0.2)
    >>> round(p.time, 3), p.word        # 2 sqrt(d / a): speed up, slow down
    (3.162, 'S')
    """
    a = finite_array(start, "start")
    b = finite_array(target, "target")
    for name, arr in (("start", a), ("target", b)):
        if arr.ndim < 1 or arr.shape[-1] not in (2, 3):
            raise SdfastError(f"{name}: expected shape (..., 2) or (..., 3) (leader-frame points), got {arr.shape}")
    if a.shape[-1] != b.shape[-1]:
        raise SdfastError(f"target: points of {b.shape[-1]} coordinates against start's {a.shape[-1]}")
    dim = a.shape[-1]
    try:
        batch = np.broadcast_shapes(a.shape[:-1], b.shape[:-1])
    except ValueError:
        raise SdfastError(f"target: shape {b.shape} does not broadcast against start's {a.shape}") from None
    d = np.ascontiguousarray(np.broadcast_to(b, batch + (dim,)).reshape(-1, dim) - np.broadcast_to(a, batch + (dim,)).reshape(-1, dim))
    if not np.all(np.isfinite(d)):
        raise SdfastError("target: target - start is beyond the float range")
    decel = None
    if isinstance(acceleration, (tuple, list, np.ndarray)):
        pair = np.asarray(acceleration, dtype=object).reshape(-1)
        if pair.size != 2:
            raise SdfastError(f"acceleration: expected a number or a pair (speeding up, slowing down), got {acceleration!r}")
        acceleration, decel = pair[0], optional_real(pair[1], "acceleration")
    vl, vm, accel = speeds(leader_speed, max_speed, acceleration)
    vmin = optional_real(min_speed, "min_speed")
    omega = positive_float(omega_max, "omega_max")
    wait = real(delay, "delay", low=0.0)
    climb = optional_real(climb_rate, "climb_rate")
    matched = choice(heading, "heading", HEADINGS) == "matched"
    tight = choice(bound, "bound", ("fast", "tight")) == "tight"
    slot = min(max(vl, vl if vmin is None else vmin), vm)
    n = d.shape[0]
    psi0 = _per_plan(start_heading, "start_heading", batch, n)
    v0 = _per_plan(slot if start_speed is None else start_speed, "start_speed", batch, n)
    r = _core.plan_switch_batch(d, psi0, v0, vl, vm, vmin, accel, decel, omega, wait, climb, matched, tight)
    words = np.array(WORDS, dtype=object)[r["word"]]
    single = batch == ()
    seg = r["segments"]

    def shaped(x: np.ndarray) -> Any:
        return float(x[0]) if single else x.reshape(batch)

    return PlanResult(
        time=shaped(r["time"]),
        bound=shaped(r["bound"]),
        gap=shaped(r["time"] - r["bound"]),
        word=str(words[0]) if single else words.reshape(batch),
        segments=seg[0] if single else seg.reshape(batch + seg.shape[1:]),
        start_speed=float(v0[0]) if single else v0.reshape(batch),
        start_heading=float(psi0[0]) if single else psi0.reshape(batch),
        start=np.broadcast_to(a, batch + (dim,)).copy(),
        target=np.broadcast_to(b, batch + (dim,)).copy(),
        leader_speed=vl,
        omega_max=omega,
    )


def _per_plan(value: Any, name: str, batch: tuple[int, ...], n: int) -> np.ndarray:
    """A start value per plan: finite, broadcast against the batch, as a flat array."""
    arr = finite_array(value, name)
    try:
        return np.ascontiguousarray(np.broadcast_to(arr, batch).reshape(n), dtype=float)
    except ValueError:
        raise SdfastError(f"{name}: shape {arr.shape} does not broadcast against the batch {batch}") from None


def fly_segments(segments: Any, *, leader_speed: float, start_speed: float, start_heading: float = 0.0) -> FlownEnd:
    """Fly a plan's pieces with NumPy (an independent check of the core): where the flight
    ends relative to its start (leader frame), its heading and its speed there.

    Each piece is flown from its closed form: constant turn rate ``w`` and acceleration ``a``
    give ``int (v + a s) e^{i(psi + w s)} ds``, here by 64-point Gauss-Legendre quadrature
    (exact to rounding for the turns of a plan, at most a few turns a piece, while the speed
    ramps).

    Parameters
    ----------
    segments : array_like, shape (K, 4)
        A plan's pieces (:attr:`sdfast.PlanResult.segments`).
    leader_speed : float, keyword-only
    start_speed : float, keyword-only
        The plan's :attr:`sdfast.PlanResult.start_speed`.
    start_heading : float, optional
        The plan's :attr:`sdfast.PlanResult.start_heading` (rad); default 0.

    Returns
    -------
    FlownEnd
        ``displacement`` (ndarray (3,): x, y, z in m, leader frame, from the start point),
        ``heading`` (rad, from the leader's), ``speed`` (m/s, Earth frame) and ``time`` (s
        flown).

    Raises
    ------
    TypeError
        Non-numeric segments.
    SdfastError (a ValueError)
        Wrong shapes, NaN or infinite values, negative durations.

    Examples
    --------
    Flown independently, a plan ends at its slot, on the leader's heading and speed:

    >>> import sdfast
    >>> p = sdfast.plan_switch([0, 0], [-40, 30], leader_speed=15, max_speed=25, min_speed=12,
    ...                        acceleration=2, omega_max=0.5, delay=0.2)
    >>> end = sdfast.fly_segments(p.segments, leader_speed=15, start_speed=p.start_speed)
    >>> end.displacement.round(3).tolist(), round(float(end.heading), 9), round(float(end.speed), 9)
    ([-40.0, 30.0, 0.0], 0.0, 15.0)
    """
    seg = finite_array(segments, "segments").reshape(-1, 4)
    vl = real(leader_speed, "leader_speed", low=0.0)
    v = real(start_speed, "start_speed", low=0.0)
    psi = real(start_heading, "start_heading")
    nodes, weights = np.polynomial.legendre.leggauss(64)
    x = y = z = t = 0.0
    for w, a, climb, dur in seg:
        if dur == 0.0:
            v += a
            z += climb
            continue
        s = 0.5 * dur * (nodes + 1.0)
        speed = v + a * s
        ang = psi + w * s
        x += 0.5 * dur * float(np.sum(weights * speed * np.cos(ang)))
        y += 0.5 * dur * float(np.sum(weights * speed * np.sin(ang)))
        z += climb * dur
        psi += w * dur
        v += a * dur
        t += dur
    return FlownEnd(displacement=np.array([x - vl * t, y, z]), heading=float(psi), speed=float(v), time=float(t))


def position_at(segments: Any, t: float, *, leader_speed: float, start_speed: float, start_heading: float = 0.0) -> np.ndarray:
    """Where a plan's flight is ``t`` seconds after the command (leader frame, relative to its
    start, ``(x, y[, z])`` for 2-D or 3-D use): its pieces flown for ``t`` seconds (all of
    them when ``t`` is at least the plan's time)."""
    seg = finite_array(segments, "segments").reshape(-1, 4)
    left = real(t, "t", low=0.0, allow_inf=True)
    cut = []
    for piece in seg:
        # Past the cut: nothing more (a jump exactly at the cut still counts).
        if left < 0.0 or (left == 0.0 and piece[3] > 0.0):
            break
        cut.append([piece[0], piece[1], piece[2], min(piece[3], left)])
        left -= piece[3]
    cut_segments = np.array(cut).reshape(-1, 4)
    return fly_segments(cut_segments, leader_speed=leader_speed, start_speed=start_speed,
                        start_heading=start_heading).displacement  # fmt: skip


def aircraft_standby(
    points: np.ndarray, weights: np.ndarray, start: np.ndarray, **model: Any
) -> tuple[np.ndarray, np.ndarray]:
    """Standby points (B, D) of slot sets ``points`` (B, M, D) with ``weights`` (B, M) for the
    expected plan time under the aircraft ``model`` keywords of :func:`plan_switch`, each
    refined from ``start`` (B, D) by a compass search (a local optimum); and that time (B,)."""
    kw = dict(model)
    matched = kw.pop("heading", "matched") == "matched"
    r = _core.aircraft_standby_batch(
        np.ascontiguousarray(points, dtype=float), np.ascontiguousarray(weights, dtype=float),
        np.ascontiguousarray(start, dtype=float), kw["leader_speed"], kw["max_speed"], kw.get("min_speed"),
        kw.get("acceleration"), kw["omega_max"], kw.get("delay", 0.0), kw.get("climb_rate"), matched,
    )  # fmt: skip
    return r["x"], r["fun"]


def plan_path(start: Any, target: Any, times: Any, **model: Any) -> np.ndarray:
    """Leader-frame points ``(..., T, D)`` of the aircraft model's plans from ``start`` to
    ``target`` (..., D) at ``times`` (T,) seconds after the command (ascending; after its
    arrival a UAV holds its slot). ``model``: the keywords of :func:`plan_switch`."""
    a, b = finite_array(start, "start"), finite_array(target, "target")
    t = finite_array(times, "times").reshape(-1)
    if np.any(np.diff(t) < 0) or np.any(t < 0):
        raise SdfastError("times: must be >= 0 and ascending")
    plan = plan_switch(a, b, **model)
    dim = a.shape[-1]
    batch = np.broadcast_shapes(a.shape[:-1], b.shape[:-1])
    seg = np.ascontiguousarray(plan.segments).reshape(-1, MAX_PIECES, 4)
    speeds = np.ascontiguousarray(np.broadcast_to(plan.start_speed, batch).reshape(-1), dtype=float)
    headings = np.ascontiguousarray(np.broadcast_to(plan.start_heading, batch).reshape(-1), dtype=float)
    rel = _core.plan_points_batch(seg, speeds, headings, float(model["leader_speed"]), np.ascontiguousarray(t))
    starts = np.broadcast_to(a, batch + (dim,)).reshape(-1, 1, dim)
    return (starts + rel[..., :dim]).reshape(batch + (len(t), dim))


def plan_energy(segments: Any, start_speed: Any, power: Any, *, until: Any = None) -> np.ndarray:
    """Energy (J) of flying plans' ``segments`` (..., S, 4) from ``start_speed`` (...,) without
    an acceleration limit (every piece at one speed, the speed changing in jumps), for at most
    ``until`` seconds each (default the whole plan): ``sum_k P(v_k) dur_k``, ``power`` a
    function of the speed (W), as :meth:`sdfast.Aircraft.power`."""
    seg = finite_array(segments, "segments")
    if np.any((seg[..., 3] > 0) & (seg[..., 1] != 0)):
        raise SdfastError("segments: the energy model holds for unaccelerated flight (pieces that change speed found)")
    dur = seg[..., 3]
    jumps = np.where(dur == 0, seg[..., 1], 0.0)
    v = np.asarray(start_speed, dtype=float)[..., None] + np.cumsum(jumps, axis=-1)
    if until is not None:
        start = np.cumsum(dur, axis=-1) - dur
        dur = np.clip(np.asarray(until, dtype=float)[..., None] - start, 0.0, dur)
    p = np.where(dur > 0, power(np.where(dur > 0, v, 1.0)), 0.0)
    return np.sum(p * dur, axis=-1)
