# Types of the Rust extension (rust/src/python/); checked by mypy.stubtest in the tests.
from collections.abc import Callable
from typing import Any, TypeVar, TypeAlias, final

import numpy as np
import numpy.typing as npt

__version__: str
STATUS_MESSAGES: list[str]
STATUS_SUCCESS: list[bool]
PIECE_SCENARIOS: int
PLAN_WORDS: list[str]
MAX_PIECES: int
PLAN_MAP_SCREEN_REACH: float

class SdfastError(ValueError):
    """A value that sdfast cannot work with (a ``ValueError``); the message starts with the
    argument's name (``name:``, ``name[3]:``)."""

class InternalError(RuntimeError):
    """A bug in sdfast (a panic of its core, whatever the input), named by the function it
    happened in (a ``RuntimeError``); it never unwinds into Python."""

_F64: TypeAlias = npt.NDArray[np.float64]
_Hist: TypeAlias = tuple[float, float, int]  # lo, hi, bins
_Options: TypeAlias = tuple[float, int, bool]  # tol, max_iter, closed_form
_Problem: TypeAlias = tuple[int, list[int], list[int]]  # M, commands, starts (0-based)
_Model: TypeAlias = tuple[float, float, float, float, float, float]  # dt, delay, omega_max, v_min, v_max, accel_max

_R = TypeVar("_R")


def geometric_median_batch(
    points: _F64, weights: _F64 | None, options: _Options, workers: int | None, out: tuple[Any, Any, tuple[Any, ...]]
) -> None: ...
def status_fields(status: Any) -> tuple[Any, Any]: ...
def geometric_median_single(points: _F64, weights: _F64 | None, options: _Options) -> dict[str, Any]: ...
def standby_time_batch(
    points: _F64,
    weights: _F64 | None,
    speeds: tuple[float, float, float | None],
    options: _Options,
    workers: int | None,
    out: tuple[Any, tuple[Any, ...]],
) -> None: ...
def expected_time_batch(
    points: _F64, weights: _F64 | None, x: _F64, speeds: tuple[float, float, float | None], workers: int | None
) -> _F64: ...
def standby_formation(
    slots: _F64, q: _F64, speeds: tuple[float, float], x: _F64, descend: bool
) -> dict[str, Any]: ...
def standby_formation_conic(slots: _F64, q: _F64, speeds: tuple[float, float]) -> dict[str, Any]: ...
def relative_speed(directions: _F64, leader_speed: float, max_speed: float) -> _F64: ...
def move_time(displacements: _F64, leader_speed: float, max_speed: float, acceleration: float | None) -> _F64: ...
def density_cubature(kind: str, parts: list[list[float]], dim: int, level: int) -> dict[str, Any]: ...
def density_standby(
    kind: str,
    parts: list[list[float]],
    dim: int,
    objective: str,
    speeds: tuple[float, float] | None,
    tol: float,
    max_level: int,
) -> dict[str, Any]: ...
def density_savings(
    kind: str,
    parts: list[list[float]],
    dim: int,
    start: list[float],
    standby: list[float],
    horizon: int,
    speeds: tuple[float, float],
    samples: int,
    seed: int,
) -> dict[str, Any]: ...
def density_formation(
    uavs: list[tuple[str, list[list[float]], int]],
    starts: list[float],
    standbys: list[float],
    horizon: int,
    speeds: tuple[float, float],
    samples: int,
    seed: int,
) -> dict[str, Any]: ...
def density_family(
    base: list[float],
    dim: int,
    scale: tuple[float, float],
    rotation: tuple[float, float],
    starts: list[float],
    standbys: list[float],
    horizon: int,
    speeds: tuple[float, float],
    samples: int,
    seed: int,
) -> dict[str, Any]: ...
def density_aircraft_savings(
    uavs: list[tuple[str, list[list[float]], int]],
    family: tuple[list[float], int, tuple[float, float], tuple[float, float]] | None,
    starts: list[float],
    standbys: list[float],
    horizon: int,
    model: tuple[
        tuple[float, float, float | None, float | None],
        tuple[float, float, float | None],
        bool,
    ],
    samples: int,
    seed: int,
) -> dict[str, Any]: ...
def plan_switch_batch(
    displacements: _F64,
    start_heading: _F64,
    start_speed: _F64,
    leader_speed: float,
    max_speed: float,
    min_speed: float | None,
    acceleration: float | None,
    deceleration: float | None,
    omega_max: float,
    delay: float,
    climb_rate: float | None,
    matched: bool,
    tight: bool = ...,
) -> dict[str, Any]: ...
def aircraft_standby_batch(
    points: _F64,
    weights: _F64,
    start: _F64,
    leader_speed: float,
    max_speed: float,
    min_speed: float | None,
    acceleration: float | None,
    omega_max: float,
    delay: float,
    climb_rate: float | None,
    matched: bool,
) -> dict[str, Any]: ...
@final
class PlanTimes:
    def __new__(
        cls,
        leader_speed: float,
        max_speed: float,
        min_speed: float | None,
        acceleration: float | None,
        omega_max: float,
        delay: float,
        climb_rate: float | None,
        matched: bool,
        reach: float = ...,
    ) -> PlanTimes: ...
    def times(self, displacements: _F64) -> _F64: ...

