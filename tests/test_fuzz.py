"""Fuzz: every public function, one argument at a time replaced by a hostile value, with one
oracle: a result whose numbers are all finite, or a TypeError / ValueError whose message
starts with the name of an argument (``name:``, ``name[3]:``). Anything else (another
exception, a panic, an infinity or NaN passed off as an answer) fails.

Each test draws a number of cases per profile: about 4 x 10^3 inputs in all with the ``ci``
profile (10^4 under SDFAST_SLOW=1, as CI runs), 10^5 with ``thorough``. Every call runs in a child process (tests/sandbox.py): a
crash or a hang fails its test, with the input, instead of ending the run.
"""

import inspect
import json
import math
import os
import re
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import sdfast
from sandbox import Sandbox

PROFILE = os.environ.get("HYPOTHESIS_PROFILE", "ci")
# The README's command draws 120 inputs per entry point; CI (SDFAST_SLOW=1) draws 300.
EXAMPLES = {"ci": 300 if os.environ.get("SDFAST_SLOW") == "1" else 120, "dev": 100, "thorough": 7000}.get(PROFILE, 120)
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=PROFILE != "thorough",
                suppress_health_check=list(HealthCheck))  # fmt: skip

NAMED = re.compile(r"^[A-Za-z_][A-Za-z_0-9.]*(\[[^\]]*\])*(\.[A-Za-z_0-9]+)*:")

# Hostile values: numbers at and beyond the edges, wrong types, and arrays of every odd kind.
EDGE = [math.nan, math.inf, -math.inf, -0.0, 0.0, 5e-324, 1e-300, 1e300, -1e300, 1.7e308, 10**400, -(10**400),
        True, False, "3", "", b"x", 1j, None, object(), [], (), {}, [[]], [1, [2]], -1, 2**63, 10**6]  # fmt: skip
ARRAYS = [
    np.array([]), np.zeros((0, 2)), np.array(3.0), np.full((2, 2), np.nan), np.full((3, 2), np.inf),
    np.array([[1e308, -1e308], [1e308, 1e308]]), np.array([[5e-324, 0.0], [0.0, 5e-324]]),
    np.ones((2, 2), dtype=np.float16), np.ones((2, 2), dtype=">f8"), np.asfortranarray(np.ones((3, 2))),
    np.ones((4, 2))[::2], np.ones((2, 2), dtype=complex), np.array([["a", "b"]]), np.ones((1, 1, 1, 1, 1, 1, 1, 2)),
    np.array([[1, 2], [3]], dtype=object), np.ones((2, 2), dtype=bool),
]  # fmt: skip


def readonly(a):
    a = np.array(a, copy=True)
    a.flags.writeable = False
    return a


ARRAYS.append(readonly(np.ones((3, 2))))
TINY, HUGE = np.finfo(float).tiny, np.finfo(float).max
signed = lambda f: st.tuples(f, st.booleans()).map(lambda t: -t[0] if t[1] else t[0])  # noqa: E731
# Each class of hostile value by name: every argument of every call draws from all of them,
# and the run counts how many inputs each class drew (FUZZ_COUNTS=path writes them as JSON).
CLASSES = {
    "edge values": st.sampled_from(EDGE),
    "odd arrays": st.sampled_from(ARRAYS),
    "any float": st.floats(allow_nan=True, allow_infinity=True),
    "subnormal floats": signed(st.floats(min_value=5e-324, max_value=TINY, exclude_max=True)),
    "near-overflow floats": signed(st.floats(min_value=1e300, max_value=HUGE)),
    "integers": st.integers(min_value=-(10**30), max_value=10**30),
    "integers beyond 64 bits": signed(st.integers(min_value=2**63, max_value=2**300)),
    "numpy integers": st.sampled_from([np.int64(-1), np.int64(2**62), np.uint64(2**64 - 1), np.int32(7), np.int8(-3), np.bool_(True)]),
    "sizes out of proportion": st.sampled_from([10**7, 10**8, 10**9, 2**31, 2**32, 10**12, 2**40, 10**15]),
    "empty arrays": st.sampled_from([[], [[]], (), np.zeros(0), np.zeros((0, 2)), np.zeros((2, 0)), np.zeros((0, 0, 2)), np.zeros((0, 3, 3))]),
    # A zero-length core dimension behind a batch: (sets, M, 0), (sets, 0, D), (N, M, 0).
    "zero-length core dimensions": st.sampled_from([np.zeros((3, 2, 0)), np.zeros((1, 2, 0)), np.zeros((2, 0, 2)),
                                                    np.zeros((2, 3, 2, 0)), np.zeros((2, 1, 0)), np.zeros((4, 0))]),
    "float lists": st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=4),
}
SCALES = [5e-324, 1e-320, 1e-310, 1e-300, 1e150, 1e200, 1e300, 1e307]
DRAWN: Counter = Counter()


