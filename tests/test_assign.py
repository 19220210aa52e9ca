"""Slot assignment against brute force over every permutation, scipy's linear_sum_assignment,
relabelling, batches, and bad input."""

import dataclasses
import itertools

import numpy as np
import pytest
import sdfast
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linear_sum_assignment

SPEEDS = {"leader_speed": 5.0, "max_speed": 20.0}


@st.composite
def problems(draw, max_n=7):
    n = draw(st.integers(1, max_n))
    d = draw(st.sampled_from([2, 3]))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    kind = draw(st.sampled_from(["random", "grid", "coincident", "collinear"]))
    if kind == "random":
        a, b = rng.uniform(-500, 500, (n, d)), rng.uniform(-500, 500, (n, d))
    elif kind == "grid":  # integer coordinates: many equal times
        a, b = rng.integers(-3, 4, (n, d)) * 100.0, rng.integers(-3, 4, (n, d)) * 100.0
    elif kind == "coincident":
        a = rng.uniform(-500, 500, (n, d))
        b = np.repeat(rng.uniform(-500, 500, (1, d)), n, axis=0)
    else:
        t = rng.uniform(-500, 500, (2 * n, 1))
        a, b = t[:n] * np.eye(d)[0], t[n:] * np.eye(d)[0]
    accel = draw(st.sampled_from([None, 3.0]))
    return a, b, accel


def costs(a, b, accel):
    d = b[None, :, :] - a[:, None, :]
    return sdfast.move_time(d, acceleration=accel, **SPEEDS)


def brute(c):
    n = len(c)
    perms = list(itertools.permutations(range(n)))
    makespan = [max(c[i, p[i]] for i in range(n)) for p in perms]
    total = [sum(c[i, p[i]] for i in range(n)) for p in perms]
    return perms, np.array(makespan), np.array(total)


@given(problems())
def test_bottleneck_and_sum_against_every_permutation(problem):
    a, b, accel = problem
    c = costs(a, b, accel)
    perms, makespan, total = brute(c)
    bott = sdfast.assign(a, b, acceleration=accel, objective="bottleneck", **SPEEDS)
    assert bott.makespan == makespan.min()  # the matrix's own value, exactly
    best = total[makespan == makespan.min()]
    assert bott.total == pytest.approx(best.min(), rel=1e-12, abs=1e-9)
    assert bott.total <= best.min() * (1 + 1e-12) + 1e-9  # never above a makespan-optimal sum
    ties = np.sum((makespan == makespan.min()) & (np.abs(total - best.min()) <= 1e-9 * max(1.0, best.min())))
    assert bott.unique == (ties == 1)
    summ = sdfast.assign(a, b, acceleration=accel, objective="sum", **SPEEDS)
    assert summ.total == pytest.approx(total.min(), rel=1e-12, abs=1e-9)
    assert summ.unique == (np.sum(np.abs(total - total.min()) <= 1e-9 * max(1.0, total.min())) == 1)
    near = np.abs(total - total.min()) <= 1e-9 * max(1.0, total.min())
    assert summ.makespan == makespan[near].min()  # ties on the sum: the least makespan
    rows, cols = linear_sum_assignment(c)
    assert summ.total == pytest.approx(c[rows, cols].sum(), rel=1e-12, abs=1e-9)
    # Reported times are the cost model's.
    np.testing.assert_array_equal(bott.times, c[np.arange(len(c)), bott.perm])
    assert sorted(bott.perm.tolist()) == list(range(len(c)))


