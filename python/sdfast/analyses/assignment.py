"""Interchangeable UAVs: every switch assigned (who takes which slot), a standby set for the
formation, and the formation's scenario statistics beside the fixed assignment's
(docs/model.md, "Slot assignment")."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Unpack

import numpy as np

from .._html import HtmlReport
from .._validate import choice
from ..interchangeable import assignment_costs, standby_set, switch_assignments
from ..errors import MissionError
from ..mission import ASSIGNMENT_CHOICES, Mission
from ..stats import EngineOptions, ScenarioStats
from .summary import evaluate, stats_keys


@dataclass(frozen=True, eq=False, repr=False)
class Switch(HtmlReport):
    """The assignment of one switch from formation ``origin`` to ``target`` (numbered from 1):
    the UAV in slot k of ``origin`` takes slot ``perm[k]`` of ``target`` (0-based slots).

    Attributes
    ----------
    origin, target : int
    perm : ndarray, shape (N,)
    makespan : float
        Seconds until the last UAV arrives.

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("shapes"))
    >>> first = sdfast.assignment_report(mission).switches[0]
    >>> first.origin, first.target, first.perm.tolist(), round(first.makespan, 2)
    (1, 2, [1, 0], 66.67)
    """

    origin: int
    target: int
    perm: np.ndarray
    makespan: float

    def as_dict(self) -> dict[str, Any]:
        return {"from": self.origin, "to": self.target, "perm": self.perm.tolist(), "makespan": self.makespan}


@dataclass(frozen=True, eq=False, repr=False)
class AssignmentReport(HtmlReport):
    """The formation's statistics with interchangeable UAVs (``formation``) and with fixed slots
    (``fixed``, the thesis' points of the mission's ``standby`` choice), the ``objective``,
    the standby set (``standby``, N points) with the expected makespan of every start of its
    local search (``starts``), and the assignment of every switch (``switches``).

    Attributes
    ----------
    objective : str
    standby : ndarray, shape (N, D)
    starts : dict
    switches : list of Switch
    formation, fixed : ScenarioStats
        The formation's statistics with the assignment, and with fixed slots.

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("shapes"))
    >>> report = sdfast.assignment_report(mission)
    >>> report.objective, len(report.switches)
    ('bottleneck', 6)
    """

    objective: str
    standby: np.ndarray
    starts: dict[str, float]
    switches: list[Switch]
    formation: ScenarioStats
    fixed: ScenarioStats

    def as_dict(self) -> dict[str, Any]:
        """The ``--json`` key ``"assignment"``."""
        return {
            "objective": self.objective,
            "standby": self.standby.tolist(),
            "starts": self.starts,
            "switches": [s.as_dict() for s in self.switches],
            "formation": stats_keys(self.formation),
            "fixed": stats_keys(self.fixed),
        }


def assignment_report(
    mission: Mission, *, objective: str | None = None, **options: Unpack[EngineOptions]
) -> AssignmentReport:
    """Approach 1 against Approach 2 for the formation when the UAVs are interchangeable and
    every switch is assigned by ``objective`` (default the mission's ``assignment``; "fixed"
    is refused here), beside the fixed assignment; ``options`` as in :func:`sdfast.evaluate`
    (with the mission's ``idle_time``, return flights are assigned and cut at it).

    Parameters
    ----------
    mission : Mission
        With interchangeable UAVs.
    objective : {"bottleneck", "total"}, optional, keyword-only
        Default the mission's ``assignment``.
    **options
        As in :func:`sdfast.evaluate`.

    Returns
    -------
    AssignmentReport

    Raises
    ------
    MissionError (a ValueError)
        A mission whose UAVs keep their slots (and no objective given).

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("shapes"))
    >>> report = sdfast.assignment_report(mission)
    >>> bool(report.formation.delta_avg >= report.fixed.delta_avg)
    True
    """
    name = mission.assignment if objective is None else choice(objective, "objective", ASSIGNMENT_CHOICES[1:])
    if name == "fixed":
        raise MissionError("assignment: the mission keeps its fixed slots; set assignment (or pass objective=)")
    free = dataclasses.replace(mission, assignment=name)
    chosen = standby_set(free)
    costs = assignment_costs(free, standby=chosen.points, idle_time=mission.idle_time)
    # Two engine runs: a checkpoint directory keeps each in its own folder.
    where = options.get("checkpoint")
    rest: dict[str, Any] = {k: v for k, v in options.items() if k != "checkpoint"}

    def part(name: str) -> Path | None:
        return None if where is None else Path(where) / name

    result = evaluate(free, costs, checkpoint=part("assigned"), **rest)
    fixed = evaluate(dataclasses.replace(mission, assignment="fixed"), checkpoint=part("fixed"), **rest)
    assert result.formation is not None and fixed.formation is not None  # time costs have one
    plan = switch_assignments(free)
    m = mission.n_formations
    switches = [
        Switch(a + 1, b + 1, plan.perm[a, b], float(plan.makespan[a, b])) for a in range(m) for b in range(m) if a != b
    ]
    return AssignmentReport(name, chosen.points, chosen.starts, switches, result.formation, fixed.formation)
