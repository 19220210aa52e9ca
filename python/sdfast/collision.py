"""Collision screening: the exact least separation of every pair of UAVs on piecewise-linear
paths (straight-line switches, or sampled flights joined by segments). Between knots the
relative motion is linear, so each segment's closest approach has a closed form: nothing is
sampled in time."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._html import HtmlReport
from . import _core
from ._validate import as_float_array, finite_array, representable
from .errors import SdfastError


@dataclass(frozen=True, eq=False, repr=False)
class Separation(HtmlReport):
    """Least distance between every pair of UAVs: ``distance[i, j]`` (m, symmetric, inf on the
    diagonal) and ``time[i, j]``, when it first occurs (s).

    Attributes
    ----------
    distance : ndarray, shape (N, N)
    time : ndarray, shape (N, N)
        NaN on the diagonal.

    Examples
    --------
    >>> import sdfast
    >>> s = sdfast.min_separation([[[0.0, 0.0], [10.0, 0.0]], [[5.0, 0.0], [5.0, 1.0]]], [0.0, 1.0])
    >>> round(float(s.distance[0, 1]), 3), round(float(s.time[0, 1]), 3)
    (0.995, 0.99)
    """

    distance: np.ndarray
    time: np.ndarray

    @property
    def min(self) -> float:
        """The least separation over all pairs (inf with fewer than two UAVs)."""
        return float(self.distance.min()) if self.distance.size else float("inf")

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: ``distance`` and ``time`` as nested lists (None for inf and NaN)."""
        def plain(a: np.ndarray) -> list[list[float | None]]:
            return [[float(v) if np.isfinite(v) else None for v in row] for row in a]

        return {"distance": plain(self.distance), "time": plain(self.time), "min": self.min if math.isfinite(self.min) else None}

    @property
    def pair(self) -> tuple[int, int] | None:
        """The pair ``(i, j)``, ``i < j``, at the least separation."""
        if self.distance.shape[0] < 2:
            return None
        i, j = np.unravel_index(int(np.argmin(self.distance)), self.distance.shape)
        return (int(min(i, j)), int(max(i, j)))


def _square(n: int, dist: np.ndarray, time: np.ndarray) -> Separation:
    d, t = np.full((n, n), np.inf), np.full((n, n), np.nan)
    iu = np.triu_indices(n, 1)
    d[iu], t[iu] = dist, time
    d.T[iu], t.T[iu] = dist, time
    return Separation(d, t)


def min_separation(positions: object, times: object = None) -> Separation:
    """Least separation of every pair of UAVs along paths sampled at common times.

    Parameters
    ----------
    positions : array_like, shape (T, N, D)
        ``positions[k, i]``: UAV i at time ``times[k]``; straight between samples.
    times : array_like, shape (T,), optional
        Non-decreasing sample times (default ``0, 1, ..., T-1``).

    Returns
    -------
    Separation

    Raises
    ------
    TypeError
        Non-numeric input.
    SdfastError (a ValueError)
        Wrong shapes, NaN or infinite values, decreasing times.

    Examples
    --------
    Two UAVs crossing: they pass within a metre of each other just before t = 1 s.

    >>> import sdfast
    >>> s = sdfast.min_separation([[[0.0, 0.0], [10.0, 0.0]], [[5.0, 0.0], [5.0, 1.0]]], [0.0, 1.0])
    >>> s.distance.round(3).tolist()
    [[inf, 0.995], [0.995, inf]]
    """
    p = as_float_array(positions, "positions")
    if p.ndim != 3 or p.shape[0] == 0 or p.shape[2] == 0:
        raise SdfastError(f"positions: expected shape (T samples, N UAVs, D), got {p.shape}")
    finite_array(p, "positions")
    t = np.arange(p.shape[0], dtype=float) if times is None else as_float_array(times, "times")
    if t.shape != (p.shape[0],):
        raise SdfastError(f"times: expected shape ({p.shape[0]},), one per sample, got {t.shape}")
    finite_array(t, "times")
    if np.any(np.diff(t) < 0):
        raise SdfastError("times: must be non-decreasing")
    r = _core.min_separation(np.ascontiguousarray(t), np.ascontiguousarray(p))
    representable(r["distance"], "positions", "separation")
    return _square(p.shape[1], r["distance"], r["time"])


def straight_separation(start: object, end: object, duration: object) -> Separation:
    """Least separation when every UAV flies a straight line from ``start[i]`` to ``end[i]``
    at constant speed in ``duration[i]`` seconds, all starting together, and then stays
    (leader frame: shapes (N, D), (N, D), (N,)).

    Parameters
    ----------
    start, end : array_like, shape (N, D)
    duration : array_like, shape (N,)
        Seconds, >= 0.

    Returns
    -------
    Separation

    Raises
    ------
    TypeError
        Non-numeric input.
    SdfastError (a ValueError)
        Wrong shapes, NaN or infinite values, negative durations.

    Examples
    --------
    >>> import sdfast
    >>> s = sdfast.straight_separation([[0.0, 0.0], [10.0, 0.0]], [[10.0, 0.0], [0.0, 1.0]], [2.0, 2.0])
    >>> round(float(s.distance[0, 1]), 3), round(float(s.time[0, 1]), 3)
    (0.499, 0.998)
    """
    a, b = as_float_array(start, "start"), as_float_array(end, "end")
    dur = as_float_array(duration, "duration")
    if a.ndim != 2 or a.shape[1] == 0:
        raise SdfastError(f"start: expected shape (N UAVs, D), got {a.shape}")
    if b.shape != a.shape:
        raise SdfastError(f"end: expected shape {a.shape}, like start, got {b.shape}")
    if dur.shape != a.shape[:1]:
        raise SdfastError(f"duration: expected shape ({a.shape[0]},), got {dur.shape}")
    for arr, name in ((a, "start"), (b, "end"), (dur, "duration")):
        finite_array(arr, name)
    if np.any(dur < 0):
        raise SdfastError("duration: must be >= 0")
    moving = np.any(a != b, axis=1)
    if np.any(moving & (dur == 0)):
        raise SdfastError("duration: a UAV that moves needs a positive duration")
    r = _core.straight_separation(np.ascontiguousarray(a), np.ascontiguousarray(b), np.ascontiguousarray(dur))
    representable(r["distance"], "end", "separation (for these start and end points)")
    return _square(a.shape[0], r["distance"], r["time"])
