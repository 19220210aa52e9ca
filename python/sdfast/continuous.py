"""Missions whose slots come from a continuous set (docs/model.md, "Slot densities"): each
UAV's slot drawn from its own region, or the whole formation from a family; every command an
independent draw, ``horizon`` commands from ``start``.

A mission file with ``region`` in its ``[[uav]]`` tables, or with a ``[family]`` table::

    leader_speed = 5.0
    max_speed = 20.0
    horizon = 10                  # commands per scenario
    start = [[0, 0], [-30, 30]]   # one point per UAV (a family's default: its base)
    standby = "time"              # optional: "distance" (default), "time", or "formation" (families)
    samples = 100000              # optional: Monte Carlo scenarios (aircraft model: 2000)
    seed = 0                      # optional
    [[uav]]
    name = "scout"
    region = { polygon = [[0, 0], [400, -100], [400, 100]] }
    [[uav]]
    region = { box = [[-300, 50], [-100, 250]] }      # lo, hi
    # or region = { gaussian = { mean = [..], sd = [..], lo = [..], hi = [..] } }
    # or region = { nodes = [[x, y], ...], weights = [...] }

or, instead of the ``[[uav]]`` regions, ``[family]`` with ``base`` (N slots), ``scale``
(low, high) and ``rotation`` (low, high, radians) and ``[[uav]]`` tables with names only.

Every flight is priced by the thesis' straight lines, or with ``model = "aircraft"`` by the
aircraft model's plans (:func:`sdfast.plan_switch`, slot state to slot state), with the keys
of a listed mission: ``omega_max`` (needed), ``min_speed``, ``acceleration``, ``delay``,
``climb_rate``, ``heading``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._html import HtmlReport
from ._result import OptimizeResult
from ._validate import integer, real
from .density import (
    OBJECTIVES,
    Density,
    Family,
    box,
    evaluate_density,
    evaluate_family,
    evaluate_formation_density,
    family,
    gaussian,
    nodes,
    polygon,
    standby_for,
    standby_for_family,
)
from . import _core
from .costs import aircraft_model, move_times, plan_times, points_for
from .errors import MissionError, SdfastError
from .flight import aircraft_standby
from .mission import MODEL_CHOICES, Mission, is_continuous, read_mission_file, refuse_unrepresentable
from .motion import move_time
from .turn import HEADINGS

#: Standby choices: per UAV for distance or time, or for the whole formation (families only:
#: the conic formation-level points fitted on FORMATION_FIT sampled formations).
STANDBY_CHOICES = (*OBJECTIVES, "formation")
FORMATION_FIT = 256

#: The aircraft model's keys (as a listed mission's); all but ``model`` need model = "aircraft".
AIRCRAFT_KEYS = ("model", "omega_max", "min_speed", "acceleration", "delay", "climb_rate", "heading")
_KEYS = {"leader_speed", "max_speed", "horizon", "start", "standby", "samples", "seed", "uav", "family", *AIRCRAFT_KEYS}
#: Default Monte Carlo scenarios: straight lines, and the aircraft model (each of its
#: flights a plan: about 4 s for 2 UAVs over 10 commands).
SAMPLES = {"thesis": 100_000, "aircraft": 2000}
_FAMILY_KEYS = {"base", "scale", "rotation"}
_REGIONS = {"polygon", "box", "gaussian", "nodes"}
#: Most drawn slots (scenarios x commands x UAVs) a mission file may ask for.
MAX_DRAWS = 10**9


@dataclass(frozen=True, eq=False)
class ContinuousMission:
    """N UAVs whose slots are drawn at every command: from ``regions`` (one density per UAV,
    independent) or from ``family`` (the whole formation at once), ``horizon`` commands from
    ``start`` (N, D).

    ``standby``: "distance" (the spatial median of each UAV's slots), "time" (least expected
    switch time), or for a family "formation" (least expected time until the whole formation
    holds its slots: the conic formation-level points, fitted on 256 sampled formations);
    ``samples`` Monte Carlo scenarios from ``seed`` (default 100000; 2000 with the aircraft
    model).

    With ``model = "aircraft"`` every flight is a plan of :func:`sdfast.plan_switch` from
    the slot state to the slot state (needs ``omega_max``; ``min_speed``, ``acceleration``,
    ``delay``, ``climb_rate`` and ``heading`` as for :class:`sdfast.Mission`). The standby
    points are then fitted to the plan times: "time" on the region's cubature nodes (or 64
    sampled formations of a family), "formation" on those formations.

    Parameters
    ----------
    leader_speed, max_speed : float
    horizon : int
        Commands per scenario.
    start : array_like, shape (N, D)
    regions : sequence of Density, optional
        One per UAV (or ``family``).
    family : Family, optional
    standby : {"distance", "time", "formation"}
    samples, seed : int
    model : {"thesis", "aircraft"}
    omega_max, min_speed, acceleration, delay, climb_rate : float, optional
    heading : {"matched", "free"}

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.ContinuousMission(leader_speed=5.0, max_speed=20.0, horizon=3, start=[[0.0, 1000.0]],
    ...                                    family=sdfast.family([[0.0, 1000.0]], scale=(0.5, 1.5)), samples=2000)
    >>> mission.horizon, mission.samples
    (3, 2000)
    """

    leader_speed: float
    max_speed: float
    horizon: int
    start: np.ndarray
    regions: tuple[Density, ...] | None = None
    family: Family | None = None
    names: tuple[str, ...] = field(default=())
    standby: str = "distance"
    samples: int = None  # type: ignore[assignment]  # None: the model's default, set on creation
    seed: int = 0
    model: str = "thesis"
    omega_max: float | None = None
    min_speed: float | None = None
    acceleration: float | None = None
    delay: float = 0.0
    climb_rate: float | None = None
    heading: str = "matched"

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        try:
            move_time(np.zeros(1), leader_speed=self.leader_speed, max_speed=self.max_speed)
        except (TypeError, SdfastError) as exc:
            raise MissionError(str(exc)) from None
        self._check_model()
        if self.samples is None:
            set_(self, "samples", SAMPLES[self.model])
        if (self.regions is None) == (self.family is None):
            raise MissionError("regions: give a region for every UAV (uav.region in a mission file) or a family "
                               "(a [family] table), one of the two")
        if self.family is not None and not isinstance(self.family, Family):
            raise TypeError(f"family: expected an sdfast.density.Family, got {type(self.family).__name__}")
        if self.regions is not None:
            if not isinstance(self.regions, (tuple, list)) or not self.regions or not all(isinstance(r, Density) for r in self.regions):
                raise TypeError("regions: expected a non-empty sequence of sdfast.density.Density, one per UAV")
            set_(self, "regions", tuple(self.regions))
        if not isinstance(self.standby, str):
            raise TypeError(f"standby: expected a string, got {type(self.standby).__name__}")
        dim = self.family.base.shape[1] if self.family is not None else self.regions[0].dim  # type: ignore[index]
        count = self.family.base.shape[0] if self.family is not None else len(self.regions)  # type: ignore[arg-type]
        if self.regions is not None and any(r.dim != dim for r in self.regions):
            raise MissionError(f"uav: every region needs the same dimension, got {[r.dim for r in self.regions]}")
        start = _array(self.start, "start")
        if start.shape != (count, dim):
            raise MissionError(f"start: expected {count} points of {dim} finite coordinates (one per UAV), got shape {start.shape}")
        set_(self, "start", start)
        names = tuple(self.names) or tuple(f"UAV {i + 1}" for i in range(count))
        if len(names) != count or not all(isinstance(n, str) for n in names):
            raise MissionError(f"uav: expected {count} names, one per UAV")
        set_(self, "names", names)
        if self.standby not in STANDBY_CHOICES:
            raise MissionError(f"standby: expected one of {', '.join(STANDBY_CHOICES)}, got {self.standby!r}")
        if self.standby == "formation" and self.family is None:
            raise MissionError('standby: "formation" needs a family (the formation moves as a whole); regions are independent, use "time"')
        for name, low in (("horizon", 1), ("samples", 1), ("seed", 0)):
            try:
                set_(self, name, integer(getattr(self, name), name, low=low))
            except (TypeError, SdfastError):
                raise MissionError(f"{name}: expected an integer >= {low}, got {getattr(self, name)!r}") from None
        if self.seed >= 2**64:
            raise MissionError(f"seed: must be below 2^64, got {self.seed}")
        if self.samples * self.horizon * count > MAX_DRAWS:
            raise MissionError(
                f"samples: {self.samples} scenarios of {self.horizon} commands for {count} UAVs are more than "
                f"{MAX_DRAWS:.0e} drawn slots"
            )

    def _check_model(self) -> None:
        """The aircraft model's keys: only with model = "aircraft", which needs omega_max; the
        envelope itself is checked by the planner (errors name the key)."""
        if not isinstance(self.model, str) or self.model not in MODEL_CHOICES:
            raise MissionError(f"model: expected one of {', '.join(MODEL_CHOICES)}, got {self.model!r}")
        given = [k for k in AIRCRAFT_KEYS[1:] if getattr(self, k) not in (None, 0.0, "matched")]
        if self.model != "aircraft":
            if given:
                raise MissionError(f'{given[0]}: describes the aircraft model; set model = "aircraft" too')
            return
        if self.omega_max is None:
            raise MissionError('model: "aircraft" needs omega_max (the turn-rate limit, rad/s)')
        if self.heading not in HEADINGS:
            raise MissionError(f"heading: expected one of {', '.join(HEADINGS)}, got {self.heading!r}")
        for name in ("omega_max", "min_speed", "acceleration", "delay", "climb_rate"):
            value = getattr(self, name)
            if value is not None:
                try:
                    object.__setattr__(self, name, real(value, name, low=0.0, strict=name != "delay"))
                except (TypeError, SdfastError) as exc:
                    raise MissionError(str(exc)) from None
        if self.min_speed is not None and not self.min_speed <= self.max_speed:
            raise MissionError(f"min_speed: must be <= max_speed ({self.max_speed:g}), got {self.min_speed:g}")
        try:
            plan_times(self)  # type: ignore[arg-type]
        except (TypeError, ValueError) as exc:
            raise MissionError(str(exc)) from None

    @property
    def n_uavs(self) -> int:
        return len(self.names)

    @classmethod
    def from_toml(cls, path: str | Path) -> ContinuousMission:
        """Load a mission file with slot regions or a family; errors name the field."""
        data = read_mission_file(path)
        if not is_continuous(data):
            raise MissionError(f"{path}: no region or [family]: its slots are listed, load it with sdfast.load_mission")
        return cls.from_dict(data)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ContinuousMission:
        """Build from the parsed contents of a mission file with regions or a family."""
        refuse_unrepresentable(data)
        unknown = sorted(set(data) - _KEYS)
        if unknown:
            raise MissionError(
                f"{unknown[0]}: not a key of a mission with slot regions or a family (expected {', '.join(sorted(_KEYS))})"
            )
        for key in ("leader_speed", "max_speed", "horizon"):
            if key not in data:
                raise MissionError(f"{key}: missing")
        uavs = data.get("uav", [])
        if not isinstance(uavs, list) or not all(isinstance(u, dict) for u in uavs):
            raise MissionError("uav: expected [[uav]] tables")
        fam = regions = None
        if "family" in data:
            fam = _family(data["family"])
            for i, u in enumerate(uavs):
                extra = sorted(set(u) - {"name"})
                if extra:
                    raise MissionError(f"uav[{i}].{extra[0]}: with a [family] table the UAVs have names only")
            if uavs and len(uavs) != fam.base.shape[0]:
                raise MissionError(f"uav: {len(uavs)} UAVs, but family.base has {fam.base.shape[0]} slots (one per UAV)")
        else:
            regions = tuple(_region(u, i) for i, u in enumerate(uavs))
        names = tuple(_name(u, i) for i, u in enumerate(uavs))
        if "start" in data:
            start = _array(data["start"], "start")
        elif fam is not None:
            start = fam.base
        else:
            raise MissionError("start: missing (one point per UAV, where the first command finds it)")
        try:
            return cls(
                leader_speed=data["leader_speed"],
                max_speed=data["max_speed"],
                horizon=data["horizon"],
                start=start,
                regions=regions,
                family=fam,
                names=names,
                standby=data.get("standby", "distance"),
                samples=data.get("samples"),  # type: ignore[arg-type]
                seed=data.get("seed", 0),
                **{k: data[k] for k in AIRCRAFT_KEYS if k in data},
            )
        except (TypeError, ValueError) as exc:
            raise MissionError(str(exc)) from None


def _name(u: dict[str, Any], i: int) -> str:
    name = u.get("name", f"UAV {i + 1}")
    if not isinstance(name, str):
        raise MissionError(f"uav[{i}].name: expected a string")
    return name


def _array(value: Any, where: str) -> np.ndarray:
    """Numbers (nested lists) as an array, or an error naming ``where``."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise MissionError(f"{where}: expected numbers (nested lists of equal length)") from None
    if not np.all(np.isfinite(arr)):
        raise MissionError(f"{where}: contains NaN or infinity")
    return arr


