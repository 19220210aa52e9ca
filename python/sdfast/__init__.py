"""sdfast: standby positions and two-stage formation reconfiguration for UAV formations.

Between formation commands each UAV waits at a standby (SD) position close to every slot it
may be sent to next: the weighted geometric median of its slots. sdfast computes those
positions, compares staying put (Approach 1) with the two-stage strategy (Approach 2) over
every command scenario, per UAV and for the formation. The numerics run in a Rust core
(``sdfast._core``); this package validates input and shapes the results.
"""

from ._core import __version__
from ._result import MedianResult, OptimizeResult
from .kinematics import integrate, simulate_switch
from .median import geometric_median
from .mission import Mission, MissionError, MissionResult, SwitchReport, UavResult, load_mission, simulate_scenario
from .motion import move_time, relative_speed
from .standby import StandbyResult, formation_standby, formation_time, standby_point
from .scenario import (
    ScenarioStats,
    count_scenarios,
    evaluate_scenarios,
    mean_tp,
    scenario_table,
    sufficient_speed,
)

__all__ = [
    "MedianResult",
    "Mission",
    "MissionError",
    "MissionResult",
    "OptimizeResult",
    "ScenarioStats",
    "SwitchReport",
    "StandbyResult",
    "UavResult",
    "__version__",
    "count_scenarios",
    "evaluate_scenarios",
    "formation_standby",
    "formation_time",
    "geometric_median",
    "integrate",
    "load_mission",
    "mean_tp",
    "move_time",
    "relative_speed",
    "scenario_table",
    "simulate_scenario",
    "simulate_switch",
    "standby_point",
    "sufficient_speed",
]
