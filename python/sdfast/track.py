"""A plan or a deconfliction sampled in time: positions, headings and speeds of every UAV,
in the leader frame or the Earth frame (docs/guides/aircraft.md, "Seeing a plan").

The leader is at the origin at the command (t = 0) and flies along +x at the leader speed;
the leader frame moves with it (x ahead, y to its left, z up), the Earth frame is the one it
was in at the command. Headings are from the leader's (the Earth's x axis), + left; speeds are
Earth speeds, the same in both frames."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._html import HtmlReport
from ._validate import choice, finite_array
from .errors import SdfastError

FRAMES = ("leader", "earth")


@dataclass(frozen=True, eq=False, repr=False)
class Track(HtmlReport):
    """Where UAVs are, where they head and how fast they fly, at given times.

    Attributes
    ----------
    time : ndarray, shape (T,)
        Seconds after the command.
    position : ndarray, shape (..., T, D)
        Positions (m) in ``frame``: a plan's batch shape, or (N,) for a deconfliction's UAVs.
    heading : ndarray, shape (..., T)
        Headings (rad, from the leader's, + left).
    speed : ndarray, shape (..., T)
        Earth speeds (m/s).
    frame : str
        "leader" or "earth".
    names : tuple of str
        The UAVs' names (a deconfliction's), or empty for plans.

    Examples
    --------
    >>> import sdfast
    >>> p = sdfast.plan_switch([-80, 80], [-120, -120], leader_speed=15, max_speed=25, omega_max=0.5)
    >>> track = p.track([0.0, p.time], frame="earth")   # no acceleration limit: 25 m/s at once
    >>> track.position.round(1).tolist(), track.speed.round(1).tolist()
    ([[-80.0, 80.0], [34.9, -120.0]], [25.0, 15.0])
    """

    time: np.ndarray
    position: np.ndarray
    heading: np.ndarray
    speed: np.ndarray
    frame: str
    names: tuple[str, ...] = ()

    def as_dict(self) -> dict[str, Any]:
        return {"frame": self.frame, "time": self.time.tolist(), "names": list(self.names),
                "position": self.position.tolist(), "heading": self.heading.tolist(), "speed": self.speed.tolist()}  # fmt: skip

    def __repr__(self) -> str:
        t = self.time
        span = f"{t[0]:.2f}-{t[-1]:.2f} s" if t.size else "no times"
        lead = self.position.shape[:-2]
        who = f"{len(self.names)} UAVs ({', '.join(self.names)})" if self.names else f"plans of shape {lead}" if lead else "one plan"
        return (f"Track of {who}, {t.size} times ({span}), {self.frame} frame: position (m) {self.position.shape}, "
                f"heading (rad) and speed (m/s) {self.heading.shape}")  # fmt: skip


def sample_times(times: Any) -> np.ndarray:
    """Times (T,) >= 0, ascending, finite: checked, named ``times``."""
    t = finite_array(times, "times").reshape(-1)
    if np.any(t < 0) or np.any(np.diff(t) < 0):
        raise SdfastError("times: must be >= 0 and ascending (seconds after the command)")
    return t


def segment_states(segments: np.ndarray, start_speed: np.ndarray, start_heading: np.ndarray,
                   t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Heading and speed (..., T) of plans' pieces ``segments`` (..., S, 4) flown from
    ``start_speed`` and ``start_heading`` (...,) at times ``t`` (T,) after their start: the
    heading integrates the turn rates, the speed the accelerations; a piece of no duration is
    a jump of the speed, taken at its instant. After the last piece both hold."""
    seg = np.asarray(segments, dtype=float)
    batch = seg.shape[:-2]
    flat = seg.reshape((-1,) + seg.shape[-2:])  # (B, S, 4)
    dur = flat[:, :, 3]
    begin = np.cumsum(dur, axis=1) - dur  # (B, S)
    elapsed = np.clip(t[None, :, None] - begin[:, None, :], 0.0, dur[:, None, :])  # (B, T, S)
    jump = (dur == 0)[:, None, :] & (t[None, :, None] >= begin[:, None, :])
    turn = np.sum(flat[:, None, :, 0] * elapsed, axis=-1)
    ramp = np.sum(np.where(jump, flat[:, None, :, 1], flat[:, None, :, 1] * elapsed), axis=-1)
    shape = batch + (t.size,)
    heading = np.broadcast_to(start_heading, batch)[..., None] + turn.reshape(shape)
    speed = np.broadcast_to(start_speed, batch)[..., None] + ramp.reshape(shape)
    return heading, speed


