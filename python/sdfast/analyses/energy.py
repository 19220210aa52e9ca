"""Energy of both approaches over the scenarios, per UAV (thesis eq. 3.21; docs/model.md,
"Energy")."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from ..costs import energy_costs
from ..mission import Mission
from ..scenario import DEFAULT_MAX_SCENARIOS
from .summary import evaluate


@dataclass(frozen=True)
class EnergyStats:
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
class EnergyResult:
    """The energy of every UAV (``uavs``) at the mission's idle time and return speed."""

    idle_time: float
    return_speed: float | str
    uavs: list[EnergyStats]

    def as_dict(self) -> dict[str, Any]:
        return {"idle_time": self.idle_time, "return_speed": self.return_speed, "uavs": [u.as_dict() for u in self.uavs]}


def evaluate_energy(
    mission: Mission,
    *,
    standby: np.ndarray | None = None,
    max_scenarios: int = DEFAULT_MAX_SCENARIOS,
    sample: int | None = None,
    seed: int = 0,
    workers: int | None = None,
    progress: Callable[[int, int], object] | None = None,
) -> EnergyResult:
    """Energy of both approaches over every scenario (or a sample), per UAV; ``standby``: the
    SD points (default the mission's choice); the other options as in :func:`sdfast.evaluate`."""
    model = energy_costs(mission, standby=standby)
    res = evaluate(
        mission, model, max_scenarios=max_scenarios, sample=sample, seed=seed, workers=workers, progress=progress
    )
    out = []
    for u in res.uavs:
        s = u.stats
        out.append(
            EnergyStats(
                name=u.name,
                approach1_mean=s.tp_mean,
                approach1_min=s.tp_min,
                approach1_max=s.tp_max,
                approach2_mean=s.t0,
                approach2_min=float(s.t0_min if s.t0_min is not None else s.t0),
                approach2_max=float(s.t0_max if s.t0_max is not None else s.t0),
                delta_avg=s.delta_avg,
                delta_min=s.delta_min,
                delta_max=s.delta_max,
                less_share=s.faster_share,
                exact=s.exact,
                delta_avg_se=s.delta_avg_se,
            )
        )
    assert mission.idle_time is not None  # energy_costs checks it
    speed = mission.max_speed if mission.return_speed is None else mission.return_speed
    return EnergyResult(mission.idle_time, speed, out)