@settings(max_examples=30, deadline=None)
@given(st.integers(24, 80), st.integers(0, 2**32 - 1), st.booleans())
def test_large_bottleneck_tie_breaks_against_scipy(n, seed, lattice):
    # From 24 UAVs on, the tie-break's few edges under the makespan are searched entry by
    # entry; its sum must be scipy's least sum over those edges, and uniqueness must hold on
    # lattices full of ties.
    rng = np.random.default_rng(seed)
    if lattice:
        a, b = rng.integers(0, 6, (n, 2)) * 100.0, rng.integers(0, 6, (n, 2)) * 100.0
    else:
        a, b = rng.uniform(-1000, 1000, (n, 2)), rng.uniform(-1000, 1000, (n, 2))
    c = costs(a, b, None)
    r = sdfast.assign(a, b, **SPEEDS)
    masked = np.where(c <= r.makespan, c, np.inf)
    rows, cols = linear_sum_assignment(masked)
    assert r.total == pytest.approx(masked[rows, cols].sum(), rel=1e-12, abs=1e-9)
    assert r.makespan == max(c[np.arange(n), r.perm]) and sorted(r.perm.tolist()) == list(range(n))
    assert not r.unique or not lattice or len({tuple(p) for p in a}) == n  # repeated points tie
    # The bottleneck itself: no assignment under it (scipy finds none below the makespan).
    below = np.where(c < r.makespan, c, np.inf)
    with pytest.raises(ValueError):
        linear_sum_assignment(below)
    # The sum objective breaks its ties by the makespan (the same search on the optimal edges).
    summ = sdfast.assign(a, b, objective="sum", **SPEEDS)
    rows, cols = linear_sum_assignment(c)
    assert summ.total == pytest.approx(c[rows, cols].sum(), rel=1e-12, abs=1e-9)
    assert summ.makespan <= c[rows, cols].max() * (1 + 1e-12) and summ.makespan >= r.makespan


@given(problems())
def test_capt_minimizes_squared_distances(problem):
    a, b, accel = problem
    sq = np.sum((b[None, :, :] - a[:, None, :]) ** 2, axis=-1)
    r = sdfast.assign(a, b, acceleration=accel, objective="capt", **SPEEDS)
    perms, _, _ = brute(sq)
    least = min(sum(sq[i, p[i]] for i in range(len(a))) for p in perms)
    assert sq[np.arange(len(a)), r.perm].sum() == pytest.approx(least, rel=1e-12, abs=1e-9)


def test_unique_and_ties():
    a = np.array([[0.0, 0.0], [0.0, 100.0]])
    two_same = np.array([[500.0, 50.0], [500.0, 50.0]])  # coincident slots: either UAV either slot
    for objective in ("bottleneck", "sum", "capt"):
        assert not sdfast.assign(a, two_same, objective=objective, **SPEEDS).unique
    apart = np.array([[0.0, 10.0], [0.0, 90.0]])
    r = sdfast.assign(a, apart, objective="sum", **SPEEDS)
    assert r.unique and r.perm.tolist() == [0, 1]


@given(problems(max_n=6), st.randoms(use_true_random=False))
def test_relabelling_uavs_or_slots_changes_nothing_but_labels(problem, rnd):
    a, b, accel = problem
    n = len(a)
    rows, cols = list(range(n)), list(range(n))
    rnd.shuffle(rows)
    rnd.shuffle(cols)
    base = sdfast.assign(a, b, acceleration=accel, **SPEEDS)
    moved = sdfast.assign(a[rows], b[cols], acceleration=accel, **SPEEDS)
    assert moved.makespan == base.makespan
    assert moved.total == pytest.approx(base.total, rel=1e-12, abs=1e-9)


def test_batches_equal_singles():
    rng = np.random.default_rng(5)
    a, b = rng.uniform(-300, 300, (4, 50, 8, 2)), rng.uniform(-300, 300, (4, 50, 8, 2))
    batch = sdfast.assign(a, b, **SPEEDS)
    assert batch.perm.shape == (4, 50, 8) and batch.makespan.shape == (4, 50)
    for k in [(0, 0), (3, 49), (2, 17)]:
        one = sdfast.assign(a[k], b[k], **SPEEDS)
        assert one.perm.tolist() == batch.perm[k].tolist() and one.makespan == batch.makespan[k]
    shared = sdfast.assign(a, b[0, 0], **SPEEDS)  # one formation for every start: broadcast
    assert shared.perm.shape == (4, 50, 8)
    serial = sdfast.assign(a, b, workers=1, **SPEEDS)
    np.testing.assert_array_equal(serial.perm, batch.perm)