def _region(u: dict[str, Any], i: int) -> Density:
    """UAV i's density from its ``region`` table: polygon, box, gaussian or nodes (+ weights)."""
    where = f"uav[{i}]"
    extra = sorted(set(u) - {"name", "region"})
    if extra:
        raise MissionError(f"{where}.{extra[0]}: unknown key (expected name, region)")
    region = u.get("region")
    if not isinstance(region, dict):
        raise MissionError(f"{where}.region: missing (every UAV needs a region: polygon, box, gaussian or nodes)")
    kinds = sorted(set(region) & _REGIONS)
    allowed = {"nodes", "weights"} if kinds == ["nodes"] else set(kinds)
    if len(kinds) != 1 or set(region) - allowed:
        raise MissionError(f"{where}.region: expected one of polygon, box, gaussian, nodes (+ weights), got {sorted(region)}")
    kind = kinds[0]
    at = f"{where}.region.{kind}"
    try:
        if kind == "polygon":
            return polygon(_array(region["polygon"], at))
        if kind == "box":
            corners = _array(region["box"], at)
            if corners.ndim != 2 or corners.shape[0] != 2:
                raise MissionError(f"{at}: expected [lo, hi], two points")
            return box(corners[0], corners[1])
        if kind == "gaussian":
            g = region["gaussian"]
            keys = {"mean", "sd", "lo", "hi"}
            if not isinstance(g, dict) or set(g) != keys:
                raise MissionError(f"{at}: expected a table with mean, sd, lo and hi")
            return gaussian(*(_array(g[k], f"{at}.{k}") for k in ("mean", "sd")), lo=_array(g["lo"], f"{at}.lo"), hi=_array(g["hi"], f"{at}.hi"))
        weights = _array(region["weights"], f"{where}.region.weights") if "weights" in region else None
        return nodes(_array(region["nodes"], at), weights)
    except MissionError:
        raise
    except (TypeError, ValueError) as exc:
        raise MissionError(f"{at}: {exc}") from None


