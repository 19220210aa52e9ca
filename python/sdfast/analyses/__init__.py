"""Analyses of a mission: each takes a :class:`~sdfast.Mission` (and, where it enumerates
scenarios, an optional :class:`~sdfast.costs.CostModel`) and returns a report, a frozen
dataclass with ``as_dict()`` (JSON-ready)."""

from .assignment import AssignmentReport, Switch, assignment_report
from .avoidance import AvoidanceReport, AvoidedSwitch, avoidance_report
from .collisions import CollisionResult, Conflict, screen_collisions, screen_flights
from .energy import EnergyResult, EnergyStats, evaluate_energy
from .idle import IdleResult, delta_vs_idle, evaluate_idle, idle_needed
from .markov import MarkovHorizon, MarkovResult, MarkovUav, markov_report
from .simulate import SwitchReport, simulate_scenario
from .sweep import SWEEPABLE, SweepResult, sweep
from .summary import MissionResult, UavResult, evaluate, exact_mean_tp, mission_result, plan, scenario_rows

__all__ = [
    "AssignmentReport",
    "AvoidanceReport",
    "AvoidedSwitch",
    "avoidance_report",
    "Switch",
    "assignment_report",
    "CollisionResult",
    "Conflict",
    "EnergyResult",
    "EnergyStats",
    "IdleResult",
    "MarkovHorizon",
    "MarkovResult",
    "MarkovUav",
    "MissionResult",
    "SwitchReport",
    "UavResult",
    "delta_vs_idle",
    "evaluate",
    "evaluate_energy",
    "evaluate_idle",
    "exact_mean_tp",
    "idle_needed",
    "markov_report",
    "mission_result",
    "plan",
    "scenario_rows",
    "screen_collisions",
    "screen_flights",
    "sweep",
    "SWEEPABLE",
    "SweepResult",
    "simulate_scenario",
]
