"""Turn-aware move times (docs/model.md, "Turn-aware move times"): a fixed-wing UAV turns on
circles of radius ``max_speed / omega_max``, so a switch is a Dubins path flown against a
slot that moves with the leader."""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _core
from ._result import OptimizeResult
from ._validate import choice, finite_array, positive_float, real, renamed, speeds
from .errors import SdfastError
from .motion import move_time

HEADINGS = ("matched", "free")

# Word names by code: each of the three pieces a base-4 digit, 0 unflown, 1 L, 2 R, 3 S.
_WORD_NAMES = np.array(["".join("LRS"[(c >> k & 3) - 1] for k in (4, 2, 0) if c >> k & 3) for c in range(64)], dtype=object)


def _words(turn: np.ndarray, length: np.ndarray) -> np.ndarray:
    """The words of paths, from the pieces that are flown: "LSR", "RS", "S", or "" for no
    move."""
    digits = np.where(length > 0, np.choose(turn.astype(np.int64) + 1, [2, 3, 1]), 0)
    return _WORD_NAMES[digits @ np.array([16, 4, 1])]


def _pairs(start: Any, target: Any) -> tuple[np.ndarray, np.ndarray, tuple[int, ...]]:
    """Validated 2-D ``start`` and ``target`` points (..., 2): the starts and the
    displacements as rows (n, 2), and the broadcast batch shape."""
    a, b = finite_array(start, "start"), finite_array(target, "target")
    for name, arr in (("start", a), ("target", b)):
        if arr.shape[-1:] != (2,):
            raise SdfastError(f"{name}: expected shape (..., 2) (2-D leader-frame points), got {arr.shape}")
    try:
        batch = np.broadcast_shapes(a.shape[:-1], b.shape[:-1])
    except ValueError:
        raise SdfastError(f"target: shape {b.shape} does not broadcast against start's {a.shape}") from None
    a_rows = np.ascontiguousarray(np.broadcast_to(a, batch + (2,))).reshape(-1, 2)
    d = np.ascontiguousarray(np.broadcast_to(b, batch + (2,)).reshape(-1, 2) - a_rows)
    return a_rows, d, batch


def _turning(leader_speed: Any, max_speed: Any, omega_max: Any, heading: Any, delay: Any) -> tuple[float, float, float, float, bool]:
    """Validated ``(leader_speed, max_speed, omega_max, delay, matched)`` for the core."""
    vl, vm, _ = speeds(leader_speed, max_speed)
    omega = positive_float(omega_max, "omega_max", allow_inf=True)
    matched = choice(heading, "heading", HEADINGS) == "matched"
    return vl, vm, omega, real(delay, "delay", low=0.0), matched


class TurnResult(OptimizeResult):
    """Result of :func:`sdfast.turn_time`.

    Attributes
    ----------
    time : float or ndarray
        Seconds from the command until the UAV is at the slot (on the leader's heading when
        ``heading="matched"``).
    word : str or ndarray of str
        The pieces flown after the delay: "LSR", "RS", "S" (straight), "" (no move).
    segments : ndarray, shape (..., 3, 2), or (..., 4, 2) with a delay
        For each piece in order its turn rate (``+omega_max`` left, ``-omega_max`` right, 0
        straight) and its duration (s); unused pieces last it 0 s. With ``delay > 0`` the first
        row is the straight flight of the delay.
    straight_time : float or ndarray
        The straight-line time ``tau(target - start)`` of :func:`sdfast.move_time`, a lower
        bound of ``time``.

    Examples
    --------
    >>> import sdfast
    >>> t = sdfast.turn_time([0, 0], [-50, 30], leader_speed=15.0, max_speed=25.0, omega_max=0.5)
    >>> t.word, bool(t.time >= t.straight_time)
    ('RLR', True)
    """