def to_frame(position: np.ndarray, t: np.ndarray, leader_speed: float, frame: str) -> np.ndarray:
    """Leader-frame positions (..., T, D) in ``frame``: the Earth frame adds the leader's
    travel ``leader_speed * t`` along x."""
    if frame == "leader":
        return position
    out = np.array(position, dtype=float, copy=True)
    out[..., 0] += leader_speed * t
    return out


def plan_track(plan: Any, times: Any, frame: str = "leader") -> Track:
    """:meth:`sdfast.flight.PlanResult.track`."""
    frame = choice(frame, "frame", FRAMES)
    t = sample_times(times)
    from . import _core

    start = np.asarray(plan.start, dtype=float)
    batch, dim = np.shape(plan.time), start.shape[-1]
    seg = np.ascontiguousarray(np.reshape(plan.segments, (-1,) + np.shape(plan.segments)[-2:]))
    speed0 = np.broadcast_to(plan.start_speed, batch)
    heading0 = np.broadcast_to(plan.start_heading, batch)
    rel = _core.plan_points_batch(seg, np.ascontiguousarray(speed0.reshape(-1), dtype=float),
                                  np.ascontiguousarray(heading0.reshape(-1), dtype=float), float(plan.leader_speed),
                                  np.ascontiguousarray(t))  # fmt: skip
    position = (np.broadcast_to(start, batch + (dim,)).reshape(-1, 1, dim) + rel[..., :dim]).reshape(batch + (t.size, dim))
    heading, speed = segment_states(np.reshape(plan.segments, batch + np.shape(plan.segments)[-2:]), speed0, heading0, t)
    return Track(t, to_frame(position, t, plan.leader_speed, frame), heading, speed, frame)


def deconfliction_track(d: Any, times: Any, frame: str = "leader") -> Track:
    """:meth:`sdfast.Deconfliction.track`."""
    frame = choice(frame, "frame", FRAMES)
    t = sample_times(times)
    position = d.positions(t)  # (N, T, D), leader frame
    n = position.shape[0]
    local = t[None, :] - d.delay[:, None]  # seconds into each UAV's plan
    if d.segments is not None:
        # Waiting in its slot, a UAV holds the slot's heading and speed: its plan's state at 0.
        heading, speed = np.empty((n, t.size)), np.empty((n, t.size))
        for i in range(n):
            h, v = segment_states(d.segments[i], np.asarray(d.start_speed), np.asarray(0.0), np.maximum(local[i], 0.0))
            heading[i], speed[i] = h, v
    else:
        # Straight lines: the Earth velocity is the leader's plus the leader-frame one, from
        # the positions a moment later (or earlier at the end of the window).
        step = 1e-6 * (1.0 + float(np.max(np.abs(t), initial=0.0)))
        later = d.positions(t + step)
        velocity = (later - position) / step
        velocity[..., 0] += d.leader_speed
        heading = np.arctan2(velocity[..., 1], velocity[..., 0])
        speed = np.linalg.norm(velocity[..., :2], axis=-1)
    return Track(t, to_frame(position, t, d.leader_speed, frame), heading, speed, frame, tuple(d.names))


def turning_radius(speed: float, omega_max: float) -> float:
    """The radius (m) of a turn at the full rate ``omega_max`` (rad/s) at ``speed`` (m/s)."""
    return speed / omega_max if omega_max > 0 else math.inf
