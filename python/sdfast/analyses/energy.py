"""Energy of both approaches over the scenarios, per UAV (thesis eq. 3.21; docs/model.md,
"Energy")."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, Unpack

import numpy as np

from .._html import HtmlReport
from ..costs import energy_costs
from ..mission import Mission
from ..stats import EngineOptions, ScenarioStats
from .summary import evaluate


@dataclass(frozen=True, repr=False)
class EnergyStats(HtmlReport):
    """One UAV's mission energy (J) over the scenarios: the mean, min and max for each
    approach, ``delta_*`` of ``Delta_power = (E_p - E_0)/E_p`` (thesis 3.25) and the share of
    scenarios where Approach 2 uses less.

    Attributes
    ----------
    name : str
    approach1_mean, approach1_min, approach1_max, approach2_mean, approach2_min, approach2_max : float
        Joules.
    delta_avg, delta_min, delta_max : float or None
    less_share : float
    exact : bool

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("realism"))
    >>> uav = sdfast.evaluate_energy(mission).uavs[0]
    >>> bool(uav.approach2_mean < uav.approach1_mean), round(uav.less_share, 4)
    (True, 0.75)
    """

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


@dataclass(frozen=True, eq=False, repr=False)
class EnergyResult(HtmlReport):
    """The energy of every UAV (``uavs``) at the mission's idle time and return speed.

    Attributes
    ----------
    uavs : list of EnergyStats
    idle_time : float
    return_speed : float or str

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("realism"))
    >>> [u.name for u in sdfast.evaluate_energy(mission).uavs]
    ['UAV 2', 'UAV 3']
    """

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
    SD points (default the mission's choice); ``options`` as in :func:`sdfast.evaluate`.

    Parameters
    ----------
    mission : Mission
        With an ``aircraft`` and an ``idle_time``.
    standby : ndarray, shape (N, D), optional, keyword-only
    **options
        As in :func:`sdfast.evaluate`.

    Returns
    -------
    EnergyResult

    Raises
    ------
    MissionError (a ValueError)
        A mission without an aircraft or an idle time.

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("realism"))
    >>> uav = sdfast.evaluate_energy(mission).uavs[0]
    >>> uav.name, round(uav.delta_avg, 4)
    ('UAV 2', 0.0616)
    """
    res = evaluate(mission, energy_costs(mission, standby=standby), **options)
    assert mission.idle_time is not None  # energy_costs checks it
    speed = mission.max_speed if mission.return_speed is None else mission.return_speed
    return EnergyResult(mission.idle_time, speed, [_energy_stats(u.name, u.stats) for u in res.uavs])
