"""Markov commands: the next formation drawn from the current formation's row of a transition
matrix, so the best standby point depends on the current formation (docs/model.md, "Markov
commands")."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from .._html import HtmlReport
from .. import _core
from .._validate import json_value, workers_count
from ..costs import move_times, points_for, transition_costs, with_formation
from ..errors import MissionError, SdfastError
from ..markov import formation_visits, stationary_distribution
from ..mission import Mission
from ..stats import ScenarioStats, bin_edges, stats_from_core

#: The Delta_time histogram of the Monte Carlo estimate.
_HIST = (-1.0, 1.0, 40)


@dataclass(frozen=True, repr=False)
class MarkovHorizon(HtmlReport):
    """A horizon of ``steps`` commands from formation ``start``: the exact expected seconds
    (``stay``, ``single``: one SD point, ``per_formation``: an SD point per current
    formation) and a Monte Carlo estimate over ``samples`` chains of Approach 1's mean
    (``stay_mc``), Approach 2's (``per_formation_mc``) and of Delta_time, with per-formation
    SD points.

    Attributes
    ----------
    steps, start, samples : int
    stay, single, per_formation : float
        Exact expected seconds over the horizon.
    stay_mc, stay_mc_se, per_formation_mc : float or None
        The Monte Carlo means and standard error (None where undefined).
    delta_avg, delta_avg_se, delta_min, delta_max : float or None
    faster_share : float
    pathological : int
    histogram, bin_edges : list

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("realism"))
    >>> h = sdfast.markov_report(mission).formation_horizon
    >>> h.steps, h.samples, round(h.per_formation, 2)
    (6, 100000, 244.46)
    """

    steps: int
    start: int
    stay: float
    single: float
    per_formation: float
    samples: int
    stay_mc: float
    stay_mc_se: float | None
    per_formation_mc: float
    delta_avg: float | None
    delta_avg_se: float | None
    delta_min: float | None
    delta_max: float | None
    faster_share: float
    pathological: int
    histogram: list[int]
    bin_edges: list[float]

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: None where a value is undefined."""
        return {f.name: json_value(getattr(self, f.name)) for f in fields(self)}


@dataclass(frozen=True, eq=False, repr=False)
class MarkovUav(HtmlReport):
    """One UAV under Markov commands: expected seconds per command (stationary regime) when
    staying put, with one SD point (weights: the stationary distribution) and with an SD point
    per current formation (weights: its row); the points; with a horizon, its
    :class:`MarkovHorizon`.

    Attributes
    ----------
    name : str
    stay, single, per_formation : float
        Expected seconds per command.
    standby : ndarray, shape (D,)
    standby_by_formation : ndarray, shape (M, D)
    horizon : MarkovHorizon or None

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("realism"))
    >>> uav = sdfast.markov_report(mission).uavs[0]
    >>> round(uav.stay, 2), round(uav.per_formation, 2)
    (46.86, 30.64)
    """

    name: str
    stay: float
    single: float
    per_formation: float
    standby: np.ndarray
    standby_by_formation: np.ndarray
    horizon: MarkovHorizon | None = None

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "name": self.name,
            "stay": self.stay,
            "single": self.single,
            "per_formation": self.per_formation,
            "standby": self.standby.tolist(),
            "standby_by_formation": self.standby_by_formation.tolist(),
        }
        if self.horizon is not None:
            out["horizon"] = self.horizon.as_dict()
        return out


@dataclass(frozen=True, eq=False, repr=False)
class MarkovResult(HtmlReport):
    """Markov commands: the stationary distribution, the objective the SD points minimize
    ("distance" or "time"), one :class:`MarkovUav` per UAV, and with a horizon the
    formation's :class:`MarkovHorizon`.

    Attributes
    ----------
    stationary : ndarray, shape (M,)
    objective : str
    uavs : list of MarkovUav
    formation_horizon : MarkovHorizon or None

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("realism"))
    >>> report = sdfast.markov_report(mission)
    >>> [u.name for u in report.uavs], report.formation_horizon.steps
    (['UAV 2', 'UAV 3'], 6)
    """

    stationary: np.ndarray
    objective: str
    uavs: list[MarkovUav]
    formation_horizon: MarkovHorizon | None = None

    def as_dict(self) -> dict[str, Any]:
        """``uavs`` (one object per UAV) and ``model`` (``stationary``, ``objective`` and,
        with a horizon, ``formation_horizon``)."""
        model: dict[str, Any] = {"stationary": self.stationary.tolist(), "objective": self.objective}
        if self.formation_horizon is not None:
            model["formation_horizon"] = self.formation_horizon.as_dict()
        return {"uavs": [u.as_dict() for u in self.uavs], "model": model}