# Counts whose run time grows with them by design (a Monte Carlo of 10^12 draws is a long run
# the user asked for, not a hang): they draw every class but the sizes out of proportion,
# which are for the arguments whose memory or work must be refused up front.
RUN_LENGTHS = {"sample", "samples", "steps", "horizon", "max_scenarios", "max_rows", "formation_samples"}


def hostile_for(valid, key=""):
    """A hostile replacement of argument ``key`` whose valid value is ``valid``: any class, or
    for a numeric argument the valid value scaled to subnormal or near-overflow magnitudes."""
    classes = list(CLASSES.items())
    if key in RUN_LENGTHS:
        classes = [(n, s) for n, s in classes if n != "sizes out of proportion"]
        # Below a long run, or refused (beyond 64 bits).
        bounded = {
            "integers": st.integers(-(10**30), 10**6) | st.integers(2**64, 10**30),
            "numpy integers": st.sampled_from([np.int64(-1), np.int64(0), np.int32(7), np.int8(-3), np.bool_(True)]),
        }
        classes = [(n, bounded.get(n, s)) for n, s in classes]
    numeric = not isinstance(valid, (bool, str)) and valid is not None and _is_numeric(valid)
    if numeric:
        scaled = st.sampled_from(SCALES).map(lambda k: _scaled(valid, k))
        classes.append(("valid values scaled to extreme magnitudes", scaled))
    return st.one_of([s.map(lambda v, name=name: (name, v)) for name, s in classes])


def _scaled(valid, k):
    with np.errstate(over="ignore", under="ignore"):
        return np.asarray(valid, dtype=float) * k


def _is_numeric(value):
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return False
    return a.size > 0 and bool(np.all(np.isfinite(a)))


@pytest.fixture(scope="module", autouse=True)
def drawn_counts():
    """Write how many inputs each hostile class drew (FUZZ_COUNTS=path), after the module."""
    yield
    path = os.environ.get("FUZZ_COUNTS")
    if path:
        Path(path).write_text(json.dumps(dict(sorted(DRAWN.items())), indent=1))


SQ = [[0.0, 1000.0], [1000.0, 1000.0], [1000.0, 0.0]]
S = {"leader_speed": 5.0, "max_speed": 20.0}
C, C0 = np.ones((3, 3)) - np.eye(3), np.array([1.0, 2.0, 3.0])
MISSION = dict(slots=[SQ, [[0.0, -1000.0], [1000.0, -1000.0], [-1000.0, 0.0]]], commands=[1, 1, 2, 3], **S)

AIRCRAFT = {"weight": 40.0, "wing_area": 0.6, "air_density": 1.225, "cd0": 0.03, "span_efficiency": 0.9, "aspect_ratio": 8.0}
MARKOV = {"transition": [[0.2, 0.5, 0.3], [0.5, 0.2, 0.3], [0.4, 0.4, 0.2]], "steps": 4, "start": 1, "samples": 300}
MISSION_FIELDS = set(inspect.signature(sdfast.Mission).parameters)