def test_every_input_form_gives_the_fast_paths_answer():
    rng = np.random.default_rng(8)
    # Whole metres, so that float32 and int copies hold the same numbers.
    a, b = rng.integers(-300, 300, (8, 2)).astype(float), rng.integers(-300, 300, (8, 2)).astype(float)
    fast = sdfast.assign(a, b, leader_speed=5.0, max_speed=20.0)  # float64 arrays: straight to the core
    assert isinstance(fast, sdfast.AssignResult) and fast.objective == "bottleneck" and fast.perm.dtype == np.int64
    wide = np.repeat(a, 2, axis=1)[:, ::2]  # a non-contiguous view of the same numbers
    for start, target, speeds in [
        (a.tolist(), b.tolist(), SPEEDS),
        (wide, b, {"leader_speed": 5.0, "max_speed": 20.0}),
        (a.astype(np.float32), b.astype(np.int64), {"leader_speed": 5, "max_speed": 20}),
        (a[None], b[None], {"leader_speed": 5.0, "max_speed": 20.0}),
    ]:
        other = sdfast.assign(start, target, **speeds)
        assert np.array_equal(np.asarray(other.perm).reshape(-1), fast.perm)
        assert float(np.asarray(other.makespan).reshape(-1)[0]) == fast.makespan
    with pytest.raises(sdfast.SdfastError, match="target: expected N = 8 slots"):
        sdfast.assign(a, b[:7], leader_speed=5.0, max_speed=20.0)
    with pytest.raises(sdfast.SdfastError, match="max_speed"):
        sdfast.assign(a, b, leader_speed=5.0, max_speed=2.0)


@pytest.mark.parametrize(
    ("kwargs", "exc", "text"),
    [
        ({"start": np.zeros((3, 2)), "target": np.zeros((2, 2))}, ValueError, "target: expected N = 3 slots"),
        ({"start": np.zeros((0, 2)), "target": np.zeros((0, 2))}, ValueError, "N = 0"),
        ({"start": [[np.nan, 0.0]], "target": [[0.0, 0.0]]}, ValueError, "start: contains NaN"),
        ({"start": [[0.0, 0.0]], "target": [[0.0, 0.0]], "objective": "min"}, ValueError, "objective: expected one of"),
        ({"start": [[0.0, 0.0]], "target": [[0.0, 0.0]], "objective": 1}, TypeError, "objective"),
        ({"start": [0.0, 0.0], "target": [0.0, 0.0]}, ValueError, r"start: expected shape \(..., N, D\)"),
        ({"start": [[0.0, 0.0]], "target": [[0.0, 0.0]], "max_speed": 5.0}, ValueError, "max_speed: must exceed"),
    ],
)
def test_bad_input(kwargs, exc, text):
    args = {**SPEEDS, **kwargs}
    with pytest.raises(exc, match=text):
        sdfast.assign(args.pop("start"), args.pop("target"), **args)


# ---------------------------------------------------------------- missions with interchangeable UAVs

from sdfast import reference as ref  # noqa: E402
from sdfast.interchangeable import expected_makespan  # noqa: E402


@st.composite
def free_missions(draw):
    n, m = draw(st.integers(1, 3)), draw(st.integers(2, 3))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    slots = rng.integers(-5, 6, (n, m, 2)) * 200.0
    commands = tuple(draw(st.lists(st.integers(1, m), min_size=1, max_size=4)))
    objective = draw(st.sampled_from(["bottleneck", "sum", "capt"]))
    mission = sdfast.Mission(slots=slots, leader_speed=5.0, max_speed=20.0, commands=commands, assignment=objective)
    return mission, rng.uniform(-1000, 1000, (n, 2))


