"""Mission realism (SPEC 7, 8): energy, finite idle time, Markov commands, collision screening.

Each function takes a :class:`~sdfast.Mission` and reads its optional inputs (``idle_time``,
``return_speed``, ``aircraft``, ``markov``, ``safety_distance``); the ``Mission`` methods of
the same names call these.

- Return flights: before each command the UAV flies from its slot toward its SD point at
  Earth speed ``V_r`` (a straight leader-frame line), for at most the idle time; the next
  switch starts where it is (SPEC 8). Approach 2's cost of command b then depends on the
  formation a before it: ``C0[a, b] = T(P_b - X_a)``, with ``X_a`` the point reached.
- Energy (SPEC 7): switches at ``V_max``, holding at ``V_l``, return flights at ``V_r``:
  ``E1[a, b] = P(V_l) T_i + P(V_max) tau(P_b - P_a)`` and
  ``E2[a, b] = P(V_r) t_r + P(V_l) (T_i - t_r) + P(V_max) tau(P_b - X_a)``, ``t_r`` the
  return flight's time (cut at ``T_i``). Both are transition costs for the scenario engine.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from . import _core
from .collision import min_separation, straight_separation
from .energy import optimal_return_speed
from .markov import formation_distributions, stationary_distribution
from .median import geometric_median
from .motion import move_time
from .scenario import DEFAULT_MAX_SCENARIOS, ScenarioStats, _stats, evaluate_scenarios, with_formation
from .standby import standby_point

if TYPE_CHECKING:
    from .mission import Mission, SwitchReport


def _error(text: str) -> ValueError:
    from .mission import MissionError

    return MissionError(text)


# ---------------------------------------------------------------- return flights and idle time


@dataclass(frozen=True)
class ReturnFlights:
    """Each UAV's flight from each slot back toward its SD point in the idle time:
    ``speed``, ``time`` (the whole flight) and ``flown`` (at most the idle time), (N, M);
    ``reach`` (N, M, D), where the UAV is when the next command comes."""

    speed: np.ndarray
    time: np.ndarray
    flown: np.ndarray
    reach: np.ndarray


def return_flights(mission: Mission, standby: np.ndarray, idle_time: float | None) -> ReturnFlights:
    """Return flights from every slot to the SD points ``standby`` (N, D); ``idle_time``
    None means long enough for every flight."""
    slots, vl, vm = mission.slots, mission.leader_speed, mission.max_speed
    d = standby[:, None, :] - slots
    idle = math.inf if idle_time is None else idle_time
    if mission.return_speed == "optimal":
        assert mission.aircraft is not None
        speed = optimal_return_speed(d, leader_speed=vl, max_speed=vm, idle_time=idle, aircraft=mission.aircraft)
    else:
        speed = np.full(d.shape[:2], vm if mission.return_speed is None else float(mission.return_speed))
    time = np.empty(d.shape[:2])
    for v in np.unique(speed):
        sel = speed == v
        time[sel] = move_time(d[sel], leader_speed=vl, max_speed=float(v))
    flown = np.minimum(time, idle)
    with np.errstate(invalid="ignore", divide="ignore"):
        share = np.where(time > 0, flown / np.where(time > 0, time, 1.0), 1.0)
    return ReturnFlights(speed, time, flown, slots + share[..., None] * d)


def occurring_pairs(mission: Mission) -> list[tuple[int, int]]:
    """The (before, command) formation pairs, 0-based, that some scenario contains."""
    m = mission.n_formations
    starts = range(m) if mission.starts is None else [s - 1 for s in mission.starts]
    counts = np.bincount(np.asarray(mission.commands) - 1, minlength=m)
    h = [b for b in range(m) if counts[b]]
    pairs = {(s, b) for s in starts for b in h}
    if len(mission.commands) >= 2:
        pairs |= {(a, b) for a in h for b in h if a != b or counts[a] >= 2}
    return sorted(pairs)


def _before(mission: Mission) -> list[int]:
    """Formations a UAV can be in when a command comes (0-based)."""
    return sorted({a for a, _ in occurring_pairs(mission)})


def idle_costs(mission: Mission, standby: np.ndarray, idle_time: float | None) -> np.ndarray:
    """(N + 1, M, M): Approach 2's seconds for command b after formation a at the idle time,
    per UAV and for the formation (the max over UAVs)."""
    reach = return_flights(mission, standby, idle_time).reach
    c0 = mission._times(mission.slots[:, None, :, :] - reach[:, :, None, :])
    return with_formation(c0)


def idle_needed(mission: Mission, standby: np.ndarray) -> np.ndarray:
    """(N + 1,): the idle time from which Approach 2 is the long-idle one: each UAV's longest
    return flight (from a formation some command can follow), and their max. With an
    "optimal" return speed, at ``max_speed``: above that idle time the optimal flights arrive."""
    if mission.return_speed == "optimal":
        d = standby[:, None, :] - mission.slots
        time = move_time(d, leader_speed=mission.leader_speed, max_speed=mission.max_speed)
    else:
        time = return_flights(mission, standby, None).time
    need = time[:, _before(mission)].max(axis=1)
    return np.concatenate([need, [need.max()]])


@dataclass(frozen=True)
class IdleResult:
    """Delta_avgT at a finite idle time, per UAV (and the formation, last), with the idle time
    from which it equals the long-idle result."""

    idle_time: float
    names: tuple[str, ...]
    stats: list[ScenarioStats]
    idle_needed: np.ndarray

    def as_json(self) -> list[dict[str, Any]]:
        out = []
        for i, name in enumerate(self.names + ("formation",)):
            s = self.stats[i]
            entry = {
                "name": name,
                "delta_avg": s.delta_avg,
                "idle_needed": float(self.idle_needed[i]),
                "t0_mean": s.t0,
                "tp_mean": s.tp_mean,
            }
            if not s.exact:
                entry["delta_avg_se"] = s.delta_avg_se
            if i == len(self.names):
                entry["formation"] = True
            out.append(entry)
        return out


def _run(mission: Mission, c: np.ndarray, c0: np.ndarray, opts: dict[str, Any]) -> list[ScenarioStats]:
    stats = evaluate_scenarios(c, c0, mission.commands, mission.starts, **opts)
    assert isinstance(stats, list)
    return stats


def evaluate_idle(
    mission: Mission,
    idle_time: float | None = None,
    *,
    standby: np.ndarray | None = None,
    max_scenarios: int = DEFAULT_MAX_SCENARIOS,
    sample: int | None = None,
    seed: int = 0,
    progress: Callable[[int, int], object] | None = None,
) -> IdleResult:
    """Approach 1 against Approach 2 when the idle time is ``idle_time`` (default the
    mission's): Approach 2's costs become a transition matrix (SPEC 8)."""
    t = mission.idle_time if idle_time is None else float(idle_time)
    if t is None:
        raise _error("idle_time: not set (give it in the mission or as an argument)")
    if not (math.isfinite(t) and t >= 0):
        raise _error(f"idle_time: must be a finite number >= 0, got {idle_time!r}")
    sd = mission.standby_points() if standby is None else standby
    c = with_formation(mission.transition_costs())
    opts = {"max_scenarios": max_scenarios, "sample": sample, "seed": seed, "progress": progress}
    stats = _run(mission, c, idle_costs(mission, sd, t), opts)
    return IdleResult(t, mission.names, stats, idle_needed(mission, sd))


def delta_vs_idle(
    mission: Mission, idle_times: Sequence[float] | np.ndarray, *, sample: int | None = None, seed: int = 0
) -> np.ndarray:
    """(len(idle_times), N + 1): Delta_avgT at each idle time, per UAV and the formation."""
    sd = mission.standby_points()
    c = with_formation(mission.transition_costs())
    rows = []
    for t in idle_times:
        stats = _run(mission, c, idle_costs(mission, sd, float(t)), {"sample": sample, "seed": seed})
        rows.append([np.nan if s.delta_avg is None else s.delta_avg for s in stats])
    return np.array(rows)


# ---------------------------------------------------------------- energy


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

    def as_json(self) -> dict[str, Any]:
        out = {k: getattr(self, k) for k in self.__dataclass_fields__}
        if self.exact:
            out.pop("delta_avg_se")
        return out


def _energy_inputs(mission: Mission) -> tuple[Any, float]:
    if mission.aircraft is None:
        raise _error("aircraft: the energy needs the [aircraft] table (eq. 3.21's constants)")
    if mission.idle_time is None:
        raise _error("idle_time: the energy needs the idle time between commands")
    if mission.acceleration is not None:
        raise _error("acceleration: the power model (eq. 3.21) holds for unaccelerated flight; remove it for the energy")
    if mission.leader_speed <= 0:
        raise _error("leader_speed: the power model needs a positive speed")
    return mission.aircraft, mission.idle_time


def energy_costs(mission: Mission, standby: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(N, M, M) each: Approach 1's and Approach 2's energy (J) of command b after formation a
    (idle period before it, then the switch)."""
    aircraft, t_i = _energy_inputs(mission)
    sd = mission.standby_points() if standby is None else standby
    flights = return_flights(mission, sd, t_i)
    p_hold, p_max = (float(p) for p in aircraft.power(np.array([mission.leader_speed, mission.max_speed])))
    p_ret = aircraft.power(flights.speed)
    c = mission.transition_costs()
    e1 = p_hold * t_i + p_max * c
    idle = p_ret * flights.flown + p_hold * (t_i - flights.flown)  # (N, M), per formation before
    switch = mission._times(mission.slots[:, None, :, :] - flights.reach[:, :, None, :])
    e2 = idle[:, :, None] + p_max * switch
    return e1, e2


def evaluate_energy(
    mission: Mission,
    *,
    standby: np.ndarray | None = None,
    max_scenarios: int = DEFAULT_MAX_SCENARIOS,
    sample: int | None = None,
    seed: int = 0,
    progress: Callable[[int, int], object] | None = None,
) -> list[EnergyStats]:
    """Energy of both approaches over every scenario (or a sample), per UAV."""
    e1, e2 = energy_costs(mission, standby)
    opts = {"max_scenarios": max_scenarios, "sample": sample, "seed": seed, "progress": progress}
    out = []
    for name, s in zip(mission.names, _run(mission, e1, e2, opts)):
        out.append(
            EnergyStats(
                name=name,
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
    return out


# ---------------------------------------------------------------- Markov commands


@dataclass(frozen=True)
class MarkovUav:
    """One UAV under Markov commands: expected seconds per command (stationary regime) when
    staying put, with one SD point (weights: the stationary distribution) and with an SD point
    per current formation (weights: its row); the points; with a horizon, its expectations
    and a Monte Carlo estimate of Delta_time (per-formation SD points)."""

    name: str
    stay: float
    single: float
    per_formation: float
    standby: np.ndarray
    standby_by_formation: np.ndarray
    horizon: dict[str, Any] | None = None

    def as_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "name": self.name,
            "stay": self.stay,
            "single": self.single,
            "per_formation": self.per_formation,
            "standby": self.standby.tolist(),
            "standby_by_formation": self.standby_by_formation.tolist(),
        }
        if self.horizon is not None:
            out["horizon"] = self.horizon
        return out


@dataclass(frozen=True)
class MarkovResult:
    """Markov commands: the stationary distribution, the objective the SD points minimize
    ("distance" or "time"), and one :class:`MarkovUav` per UAV."""

    stationary: np.ndarray
    objective: str
    uavs: list[MarkovUav]
    formation_horizon: dict[str, Any] | None = None


def _markov_points(mission: Mission, weights: np.ndarray, objective: str) -> np.ndarray:
    """SD points (N, D) for one weight vector over the formations."""
    if objective == "distance":
        return geometric_median(mission.slots, weights).x
    return standby_point(
        mission.slots,
        weights,
        leader_speed=mission.leader_speed,
        max_speed=mission.max_speed,
        objective="time",
        acceleration=mission.acceleration,
    ).x


def markov_report(mission: Mission) -> MarkovResult:
    """SPEC 8's Markov command model for every UAV (see :class:`MarkovUav`). The SD points
    minimize the mission's objective: distance for ``standby = "distance"``, else time. Each
    per-formation point is optimal for its row, and the single point and the slot itself are
    among its candidates, so it is never worse than either on that objective."""
    spec = mission.markov
    if spec is None:
        raise _error("markov: the mission has no [markov] table")
    t = spec.transition
    objective = "distance" if mission.standby == "distance" else "time"
    try:
        pi = stationary_distribution(t)
    except ValueError as exc:
        raise _error(f"markov.{exc}") from None
    n, m, _ = mission.slots.shape
    c = mission.transition_costs()  # (N, M, M)
    single = _markov_points(mission, pi, objective)  # (N, D)
    rows = np.stack([_markov_points(mission, t[a], objective) for a in range(m)], axis=1)  # (N, M, D)
    c_single = mission._times(mission.slots - single[:, None, :])  # (N, M)
    c_rows = mission._times(mission.slots[:, None, :, :] - rows[:, :, None, :])  # (N, a, b)
    stay = np.einsum("a,ab,iab->i", pi, t, c)
    one = c_single @ pi
    per = np.einsum("a,ab,iab->i", pi, t, c_rows)
    horizons: list[dict[str, Any] | None] = [None] * n
    formation_horizon = None
    if spec.steps is not None:
        visits = formation_distributions(t, spec.start, spec.steps).sum(axis=0)  # (M,)
        trans = with_formation(c)
        a2 = with_formation(c_rows)
        a2_single = np.broadcast_to(c_single[:, None, :], c.shape)
        a2_single = with_formation(a2_single)
        exact = {
            "stay": np.einsum("a,ab,kab->k", visits, t, trans),
            "single": np.einsum("a,ab,kab->k", visits, t, a2_single),
            "per_formation": np.einsum("a,ab,kab->k", visits, t, a2),
        }
        raw = _core.markov_monte_carlo(
            t,
            np.ascontiguousarray(trans),
            np.ascontiguousarray(a2),
            spec.start - 1,
            spec.steps,
            spec.samples,
            spec.seed % 2**64,
            -1.0,
            1.0,
            40,
        )
        edges = np.linspace(-1.0, 1.0, 41)
        stats = [_stats(r, edges, exact=False) for r in raw]
        entries = []
        for k, s in enumerate(stats):
            entries.append(
                {
                    "steps": spec.steps,
                    "start": spec.start,
                    "stay": float(exact["stay"][k]),
                    "single": float(exact["single"][k]),
                    "per_formation": float(exact["per_formation"][k]),
                    "samples": s.scenarios,
                    "stay_mc": s.tp_mean,
                    "stay_mc_se": s.tp_mean_se,
                    "per_formation_mc": s.t0,
                    "delta_avg": s.delta_avg,
                    "delta_avg_se": s.delta_avg_se,
                    "delta_min": s.delta_min,
                    "delta_max": s.delta_max,
                    "faster_share": s.faster_share,
                    "pathological": s.pathological,
                    "histogram": s.histogram.tolist(),
                    "bin_edges": edges.tolist(),
                }
            )
        horizons = list(entries[:n])
        formation_horizon = entries[n]
    uavs = [
        MarkovUav(mission.names[i], float(stay[i]), float(one[i]), float(per[i]), single[i], rows[i], horizons[i])
        for i in range(n)
    ]
    return MarkovResult(pi, objective, uavs, formation_horizon)


# ---------------------------------------------------------------- collision screening


@dataclass(frozen=True)
class Conflict:
    """Two UAVs closer than the safety distance during a switch from formation ``origin`` to
    ``target`` (numbered from 1) with ``approach`` 1 or 2 (2: the return flight to the SD
    points, then the switch from there)."""

    uavs: tuple[str, str]
    origin: int
    target: int
    approach: int
    separation: float

    def as_json(self) -> dict[str, Any]:
        return {
            "uavs": list(self.uavs),
            "from": self.origin,
            "to": self.target,
            "approach": self.approach,
            "separation": self.separation,
        }


@dataclass(frozen=True)
class CollisionResult:
    """The least separation over every screened switch, and every (pair, switch, approach)
    below ``safety_distance``."""

    safety_distance: float
    min_separation: float
    conflicts: list[Conflict]
    switches: int

    def as_json(self) -> dict[str, Any]:
        return {
            "safety_distance": self.safety_distance,
            # None when there is no pair to separate (one UAV): JSON has no infinity.
            "min_separation": self.min_separation if math.isfinite(self.min_separation) else None,
            "switches": self.switches,
            "conflicts": [c.as_json() for c in self.conflicts],
        }


def screen_collisions(mission: Mission, safety_distance: float | None = None) -> CollisionResult:
    """Check every switch that some scenario contains, for both approaches (Approach 2 with its
    return flights, cut at the idle time when one is set). Each UAV flies its straight line at
    its own constant leader-frame speed (``max_speed``; ``return_speed`` for return flights),
    all starting together; the separations are exact (piecewise-linear relative motion)."""
    limit = mission.safety_distance if safety_distance is None else float(safety_distance)
    if limit is None:
        raise _error("safety_distance: not set (give it in the mission or as an argument)")
    if not (math.isfinite(limit) and limit > 0):
        raise _error(f"safety_distance: must be a finite number > 0, got {safety_distance!r}")
    slots, vl, vm = mission.slots, mission.leader_speed, mission.max_speed
    sd = mission.standby_points()
    flights = return_flights(mission, sd, mission.idle_time)
    n = mission.n_uavs
    conflicts: list[Conflict] = []
    least = math.inf
    switches = 0

    def fly(start: np.ndarray, end: np.ndarray) -> np.ndarray:
        return move_time(end - start, leader_speed=vl, max_speed=vm)

    def check(dist: np.ndarray, a: int, b: int, approach: int) -> None:
        nonlocal least
        least = min(least, float(dist.min()) if n > 1 else math.inf)
        for i in range(n):
            for j in range(i + 1, n):
                if dist[i, j] < limit:
                    conflicts.append(Conflict((mission.names[i], mission.names[j]), a + 1, b + 1, approach, float(dist[i, j])))

    back = {}
    for a, b in occurring_pairs(mission):
        if a != b:
            switches += 1
            p0, p1 = slots[:, a], slots[:, b]
            check(straight_separation(p0, p1, fly(p0, p1)).distance, a, b, 1)
        if a not in back:
            back[a] = straight_separation(slots[:, a], flights.reach[:, a], flights.flown[:, a]).distance
        switches += 1
        x = flights.reach[:, a]
        out = straight_separation(x, slots[:, b], fly(x, slots[:, b])).distance
        check(np.minimum(back[a], out), a, b, 2)
    return CollisionResult(limit, least, conflicts, switches)


def screen_flights(reports: Sequence[SwitchReport], dt: float, safety_distance: float) -> CollisionResult:
    """Screen the simulated flights of :func:`sdfast.simulate_scenario` (its reports, sampled
    every ``dt`` seconds) the same way: for each leg, every UAV's leader-frame path from the
    leg's common start, joined by segments (a UAV that has arrived stays at its slot), the
    exact least separation of every pair. Conflicts number the SD point 0."""
    limit = float(safety_distance)
    if not (math.isfinite(limit) and limit > 0):
        raise _error(f"safety_distance: must be a finite number > 0, got {safety_distance!r}")
    if not (math.isfinite(dt) and dt > 0):
        raise _error(f"dt: must be a finite number > 0, got {dt!r}")
    names = list(dict.fromkeys(r.uav for r in reports))
    n = len(names)
    if n == 0 or len(reports) % n:
        raise _error("reports: expected the reports of simulate_scenario (the same legs for every UAV)")
    per = len(reports) // n
    conflicts: list[Conflict] = []
    least = math.inf
    for k in range(per):
        group = [reports[i * per + k] for i in range(n)]
        length = max(len(r.path) for r in group)
        paths = np.stack([np.vstack([r.path, np.repeat(r.path[-1:], length - len(r.path), 0)]) for r in group], 1)
        sep = min_separation(paths, dt * np.arange(length))
        least = min(least, sep.min)
        for i in range(n):
            for j in range(i + 1, n):
                if sep.distance[i, j] < limit:
                    g = group[0]
                    conflicts.append(Conflict((names[i], names[j]), g.origin, g.target, g.approach, float(sep.distance[i, j])))
    return CollisionResult(limit, least, conflicts, per)