def _on_mission(analysis, kwargs, aircraft=False, own=()):
    """``analysis(Mission(...), **rest)``: the mission's fields, its aircraft constants and
    Markov table built from the keywords of those names, the rest (and ``own``: the
    analysis' own arguments of a field's name) passed to the analysis."""
    fields = {k: v for k, v in kwargs.items() if k in MISSION_FIELDS and k not in own}
    taken = (MISSION_FIELDS - set(own)) | (set(AIRCRAFT) if aircraft else set()) | (set(MARKOV) if "transition" in kwargs else set())
    rest = {k: v for k, v in kwargs.items() if k not in taken}
    if aircraft:
        fields["aircraft"] = sdfast.Aircraft(**{k: kwargs[k] for k in AIRCRAFT})
    if "transition" in kwargs:
        fields["markov"] = sdfast.MarkovSpec(**{k: kwargs[k] for k in MARKOV})
    return analysis(sdfast.Mission(**fields), **rest)


# name -> (function, valid keyword arguments); positional arguments are given by keyword too.
CALLS = {
    "geometric_median": (sdfast.geometric_median, {"points": SQ, "weights": [0.5, 0.25, 0.25]}),
    "standby_point": (sdfast.standby_point, {"points": SQ, "weights": [0.5, 0.25, 0.25], "objective": "time", **S}),
    "formation_standby": (sdfast.formation_standby, {"slots": [SQ, SQ], "weights": [0.5, 0.25, 0.25], **S}),
    "move_time": (sdfast.move_time, {"displacements": [[1.0, 2.0]], "acceleration": None, **S}),
    "relative_speed": (sdfast.relative_speed, {"directions": [[1.0, 2.0]], **S}),
    "assign": (sdfast.assign, {"start": SQ, "target": SQ[::-1], "objective": "bottleneck", **S}),
    "evaluate_scenarios": (sdfast.evaluate_scenarios, {"transition_costs": C, "standby_costs": C0, "commands": [1, 2, 3], "bins": 8}),
    "count_scenarios": (sdfast.count_scenarios, {"commands": [1, 1, 2], "starts": [1, 2]}),
    "mean_tp": (sdfast.mean_tp, {"transition_costs": C, "commands": [1, 2, 3]}),
    "scenario_table": (sdfast.scenario_table, {"transition_costs": C, "standby_costs": C0, "commands": [1, 2, 3]}),
    "sufficient_speed": (sdfast.sufficient_speed, {"d_p": [2.0], "d_0": [1.0], "leader_speed": 5.0}),
    "integrate": (sdfast.integrate, {"state0": [0.0, 0.0, 0.0], "u": [0.1, 0.2], "dt": 0.5, "speed": 10.0, "delay": 0.3}),
    "integrate_kept": (sdfast.integrate, {"state0": [[0.0, 0.0, 0.0], [1.0, 2.0, 0.3]], "u": [[0.1, 0.2, -0.1], [0.0, 0.3, 0.2]],
                                          "dt": 0.5, "speed": 10.0, "delay": 0.3, "keep": 2, "out": np.empty((2, 2, 3))}),
    "integrate_times": (sdfast.integrate, {"state0": [0.0, 0.0, 0.0], "u": [0.1, 0.2, -0.1], "dt": 0.5, "speed": 10.0,
                                           "times": [0.0, 0.7, 1.5]}),
    "min_separation": (sdfast.min_separation, {"positions": [[[0.0, 0.0], [1.0, 1.0]], [[5.0, 0.0], [5.0, 1.0]]]}),
    "straight_separation": (sdfast.straight_separation, {"start": [[0.0, 0.0], [10.0, 0.0]], "end": [[10.0, 0.0], [0.0, 1.0]], "duration": [2.0, 2.0]}),
    "formation_visits": (sdfast.formation_visits, {"transition": [[0.2, 0.8], [0.6, 0.4]], "start": 1, "steps": 10**6}),
    "turn_time": (sdfast.turn_time, {"start": [0.0, 0.0], "target": [[-50.0, 30.0], [80.0, 0.0]], "omega_max": 0.5, "delay": 0.5, "heading": "matched", **S}),
    "turn_standby": (sdfast.turn_standby, {"points": SQ, "weights": [0.5, 0.25, 0.25], "omega_max": 0.5, "heading": "free", **S}),
    "density.polygon": (sdfast.density.polygon, {"vertices": SQ}),
    "density.gaussian": (sdfast.density.gaussian, {"mean": [1.0, 2.0], "sd": [3.0, 4.0], "lo": [-5.0, -5.0], "hi": [5.0, 5.0]}),
    "standby_for": (sdfast.standby_for, {"density": sdfast.density.box([0.0, 0.0], [1.0, 2.0]), "objective": "time", "tol": 1e-4, "max_level": 4, **S}),
    "evaluate_density": (sdfast.evaluate_density, {"density": sdfast.density.polygon(SQ), "start": [0.0, 0.0], "horizon": 3, "samples": 100, "seed": 1, **S}),
    "standby_for_family": (sdfast.standby_for_family, {"formations": sdfast.family(SQ, scale=(0.5, 1.5), rotation=(-0.2, 0.2)), "objective": "time", "samples": 500, "seed": 2, "formation_samples": 3, **S}),
    "evaluate_formation_density": (sdfast.evaluate_formation_density, {"densities": [sdfast.density.polygon(SQ), sdfast.density.box([0.0, 0.0], [5.0, 5.0])], "start": [[0.0, 0.0], [1.0, 1.0]], "horizon": 2, "samples": 100, "seed": 1, **S}),
    "evaluate_family": (sdfast.evaluate_family, {"formations": sdfast.family(SQ, scale=(0.5, 1.5), rotation=(-0.2, 0.2)), "start": SQ, "standby": SQ, "horizon": 3, "samples": 100, "seed": 1, **S}),
    "plan_switch": (sdfast.plan_switch, {"start": [0.0, 0.0], "target": [[-40.0, 30.0], [5.0, 0.6]], "leader_speed": 15.0,
                                         "max_speed": 25.0, "min_speed": 12.0, "acceleration": 2.0, "omega_max": 0.5,
                                         "delay": 0.2, "climb_rate": None, "heading": "matched"}),
    "deconflict": (sdfast.deconflict, {"start": [[-20.0, 0.0], [0.0, -20.0]], "target": [[20.0, 0.0], [0.0, 20.0]],
                                       "safety_distance": 10.0, "leader": False, **S}),
    "deconflict_aircraft": (sdfast.deconflict, {"start": [[-40.0, 20.0], [-40.0, -20.0]], "target": [[-70.0, -20.0], [-70.0, 20.0]],
                                                "safety_distance": 10.0, "leader_speed": 15.0, "max_speed": 25.0, "min_speed": 12.0,
                                                "acceleration": 2.0, "omega_max": 0.5, "delay": 0.2}),
    "Mission": (sdfast.Mission, MISSION),
    "power_required": (sdfast.power_required, {"speed": [5.0, 20.0], **AIRCRAFT}),
    "evaluate": (lambda **kw: _on_mission(sdfast.evaluate, kw), {**MISSION, "sample": 300, "seed": 1, "bins": 8, "tasks": 2}),
    "evaluate_exhaustive": (lambda **kw: _on_mission(sdfast.evaluate, kw), {**MISSION, "acceleration": 1.0, "max_scenarios": 100, "bins": 8}),
    "evaluate_idle": (lambda **kw: _on_mission(sdfast.evaluate_idle, kw), {**MISSION, "idle_time": 70.0, "bins": 8}),
    "evaluate_energy": (lambda **kw: _on_mission(sdfast.evaluate_energy, kw, aircraft=True), {**MISSION, **AIRCRAFT, "idle_time": 70.0}),
    "markov_report": (lambda **kw: _on_mission(sdfast.markov_report, kw), {**MISSION, **MARKOV}),
    "screen_collisions": (lambda **kw: _on_mission(sdfast.screen_collisions, kw), {**MISSION, "safety_distance": 100.0}),
    "scenario_rows": (lambda **kw: _on_mission(sdfast.scenario_rows, kw), {**MISSION, "max_rows": 1000}),
    "exact_mean_tp": (lambda **kw: _on_mission(sdfast.exact_mean_tp, kw), {**MISSION}),
    "simulate_scenario": (lambda **kw: _on_mission(sdfast.simulate_scenario, kw, own=("omega_max",)), {**MISSION, "start": 1, "sequence": [2, 3], "omega_max": 0.5, "dt": 0.05}),
    "ContinuousMission": (sdfast.ContinuousMission, {"leader_speed": 5.0, "max_speed": 20.0, "horizon": 3, "start": SQ,
                                                     "family": sdfast.family(SQ, scale=(0.5, 1.5)), "samples": 200}),
}


