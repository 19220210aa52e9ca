"""Leader-frame speeds and move times (docs/model.md, "Frames, speeds and move times")."""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _core
from ._validate import representable, speeds, vectors
from .errors import SdfastError


def relative_speed(directions: Any, *, leader_speed: float, max_speed: float) -> np.ndarray:
    """Leader-frame speed ``s(u) = -V_l u_x + sqrt(V_max^2 - V_l^2 (1 - u_x^2))`` along each direction.

    Parameters
    ----------
    directions : array_like, shape (..., D)
        Non-zero vectors in the leader frame (x along the leader's velocity); need not be unit.
    leader_speed, max_speed : float, keyword-only
        Earth-frame speeds of the leader and of the follower, ``0 <= leader_speed < max_speed``.

    Returns
    -------
    ndarray, shape (...)
        Between ``max_speed - leader_speed`` (straight ahead) and ``max_speed + leader_speed``.

    Raises
    ------
    TypeError
        Non-numeric directions.
    SdfastError (a ValueError)
        A zero vector, NaN or infinite values, or speeds outside ``0 <= leader_speed < max_speed``.

    Examples
    --------
    Ahead, behind and abeam of the leader:

    >>> import sdfast
    >>> sdfast.relative_speed([[1, 0], [-1, 0], [0, 1]], leader_speed=5.0, max_speed=20.0).round(2).tolist()
    [15.0, 25.0, 19.36]
    """
    rows, batch = vectors(directions, "directions")
    if np.any(np.all(rows == 0, axis=1)):
        raise SdfastError("directions: a zero vector has no direction")
    vl, vm, _ = speeds(leader_speed, max_speed)
    return _core.relative_speed(rows, vl, vm).reshape(batch)


def move_time(
    displacements: Any, *, leader_speed: float, max_speed: float, acceleration: float | None = None
) -> np.ndarray:
    """Time to fly each leader-frame displacement along a straight line.

    Without ``acceleration``: ``tau(d) = (V_l d_x + sqrt(V_max^2 d_x^2 + k |d_lat|^2)) / k``,
    ``k = V_max^2 - V_l^2``. With a leader-frame ``acceleration`` (thesis section 3.3): the
    trapezoidal profile from rest to rest at ``V = s(d/|d|)``: ``|d|/V + V/a`` if
    ``|d| >= V^2/a``, else ``2 sqrt(|d|/a)``.

    Parameters
    ----------
    displacements : array_like, shape (..., D)
        Leader-frame displacements (x along the leader's velocity), D >= 1.
    leader_speed, max_speed : float, keyword-only
        ``0 <= leader_speed < max_speed`` (Earth frame).
    acceleration : float, optional, keyword-only
        Leader-frame acceleration, > 0.

    Returns
    -------
    ndarray, shape (...)
        Seconds; 0 for a zero displacement.

    Raises
    ------
    TypeError
        Non-numeric displacements.
    SdfastError (a ValueError)
        NaN or infinite values, bad speeds, a non-positive acceleration, or a time beyond the
        float range.

    Examples
    --------
    >>> import sdfast
    >>> sdfast.move_time([[1000, 0], [-1000, 0], [0, 1000]], leader_speed=5.0, max_speed=20.0).round(2).tolist()
    [66.67, 40.0, 51.64]
    >>> sdfast.move_time([[1000, 0]], leader_speed=5.0, max_speed=20.0, acceleration=3.0).round(2).tolist()
    [71.67]
    """
    return times_of(displacements, "displacements", leader_speed=leader_speed, max_speed=max_speed,
                    acceleration=acceleration)  # fmt: skip


def times_of(displacements: Any, name: str, *, leader_speed: float, max_speed: float,
             acceleration: float | None = None) -> np.ndarray:  # fmt: skip
    """:func:`move_time` whose messages name ``name``, the caller's argument the displacements
    come from (``points``, ``slots``, ``target``): the user never passed ``displacements``."""
    rows, batch = vectors(displacements, name)
    vl, vm, a = speeds(leader_speed, max_speed, acceleration)
    return representable(_core.move_time(rows, vl, vm, a), name, "move time").reshape(batch)
