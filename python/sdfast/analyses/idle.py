"""Finite idle time: a command that comes before a UAV is back at its standby point starts the
next switch from where it is, so Approach 2's cost of a command depends on the formation
before it (see docs/model.md, "Finite idle time")."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Unpack

import numpy as np

from .._html import HtmlReport
from .._validate import real
from ..costs import (
    formations_before,
    move_times,
    return_flights,
    standby_points,
    time_costs,
)
from ..errors import MissionError, SdfastError
from ..mission import Mission
from ..stats import EngineOptions, ScenarioStats
from .summary import evaluate


def idle_needed(mission: Mission, standby: np.ndarray) -> np.ndarray:
    """(N + 1,): the idle time from which Approach 2 is the long-idle one: each UAV's longest
    return flight (from a formation some command can follow), and their max. With an
    "optimal" return speed, at ``max_speed``: above that idle time the optimal flights arrive."""
    if mission.return_speed == "optimal":
        time = move_times(mission, standby[:, None, :] - mission.slots, speed=mission.max_speed)
    else:
        time = return_flights(mission, standby, None).time
    need = time[:, formations_before(mission)].max(axis=1)
    return np.concatenate([need, [need.max()]])


@dataclass(frozen=True, eq=False, repr=False)
class IdleResult(HtmlReport):
    """Delta_avgT at a finite idle time, per UAV then the formation (``stats``, N + 1), with
    the idle time from which each equals the long-idle result (``idle_needed``, N + 1).

    Attributes
    ----------
    idle_time : float
    names : tuple of str
    stats : list of ScenarioStats
    idle_needed : ndarray, shape (N + 1,)
        Seconds.

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("realism"))
    >>> sdfast.evaluate_idle(mission).idle_needed.round(1).tolist()
    [60.9, 87.6, 87.6]
    """

    idle_time: float
    names: tuple[str, ...]
    stats: list[ScenarioStats]
    idle_needed: np.ndarray

    def as_dict(self) -> dict[str, Any]:
        """``idle_time`` and ``entries``: one object per UAV, then the formation's."""
        entries = []
        for i, name in enumerate(self.names + ("formation",)):
            s = self.stats[i]
            entry: dict[str, Any] = {
                "name": name,
                "delta_avg": s.delta_avg,
                "idle_needed": float(self.idle_needed[i]),
                "t0_mean": s.t0,
                "tp_mean": s.tp_mean,
            }
            if not s.exact:
                entry["delta_avg_se"] = s.delta_avg_se
            if i == len(self.names):
                entry["formation"] = True
            entries.append(entry)
        return {"idle_time": self.idle_time, "entries": entries}


def _idle_time(mission: Mission, idle_time: float | None) -> float:
    if idle_time is None:
        if mission.idle_time is None:
            raise MissionError("idle_time: not set (give it in the mission or as an argument)")
        return mission.idle_time
    try:
        return real(idle_time, "idle_time", low=0.0)
    except SdfastError as exc:
        raise MissionError(str(exc)) from None


def evaluate_idle(
    mission: Mission,
    idle_time: float | None = None,
    *,
    standby: np.ndarray | None = None,
    **options: Unpack[EngineOptions],
) -> IdleResult:
    """Approach 1 against Approach 2 when the idle time is ``idle_time`` (default the
    mission's): Approach 2's costs become a transition matrix. ``standby``: the SD points
    (default the mission's choice); ``options`` as in :func:`sdfast.evaluate`.

    Parameters
    ----------
    mission : Mission
    idle_time : float, optional
        Seconds between commands; default the mission's.
    standby : ndarray, shape (N, D), optional, keyword-only
    **options
        As in :func:`sdfast.evaluate`.

    Returns
    -------
    IdleResult

    Raises
    ------
    MissionError (a ValueError)
        No idle time given and none in the mission.
    SdfastError (a ValueError)
        A non-positive idle time.

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("realism"))
    >>> res = sdfast.evaluate_idle(mission)
    >>> res.idle_time, round(res.stats[-1].delta_avg, 4)
    (70.0, 0.2946)
    """
    t = _idle_time(mission, idle_time)
    sd = standby_points(mission) if standby is None else standby
    res = evaluate(mission, time_costs(mission, standby=sd, idle_time=t), **options)
    return IdleResult(t, mission.names, [s for _, s in res.rows()], idle_needed(mission, sd))


def delta_vs_idle(
    mission: Mission, idle_times: Sequence[float] | np.ndarray, *, sample: int | None = None, seed: int = 0
) -> np.ndarray:
    """(len(idle_times), N + 1): Delta_avgT at each idle time, per UAV and the formation.

    Parameters
    ----------
    mission : Mission
    idle_times : sequence of float
        Seconds, > 0.
    sample, seed : keyword-only
        As in :func:`sdfast.evaluate`.

    Returns
    -------
    ndarray, shape (len(idle_times), N + 1)

    Raises
    ------
    SdfastError (a ValueError)
        A non-positive or non-finite idle time.

    Examples
    --------
    A short idle time cuts the return to standby and most of the saving:

    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("example4"))
    >>> sdfast.delta_vs_idle(mission, [10.0, 1000.0]).round(4).tolist()
    [[0.0489, 0.0677, 0.0607], [0.1399, 0.429, 0.3562]]
    """
    sd = standby_points(mission)
    rows = []
    for t in idle_times:
        res = evaluate_idle(mission, float(t), standby=sd, sample=sample, seed=seed)
        rows.append([np.nan if s.delta_avg is None else s.delta_avg for s in res.stats])
    return np.array(rows)
