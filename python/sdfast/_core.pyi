# Types of the Rust extension (rust/src/python.rs); checked by mypy.stubtest in the tests.
from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str
STATUS_MESSAGES: list[str]
STATUS_SUCCESS: list[bool]

def geometric_median_batch(
    points: npt.NDArray[np.float64],
    weights: npt.NDArray[np.float64] | None,
    tol: float,
    max_iter: int,
    closed_form: bool,
    workers: int | None,
) -> tuple[
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.int64],
    npt.NDArray[np.int64],
    npt.NDArray[np.bool_],
    npt.NDArray[np.uint8],
]: ...
def geometric_median_single(
    points: npt.NDArray[np.float64],
    weights: npt.NDArray[np.float64] | None,
    tol: float,
    max_iter: int,
    closed_form: bool,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], float, float, int, int, bool, int]: ...
def relative_speed(directions: npt.NDArray[np.float64], leader_speed: float, max_speed: float) -> npt.NDArray[np.float64]: ...
def power_required(
    speed: npt.NDArray[np.float64], constants: tuple[float, float, float, float, float, float, float]
) -> npt.NDArray[np.float64]: ...
def min_power_speed(constants: tuple[float, float, float, float, float, float, float]) -> float: ...
def optimal_return_speed(
    displacements: npt.NDArray[np.float64],
    leader_speed: float,
    max_speed: float,
    idle_time: float,
    constants: tuple[float, float, float, float, float, float, float],
) -> npt.NDArray[np.float64]: ...
def move_time(
    displacements: npt.NDArray[np.float64], leader_speed: float, max_speed: float, acceleration: float | None
) -> npt.NDArray[np.float64]: ...
def scenario_stats(
    m: int,
    commands: list[int],
    starts: list[int],
    trans: npt.NDArray[np.float64],
    standby: npt.NDArray[np.float64],
    hist_lo: float,
    hist_hi: float,
    bins: int,
    progress: Callable[[int, int], object] | None = None,
) -> list[dict[str, Any]]: ...
def scenario_monte_carlo(
    m: int,
    commands: list[int],
    starts: list[int],
    trans: npt.NDArray[np.float64],
    standby: npt.NDArray[np.float64],
    samples: int,
    seed: int,
    hist_lo: float,
    hist_hi: float,
    bins: int,
) -> list[dict[str, Any]]: ...
def markov_monte_carlo(
    transition: npt.NDArray[np.float64],
    trans: npt.NDArray[np.float64],
    standby: npt.NDArray[np.float64],
    start: int,
    steps: int,
    samples: int,
    seed: int,
    hist_lo: float,
    hist_hi: float,
    bins: int,
) -> list[dict[str, Any]]: ...
def min_separation(
    times: npt.NDArray[np.float64], positions: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def straight_separation(
    start: npt.NDArray[np.float64], end: npt.NDArray[np.float64], duration: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def scenario_rows(
    m: int, commands: list[int], starts: list[int], trans: npt.NDArray[np.float64], standby: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.uint8], npt.NDArray[np.uint8], npt.NDArray[np.float64]]: ...
def scenario_mean_tp(
    m: int, commands: list[int], starts: list[int], trans: npt.NDArray[np.float64], standby: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]: ...
def standby_time_batch(
    points: npt.NDArray[np.float64],
    weights: npt.NDArray[np.float64] | None,
    leader_speed: float,
    max_speed: float,
    acceleration: float | None,
    tol: float,
    max_iter: int,
    workers: int | None,
) -> tuple[
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.int64],
    npt.NDArray[np.int64],
    npt.NDArray[np.uint8],
]: ...
def standby_formation(
    slots: npt.NDArray[np.float64],
    q: npt.NDArray[np.float64],
    leader_speed: float,
    max_speed: float,
    x0: npt.NDArray[np.float64],
) -> tuple[npt.NDArray[np.float64], float]: ...
def formation_time(
    slots: npt.NDArray[np.float64],
    q: npt.NDArray[np.float64],
    leader_speed: float,
    max_speed: float,
    x: npt.NDArray[np.float64],
) -> float: ...
def integrate_batch(
    starts: npt.NDArray[np.float64],
    u: npt.NDArray[np.float64],
    v_cmd: npt.NDArray[np.float64],
    history: npt.NDArray[np.float64],
    dt: float,
    delay: float,
    omega_max: float,
    v_min: float,
    v_max: float,
    accel_max: float,
) -> npt.NDArray[np.float64]: ...
def simulate_switch_batch(
    starts: npt.NDArray[np.float64],
    targets: npt.NDArray[np.float64],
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
) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.float64], list[npt.NDArray[np.float64]]]: ...
