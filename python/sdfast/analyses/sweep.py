"""Parameter sweeps: one evaluation per point of a grid of a mission's top-level numbers."""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Unpack

import numpy as np

from .._html import HtmlReport
from .._validate import real
from ..costs import time_costs
from ..errors import SdfastError
from ..mission import Mission
from ..stats import EngineOptions
from .summary import MissionResult, evaluate

#: The mission numbers a sweep may vary.
SWEEPABLE = ("leader_speed", "max_speed", "acceleration", "idle_time", "return_speed", "safety_distance")
#: Those for which infinity means "not set" (long idle, no acceleration profile...).
_INF_IS_NONE = ("acceleration", "idle_time", "safety_distance")


@dataclass(frozen=True, eq=False, repr=False)
class SweepResult(HtmlReport):
    """A sweep: the varied parameters, and per point (in grid order, the last parameter
    fastest) its values and its evaluation.

    Attributes
    ----------
    parameters : tuple of str
    points : list
        Each point's values and its MissionResult.

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("example4"))
    >>> grid = sdfast.sweep(mission, {"leader_speed": [3.0, 5.0]})
    >>> [(r["leader_speed"], round(r["formation delta_avg"], 4)) for r in grid.rows()]
    [(3.0, 0.3874), (5.0, 0.3562)]
    """

    parameters: tuple[str, ...]
    points: tuple[dict[str, float], ...]
    results: tuple[MissionResult, ...]

    def as_dict(self) -> dict[str, Any]:
        """``{"parameters": [...], "rows": [{name: value, ..., "formation": ..., "uavs": ...}]}``,
        ``formation`` and ``uavs`` as in ``sdfast run --json``."""
        rows = []
        for point, res in zip(self.points, self.results):
            doc = res.as_dict()
            rows.append({**point, "formation": doc["formation"], "uavs": doc["uavs"]})
        return {"parameters": list(self.parameters), "rows": rows}

    def rows(self) -> list[dict[str, Any]]:
        """A flat row per point: the values, then the formation's and each UAV's t0, mean t_p
        and Delta_avgT (``<name> t0`` ...)."""
        out = []
        for point, res in zip(self.points, self.results):
            row: dict[str, Any] = dict(point)
            for name, s in res.rows():
                row.update({f"{name} t0": s.t0, f"{name} tp_mean": s.tp_mean, f"{name} delta_avg": s.delta_avg})
            out.append(row)
        return out

    def to_frame(self) -> Any:
        """:meth:`rows` as a pandas DataFrame (needs pandas)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("to_frame needs pandas: pip install pandas") from None
        return pd.DataFrame(self.rows())


def sweep_values(name: str, values: Any) -> list[float]:
    """A parameter's values: a sequence of numbers (``inf`` allowed where it means unset)."""
    if name not in SWEEPABLE:
        raise SdfastError(f"{name}: not a number a sweep can vary (one of {', '.join(SWEEPABLE)})")
    if isinstance(values, (str, bytes)) or not isinstance(values, Sequence | np.ndarray):
        raise TypeError(f"{name}: expected a sequence of values, got {type(values).__name__}")
    out = [real(v, f"{name}[{i}]", allow_inf=name in _INF_IS_NONE) for i, v in enumerate(values)]
    if not out:
        raise SdfastError(f"{name}: expected at least one value")
    return out


def sweep(mission: Mission, values: Mapping[str, Any], **options: Unpack[EngineOptions]) -> SweepResult:
    """Evaluate ``mission`` at every point of the product of ``values``.

    Parameters
    ----------
    mission : Mission
    values : mapping
        ``{"leader_speed": [3, 4, 5], "idle_time": [30, 60, inf], ...}``: any of
        ``SWEEPABLE``; ``inf`` for ``idle_time``, ``acceleration`` or ``safety_distance`` means
        unset (long idle, no acceleration profile, no screening).
    **options
        As in :func:`sdfast.evaluate` (``executor=`` runs each point's tasks there).

    Returns
    -------
    SweepResult
        Each point's statistics: with a finite idle time, under that idle time (the return
        flights cut at it), else those of :func:`sdfast.evaluate`.

    Raises
    ------
    SdfastError (a ValueError)
        A parameter that cannot be swept, an empty or non-finite list of values, or a point
        whose mission is invalid (named with its values).

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("example4"))
    >>> grid = sdfast.sweep(mission, {"leader_speed": [3.0, 5.0, 7.0]})
    >>> [round(r["formation delta_avg"], 4) for r in grid.rows()]
    [0.3874, 0.3562, 0.3245]
    """
    if not isinstance(mission, Mission):
        raise TypeError(f"mission: expected an sdfast.Mission, got {type(mission).__name__}")
    if not isinstance(values, Mapping) or not values:
        raise SdfastError("values: expected a non-empty mapping of parameter names to values")
    grid = {name: sweep_values(name, v) for name, v in values.items()}
    names = tuple(grid)
    points, results = [], []
    for combo in itertools.product(*grid.values()):
        point = dict(zip(names, combo))
        changes: dict[str, Any] = {k: (None if k in _INF_IS_NONE and math.isinf(v) else v) for k, v in point.items()}
        m = dataclasses.replace(mission, **changes)
        costs = time_costs(m, idle_time=m.idle_time) if m.idle_time is not None else None
        points.append(point)
        results.append(evaluate(m, costs, **options))
    return SweepResult(names, tuple(points), tuple(results))