def _family(table: Any) -> Family:
    if not isinstance(table, dict):
        raise MissionError("family: expected a table with base, scale and rotation")
    extra = sorted(set(table) - _FAMILY_KEYS)
    if extra:
        raise MissionError(f"family.{extra[0]}: unknown key (expected base, scale, rotation)")
    if "base" not in table:
        raise MissionError("family.base: missing (the formation's N slots)")
    args = {k: _array(table[k], f"family.{k}") for k in ("scale", "rotation") if k in table}
    try:
        return family(_array(table["base"], "family.base"), **args)
    except (TypeError, ValueError) as exc:
        raise MissionError(f"family.{exc}") from None


class ContinuousResult(OptimizeResult, HtmlReport):
    """Result of :func:`evaluate_continuous`.

    Attributes
    ----------
    kind : str
        "regions" or "family".
    uavs : list of OptimizeResult
        Per UAV: ``name``, ``standby`` (D,), ``standby_error`` (the cubature error of the
        standby objective, or the standard error of the sample average), and the savings
        ``t0_mean``, ``t0_error``, ``tp_mean``, ``tp_error`` (exact by cubature with error
        estimates for regions; Monte Carlo with standard errors for a family),
        ``delta_avg``, ``delta_avg_se``, ``faster_share``, ``faster_share_se``.
    formation : OptimizeResult
        The same fields for the formation (each command lasts until its last UAV arrives;
        Monte Carlo) and its Delta histogram: ``delta_hist``, ``delta_edges``, ``delta_below``.
    model : str
        "thesis" or "aircraft". Under the aircraft model every row is a Monte Carlo estimate
        (``t0_error``, ``tp_error`` its standard errors), and ``switches`` counts the
        distinct switches planned.

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.ContinuousMission(leader_speed=5.0, max_speed=20.0, horizon=3, start=[[0.0, 1000.0]],
    ...                                    family=sdfast.family([[0.0, 1000.0]], scale=(0.5, 1.5)), samples=2000)
    >>> r = sdfast.evaluate_continuous(mission)
    >>> r.kind, r.uavs[0].name, round(r.uavs[0].delta_avg, 4)
    ('family', 'UAV 1', 0.0624)
    """

    def as_dict(self) -> dict[str, Any]:
        """Plain numbers and lists (the JSON key ``continuous``)."""

        def plain(r: Any) -> dict[str, Any]:
            return {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in r.items()}

        return {
            "kind": self.kind, "horizon": self.horizon, "standby_objective": self.standby_objective,
            "samples": self.samples, "seed": self.seed, "model": self.model,
            "uavs": [plain(u) for u in self.uavs], "formation": plain(self.formation),
        }  # fmt: skip


