"""Energy of both approaches over the scenarios, per UAV (thesis eq. 3.21; docs/model.md,
"Energy")."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, Unpack

import numpy as np

from .._html import HtmlReport
from ..costs import energy_costs
from ..mission import Mission
from ..scenario import EngineOptions, ScenarioStats
from .summary import evaluate


@dataclass(frozen=True)
class EnergyStats(HtmlReport):
    """One UAV's mission energy (J) over the scenarios: the mean, min and max for each
    approach, ``delta_*`` of ``Delta_power = (E_p - E_0)/E_p`` (thesis 3.25) and the share of
    scenarios where Approach 2 uses less."""

    name: str
    approach1_mean: float
    approach1_min: float
    approach1_max: float
    approach2_mean: float
    approach2_min: float
    approach2_max: float
    delta_avg: float | None
    delta_min: float | None
    delta_max: float | None
    less_share: float
    exact: bool = True
    delta_avg_se: float | None = None

    def as_dict(self) -> dict[str, Any]:
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        if self.exact:
            out.pop("delta_avg_se")
        return out


@dataclass(frozen=True, eq=False)
class EnergyResult(HtmlReport):
    """The energy of every UAV (``uavs``) at the mission's idle time and return speed."""

    idle_time: float
    return_speed: float | str
    uavs: list[EnergyStats]

    def as_dict(self) -> dict[str, Any]:
        return {"idle_time": self.idle_time, "return_speed": self.return_speed, "uavs": [u.as_dict() for u in self.uavs]}


#: EnergyStats fields read off one UAV's statistics of the energy cost sets.
_FROM_STATS = {
    "approach1_mean": "tp_mean",
    "approach1_min": "tp_min",
    "approach1_max": "tp_max",
    "approach2_mean": "t0",
    "delta_avg": "delta_avg",
    "delta_min": "delta_min",
    "delta_max": "delta_max",
    "less_share": "faster_share",
    "exact": "exact",
    "delta_avg_se": "delta_avg_se",
}


def _energy_stats(name: str, s: ScenarioStats) -> EnergyStats:
    low, high = (float(s.t0 if v is None else v) for v in (s.t0_min, s.t0_max))
    fields_: dict[str, Any] = {k: getattr(s, v) for k, v in _FROM_STATS.items()}
    return EnergyStats(name=name, approach2_min=low, approach2_max=high, **fields_)


def evaluate_energy(
    mission: Mission, *, standby: np.ndarray | None = None, **options: Unpack[EngineOptions]
) -> EnergyResult:
    """Energy of both approaches over every scenario (or a sample), per UAV; ``standby``: the
    SD points (default the mission's choice); ``options`` as in :func:`sdfast.evaluate`."""
    res = evaluate(mission, energy_costs(mission, standby=standby), **options)
    assert mission.idle_time is not None  # energy_costs checks it
    speed = mission.max_speed if mission.return_speed is None else mission.return_speed
    return EnergyResult(mission.idle_time, speed, [_energy_stats(u.name, u.stats) for u in res.uavs])
