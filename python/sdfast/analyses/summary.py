"""Approach 1 against Approach 2 over every scenario of a mission (or a sample): per UAV and
for the formation, in one engine pass."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Unpack

import numpy as np

from .._html import HtmlReport
from .._validate import json_value
from ..costs import CostModel, time_costs
from ..mission import Mission
from ..scenario import (
    EngineOptions,
    ScenarioPlan,
    ScenarioStats,
    evaluate_scenarios,
    mean_tp,
    plan_scenarios,
    scenario_table,
)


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


@dataclass(frozen=True, eq=False)
class UavResult(HtmlReport):
    """One UAV's standby point and scenario statistics."""

    name: str
    standby: np.ndarray
    stats: ScenarioStats

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "standby": self.standby.tolist(), **stats_keys(self.stats)}


@dataclass(frozen=True, eq=False)
class MissionResult(HtmlReport):
    """The scenario statistics of a mission, per UAV and for the formation (ready when its
    last UAV arrives; with one UAV, that UAV's statistics; None for cost sets without a
    formation, as energies)."""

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
    """
    model = time_costs(mission) if costs is None else costs
    stats = evaluate_scenarios(model.transition, model.standby, mission.commands, mission.starts, **options)
    return mission_result(mission, model, stats)


def mission_result(mission: Mission, model: CostModel, stats: ScenarioStats) -> MissionResult:
    """A mission's report from the statistics of its cost model's K sets (one engine run)."""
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
    """
    model = time_costs(mission) if costs is None else costs
    return plan_scenarios(model.transition, model.standby, mission.commands, mission.starts, tasks=tasks, **options)


def scenario_rows(mission: Mission, costs: CostModel | None = None, *, max_rows: int = 1_000_000) -> dict[str, np.ndarray]:
    """Per-scenario rows (see :func:`sdfast.scenario_table`); columns: every UAV, then the
    formation (N + 1; with one UAV the formation's column repeats the UAV's)."""
    model = time_costs(mission) if costs is None else costs
    rows = scenario_table(model.transition, model.standby, mission.commands, mission.starts, max_rows=max_rows)
    for key in ("tp", "delta", "t0"):
        rows[key] = model.per_uav_and_formation(rows[key].T).T
    return rows


def exact_mean_tp(mission: Mission, costs: CostModel | None = None) -> np.ndarray:
    """Exact mean of Approach 1's time per UAV and for the formation, (N + 1,), without
    enumerating the scenarios."""
    model = time_costs(mission) if costs is None else costs
    return model.per_uav_and_formation(np.asarray(mean_tp(model.transition, mission.commands, mission.starts)))
