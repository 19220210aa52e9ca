"""sdfast: standby positions and two-stage formation reconfiguration for UAV formations.

Between formation commands each UAV waits at a standby (SD) position close to every slot it
may be sent to next: the weighted geometric median of its slots. sdfast computes those
positions, compares staying put (Approach 1) with the two-stage strategy (Approach 2) over
every command scenario, per UAV and for the formation. The numerics run in a Rust core
(``sdfast._core``); this package validates input and shapes the results.
"""

from ._core import __version__
from ._result import MedianResult, OptimizeResult
from .collision import Separation, min_separation, straight_separation
from .energy import Aircraft, optimal_return_speed, power_required
from .kinematics import integrate, simulate_switch
from .markov import check_transition, formation_distributions, stationary_distribution
from .median import geometric_median
from .mission import (
    MarkovSpec,
    Mission,
    MissionError,
    MissionResult,
    SwitchReport,
    UavResult,
    load_mission,
    simulate_scenario,
)
from .realism import CollisionResult, Conflict, EnergyStats, IdleResult, MarkovResult, MarkovUav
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
    "Aircraft",
    "CollisionResult",
    "Conflict",
    "EnergyStats",
    "IdleResult",
    "MarkovResult",
    "MarkovSpec",
    "MarkovUav",
    "MedianResult",
    "Separation",
    "check_transition",
    "formation_distributions",
    "min_separation",
    "optimal_return_speed",
    "power_required",
    "stationary_distribution",
    "straight_separation",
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