@given(free_missions())
def test_assigned_mission_costs_and_statistics_against_brute_force(case):
    mission, standby = case
    model = sdfast.assignment_costs(mission, standby=standby)
    c, c0 = ref.assigned_costs(mission.slots, standby, 5.0, 20.0, mission.assignment)
    np.testing.assert_allclose(model.transition[0], c, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(model.standby[0], c0, rtol=1e-12, atol=1e-9)
    stats = sdfast.evaluate(mission, model).formation
    starts = list(range(1, mission.n_formations + 1))
    tp, t0 = ref.scenario_times(c, c0, list(mission.commands), starts)
    assert stats.scenarios == len(tp) and stats.t0 == pytest.approx(t0, rel=1e-12, abs=1e-9)
    assert stats.tp_mean == pytest.approx(tp.mean(), rel=1e-12, abs=1e-9)
    regular = tp > 0
    if regular.any():
        assert stats.delta_avg == pytest.approx(np.mean(1 - t0 / tp[regular]), rel=1e-9, abs=1e-12)


@given(free_missions())
def test_the_standby_set_is_never_worse_than_the_fixed_points(case):
    mission, _ = case
    if mission.assignment != "bottleneck":
        return  # only the makespan-optimal assignment is never above the fixed labelling
    chosen = sdfast.standby_set(mission)
    q = mission.weights
    fixed = sdfast.formation_standby(mission.slots, q, leader_speed=5.0, max_speed=20.0)
    assert chosen.objective <= fixed.time * (1 + 1e-9) + 1e-9
    assert chosen.objective == pytest.approx(expected_makespan(mission, chosen.points)[0], rel=1e-12)
    assert chosen.objective == pytest.approx(min(chosen.starts.values()), rel=1e-12)


def test_the_standby_set_against_a_grid(capsys):
    # N = 2, M = 3: every labelling of every point pair on a 41 x 41 grid per UAV is too many;
    # a grid over both points at a coarse step, then the gap of the local search is printed.
    rng = np.random.default_rng(7)
    slots = rng.uniform(-800, 800, (2, 3, 2))
    mission = sdfast.Mission(slots=slots, leader_speed=5.0, max_speed=20.0, commands=(1, 2, 3), assignment="bottleneck")
    chosen = sdfast.standby_set(mission)
    axis = np.linspace(-1000, 1000, 17)
    grid = np.stack(np.meshgrid(axis, axis), -1).reshape(-1, 2)
    pairs = np.stack([np.repeat(grid, len(grid), axis=0), np.tile(grid, (len(grid), 1))], 1)  # (G^2, 2, 2)
    forms = slots.transpose(1, 0, 2)
    r = sdfast.assign(pairs[:, None], forms[None], leader_speed=5.0, max_speed=20.0)  # (G^2, 3)
    best_grid = float((r.makespan @ mission.weights).min())
    with capsys.disabled():
        print(f"\n  standby set: {chosen.objective:.3f} s, best of a 17 x 17 grid per UAV: {best_grid:.3f} s")
    assert chosen.objective <= best_grid * (1 + 1e-9)  # the grid's spacing is far coarser than the search


SHAPES = """
leader_speed = 5.0
max_speed = 20.0
commands = [1, 1, 2, 3]
assignment = "bottleneck"
[[formation]]
name = "column"
slots = [[0, 1000], [0, -1000]]
[[formation]]
slots = [[1000, -1000], [1000, 1000]]
[[formation]]
slots = [[1000, 0], [-1000, 0]]
"""


def test_formations_as_shapes_in_a_mission_file(tmp_path):
    path = tmp_path / "m.toml"
    path.write_text(SHAPES)
    m = sdfast.load_mission(path)
    assert m.assignment == "bottleneck" and m.n_uavs == 2 and m.n_formations == 3
    assert m.formation_names == ("column", "formation 2", "formation 3") and m.names == ("UAV 1", "UAV 2")
    np.testing.assert_array_equal(m.slots[:, 1], [[1000, -1000], [1000, 1000]])  # formation 2's points
    named = SHAPES.replace("[[formation]]", '[[uav]]\nname = "lead"\n[[uav]]\nname = "wing"\n[[formation]]', 1)
    path.write_text(named)
    assert sdfast.load_mission(path).names == ("lead", "wing")


@pytest.mark.parametrize(
    ("edit", "text"),
    [
        (lambda t: t.replace("[[0, 1000], [0, -1000]]", "[[0, 1000]]"), "formation[1].slots: 2 slots, but formation[0] has 1"),
        (lambda t: 'uavs = 3\n' + t, "uavs: 3 UAVs, but each formation has 2 slots"),
        (lambda t: t + 'uavs = 2\n', "formation[2].uavs: unknown key"),
        (lambda t: t.replace('assignment = "bottleneck"', 'assignment = "random"'), "assignment: expected one of fixed"),
        (lambda t: t.replace("[[formation]]", "[[uav]]\nslots = [[0, 0]]\n[[formation]]", 1), "uav[0].slots: with [[formation]] tables"),
        (lambda t: t.replace("[1000, 0], [-1000, 0]", "[1000, 0, 5], [-1000, 0, 5]"), "formation[2].slots[0]: expected 2 numbers, got 3"),
    ],
)
def test_formation_file_errors(tmp_path, edit, text):
    path = tmp_path / "m.toml"
    path.write_text(edit(SHAPES))
    with pytest.raises(sdfast.MissionError) as info:
        sdfast.load_mission(path)
    assert text in str(info.value)


def test_run_prints_and_writes_the_assignment(tmp_path):
    import json
    import subprocess
    import sys

    path = tmp_path / "m.toml"
    path.write_text(SHAPES)
    out = subprocess.run([sys.executable, "-m", "sdfast", "run", str(path), "--table"], capture_output=True, text=True).stdout
    report = sdfast.assignment_report(sdfast.load_mission(path))
    assert "interchangeable UAVs" in out and f"{100 * report.formation.delta_avg:.2f} %" in out
    assert f"{100 * report.fixed.delta_avg:.2f} %" in out and "2 -> 1" in out  # who goes where
    doc = json.loads(subprocess.run([sys.executable, "-m", "sdfast", "run", str(path), "--json", "-"], capture_output=True, text=True).stdout)
    a = doc["assignment"]
    assert a["objective"] == "bottleneck" and len(a["standby"]) == 2 and len(a["switches"]) == 6
    assert set(a["switches"][0]) == {"from", "to", "perm", "makespan"}
    assert a["formation"]["delta_avg"] == pytest.approx(report.formation.delta_avg)
    # Reassigning never costs the formation time on a switch: each makespan is at most the
    # fixed slots' (the bottleneck objective), so the mean t_p is not above the fixed one.
    assert report.formation.tp_mean <= report.fixed.tp_mean + 1e-9
    with pytest.raises(sdfast.MissionError, match="fixed slots"):
        sdfast.assignment_report(sdfast.load_mission(sdfast.examples.path("example4")))


def test_collision_screening_flies_the_assigned_switches():
    # Formation 2 is listed crosswise: with fixed slots the two UAVs cross at mid-switch.
    slots = np.array([[[0.0, 100.0], [500.0, -100.0]], [[0.0, -100.0], [500.0, 100.0]]])
    fixed = sdfast.Mission(slots=slots, leader_speed=5.0, max_speed=20.0, commands=(2,), starts=(1,), safety_distance=150.0)
    crossing = sdfast.screen_collisions(fixed)
    assert any(c.approach == 1 and c.separation < 1e-6 for c in crossing.conflicts)
    for objective in ("bottleneck", "capt"):
        free = sdfast.screen_collisions(dataclasses.replace(fixed, assignment=objective))
        pairs = [c for c in free.conflicts if c.approach == 1 and "leader" not in c.uavs]
        assert not pairs  # parallel flights, 200 m apart
        # Both start 100 m beside the leader, inside the 150 m: the leader is screened too.
        assert {c.uavs for c in free.conflicts if c.approach == 1} == {("UAV 1", "leader"), ("UAV 2", "leader")}
    both = sdfast.screen_collisions(dataclasses.replace(fixed, assignment="bottleneck"))
    assert both.by_objective == {"bottleneck": len(both.conflicts), "capt": len(sdfast.screen_collisions(dataclasses.replace(fixed, assignment="capt")).conflicts)}
    assert crossing.by_objective is None


def test_assigned_idle_time_from_nothing_to_long():
    mission = sdfast.load_mission(sdfast.examples.path("shapes"))
    sd = sdfast.standby_set(mission).points
    long = sdfast.evaluate(mission, sdfast.assignment_costs(mission, standby=sd)).formation
    none = sdfast.assignment_costs(mission, standby=sd, idle_time=0.0)
    np.testing.assert_allclose(none.standby[0], none.transition[0])  # no idle time: Approach 1
    assert sdfast.evaluate(mission, none).formation.delta_avg == pytest.approx(0.0, abs=1e-12)
    plenty = sdfast.evaluate(mission, sdfast.assignment_costs(mission, standby=sd, idle_time=1e4)).formation
    assert plenty.delta_avg == pytest.approx(long.delta_avg, rel=1e-9)  # every return arrives
    some = sdfast.evaluate(mission, sdfast.assignment_costs(mission, standby=sd, idle_time=20.0)).formation
    assert 0.0 < some.delta_avg < long.delta_avg


def test_mission_level_bad_input(tmp_path):
    shapes = sdfast.load_mission(sdfast.examples.path("shapes"))
    with pytest.raises(sdfast.SdfastError, match=r"standby: expected 2 points of D = 2"):
        sdfast.assignment_costs(shapes, standby=np.zeros((3, 2)))
    with pytest.raises(sdfast.SdfastError, match="standby: contains NaN"):
        sdfast.assignment_costs(shapes, standby=[[np.nan, 0.0], [0.0, 0.0]])
    fixed = dataclasses.replace(shapes, assignment="fixed")
    for call in (sdfast.standby_set, sdfast.assignment_costs):
        with pytest.raises(sdfast.MissionError, match="assignment: the mission keeps fixed slots"):
            call(fixed)
    (tmp_path / "file").write_text("")
    with pytest.raises(sdfast.SdfastError, match="directory: cannot make"):
        sdfast.examples.copy(tmp_path / "file")