_FIELDS = ("delta_avg", "delta_avg_se", "faster_share", "faster_share_se")


def evaluate_continuous(mission: ContinuousMission) -> ContinuousResult:
    """Standby points and the savings of the two-stage strategy for a mission with slot
    regions or a family: per UAV and for the formation.

    Parameters
    ----------
    mission : ContinuousMission

    Returns
    -------
    ContinuousResult

    Raises
    ------
    TypeError
        Not a ContinuousMission.
    SdfastError (a ValueError)
        Run sizes out of proportion (as :func:`sdfast.evaluate_density`).

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.ContinuousMission(leader_speed=5.0, max_speed=20.0, horizon=3, start=[[0.0, 1000.0]],
    ...                                    family=sdfast.family([[0.0, 1000.0]], scale=(0.5, 1.5)), samples=2000)
    >>> r = sdfast.evaluate_continuous(mission)
    >>> r.samples, r.uavs[0].standby.round(1).tolist()
    (2000, [0.0, 997.2])
    """
    if not isinstance(mission, ContinuousMission):
        raise TypeError(f"mission: expected an sdfast.ContinuousMission, got {type(mission).__name__}")
    if mission.model == "aircraft":
        return _evaluate_aircraft(mission)
    m = mission
    speeds: dict[str, Any] = {"leader_speed": m.leader_speed, "max_speed": m.max_speed}
    run: dict[str, Any] = {"horizon": m.horizon, "samples": m.samples, "seed": m.seed, "max_draws": MAX_DRAWS}
    uavs = []
    f: Any
    if m.regions is not None:
        kw = speeds if m.standby == "time" else {}
        for name, region, start in zip(m.names, m.regions, m.start):
            sd = standby_for(region, objective=m.standby, **kw)
            r: Any = evaluate_density(region, start=start, standby=sd.x, **speeds, **run)
            uavs.append(OptimizeResult(
                name=name, standby=sd.x, standby_error=sd.cubature_error,
                t0_mean=r.t0_mean, t0_error=r.t0_error, tp_mean=r.tp_mean, tp_error=r.tp_error,
                **{k: r[k] for k in _FIELDS},
            ))  # fmt: skip
        standby = np.array([u.standby for u in uavs])
        f = evaluate_formation_density(list(m.regions), start=m.start, standby=standby, **speeds, **run)
    else:
        assert m.family is not None
        fit = {"objective": "time", "formation_samples": min(m.samples, FORMATION_FIT)} if m.standby == "formation" else {"objective": m.standby}
        sd_fit = standby_for_family(m.family, samples=min(m.samples, 10**5), seed=m.seed, **fit, **speeds)
        if m.standby == "formation":
            # The formation-level points (or the per-UAV ones where they did better on all
            # the samples), with the per-UAV standard errors as the points' own.
            sd_fit["x"] = sd_fit["formation_x"]
        for i, name in enumerate(m.names):
            one = family(m.family.base[i : i + 1], scale=m.family.scale, rotation=m.family.rotation)
            r = evaluate_family(one, start=m.start[i : i + 1], standby=sd_fit.x[i : i + 1], **speeds, **run)
            uavs.append(OptimizeResult(
                name=name, standby=sd_fit.x[i], standby_error=float(sd_fit.fun_se[i]),
                t0_mean=r.t0_mean, t0_error=r.t0_se, tp_mean=r.tp_mean, tp_error=r.tp_se,
                **{k: r[k] for k in _FIELDS},
            ))  # fmt: skip
        f = evaluate_family(m.family, start=m.start, standby=sd_fit.x, **speeds, **run)
    formation = OptimizeResult(
        t0_mean=f.t0_mean, t0_error=f.t0_se, tp_mean=f.tp_mean, tp_error=f.tp_se,
        delta_hist=f.delta_hist, delta_edges=f.delta_edges, delta_below=f.delta_below,
        **{k: f[k] for k in _FIELDS},
    )  # fmt: skip
    return ContinuousResult(
        kind="regions" if m.regions is not None else "family", horizon=m.horizon, standby_objective=m.standby,
        samples=m.samples, seed=m.seed, uavs=uavs, formation=formation, model=m.model,
    )  # fmt: skip