def track_plan_batch(
    starts: _F64,
    targets: _F64,
    segments: _F64,
    uav: tuple[float, float, float, float, float, float],
    leader_speed: float,
    arrival: tuple[float, float, float, float, bool],
    time_limit: _F64,
    record: bool,
) -> dict[str, Any]: ...
def assign_cost_batch(costs: _F64, squared: _F64, objective: str) -> dict[str, Any]: ...
def plan_points_batch(segments: _F64, speeds: _F64, headings: _F64, leader_speed: float, times: _F64) -> _F64: ...
def deconflict_batch(
    start: _F64,
    target: _F64,
    safety_distance: float,
    leader: bool,
    order: list[int] | None,
    leader_speed: float,
    max_speed: float,
    min_speed: float | None,
    acceleration: float | None,
    omega_max: float | None,
    delay: float,
    climb_rate: float | None,
    matched: bool,
) -> dict[str, Any]: ...
def safe_path_points(
    start: _F64,
    route: _F64,
    delay: _F64,
    segments: _F64,
    leader_speed: float,
    slot_speed: float,
    acceleration: float | None,
    lines: bool,
    times: _F64,
) -> _F64: ...
def turn_time_batch(
    displacements: _F64, leader_speed: float, max_speed: float, omega_max: float, delay: float, matched: bool
) -> dict[str, Any]: ...
def turn_path_points(
    displacements: _F64, times: _F64, leader_speed: float, max_speed: float, omega_max: float, delay: float, matched: bool
) -> _F64: ...
def turn_standby_batch(
    points: _F64,
    weights: _F64,
    speeds: tuple[float, float],
    omega_max: float,
    delay: float,
    matched: bool,
    start: _F64,
) -> dict[str, Any]: ...
def power_required(speed: _F64, constants: tuple[float, float, float, float, float, float, float]) -> _F64: ...
def min_power_speed(constants: tuple[float, float, float, float, float, float, float]) -> float: ...
def optimal_return_speed(
    displacements: _F64,
    leader_speed: float,
    max_speed: float,
    idle_time: float,
    constants: tuple[float, float, float, float, float, float, float],
) -> _F64: ...
def scenario_stats(
    problem: _Problem,
    costs: tuple[_F64, _F64],
    hist: _Hist,
    sample: int | None = None,
    seed: int = 0,
    workers: int | None = None,
    progress: Callable[[int, int], object] | None = None,
) -> dict[str, Any]: ...
def markov_monte_carlo(
    transition: _F64,
    costs: tuple[_F64, _F64],
    chain: tuple[int, int],
    draws: tuple[int, int],
    hist: _Hist,
    workers: int | None = None,
) -> dict[str, Any]: ...
def scenario_rows(problem: _Problem, costs: tuple[_F64, _F64]) -> dict[str, Any]: ...
def scenario_mean_tp(problem: _Problem, trans: _F64) -> _F64: ...
def check_transition(transition: _F64) -> None: ...
def min_separation(times: _F64, positions: _F64) -> dict[str, _F64]: ...
def straight_separation(start: _F64, end: _F64, duration: _F64) -> dict[str, _F64]: ...
def integrate_batch(uav: _Model, starts: _F64, u: _F64, v_cmd: _F64, history: _F64) -> _F64: ...
def integrate_kept_batch(
    uav: _Model, starts: _F64, u: _F64, v_cmd: _F64, history: _F64, steps: npt.NDArray[np.uint64], into: _F64, out: _F64
) -> None: ...
def simulate_switch_batch(
    guidance: tuple[float, float, float, float, float],
    uav: _Model,
    starts: _F64,
    targets: _F64,
    record: bool,
) -> dict[str, Any]: ...
def assign_batch(
    start: _F64, target: _F64, speeds: tuple[float, float, float | None], objective: str, workers: int | None = None
) -> dict[str, Any]: ...
def assign_one(
    start: Any,
    target: Any,
    leader_speed: float,
    max_speed: float,
    acceleration: float | None,
    objective: str,
    result: type[_R],
) -> _R | None: ...
def plan_pieces(problem: _Problem, sample: tuple[int, int] | None, per_piece: int) -> list[tuple[int, int]]: ...
def run_piece(
    problem: _Problem,
    costs: tuple[_F64, _F64],
    hist: _Hist,
    sample: tuple[int, int] | None,
    piece: tuple[int, int],
    workers: int | None = None,
    progress: Any = None,
) -> bytes: ...
def merge_pieces(hist: _Hist, parts: list[bytes]) -> dict[str, Any]: ...
