"""A reconfiguration mission as data: slots, speeds, commands and the optional realism inputs,
and its TOML loader. Analyses take a mission (see :mod:`sdfast.costs` and :mod:`sdfast.analyses`).

A mission file is TOML (formations and UAVs are numbered from 1 in its values; error messages
give array positions from 0, as ``uav[1].slots[2]``)::

    leader_speed = 5.0        # m/s
    max_speed = 20.0          # m/s
    acceleration = 3.0        # optional, m/s^2 (leader frame)
    commands = [1, 1, 2, 3]   # H; formations are numbered from 1
    starts = [1, 2, 3]        # optional; the default is every formation
    idle_time = 70.0          # optional, s: finite idle time, needed for the energy
    return_speed = 20.0       # optional, m/s or "optimal" (needs [aircraft]); default max_speed
    safety_distance = 50.0    # optional, m: screen every switch for close approaches
    tracking_margin = 1.0     # optional, m: how far flights may stray from safe plans
    omega_max = 0.5           # optional, rad/s: turn-aware times (2-D slots; see docs/model.md)
    heading = "matched"       # optional, with omega_max: "matched" (default) or "free"
    delay = 0.2               # optional, s, with omega_max: actuator delay before a turn
    model = "aircraft"        # optional: "thesis" (default) or "aircraft" (needs omega_max)
    min_speed = 12.0          # optional, m/s, aircraft model: stall (default leader_speed)
    climb_rate = 3.0          # optional, m/s, aircraft model: 3-D slots (default no limit)
    [aircraft]                # optional: power required, thesis eq. 3.21 (no defaults)
    weight = 40.0             # N
    wing_area = 0.6           # m^2
    air_density = 1.225       # kg/m^3
    cd0 = 0.03
    span_efficiency = 0.9
    aspect_ratio = 8.0
    cd0l = 0.0                # optional
    [markov]                  # optional: commands from a Markov chain
    transition = [[0.2, 0.5, 0.3], [0.5, 0.2, 0.3], [0.4, 0.4, 0.2]]
    steps = 6                 # optional: a finite horizon of L commands ...
    start = 1                 # ... from this formation (default 1)
    samples = 100000          # optional: Monte Carlo chains for the Delta distribution
    [[uav]]
    name = "UAV 2"
    slots = [[0, 1000], [1000, 1000], [1000, 0]]   # one slot per formation
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import tomllib

from ._validate import integer, real, short_integer
from .energy import Aircraft
from .errors import MissionError, SdfastError
from .markov import check_transition
from .motion import move_time
from .stats import count_scenarios
from .turn import HEADINGS

STANDBY_CHOICES = ("distance", "time", "formation")
#: "thesis": straight lines (turn-aware words with omega_max) at max_speed, the thesis' leader-
#: frame acceleration profile; "aircraft": the aircraft model of :func:`sdfast.plan_switch`.
MODEL_CHOICES = ("thesis", "aircraft")
#: "fixed": UAV i always takes its own slot (the thesis); otherwise the UAVs are interchangeable
#: and every switch is assigned by that objective (see :func:`sdfast.assign`).
ASSIGNMENT_CHOICES = ("fixed", "bottleneck", "sum", "capt")
_KEYS = {
    "leader_speed",
    "max_speed",
    "acceleration",
    "commands",
    "starts",
    "uav",
    "standby",
    "idle_time",
    "return_speed",
    "safety_distance",
    "tracking_margin",
    "aircraft",
    "markov",
    "formation",
    "uavs",
    "assignment",
    "omega_max",
    "heading",
    "delay",
    "model",
    "min_speed",
    "climb_rate",
}
_FORMATION_KEYS = {"name", "slots"}
_UAV_KEYS = {"name", "slots"}
_MARKOV_KEYS = {"transition", "steps", "start", "samples", "seed"}


def _formation_count(uavs: list[Any]) -> int:
    """M for a mission file: the number of slots most UAVs have (the largest on a tie), so
    that an error blames the UAV whose list is off, not its neighbour."""
    counts = [len(u["slots"]) for u in uavs if isinstance(u, dict) and isinstance(u.get("slots"), list)]
    return max(set(counts), key=lambda c: (counts.count(c), c))


def _labels(given: Any, where: str, count: int, kind: str) -> tuple[str, ...]:
    """``count`` names (default "<kind> 1", "<kind> 2", ...)."""
    names = tuple(given) if given else tuple(f"{kind} {k + 1}" for k in range(count))
    if len(names) != count or not all(isinstance(x, str) for x in names):
        raise MissionError(f"{where}: expected {count} strings, one per {kind}")
    return names


def _number(value: Any, where: str, *, positive: bool = False) -> float:
    """A finite number >= 0 (> 0 with ``positive``) from a mission, as a MissionError."""
    try:
        return real(value, where, low=0.0, strict=positive)
    except (TypeError, SdfastError) as exc:
        raise MissionError(str(exc)) from None


def _int_list(value: Any, where: str, m: int) -> tuple[int, ...]:
    if isinstance(value, np.ndarray) and value.ndim == 1:
        value = value.tolist()
    if not isinstance(value, (list, tuple)) or not value:
        raise MissionError(f"{where}: expected a non-empty list of formation numbers")
    out = []
    for i, v in enumerate(value):
        try:
            v = integer(v, f"{where}[{i}]")
        except TypeError:
            raise MissionError(f"{where}[{i}]: expected a formation number, got {v!r}") from None
        if not 1 <= v <= m:
            raise MissionError(f"{where}[{i}]: formation {v} does not exist (the UAVs have {m} slots each: 1..{m})")
        out.append(v)
    return tuple(out)


@dataclass(frozen=True)
class MarkovSpec:
    """A Markov command model: ``transition[a, b]`` is the probability that the command after
    formation a+1 is b+1 (rows sum to 1). With ``steps``, also a finite horizon of that many
    commands from formation ``start`` (from 1), with ``samples`` Monte Carlo chains (seeded).

    Attributes
    ----------
    transition : ndarray, shape (M, M)
    steps : int or None
    start, samples, seed : int

    Examples
    --------
    >>> import sdfast
    >>> spec = sdfast.MarkovSpec([[0.2, 0.8], [0.6, 0.4]], steps=4, start=1, samples=1000)
    >>> spec.transition.shape, spec.steps
    ((2, 2), 4)
    """

    transition: np.ndarray
    steps: int | None = None
    start: int = 1
    samples: int = 100_000
    seed: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "transition", check_transition(self.transition))
        for name in ("steps", "start", "samples", "seed"):
            v = getattr(self, name)
            if v is None and name == "steps":
                continue
            low = 0 if name == "seed" else 1
            try:
                object.__setattr__(self, name, integer(v, f"markov.{name}", low=low))
            except (TypeError, SdfastError):
                raise MissionError(f"markov.{name}: expected an integer >= {low}, got {v!r}") from None
        m = self.transition.shape[0]
        if not 1 <= self.start <= m:
            raise MissionError(f"markov.start: formation {self.start} does not exist (1..{m})")

    @classmethod
    def from_dict(cls, data: Any) -> MarkovSpec:
        if not isinstance(data, dict):
            raise MissionError("markov: expected a table")
        unknown = sorted(set(data) - _MARKOV_KEYS)
        if unknown:
            raise MissionError(f"markov.{unknown[0]}: unknown key (expected {', '.join(sorted(_MARKOV_KEYS))})")
        if "transition" not in data:
            raise MissionError("markov.transition: missing")
        try:
            return cls(**data)
        except (TypeError, ValueError) as exc:
            text = str(exc)
            raise MissionError(text if text.startswith("markov.") else f"markov.{text}") from None


@dataclass(frozen=True, eq=False)
class Mission:
    """Slots of N UAVs in M formations (leader frame), speeds, and the command model.

    Parameters
    ----------
    slots : array_like, shape (N, M, D)
        ``slots[i, j]``: UAV i's slot in formation j+1, D = 2 or 3, metres.
    leader_speed, max_speed : float
        Earth-frame speeds (m/s), ``0 <= leader_speed < max_speed``.
    commands : sequence of int
        The command multiset H, formations numbered from 1.
    starts : sequence of int, optional
        Allowed start formations (default: every formation).
    acceleration : float, optional
        Leader-frame acceleration (m/s^2): switches then follow thesis section 3.3.
    names : sequence of str, optional
        UAV names (default "UAV 1", "UAV 2", ...).
    standby : str
        How the standby (SD) points are chosen: "distance", the weighted geometric median of
        each UAV's slots (the thesis' choice); "time", each UAV's point of least expected
        switch time (with the acceleration profile when one is set); "formation", all
        UAVs' points together, for the least expected formation switch time (constant speed).
    idle_time : float, optional
        Seconds between commands: a UAV that has not reached its SD point when
        the next command comes starts from where it is. Needed for the energy.
    return_speed : float or "optimal", optional
        Earth speed of the flights back to the SD point, in ``(leader_speed, max_speed]``
        (default ``max_speed``); "optimal": per flight, the speed of least idle-period energy
        that still arrives in time (needs ``aircraft``).
    aircraft : Aircraft, optional
        Eq. 3.21's constants: enables the energy comparison.
    markov : MarkovSpec, optional
        A Markov command model (see :func:`sdfast.markov_report`).
    safety_distance : float, optional
        Screen every switch for pairs of UAVs closer than this (m).
    tracking_margin : float, optional
        How far a flight may stray from its collision-free plan (m, >= 0): avoidance plans
        for ``safety_distance`` plus twice it (:func:`sdfast.deconflict`). Default 0.01 m
        with the aircraft model (sdfast's own plan tracking), 0 on straight lines; about 1 m
        covers a JSBSim 6-DOF aircraft's tracking in its identified envelope.
    assignment : str
        "fixed" (default, the thesis): UAV i always takes ``slots[i, j]``. "bottleneck", "sum"
        or "capt": the UAVs are interchangeable, formation j is the set of points
        ``slots[:, j]`` and every switch is assigned by that objective (see
        :func:`sdfast.assignment_report`).
    formation_names : sequence of str, optional
        Names of the formations (default "formation 1", ...).
    omega_max : float, optional
        Turn-rate limit (rad/s): every flight the cost model prices is then a turn-aware time
        (:func:`sdfast.turn_time`, 2-D slots) instead of the straight-line one.
    heading : str
        With ``omega_max``: "matched" (default: arrive in formation) or "free".
    delay : float
        With ``omega_max``: actuator delay (s) before the first turn of every flight.
    model : str
        "thesis" (default): the thesis' straight lines and leader-frame acceleration profile
        (turn-aware words with ``omega_max``). "aircraft": every flight is priced by
        :func:`sdfast.plan_switch` (speed envelope, Earth-frame acceleration, turns through
        the delay, climb rate); needs ``omega_max``.
    min_speed : float, optional
        Aircraft model: the slowest Earth speed (m/s); default ``leader_speed``.
    climb_rate : float, optional
        Aircraft model: the largest climb rate (m/s) for 3-D slots; default no limit.

    Examples
    --------
    Example 4 written out (``sdfast.load_mission`` reads the same from a file):

    >>> import sdfast
    >>> m = sdfast.Mission(slots=[[[0, 1000], [1000, 1000], [1000, 0]], [[0, -1000], [1000, -1000], [-1000, 0]]],
    ...                    commands=[1, 1, 2, 3], leader_speed=5.0, max_speed=20.0)
    >>> m.names, m.n_formations, m.scenario_count
    (('UAV 1', 'UAV 2'), 3, 36)
    """

    slots: np.ndarray
    leader_speed: float
    max_speed: float
    commands: tuple[int, ...]
    starts: tuple[int, ...] | None = None
    acceleration: float | None = None
    names: tuple[str, ...] = field(default=())
    standby: str = "distance"
    idle_time: float | None = None
    return_speed: float | str | None = None
    aircraft: Aircraft | None = None
    markov: MarkovSpec | None = None
    safety_distance: float | None = None
    tracking_margin: float | None = None
    assignment: str = "fixed"
    formation_names: tuple[str, ...] = field(default=())
    omega_max: float | None = None
    heading: str = "matched"
    delay: float = 0.0
    model: str = "thesis"
    min_speed: float | None = None
    climb_rate: float | None = None

    def __post_init__(self) -> None:
        try:
            raw = np.asarray(self.slots)
            if raw.dtype.kind == "c":
                raise MissionError("slots: expected real coordinates, got complex numbers")
            slots = raw.astype(float)
        except OverflowError:
            raise MissionError("slots: a coordinate is beyond the float range (about 1.8e308)") from None
        except (TypeError, ValueError):
            raise MissionError("slots: expected an array of numbers of shape (N, M, D)") from None
        if slots.ndim != 3 or 0 in slots.shape or slots.shape[2] not in (2, 3):
            raise MissionError(f"slots: expected shape (N UAVs, M formations, D = 2 or 3), got {slots.shape}")
        if not np.all(np.isfinite(slots)):
            raise MissionError("slots: contain NaN or infinity")
        n, m, _ = slots.shape
        set_ = object.__setattr__
        set_(self, "slots", slots)
        set_(self, "leader_speed", _number(self.leader_speed, "leader_speed"))
        set_(self, "max_speed", _number(self.max_speed, "max_speed", positive=True))
        if self.acceleration is not None:
            set_(self, "acceleration", _number(self.acceleration, "acceleration", positive=True))
        try:  # the core's own check of the speeds (max_speed > leader_speed)
            move_time(np.zeros(1), leader_speed=self.leader_speed, max_speed=self.max_speed, acceleration=self.acceleration)
        except SdfastError as exc:
            raise MissionError(str(exc)) from None
        set_(self, "commands", _int_list(self.commands, "commands", m))
        if self.starts is not None:
            set_(self, "starts", tuple(sorted(set(_int_list(self.starts, "starts", m)))))
        set_(self, "names", _labels(self.names, "names", n, "UAV"))
        set_(self, "formation_names", _labels(self.formation_names, "formation_names", m, "formation"))
        if self.assignment not in ASSIGNMENT_CHOICES:
            raise MissionError(f"assignment: expected one of {', '.join(ASSIGNMENT_CHOICES)}, got {self.assignment!r}")
        if self.standby not in STANDBY_CHOICES:
            raise MissionError(f"standby: expected one of {', '.join(STANDBY_CHOICES)}, got {self.standby!r}")
        if self.idle_time is not None:
            set_(self, "idle_time", _number(self.idle_time, "idle_time"))
        if self.safety_distance is not None:
            set_(self, "safety_distance", _number(self.safety_distance, "safety_distance", positive=True))
        if self.tracking_margin is not None:
            set_(self, "tracking_margin", _number(self.tracking_margin, "tracking_margin"))
        if self.aircraft is not None and not isinstance(self.aircraft, Aircraft):
            raise MissionError(f"aircraft: expected an sdfast.Aircraft, got {type(self.aircraft).__name__}")
        if self.markov is not None:
            if not isinstance(self.markov, MarkovSpec):
                raise MissionError(f"markov: expected an sdfast.MarkovSpec, got {type(self.markov).__name__}")
            if self.markov.transition.shape[0] != m:
                raise MissionError(
                    f"markov.transition: expected {m} x {m} (one row per formation), got {self.markov.transition.shape}"
                )
        self._check_turns()
        rs = self.return_speed
        if isinstance(rs, str):
            if rs != "optimal":
                raise MissionError(f"return_speed: expected a speed or \"optimal\", got {rs!r}")
            if self.aircraft is None:
                raise MissionError("return_speed: \"optimal\" needs the [aircraft] table (it minimizes energy)")
        elif rs is not None:
            v = _number(rs, "return_speed", positive=True)
            if not self.leader_speed < v <= self.max_speed:
                raise MissionError(
                    f"return_speed: must be in (leader_speed, max_speed] = ({self.leader_speed:g}, {self.max_speed:g}], got {rs}"
                )
            set_(self, "return_speed", v)

    def _check_turns(self) -> None:
        set_ = object.__setattr__
        if self.model not in MODEL_CHOICES:
            raise MissionError(f"model: expected one of {', '.join(MODEL_CHOICES)}, got {self.model!r}")
        aircraft = self.model == "aircraft"
        for name in ("min_speed", "climb_rate"):
            value = getattr(self, name)
            if value is not None:
                if not aircraft:
                    raise MissionError(f'{name}: describes the aircraft model; set model = "aircraft" too')
                set_(self, name, _number(value, name, positive=name == "climb_rate"))
        if aircraft:
            if self.omega_max is None:
                raise MissionError('model: "aircraft" needs omega_max (the turn-rate limit, rad/s)')
            if self.min_speed is not None and not self.min_speed <= self.max_speed:
                raise MissionError(f"min_speed: must be <= max_speed ({self.max_speed:g}), got {self.min_speed:g}")
        if self.heading not in HEADINGS:
            raise MissionError(f"heading: expected one of {', '.join(HEADINGS)}, got {self.heading!r}")
        set_(self, "delay", _number(self.delay, "delay"))
        if self.omega_max is None:
            if self.heading != "matched" or self.delay != 0.0:
                raise MissionError("omega_max: heading and delay describe turns; give omega_max too")
            return
        set_(self, "omega_max", _number(self.omega_max, "omega_max", positive=True))
        if aircraft:
            # The aircraft model prices 3-D slots, acceleration, free heading and assignment.
            return
        if self.slots.shape[2] != 2:
            raise MissionError("omega_max: turn-aware times need 2-D slots")
        # Not yet turn-aware: these would price or screen straight flights beside turning ones.
        if self.acceleration is not None:
            raise MissionError("omega_max: turn-aware times do not combine with acceleration yet")
        if self.return_speed == "optimal":
            raise MissionError('omega_max: turn-aware times do not combine with return_speed = "optimal" yet')
        if self.assignment != "fixed":
            raise MissionError("omega_max: turn-aware times do not combine with assignment yet")

    # ------------------------------------------------------------------ loading

    @classmethod
    def from_toml(cls, path: str | Path) -> Mission:
        """Load a mission file; errors name the field, as ``uav[1].slots[2]: ...``."""
        data = read_mission_file(path)
        if is_continuous(data):
            raise MissionError(
                f"{path}: its slots are regions or a family: load it with sdfast.ContinuousMission.from_toml"
            )
        return cls.from_dict(data)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Mission:
        """Build from the parsed contents of a mission file."""
        refuse_unrepresentable(data)
        unknown = sorted(set(data) - _KEYS)
        if unknown:
            raise MissionError(f"{unknown[0]}: unknown key (expected {', '.join(sorted(_KEYS))})")
        for key in ("leader_speed", "max_speed", "commands"):
            if key not in data:
                raise MissionError(f"{key}: missing")
        if "formation" in data:
            slots_array, names, fnames = _from_formations(data)
        else:
            if "uav" not in data:
                raise MissionError("uav: missing (give [[uav]] tables with slots, or [[formation]] tables)")
            slots_array, names = _from_uavs(data["uav"])
            fnames = []
        aircraft = data.get("aircraft")
        if aircraft is not None:
            if not isinstance(aircraft, dict):
                raise MissionError("aircraft: expected a table")
            try:
                aircraft = Aircraft.from_dict(aircraft)
            except (TypeError, ValueError) as exc:
                raise MissionError(str(exc)) from None
        markov = data.get("markov")
        if markov is not None:
            markov = MarkovSpec.from_dict(markov)
        return cls(
            slots=slots_array,
            leader_speed=data["leader_speed"],
            max_speed=data["max_speed"],
            commands=tuple(data["commands"]) if isinstance(data["commands"], list) else data["commands"],
            starts=tuple(data["starts"]) if isinstance(data.get("starts"), list) else data.get("starts"),
            acceleration=data.get("acceleration"),
            names=tuple(names),
            standby=data.get("standby", "distance"),
            idle_time=data.get("idle_time"),
            return_speed=data.get("return_speed"),
            aircraft=aircraft,
            markov=markov,
            safety_distance=data.get("safety_distance"),
            tracking_margin=data.get("tracking_margin"),
            assignment=data.get("assignment", "fixed"),
            formation_names=tuple(fnames),
            omega_max=data.get("omega_max"),
            heading=data.get("heading", "matched"),
            delay=data.get("delay", 0.0),
            model=data.get("model", "thesis"),
            min_speed=data.get("min_speed"),
            climb_rate=data.get("climb_rate"),
        )

    # ------------------------------------------------------------------ derived values

    @property
    def n_uavs(self) -> int:
        return self.slots.shape[0]

    @property
    def n_formations(self) -> int:
        return self.slots.shape[1]

    @property
    def weights(self) -> np.ndarray:
        """Probability of each formation being commanded: ``q_j = n_j / L``."""
        counts = np.bincount(np.asarray(self.commands) - 1, minlength=self.n_formations)
        return counts / len(self.commands)

    @property
    def scenario_count(self) -> int:
        return count_scenarios(self.commands, self.starts, n_formations=self.n_formations)


def _from_uavs(uavs: Any) -> tuple[np.ndarray, list[str]]:
    """Slots (N, M, D) and names from ``[[uav]]`` tables, each with one slot per formation."""
    if not isinstance(uavs, list) or not uavs:
        raise MissionError("uav: expected at least one [[uav]] table")
    slots, names = [], []
    shape: tuple[int, int] | None = None
    for i, uav in enumerate(uavs):
        if not isinstance(uav, dict):
            raise MissionError(f"uav[{i}]: expected a table")
        extra = sorted(set(uav) - _UAV_KEYS)
        if extra:
            hint = ""
            if extra[0] in _KEYS:  # TOML puts keys written after a [[uav]] header inside that table
                hint = f"; {extra[0]} is a top-level key: write it before the first [[uav]] table"
            raise MissionError(f"uav[{i}].{extra[0]}: unknown key (expected name, slots){hint}")
        name = uav.get("name", f"UAV {i + 1}")
        if not isinstance(name, str):
            raise MissionError(f"uav[{i}].name: expected a string")
        rows = uav.get("slots")
        if not isinstance(rows, list) or not rows:
            raise MissionError(f"uav[{i}].slots: expected a list of slots, one per formation")
        if shape is None:
            first = rows[0]
            if not isinstance(first, list) or len(first) not in (2, 3):
                raise MissionError(f"uav[{i}].slots[0]: expected 2 or 3 numbers")
            shape = (_formation_count(uavs), len(first))
        if len(rows) != shape[0]:
            raise MissionError(
                f"uav[{i}].slots: {len(rows)} slots, but the mission has {shape[0]} formations "
                "(one slot per formation for every UAV)"
            )
        slots.append(_points(rows, f"uav[{i}].slots", shape[1]))
        names.append(name)
    return np.array(slots, dtype=float), names


def _points(rows: Any, where: str, d: int | None) -> list[list[float]]:
    """A list of points of 2 or 3 finite numbers (all of dimension ``d`` when given)."""
    if not isinstance(rows, list) or not rows:
        raise MissionError(f"{where}: expected a list of points")
    for j, row in enumerate(rows):
        want = d if d is not None else len(row) if isinstance(row, list) else 0
        if not isinstance(row, list) or len(row) != want or want not in (2, 3):
            got = len(row) if isinstance(row, list) else type(row).__name__
            raise MissionError(f"{where}[{j}]: expected {d or '2 or 3'} numbers, got {got}")
        for c, v in enumerate(row):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
                raise MissionError(f"{where}[{j}][{c}]: expected a finite number, got {v!r}")
        d = want
    return rows


def _from_formations(data: dict[str, Any]) -> tuple[np.ndarray, list[str], list[str]]:
    """Slots (N, M, D), UAV names and formation names from ``[[formation]]`` tables of N
    points each (formation j's point i is UAV i's slot under the fixed assignment)."""
    forms = data["formation"]
    if not isinstance(forms, list) or not forms:
        raise MissionError("formation: expected at least one [[formation]] table")
    points: list[list[list[float]]] = []
    fnames: list[str] = []
    for j, form in enumerate(forms):
        if not isinstance(form, dict):
            raise MissionError(f"formation[{j}]: expected a table")
        extra = sorted(set(form) - _FORMATION_KEYS)
        if extra:
            hint = f"; {extra[0]} is a top-level key: write it before the first [[formation]] table" if extra[0] in _KEYS else ""
            raise MissionError(f"formation[{j}].{extra[0]}: unknown key (expected name, slots){hint}")
        name = form.get("name", f"formation {j + 1}")
        if not isinstance(name, str):
            raise MissionError(f"formation[{j}].name: expected a string")
        rows = _points(form.get("slots"), f"formation[{j}].slots", len(points[0][0]) if points else None)
        if points and len(rows) != len(points[0]):
            raise MissionError(f"formation[{j}].slots: {len(rows)} slots, but formation[0] has {len(points[0])} (one per UAV)")
        points.append(rows)
        fnames.append(name)
    n = len(points[0])
    uavs = data.get("uav")
    if uavs is not None:
        if not isinstance(uavs, list) or not all(isinstance(u, dict) for u in uavs):
            raise MissionError("uav: expected [[uav]] tables")
        for i, u in enumerate(uavs):
            if "slots" in u:
                raise MissionError(f"uav[{i}].slots: with [[formation]] tables the slots are the formations'; give names only")
            if set(u) - {"name"}:
                raise MissionError(f"uav[{i}].{sorted(set(u) - {'name'})[0]}: unknown key (expected name)")
        names = [u.get("name", f"UAV {i + 1}") for i, u in enumerate(uavs)]
    else:
        count = data.get("uavs", n)
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            raise MissionError(f"uavs: expected a number of UAVs >= 1, got {count!r}")
        names = [f"UAV {i + 1}" for i in range(count)]
    if len(names) != n:
        raise MissionError(f"uavs: {len(names)} UAVs, but each formation has {n} slots (one per UAV)")
    slots = np.array(points, dtype=float).transpose(1, 0, 2)  # (M, N, D) -> (N, M, D)
    return slots, names, fnames


#: Mission files larger than this are refused before they are read.
MAX_FILE_BYTES = 64 * 1024 * 1024


def read_mission_file(path: str | Path) -> dict[str, Any]:
    """The parsed TOML of a mission file, or a MissionError naming the file."""
    p = Path(path)
    try:
        size = p.stat().st_size
        if size > MAX_FILE_BYTES:
            raise MissionError(f"{path}: {size:,} bytes is not a mission file (at most {MAX_FILE_BYTES:,})")
        raw = p.read_bytes()
    except OSError as exc:
        raise MissionError(f"{path}: cannot read the mission file ({exc.strerror or exc})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise MissionError(f"{path}: not UTF-8 text (byte {exc.start} is {raw[exc.start]:#04x})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise MissionError(f"{path}: not valid TOML ({exc})") from None
    except RecursionError:
        raise MissionError(f"{path}: nested too deeply to be a mission file") from None


def refuse_unrepresentable(value: Any, where: str = "") -> None:
    """Refuse an integer anywhere in parsed mission data that float64 cannot hold (TOML
    integers have any size), naming its field as ``uav[0].slots[1][0]``: every number of a
    mission is used as a float or a count."""
    if isinstance(value, dict):
        for key, v in value.items():
            refuse_unrepresentable(v, f"{where}.{key}" if where else str(key))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            refuse_unrepresentable(v, f"{where}[{i}]")
    elif isinstance(value, int) and not isinstance(value, bool) and abs(value) > _FLOAT_MAX_INT:
        raise MissionError(f"{where}: {short_integer(value)} is beyond the float range")


_FLOAT_MAX_INT = int(np.finfo(float).max)


def is_continuous(data: dict[str, Any]) -> bool:
    """Whether a parsed mission file draws its slots from regions or a family (a
    :class:`sdfast.ContinuousMission`) rather than listing them."""
    uavs = data.get("uav")
    regions = isinstance(uavs, list) and any(isinstance(u, dict) and "region" in u for u in uavs)
    return "family" in data or regions


def load_mission(path: str | Path) -> Mission:
    """Load a mission file (see :class:`Mission` and the README for the schema).

    Parameters
    ----------
    path : str or os.PathLike
        A TOML file (at most 64 MiB).

    Returns
    -------
    Mission

    Raises
    ------
    MissionError (a ValueError)
        A file that cannot be read or parsed, or a field that is missing or wrong (named with
        its array positions, as ``uav[1].slots[2]``).

    Examples
    --------
    >>> import sdfast
    >>> mission = sdfast.load_mission(sdfast.examples.path("example4"))
    >>> mission.commands, mission.leader_speed, mission.max_speed
    ((1, 1, 2, 3), 5.0, 20.0)
    """
    return Mission.from_toml(path)