def _horizon(steps: int, start: int, exact: dict[str, float], s: ScenarioStats) -> MarkovHorizon:
    return MarkovHorizon(
        steps=steps,
        start=start,
        stay=exact["stay"],
        single=exact["single"],
        per_formation=exact["per_formation"],
        samples=s.scenarios,
        stay_mc=s.tp_mean,
        stay_mc_se=s.tp_mean_se,
        per_formation_mc=s.t0,
        delta_avg=s.delta_avg,
        delta_avg_se=s.delta_avg_se,
        delta_min=s.delta_min,
        delta_max=s.delta_max,
        faster_share=s.faster_share,
        pathological=s.pathological,
        histogram=s.histogram.tolist(),
        bin_edges=s.bin_edges.tolist(),
    )


def markov_report(mission: Mission, *, workers: int | None = None) -> MarkovResult:
    """The Markov command model for every UAV (see :class:`MarkovUav`). The SD points
    minimize the mission's objective: distance for ``standby = "distance"``, else time. Each
    per-formation point is optimal for its row, and the single point and the slot itself are
    among its candidates, so it is never worse than either on that objective.

    Parameters
    ----------
    mission : Mission
        With a ``[markov]`` table.
    workers : int, optional, keyword-only
        Threads of the Monte Carlo horizon.

    Returns
    -------
    MarkovResult

    Raises
    ------
    MissionError (a ValueError)
        A mission without a Markov table, or a chain without a unique stationary distribution.

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("realism"))
    >>> report = sdfast.markov_report(mission)
    >>> report.objective, report.stationary.round(4).tolist()
    ('distance', [0.3636, 0.3636, 0.2727])
    """
    spec = mission.markov
    if spec is None:
        raise MissionError("markov: the mission has no [markov] table")
    t = spec.transition
    objective = "distance" if mission.standby == "distance" else "time"
    try:
        pi = stationary_distribution(t)
    except SdfastError as exc:
        raise MissionError(f"markov.{exc}") from None
    n, m, _ = mission.slots.shape
    c = transition_costs(mission)  # (N, M, M)
    single = points_for(mission, pi, objective)  # (N, D)
    rows = np.stack([points_for(mission, t[a], objective) for a in range(m)], axis=1)  # (N, M, D)
    c_single = move_times(mission, mission.slots - single[:, None, :])  # (N, M)
    c_rows = move_times(mission, mission.slots[:, None, :, :] - rows[:, :, None, :])  # (N, a, b)
    stay = np.einsum("a,ab,iab->i", pi, t, c)
    one = c_single @ pi
    per = np.einsum("a,ab,iab->i", pi, t, c_rows)
    horizons: list[MarkovHorizon | None] = [None] * n
    formation_horizon = None
    if spec.steps is not None:
        visits = formation_visits(t, spec.start, spec.steps)  # (M,)
        trans, a2 = with_formation(c), with_formation(c_rows)
        a2_single = with_formation(np.broadcast_to(c_single[:, None, :], c.shape))
        exact = {
            "stay": np.einsum("a,ab,kab->k", visits, t, trans),
            "single": np.einsum("a,ab,kab->k", visits, t, a2_single),
            "per_formation": np.einsum("a,ab,kab->k", visits, t, a2),
        }
        costs = (np.ascontiguousarray(trans), np.ascontiguousarray(a2))
        draws = (spec.samples, spec.seed % 2**64)
        raw = _core.markov_monte_carlo(t, costs, (spec.start - 1, spec.steps), draws, _HIST, workers_count(workers))
        stats = stats_from_core(raw, bin_edges(_HIST), exact=False)
        entries = [
            _horizon(spec.steps, spec.start, {key: float(v[k]) for key, v in exact.items()}, stats.select(k))
            for k in range(len(trans))
        ]
        horizons = list(entries[:n])
        formation_horizon = entries[-1]
    uavs = [
        MarkovUav(mission.names[i], float(stay[i]), float(one[i]), float(per[i]), single[i], rows[i], horizons[i])
        for i in range(n)
    ]
    return MarkovResult(pi, objective, uavs, formation_horizon)