#: The most cubature nodes a region's standby point is fitted on under the aircraft model
#: (each compass step prices a plan to every node).
FIT_NODES = 64


def _fit_nodes(region: Density) -> tuple[int, np.ndarray, np.ndarray]:
    """The finest cubature level of ``region`` with at most FIT_NODES nodes (level 0 at
    least), its nodes and weights: where the aircraft model's "time" points are fitted."""
    level, (p, w) = 0, region.cubature(0)
    while level < 8:
        q, v = region.cubature(level + 1)
        if len(v) > FIT_NODES or len(v) == len(w):
            break
        level, p, w = level + 1, q, v
    return level, p, w


def _listed(m: ContinuousMission, formations: np.ndarray) -> Mission:
    """A listed mission of ``formations`` (K, N, D) with ``m``'s aircraft model, for the
    listed missions' aircraft standby optimizers."""
    return Mission(
        slots=np.ascontiguousarray(np.transpose(formations, (1, 0, 2))), leader_speed=m.leader_speed,
        max_speed=m.max_speed, commands=tuple(range(1, len(formations) + 1)), model="aircraft", omega_max=m.omega_max,
        min_speed=m.min_speed, acceleration=m.acceleration, delay=m.delay, climb_rate=m.climb_rate, heading=m.heading,
    )  # fmt: skip


