# Types of the Rust extension (rust/src/python/); checked by mypy.stubtest in the tests.
from collections.abc import Callable
from typing import Any, TypeAlias

import numpy as np
import numpy.typing as npt

__version__: str
STATUS_MESSAGES: list[str]
STATUS_SUCCESS: list[bool]

class SdfastError(ValueError): ...


_F64: TypeAlias = npt.NDArray[np.float64]
_Hist: TypeAlias = tuple[float, float, int]
_Progress: TypeAlias = Callable[[int, int], object] | None

def geometric_median_batch(
    points: _F64, weights: _F64 | None, tol: float, max_iter: int, closed_form: bool, workers: int | None
) -> dict[str, Any]: ...
def geometric_median_single(
    points: _F64, weights: _F64 | None, tol: float, max_iter: int, closed_form: bool
) -> dict[str, Any]: ...
def relative_speed(directions: _F64, leader_speed: float, max_speed: float) -> _F64: ...
def move_time(displacements: _F64, leader_speed: float, max_speed: float, acceleration: float | None) -> _F64: ...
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
    m: int,
    commands: list[int],
    starts: list[int],
    trans: _F64,
    standby: _F64,
    hist: _Hist,
    workers: int | None = None,
    progress: _Progress = None,
) -> dict[str, Any]: ...
def scenario_monte_carlo(
    m: int,
    commands: list[int],
    starts: list[int],
    trans: _F64,
    standby: _F64,
    samples: int,
    seed: int,
    hist: _Hist,
    workers: int | None = None,
    progress: _Progress = None,
) -> dict[str, Any]: ...
def markov_monte_carlo(
    transition: _F64,
    trans: _F64,
    standby: _F64,
    start: int,
    steps: int,
    samples: int,
    seed: int,
    hist: _Hist,
    workers: int | None = None,
) -> dict[str, Any]: ...
def scenario_rows(m: int, commands: list[int], starts: list[int], trans: _F64, standby: _F64) -> dict[str, Any]: ...
def scenario_mean_tp(m: int, commands: list[int], starts: list[int], trans: _F64) -> _F64: ...
def check_transition(transition: _F64) -> None: ...
def min_separation(times: _F64, positions: _F64) -> dict[str, _F64]: ...
def straight_separation(start: _F64, end: _F64, duration: _F64) -> dict[str, _F64]: ...
def standby_time_batch(
    points: _F64,
    weights: _F64 | None,
    leader_speed: float,
    max_speed: float,
    acceleration: float | None,
    tol: float,
    max_iter: int,
    workers: int | None,
) -> dict[str, Any]: ...
def standby_formation(slots: _F64, q: _F64, leader_speed: float, max_speed: float, x0: _F64) -> dict[str, Any]: ...
def formation_time(slots: _F64, q: _F64, leader_speed: float, max_speed: float, x: _F64) -> float: ...
def integrate_batch(
    starts: _F64,
    u: _F64,
    v_cmd: _F64,
    history: _F64,
    dt: float,
    delay: float,
    omega_max: float,
    v_min: float,
    v_max: float,
    accel_max: float,
) -> _F64: ...
def simulate_switch_batch(
    starts: _F64,
    targets: _F64,
    dt: float,
    delay: float,
    omega_max: float,
    v_min: float,
    v_max: float,
    accel_max: float,
    leader_speed: float,
    heading_gain: float,
    speed_gain: float,
    arrival_radius: float,
    time_limit: float,
    record: bool,
) -> dict[str, Any]: ...
