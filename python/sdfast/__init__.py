"""sdfast: standby positions and two-stage formation reconfiguration for UAV formations.

Between formation commands each UAV waits at a standby (SD) position close to every slot it
may be sent to next: the weighted geometric median of its slots. sdfast computes those
positions, compares staying put (Approach 1) with the two-stage strategy (Approach 2) over
every command scenario, per UAV and for the formation. The numerics run in a Rust core
(``sdfast._core``); this package validates input and shapes the results.

Layers: :mod:`sdfast.mission` (a mission as data) -> :mod:`sdfast.costs` (the cost model) ->
the scenario engine (:func:`evaluate_scenarios`) -> :mod:`sdfast.analyses` (reports).
"""

from . import density, examples
from ._core import __version__
from ._result import MedianResult, OptimizeResult
from .analyses import (
    AssignmentReport,
    AvoidanceReport,
    AvoidedSwitch,
    avoidance_report,
    Switch,
    assignment_report,
    CollisionResult,
    Conflict,
    EnergyResult,
    EnergyStats,
    IdleResult,
    MarkovHorizon,
    MarkovResult,
    MarkovUav,
    MissionResult,
    SwitchReport,
    UavResult,
    delta_vs_idle,
    evaluate,
    evaluate_energy,
    evaluate_idle,
    exact_mean_tp,
    markov_report,
    mission_result,
    plan,
    scenario_rows,
    screen_collisions,
    screen_flights,
    simulate_scenario,
    SweepResult,
    sweep,
)
from .assign import AssignResult, assign
from .collision import Separation, min_separation, straight_separation
from .continuous import ContinuousMission, ContinuousResult, evaluate_continuous
from .costs import CostModel, energy_costs, flown_costs, hold_costs, standby_points, time_costs
from .interchangeable import assignment_costs, standby_set
from .density import (
    DensitySavingsResult,
    DensityStandbyResult,
    FamilyStandbyResult,
    FormationDensityResult,
    evaluate_density,
    evaluate_family,
    evaluate_formation_density,
    family,
    standby_for,
    standby_for_family,
)
from .energy import Aircraft, optimal_return_speed, power_required
from .errors import InternalError, MissionError, SdfastError
from .avoid import Deconfliction, deconflict
from .flight import FlownEnd, PlanResult, fly_segments, plan_switch
from .plot import plot_plan
from .track import Track
from .kinematics import SwitchResult, integrate, simulate_switch
from .markov import check_transition, formation_distributions, formation_visits, stationary_distribution
from .median import geometric_median
from .mission import MarkovSpec, Mission, load_mission
from .motion import move_time, relative_speed
from .turn import TurnResult, TurnStandbyResult, turn_path, turn_standby, turn_time
from .scenario import evaluate_scenarios, mean_tp, scenario_table, sufficient_speed
from .stats import ScenarioStats, count_scenarios
from .tasks import PartialStats, ScenarioPlan, ScenarioTask, plan_scenarios, run_task
from .standby import (
    FormationStandbyResult,
    StandbyResult,
    formation_standby,
    formation_time,
    standby_point,
)

__all__ = [
    "Aircraft",
    "AssignResult",
    "AssignmentReport",
    "CollisionResult",
    "Conflict",
    "CostModel",
    "DensitySavingsResult",
    "DensityStandbyResult",
    "EnergyResult",
    "EnergyStats",
    "FormationStandbyResult",
    "IdleResult",
    "InternalError",
    "MarkovHorizon",
    "MarkovResult",
    "MarkovSpec",
    "MarkovUav",
    "MedianResult",
    "Mission",
    "MissionError",
    "MissionResult",
    "OptimizeResult",
    "PartialStats",
    "ScenarioPlan",
    "ScenarioStats",
    "ScenarioTask",
    "SdfastError",
    "Separation",
    "StandbyResult",
    "SwitchReport",
    "Switch",
    "SwitchResult",
    "UavResult",
    "__version__",
    "assign",
    "assignment_report",
    "check_transition",
    "count_scenarios",
    "delta_vs_idle",
    "assignment_costs",
    "energy_costs",
    "evaluate",
    "evaluate_density",
    "evaluate_energy",
    "evaluate_family",
    "evaluate_formation_density",
    "evaluate_idle",
    "evaluate_scenarios",
    "density",
    "examples",
    "family",
    "FamilyStandbyResult",
    "FormationDensityResult",
    "exact_mean_tp",
    "formation_distributions",
    "formation_visits",
    "formation_standby",
    "formation_time",
    "geometric_median",
    "integrate",
    "load_mission",
    "ContinuousMission",
    "ContinuousResult",
    "evaluate_continuous",
    "markov_report",
    "mean_tp",
    "min_separation",
    "mission_result",
    "move_time",
    "standby_for",
    "standby_for_family",
    "turn_time",
    "plan_switch",
    "PlanResult",
    "FlownEnd",
    "Track",
    "plot_plan",
    "fly_segments",
    "TurnResult",
    "turn_standby",
    "turn_path",
    "TurnStandbyResult",
    "optimal_return_speed",
    "plan",
    "plan_scenarios",
    "power_required",
    "relative_speed",
    "run_task",
    "scenario_rows",
    "scenario_table",
    "screen_collisions",
    "screen_flights",
    "simulate_scenario",
    "simulate_switch",
    "standby_point",
    "standby_points",
    "standby_set",
    "stationary_distribution",
    "straight_separation",
    "sufficient_speed",
    "sweep",
    "SweepResult",
    "time_costs",
    "flown_costs",
    "hold_costs",
    "deconflict",
    "Deconfliction",
    "avoidance_report",
    "AvoidanceReport",
    "AvoidedSwitch",
]