def _expected(timer: Any, x: np.ndarray, nodes: np.ndarray, weights: np.ndarray) -> float:
    """The expected plan time from ``x`` to slots ``nodes`` (K, D) with ``weights``."""
    return float(weights @ timer.times(np.ascontiguousarray(nodes - x)))


def _family_medians(m: ContinuousMission) -> Any:
    """Each UAV's spatial median over the family, as on straight lines."""
    assert m.family is not None
    return standby_for_family(m.family, samples=min(m.samples, 10**5), seed=m.seed, objective="distance")


def _aircraft_standby(m: ContinuousMission) -> tuple[np.ndarray, np.ndarray]:
    """Standby points (N, D) for the aircraft model, and each one's objective error estimate.

    "distance" as on straight lines. "time": each UAV's point compass-refined (from the
    straight-line time point) for the expected plan time on a region's cubature nodes (at
    most FIT_NODES) or on the family's tensor Gauss-Legendre formations (3 scales x 6
    turns); then judged against the distance point on the next finer nodes (6 x 12 for a
    family), the better kept; the error is the change between the two node sets.
    "formation" (families): the listed missions' candidates on the same formations, kept
    whole (the error as for "time")."""
    if m.standby == "distance":
        if m.regions is not None:
            fits = [standby_for(r) for r in m.regions]
            return np.array([f.x for f in fits]), np.array([f.cubature_error for f in fits])
        fit = _family_medians(m)
        return fit.x, np.asarray(fit.fun_se)
    candidates = []
    if m.regions is not None:
        for region in m.regions:
            level, p, w = _fit_nodes(region)
            start = standby_for(region, objective="time", leader_speed=m.leader_speed, max_speed=m.max_speed).x
            x, _ = aircraft_standby(p[None], w[None], start[None], **aircraft_model(m))  # type: ignore[arg-type]
            candidates.append((x[0], standby_for(region).x, (p, w), region.cubature(level + 1)))
    else:
        assert m.family is not None
        formations, weights = m.family.cubature()
        x = points_for(_listed(m, formations), weights, m.standby)
        finer, finer_w = m.family.cubature(6, 12)
        # The formation's points are kept as a whole (judging them UAV by UAV would undo them).
        median = x if m.standby == "formation" else _family_medians(m).x
        candidates = [(x[i], median[i], (formations[:, i], weights), (finer[:, i], finer_w)) for i in range(m.n_uavs)]
    points, errors = [], []
    timer = plan_times(m)  # type: ignore[arg-type]
    for x, median, (p, w), (q, v) in candidates:
        judged = [_expected(timer, c, q, v) for c in (x, median)]
        best = int(np.argmin(judged))
        points.append((x, median)[best])
        errors.append(abs(judged[best] - _expected(timer, points[-1], p, w)))
    return np.array(points), np.array(errors)