# Documented infinities: no speed guarantees the saving; a UAV's distance to itself.
INFINITE_ALLOWED = {"sufficient_speed"}


def check_result(value, where):
    """Every number in a result is finite (NaN only where a field is documented as undefined:
    None, or a NaN in a statistics array for an all-pathological set is not expected here)."""
    if isinstance(value, (bool, str, type(None), sdfast.Mission, sdfast.density.Density, sdfast.density.Family)):
        return
    if isinstance(value, (int, float, np.floating, np.integer)):
        assert math.isfinite(float(value)), f"{where}: {value!r} passed off as an answer"
        return
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "fc":
            assert np.all(np.isfinite(value)), f"{where}: non-finite values in {value!r}"
        return
    if isinstance(value, dict):
        for k, v in value.items():
            if k in ("gap",) and isinstance(v, float) and math.isnan(v):
                continue  # no certificate (documented), not an answer
            if k == "delta" and isinstance(v, np.ndarray):
                v = np.nan_to_num(v, nan=0.0)  # NaN in pathological rows (documented)
            check_result(v, f"{where}.{k}")
        return
    if isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            check_result(v, f"{where}[{i}]")
        return
    if isinstance(value, sdfast.Separation):
        off = ~np.eye(len(value.distance), dtype=bool)
        check_result(value.distance[off], f"{where}.distance")
        return
    if hasattr(value, "__dataclass_fields__"):
        for k in value.__dataclass_fields__:
            v = getattr(value, k)
            if v is None or (k.startswith("delta") and isinstance(v, float) and math.isnan(v)):
                continue
            if k == "min_separation" and v == math.inf:
                continue  # documented: no pair to separate
            if k == "simulated" and getattr(value, "arrived", True) is False:
                continue  # documented: inf for a flight that did not arrive in its time limit
            check_result(v, f"{where}.{k}")