def turn_time(
    start: Any,
    target: Any,
    *,
    leader_speed: float,
    max_speed: float,
    omega_max: float,
    heading: str = "matched",
    delay: float = 0.0,
) -> TurnResult:
    """Least time from leader-frame point ``start`` to slot ``target`` for a UAV that flies at
    ``max_speed`` and turns at most at ``omega_max``.

    The UAV starts in formation (heading along the leader's velocity, +x); the slot moves with
    the leader. It flies at ``max_speed`` throughout, cannot turn during the first ``delay``
    seconds, and arrives at the slot's position on the leader's heading (``"matched"``: then it
    is in formation) or on any heading (``"free"``, a lower bound). As ``omega_max`` grows the
    time tends to the straight-line time; a zero displacement costs 0.

    Parameters
    ----------
    start, target : array_like, shape (..., 2)
        Leader-frame points (m); leading dimensions are a batch (broadcast).
    leader_speed, max_speed : float, keyword-only
        ``0 <= leader_speed < max_speed`` (m/s, Earth frame).
    omega_max : float, keyword-only
        Largest turn rate (rad/s), > 0; ``inf`` turns on the spot.
    heading : {"matched", "free"}, keyword-only
    delay : float, keyword-only
        Actuator delay (s), >= 0: the UAV flies straight that long before it can turn.

    Returns
    -------
    TurnResult

    Raises
    ------
    TypeError
        Non-numeric input.
    SdfastError (a ValueError)
        NaN or infinite positions, bad speeds, a non-positive ``omega_max``, a negative delay,
        an unknown heading, a turn radius beyond the float range.

    Examples
    --------
    A slot behind and to the left: the turn-aware time is ten times the straight line's.

    >>> import sdfast
    >>> t = sdfast.turn_time([0, 0], [-50, 30], leader_speed=15.0, max_speed=25.0, omega_max=0.5)
    >>> round(float(t.time), 2), t.word, round(float(t.straight_time), 2)
    (15.57, 'RLR', 1.59)
    """
    _, d, batch = _pairs(start, target)
    vl, vm, omega, wait, matched = _turning(leader_speed, max_speed, omega_max, heading, delay)
    with renamed(displacements="target"):
        r = _core.turn_time_batch(d, vl, vm, omega, wait, matched)
    rates = r["turn"] * (0.0 if np.isinf(omega) else omega)
    segments = np.stack([rates, r["length"] / vm], axis=-1)  # (n, 3, 2)
    if wait > 0:
        first = np.stack([np.zeros_like(r["delay"]), r["delay"]], axis=-1)[:, None, :]
        segments = np.concatenate([first, segments], axis=1)
    straight = move_time(d, leader_speed=vl, max_speed=vm)
    single = batch == ()
    words = _words(r["turn"], r["length"])
    return TurnResult(
        time=float(r["time"][0]) if single else r["time"].reshape(batch),
        word=str(words[0]) if single else words.reshape(batch),
        segments=segments[0] if single else segments.reshape(batch + segments.shape[1:]),
        straight_time=float(straight[0]) if single else straight.reshape(batch),
    )


class TurnStandbyResult(OptimizeResult):
    """Result of :func:`sdfast.turn_standby`.

    Attributes
    ----------
    x : ndarray, shape (..., 2)
        The standby points: the best local optimum found of the expected turn-aware time.
    time : float or ndarray
        The expected turn-aware switch time from them, ``sum_j q_j T(P_j - x)`` (s).
    start : ndarray, shape (..., 2)
        Where the refinement started (the straight-line time-optimal points by default).

    Examples
    --------
    >>> import sdfast
    >>> r = sdfast.turn_standby([[0, 1000], [1000, 1000], [1000, 0]], [0.5, 0.25, 0.25],
    ...                         leader_speed=5.0, max_speed=20.0, omega_max=0.5)
    >>> r.start.round(1).tolist()
    [828.9, 852.8]
    """


