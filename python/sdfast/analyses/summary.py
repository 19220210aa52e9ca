"""Approach 1 against Approach 2 over every scenario of a mission (or a sample): per UAV and
for the formation, in one engine pass."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Unpack

import numpy as np

from .._html import HtmlReport
from .._validate import json_value
from ..costs import CostModel, named_for_the_mission, time_costs
from ..mission import Mission
from ..scenario import evaluate_scenarios, mean_tp, scenario_table
from ..stats import EngineOptions, ScenarioStats
from ..tasks import ScenarioPlan, plan_scenarios


def stats_keys(s: ScenarioStats) -> dict[str, Any]:
    """The JSON keys of one cost set's statistics (see the README's ``--json``)."""
    d = s.as_dict()
    out = {k: d[k] for k in ("t0", "tp_mean", "tp_min", "tp_max", "delta_avg", "delta_min", "delta_max")}
    out.update(
        faster_share=d["faster_share"],
        pathological=d["pathological"],
        histogram=d["histogram"],
        bin_edges=d["bin_edges"],
    )
    if not s.exact:
        out.update(tp_mean_se=d["tp_mean_se"], delta_avg_se=d["delta_avg_se"], samples=s.scenarios)
    return out


@dataclass(frozen=True, eq=False, repr=False)
class UavResult(HtmlReport):
    """One UAV's standby point and scenario statistics.

    Attributes
    ----------
    name : str
    standby : ndarray, shape (D,)
    stats : ScenarioStats

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("example4"))
    >>> uav = sdfast.evaluate(mission).uavs[0]
    >>> uav.name, uav.standby.tolist(), round(uav.stats.t0, 2)
    ('UAV 2', [0.0, 1000.0], 154.24)
    """

    name: str
    standby: np.ndarray
    stats: ScenarioStats

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "standby": self.standby.tolist(), **stats_keys(self.stats)}


@dataclass(frozen=True, eq=False, repr=False)
class MissionResult(HtmlReport):
    """The scenario statistics of a mission, per UAV and for the formation (ready when its
    last UAV arrives; with one UAV, that UAV's statistics; None for cost sets without a
    formation, as energies).

    Attributes
    ----------
    scenarios : int
        The mission's scenario count (exact, any size).
    uavs : list of UavResult
    formation : ScenarioStats or None
    sampled : bool
        True for a Monte Carlo estimate.
    standby, model : str
        How the SD points were chosen, and which flight model priced the switches.

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("example4"))
    >>> res = sdfast.evaluate(mission)
    >>> [(name, round(s.delta_avg, 4)) for name, s in res.rows()]
    [('UAV 2', 0.1399), ('UAV 3', 0.429), ('formation', 0.3562)]
    """

    scenarios: int
    uavs: list[UavResult]
    formation: ScenarioStats | None
    sampled: bool = False
    standby: str = "distance"
    #: The model that priced every flight: "thesis" or "aircraft".
    model: str = "thesis"

    def rows(self) -> list[tuple[str, ScenarioStats]]:
        """``(name, statistics)`` of every UAV, then ``("formation", ...)`` when present."""
        out = [(u.name, u.stats) for u in self.uavs]
        return out + ([("formation", self.formation)] if self.formation is not None else [])

    def as_dict(self) -> dict[str, Any]:
        """The ``--json`` document: ``scenarios``, ``standby``, ``sampled``, ``uavs`` and
        ``formation`` (see the README)."""
        return {
            "scenarios": json_value(self.scenarios),
            "standby": self.standby,
            "model": self.model,
            "sampled": self.sampled,
            "uavs": [u.as_dict() for u in self.uavs],
            "formation": None if self.formation is None else stats_keys(self.formation),
        }


def evaluate(mission: Mission, costs: CostModel | None = None, **options: Unpack[EngineOptions]) -> MissionResult:
    """Approach 1 against Approach 2 over every scenario (or a sample of them), per UAV and
    for the formation, in one engine call with every cost set.

    Parameters
    ----------
    mission : Mission
    costs : CostModel, optional
        The cost sets (default :func:`sdfast.costs.time_costs`: mission time, long idle).
    **options
        The engine's keyword options, as in :func:`sdfast.evaluate_scenarios`:
        ``max_scenarios``, ``sample``, ``seed``, ``bins``, ``hist_range``, ``workers``,
        ``progress``.

    Returns
    -------
    MissionResult

    Raises
    ------
    TypeError, SdfastError
        As :func:`sdfast.evaluate_scenarios` (a mission problem as
        :class:`sdfast.MissionError`).

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("example4"))
    >>> res = sdfast.evaluate(mission)
    >>> res.scenarios, round(res.formation.delta_avg, 4)
    (36, 0.3562)
    >>> [(u.name, round(u.stats.t0, 2)) for u in res.uavs]
    [('UAV 2', 154.24), ('UAV 3', 127.57)]
    """
    model = time_costs(mission) if costs is None else costs
    with named_for_the_mission():
        stats = evaluate_scenarios(model.transition, model.standby, mission.commands, mission.starts, **options)
    return mission_result(mission, model, stats)


def mission_result(mission: Mission, model: CostModel, stats: ScenarioStats) -> MissionResult:
    """A mission's report from the statistics of its cost model's K sets (one engine run).

    Parameters
    ----------
    mission : Mission
    model : CostModel
        The cost sets the statistics were computed from.
    stats : ScenarioStats
        Statistics of the model's K sets (from :func:`sdfast.evaluate_scenarios` or a plan).

    Returns
    -------
    MissionResult

    Raises
    ------
    SdfastError (a ValueError)
        Statistics of another number of cost sets than the model's.

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("example4"))
    >>> model = sdfast.time_costs(mission)
    >>> stats = sdfast.evaluate_scenarios(model.transition, model.standby, mission.commands)
    >>> round(sdfast.mission_result(mission, model, stats).formation.delta_avg, 4)
    0.3562
    """
    per_uav, formation = model.split(stats)
    uavs = [UavResult(name, model.points[i], per_uav[i]) for i, name in enumerate(model.names)]
    return MissionResult(mission.scenario_count, uavs, formation, sampled=not stats.exact, standby=mission.standby,
                         model=mission.model)  # fmt: skip


def plan(mission: Mission, costs: CostModel | None = None, *, tasks: int | None = None, **options: Any) -> ScenarioPlan:
    """The tasks of :func:`evaluate` with the same arguments (see :func:`sdfast.plan_scenarios`):
    ``mission_result(mission, costs, plan.merge(partials))`` is its report.

    Parameters
    ----------
    tasks : int, optional, keyword-only
        About this many tasks (default: about 10^8 scenarios each).
    **options
        ``max_scenarios``, ``sample``, ``seed``, ``bins``, ``hist_range``.

    Returns
    -------
    ScenarioPlan

    Raises
    ------
    TypeError, SdfastError
        As :func:`sdfast.plan_scenarios`.

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("example4"))
    >>> plan = sdfast.plan(mission, tasks=4)
    >>> res = sdfast.mission_result(mission, sdfast.time_costs(mission), plan.run())
    >>> len(plan.tasks), round(res.formation.delta_avg, 4)
    (4, 0.3562)
    """
    model = time_costs(mission) if costs is None else costs
    with named_for_the_mission():
        return plan_scenarios(model.transition, model.standby, mission.commands, mission.starts, tasks=tasks, **options)


def scenario_rows(mission: Mission, costs: CostModel | None = None, *, max_rows: int = 1_000_000) -> dict[str, np.ndarray]:
    """Per-scenario rows (see :func:`sdfast.scenario_table`); columns: every UAV, then the
    formation (N + 1; with one UAV the formation's column repeats the UAV's).

    Parameters
    ----------
    mission : Mission
    costs : CostModel, optional
        Default :func:`sdfast.time_costs`.
    max_rows : int, keyword-only
        More scenarios than this are refused.

    Returns
    -------
    dict of ndarray
        ``start``, ``sequence``, and ``tp``, ``delta``, ``t0`` with a column per UAV and the
        formation.

    Raises
    ------
    SdfastError (a ValueError)
        More than ``max_rows`` scenarios, or times beyond the float range.

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("example4"))
    >>> rows = sdfast.scenario_rows(mission)
    >>> rows["tp"].shape, rows["tp"][0].round(2).tolist()
    ((36, 3), [118.31, 158.51, 158.51])
    """
    model = time_costs(mission) if costs is None else costs
    with named_for_the_mission():
        rows = scenario_table(model.transition, model.standby, mission.commands, mission.starts, max_rows=max_rows)
    for key in ("tp", "delta", "t0"):
        rows[key] = model.per_uav_and_formation(rows[key].T).T
    return rows


def exact_mean_tp(mission: Mission, costs: CostModel | None = None) -> np.ndarray:
    """Exact mean of Approach 1's time per UAV and for the formation, (N + 1,), without
    enumerating the scenarios.

    Parameters
    ----------
    mission : Mission
    costs : CostModel, optional
        Default :func:`sdfast.time_costs`.

    Returns
    -------
    ndarray, shape (N + 1,)
        Seconds.

    Raises
    ------
    SdfastError (a ValueError)
        Times beyond the float range.

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("example4"))
    >>> sdfast.exact_mean_tp(mission).round(2).tolist()
    [191.67, 238.47, 254.02]
    """
    model = time_costs(mission) if costs is None else costs
    with named_for_the_mission():
        return model.per_uav_and_formation(np.asarray(mean_tp(model.transition, mission.commands, mission.starts)))