# Names a message may start with beside the call's own arguments: the mission a call on a
# mission builds from its fields, and the aircraft and Markov tables built from theirs.
BUILT = {"mission", "aircraft", "markov"}


def argument_names(fn, kwargs):
    """The names an error of ``fn(**kwargs)`` may give: the arguments passed, the function's
    parameters and, for a call on a mission, what the call builds."""
    names = set(kwargs)
    try:
        names |= set(inspect.signature(fn).parameters)
    except (TypeError, ValueError):
        pass
    if names & MISSION_FIELDS:
        names |= BUILT | MISSION_FIELDS
    return names


def oracle(fn, kwargs, where):
    try:
        out = fn(**kwargs)
    except (TypeError, ValueError) as exc:
        assert NAMED.match(str(exc)), f"{where}: {type(exc).__name__} naming no argument: {exc}"
        # The argument named is one of this entry point's: a message naming another
        # function's argument (slots for a cost matrix) points the user the wrong way.
        named = re.match(r"[A-Za-z_][A-Za-z_0-9]*", str(exc)).group(0)
        allowed = argument_names(fn, kwargs)
        assert named in allowed, f"{where}: the message names {named!r}, not an argument of this call: {exc}"
        return
    if where.split("(")[0] in INFINITE_ALLOWED:
        out = np.where(np.isinf(out), 0.0, out)
    check_result(out, where)