def turn_standby(
    points: Any,
    weights: Any = None,
    *,
    leader_speed: float,
    max_speed: float,
    omega_max: float,
    heading: str = "matched",
    delay: float = 0.0,
    start: Any = None,
    workers: int | None = None,
) -> TurnStandbyResult:
    """Standby points for turn-aware switch times: the expected time ``sum_j q_j T(P_j - x)``
    with T of :func:`turn_time` (the UAV waits at x in formation, heading along +x) is not
    convex, so ``start`` (default: :func:`sdfast.standby_point` for time, on straight lines) and
    the slots themselves are refined by compass search and the best local optimum is returned.

    Parameters
    ----------
    points : array_like, shape (..., M, 2)
        Slots in the leader frame; leading dimensions are a batch.
    weights : array_like, shape (..., M), optional
        How often each slot is commanded (normalized internally); default equal.
    leader_speed, max_speed, omega_max, heading, delay : keyword-only
        As in :func:`turn_time`.
    start : array_like, shape (..., 2), optional
    workers : int, optional
        Threads for the straight-line start points.

    Returns
    -------
    TurnStandbyResult

    Raises
    ------
    TypeError, SdfastError
        As :func:`sdfast.standby_point` and :func:`sdfast.turn_time`; 2-D points only.

    Examples
    --------
    >>> import sdfast
    >>> r = sdfast.turn_standby([[0, 1000], [1000, 1000], [1000, 0]], [0.5, 0.25, 0.25],
    ...                         leader_speed=5.0, max_speed=20.0, omega_max=0.5)
    >>> r.x.round(1).tolist(), round(r.time, 2)
    ([745.7, 752.6], 36.97)
    """
    from .standby import standby_point  # the straight-line start

    pts = finite_array(points, "points")
    if pts.ndim < 2 or pts.shape[-1] != 2 or pts.shape[-2] == 0:
        raise SdfastError(f"points: expected shape (..., M, 2) with M >= 1 (2-D slots), got {pts.shape}")
    vl, vm, omega, wait, matched = _turning(leader_speed, max_speed, omega_max, heading, delay)
    first = standby_point(pts, weights, leader_speed=vl, max_speed=vm, objective="time", workers=workers).x
    m = pts.shape[-2]
    w = np.ones(m) if weights is None else finite_array(weights, "weights")  # checked by standby_point
    # The batch of the points and the weights broadcast together, as standby_point's.
    batch = np.broadcast_shapes(pts.shape[:-2], w.shape[:-1])
    if start is not None:
        first = finite_array(start, "start")
        if first.shape != batch + (2,):
            raise SdfastError(f"start: expected shape {batch + (2,)}, got {first.shape}")
    q = np.ascontiguousarray(np.broadcast_to(w, batch + (m,)), dtype=float).reshape(-1, m)
    sets = np.ascontiguousarray(np.broadcast_to(pts, batch + (m, 2))).reshape(-1, m, 2)
    with renamed(displacements="points"):
        r = _core.turn_standby_batch(
            sets, q, (vl, vm), omega, wait, matched,
            np.ascontiguousarray(first, dtype=float).reshape(-1, 2),
        )  # fmt: skip
    single = batch == ()
    return TurnStandbyResult(
        x=r["x"][0] if single else r["x"].reshape(batch + (2,)),
        time=float(r["fun"][0]) if single else r["fun"].reshape(batch),
        start=np.asarray(first),
    )


def turn_path(
    start: Any,
    target: Any,
    times: Any,
    *,
    leader_speed: float,
    max_speed: float,
    omega_max: float,
    heading: str = "matched",
    delay: float = 0.0,
) -> np.ndarray:
    """Leader-frame points along the turn-aware paths of :func:`turn_time`: for ``start``,
    ``target`` (..., 2) and ``times`` (T,) in seconds after the command, the points
    (..., T, 2); from its arrival on a UAV is at its slot. Drawn or screened, these are the
    paths the turn-aware times price.

    Parameters
    ----------
    start, target : array_like, shape (..., 2)
        Leader-frame positions.
    times : array_like, shape (T,)
        Seconds after the command, >= 0.
    leader_speed, max_speed, omega_max, heading, delay : keyword-only
        As in :func:`sdfast.turn_time`.

    Returns
    -------
    ndarray, shape (..., T, 2)

    Raises
    ------
    TypeError, SdfastError
        As :func:`sdfast.turn_time`; also negative or non-finite times.

    Examples
    --------
    >>> import sdfast
    >>> sdfast.turn_path([0, 0], [-50, 30], [0.0, 1.0, 100.0], leader_speed=15.0, max_speed=25.0, omega_max=0.5).round(1).tolist()
    [[0.0, 0.0], [9.0, -6.1], [-50.0, 30.0]]
    """
    a_rows, d, batch = _pairs(start, target)
    t = finite_array(times, "times")
    if t.ndim != 1:
        raise SdfastError(f"times: expected shape (T,), got {t.shape}")
    vl, vm, omega, wait, matched = _turning(leader_speed, max_speed, omega_max, heading, delay)
    rows = np.ascontiguousarray(np.broadcast_to(t, (len(d), len(t))))
    with renamed(displacements="target"):
        rel = _core.turn_path_points(d, rows, vl, vm, omega, wait, matched)
    return (rel + a_rows[:, None, :]).reshape(batch + (len(t), 2))