def _evaluate_aircraft(m: ContinuousMission) -> ContinuousResult:
    """:func:`evaluate_continuous` under the aircraft model: the standby points fitted to
    plan times, then one seeded Monte Carlo for every UAV and the formation, each flight
    timed by a plan map (every time a flyable plan's)."""
    x, errors = _aircraft_standby(m)
    kw = aircraft_model(m)  # type: ignore[arg-type]
    model = ((kw["leader_speed"], kw["max_speed"], kw["min_speed"], kw["acceleration"]),
             (kw["omega_max"], kw["delay"], kw["climb_rate"]), kw["heading"] == "matched")  # fmt: skip
    uavs_in = [] if m.regions is None else [(r.kind, r._lists(), r.dim) for r in m.regions]
    fam = None if m.family is None else (m.family.base.ravel().tolist(), m.family.base.shape[1], m.family.scale, m.family.rotation)
    try:
        r = _core.density_aircraft_savings(uavs_in, fam, m.start.ravel().tolist(), np.asarray(x).ravel().tolist(),
                                           m.horizon, model, m.samples, m.seed)  # fmt: skip
    except ValueError as exc:
        raise SdfastError(str(exc)) from None

    def row(f: dict[str, Any]) -> dict[str, Any]:
        return {"t0_mean": f["t0_mean"], "t0_error": f["t0_se"], "tp_mean": f["tp_mean"], "tp_error": f["tp_se"],
                **{k: f[k] for k in _FIELDS}}  # fmt: skip

    uavs = [OptimizeResult(name=name, standby=x[i], standby_error=float(errors[i]), **row(u))
            for i, (name, u) in enumerate(zip(m.names, r["uavs"]))]  # fmt: skip
    f = r["formation"]
    formation = OptimizeResult(**row(f), delta_hist=f["delta_hist"], delta_edges=f["delta_edges"], delta_below=f["delta_below"])
    return ContinuousResult(
        kind="regions" if m.regions is not None else "family", horizon=m.horizon, standby_objective=m.standby,
        samples=m.samples, seed=m.seed, uavs=uavs, formation=formation, model=m.model, switches=r["switches"],
    )  # fmt: skip