@pytest.fixture(scope="module")
def sandbox():
    box = Sandbox()
    yield box
    box.close()


def api_call(name, kwargs, where):
    """The oracle on one call of a public function (run in the sandbox)."""
    oracle(CALLS[name][0], kwargs, where)


@pytest.mark.parametrize("name", sorted(CALLS))
@FUZZ
@given(data=st.data())
def test_one_hostile_argument(sandbox, name, data):
    valid = CALLS[name][1]
    key = data.draw(st.sampled_from(sorted(valid)), label="argument")
    kind, value = data.draw(hostile_for(valid[key], key), label="value")
    DRAWN[kind] += 1
    sandbox.call(__name__, "api_call", name, {**valid, key: value}, f"{name}({key}={value!r:.80})")


def test_the_sandbox_reports_crashes_and_hangs():
    box = Sandbox(timeout=2.0)
    try:
        with pytest.raises(AssertionError, match="died .*exit code"):
            box.call("os", "_exit", 3)
        with pytest.raises(AssertionError, match="a hang"):
            box.call("time", "sleep", 30)
        assert box.call("math", "sqrt", 4.0) == 2.0  # a fresh child after each
    finally:
        box.close()


def hog(megabytes, seconds):
    """Hold ``megabytes`` of touched memory for ``seconds`` (the sandbox's memory watch)."""
    import time

    block = np.ones(megabytes * 2**20 // 8)
    time.sleep(seconds)
    return float(block[-1])


def test_the_sandbox_reports_memory_out_of_proportion():
    box = Sandbox(timeout=20.0, memory_limit=400 * 2**20)
    try:
        assert box.call(__name__, "hog", 10, 0.0) == 1.0
        with pytest.raises(AssertionError, match=r"GiB resident, over the 0.390625 GiB limit"):
            box.call(__name__, "hog", 600, 5.0)  # caught while it holds the memory
        with pytest.raises(AssertionError, match=r"GiB resident, over"):
            box.call(__name__, "hog", 600, 0.0)  # the watch, or the call's peak if it was quicker
        assert box.call(__name__, "hog", 10, 0.0) == 1.0  # the peak is per call
    finally:
        box.close()


def test_the_valid_calls_succeed():
    for name, (fn, valid) in CALLS.items():
        check_result(fn(**valid), name)


# ---------------------------------------------------------------- mission files and the CLI

from sdfast import cli  # noqa: E402

GOOD_FILE = (sdfast.examples.path("example4")).read_bytes()
# Missions with slot regions or a family, with small Monte Carlo runs.
CONTINUOUS_FILES = [sdfast.examples.path(name).read_bytes().replace(b"samples = 100000", b"samples = 500")
                    for name in ("sector", "vfamily")]  # fmt: skip
FIELDS = ["leader_speed", "max_speed", "commands", "starts", "acceleration", "standby", "idle_time",
          "assignment", "safety_distance", "slots", "name", "horizon", "start", "samples", "seed", "region",
          "base", "scale", "rotation"]  # fmt: skip
TOML_VALUES = ["nan", "inf", "-1", "0", "1e400", '"x"', "true", "[]", "[[1, 2], [3]]", "{a = 1}", "1979-05-27",
               '"\\u00e9"', "[1, 2, 3]", "99999999999999999999",
               str(10**400), str(-(10**400)), f"[[0, {10**400}], [1, 2]]"]  # fmt: skip


@st.composite
def mutated_files(draw):
    text = draw(st.sampled_from([GOOD_FILE, *CONTINUOUS_FILES]))
    how = draw(st.sampled_from(["flip", "truncate", "field", "insert", "integer"]))
    if how == "flip":
        for _ in range(draw(st.integers(1, 4))):
            i = draw(st.integers(0, len(text) - 1))
            text = text[:i] + bytes([draw(st.integers(0, 255))]) + text[i + 1 :]
    elif how == "truncate":
        text = text[: draw(st.integers(0, len(text)))]
    elif how == "field":
        field, value = draw(st.sampled_from(FIELDS)), draw(st.sampled_from(TOML_VALUES))
        lines = [ln for ln in text.decode().splitlines() if not ln.startswith(field)]
        text = (f"{field} = {value}\n" + "\n".join(lines) + "\n").encode()
    elif how == "integer":
        # An integer literal anywhere (a slot coordinate, a vertex, a count) beyond the float
        # range: TOML integers have any size.
        numbers = list(re.finditer(rb"(?<![\w.])\d+(?![\w.])", text))
        if numbers:
            hit = numbers[draw(st.integers(0, len(numbers) - 1))]
            big = draw(st.sampled_from([10**400, -(10**400), 2**1024, 10**308 * 2]))
            text = text[: hit.start()] + str(big).encode() + text[hit.end() :]
    else:
        text = text + draw(st.sampled_from([b"\n[[uav]]\n", b"\nunknown = 1\n", b"\n[aircraft]\nmass = -1\n", b"\xff\xfe"]))
    return text


def cli_call(args, cwd):
    """``sdfast ARGS`` in ``cwd`` (run in the sandbox): the exit code and what went to stderr."""
    import contextlib
    import io

    err = io.StringIO()
    here = os.getcwd()
    os.chdir(cwd)  # what a command writes stays out of the tree
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            code = cli.main(args)
    except SystemExit as exc:  # --help and --version exit on their own
        code = "exit 0" if exc.code == 0 else f"exit {exc.code}"
    finally:
        os.chdir(here)
    return code, err.getvalue()


@FUZZ
@given(text=mutated_files(), command=st.sampled_from([["run"], ["run", "--sample", "100"], ["sweep", "--vary", "leader_speed=1,2"]]))
def test_mutated_mission_files(sandbox, tmp_path_factory, text, command):
    DRAWN["mission files"] += 1
    path = tmp_path_factory.mktemp("m") / "mission.toml"
    path.write_bytes(text)
    args = [command[0], str(path), *command[1:], "--json", str(path.with_suffix(".json"))]
    code, err = sandbox.call(__name__, "cli_call", args, str(path.parent))
    assert code in (0, 2), (code, err)
    if code == 2:
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("sdfast: error:"), err
    else:
        import json

        json.loads(path.with_suffix(".json").read_text())  # valid JSON: no NaN or Infinity


@FUZZ
@given(args=st.lists(st.sampled_from(["run", "simulate", "sweep", "example4", "--sample", "-1", "0", "1e300", "nan", "--dt",
                                      "--scenario", "1,2", "--vary", "x=1", "--json", "-", "--seed", "abc", "--max-scenarios",
                                      "--local-cluster", "--omega-max", "--delay", "inf", "--standby", "all", "--table",
                                      "--bins", "--workers", "--tasks", "--checkpoint", "10000000", "4294967296",
                                      "99999999999999999999999", "-99999999999999999999999"]),  # fmt: skip
                     max_size=6))
def test_command_lines(sandbox, tmp_path_factory, args):
    # Sizes through the command line: --sample, --bins, --max-scenarios, --workers, --tasks
    # with counts out of proportion and beyond 64 bits (runs of days, as --sample 10^14 is,
    # are the user's to ask for and not drawn here).
    DRAWN["command lines"] += 1
    code, err = sandbox.call(__name__, "cli_call", args, str(tmp_path_factory.mktemp("cwd")))
    assert code in (0, 2, "exit 0"), (args, code, err)
    if code == 2:
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("sdfast: error:"), (args, err)
