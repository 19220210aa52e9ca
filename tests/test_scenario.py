"""Move times, the scenario engine and missions: the thesis' numbers, the NumPy brute force,
the exact mean, Monte Carlo, and every error path."""

import dataclasses
import math
import os
from importlib import resources

import numpy as np
import pytest
import sdfast
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from sdfast import reference as ref

VL, VMAX = 5.0, 20.0


def example(name):
    with resources.as_file(resources.files("sdfast").joinpath("data", name)) as p:
        return sdfast.load_mission(p)


# ---------------------------------------------------------------- motion

vectors = hnp.arrays(np.float64, st.sampled_from([(2,), (3,)]), elements=st.floats(-1e3, 1e3)).filter(
    lambda v: np.linalg.norm(v) > 1e-3
)
speeds = st.tuples(st.floats(0.0, 30.0), st.floats(1.0, 50.0)).map(lambda t: (t[0], t[0] + t[1]))


@given(vectors, speeds)
def test_move_time_closed_form_matches_its_definition(d, sp):
    vl, vm = sp
    tau = sdfast.move_time(d, leader_speed=vl, max_speed=vm)
    assert tau == pytest.approx(ref.move_time(d, vl, vm), rel=1e-10)
    s = sdfast.relative_speed(d, leader_speed=vl, max_speed=vm)
    assert s == pytest.approx(ref.relative_speed(d, vl, vm), rel=1e-10)
    assert vm - vl - 1e-9 <= s <= vm + vl + 1e-9
    assert tau == pytest.approx(np.linalg.norm(d) / s, rel=1e-10)


@given(vectors, vectors, speeds, st.floats(0.01, 100))
def test_move_time_is_a_gauge(a, b, sp, c):
    """Positively homogeneous and convex (so subadditive); asymmetric unless d_x = 0."""
    if a.shape != b.shape:
        return
    vl, vm = sp
    tau = lambda d: float(sdfast.move_time(d, leader_speed=vl, max_speed=vm))
    assert tau(c * a) == pytest.approx(c * tau(a), rel=1e-10)
    assert tau(a + b) <= tau(a) + tau(b) + 1e-9 * (tau(a) + tau(b))
    if vl > 1e-3 and abs(a[0]) > 1e-3 * np.linalg.norm(a):
        assert (tau(a) < tau(-a)) == (a[0] < 0)  # ahead is slow, behind is fast


def test_move_time_special_cases():
    d = np.array([[3.0, 4.0], [0.0, 0.0], [0.0, 7.0]])
    np.testing.assert_allclose(sdfast.move_time(d, leader_speed=0.0, max_speed=5.0), [1.0, 0.0, 1.4])
    # Straight ahead at V_max - V_l, straight back at V_max + V_l.
    assert sdfast.move_time([150.0, 0.0], leader_speed=VL, max_speed=VMAX) == pytest.approx(10.0)
    assert sdfast.move_time([-250.0, 0.0, 0.0], leader_speed=VL, max_speed=VMAX) == pytest.approx(10.0)
    assert sdfast.move_time(np.zeros((2, 3, 2)), leader_speed=VL, max_speed=VMAX).shape == (2, 3)


@given(vectors, speeds, st.floats(0.05, 20.0))
def test_acceleration_profile(d, sp, a):
    vl, vm = sp
    t = float(sdfast.move_time(d, leader_speed=vl, max_speed=vm, acceleration=a))
    assert t == pytest.approx(ref.move_time(d, vl, vm, a), rel=1e-10)
    assert t >= float(sdfast.move_time(d, leader_speed=vl, max_speed=vm)) * (1 - 1e-12)


@pytest.mark.parametrize(
    ("kwargs", "text"),
    [
        ({"leader_speed": 20.0, "max_speed": 20.0}, "max_speed: must exceed leader_speed"),
        ({"leader_speed": 25.0, "max_speed": 20.0}, "max_speed: must exceed leader_speed"),
        ({"leader_speed": -1.0, "max_speed": 20.0}, "leader_speed: must be finite and >= 0"),
        ({"leader_speed": float("nan"), "max_speed": 20.0}, "leader_speed"),
        ({"leader_speed": 5.0, "max_speed": float("nan")}, "max_speed"),
        ({"leader_speed": 5.0, "max_speed": 20.0, "acceleration": 0.0}, "acceleration: must be finite and > 0"),
        ({"leader_speed": 5.0, "max_speed": 20.0, "acceleration": -3.0}, "acceleration"),
    ],
)
def test_bad_speeds(kwargs, text):
    with pytest.raises(ValueError, match=text):
        sdfast.move_time([1.0, 2.0], **kwargs)


def test_bad_vectors():
    with pytest.raises(ValueError, match="directions: a zero vector"):
        sdfast.relative_speed([0.0, 0.0], leader_speed=VL, max_speed=VMAX)
    with pytest.raises(ValueError, match="displacements: contains NaN"):
        sdfast.move_time([np.nan, 0.0], leader_speed=VL, max_speed=VMAX)
    with pytest.raises(TypeError, match="displacements: expected real numbers"):
        sdfast.move_time(["a", "b"], leader_speed=VL, max_speed=VMAX)
    with pytest.raises(TypeError, match="max_speed: expected a real number"):
        sdfast.move_time([1.0, 0.0], leader_speed=VL, max_speed="20")
    with pytest.raises(ValueError, match="expected shape"):
        sdfast.move_time(3.0, leader_speed=VL, max_speed=VMAX)


# ---------------------------------------------------------------- the thesis' numbers (docs/model.md)

# Tables 3.2 and 3.3 of the thesis: t_p (s) by sequence, for starts 1, 2, 3.
TABLE_3_2 = {
    "1-3-2-1": (179.21, 219.21, 240.11), "1-3-1-2": (215.14, 255.14, 276.04), "1-1-3-2": (139.21, 179.21, 200.11),
    "1-1-2-3": (118.31, 158.31, 179.21), "1-2-3-1": (179.21, 219.21, 240.11), "1-2-1-3": (194.24, 234.24, 255.14),
    "2-1-3-1": (255.14, 188.47, 240.11), "2-1-1-3": (194.24, 127.57, 179.21), "2-3-1-1": (179.21, 112.54, 164.18),
    "3-1-2-1": (255.14, 219.21, 167.57), "3-1-1-2": (215.14, 179.21, 127.57), "3-2-1-1": (179.21, 143.28, 91.64),
}  # fmt: skip
TABLE_3_3 = {
    "1-3-2-1": (246.08, 286.08, 333.65), "1-3-1-2": (215.14, 255.14, 302.71), "1-1-3-2": (206.08, 246.08, 293.65),
    "1-1-2-3": (158.51, 198.51, 246.08), "1-2-3-1": (246.08, 286.08, 333.65), "1-2-1-3": (167.57, 207.57, 255.14),
    "2-1-3-1": (255.14, 188.47, 333.65), "2-1-1-3": (167.57, 100.9, 246.08), "2-3-1-1": (246.08, 179.41, 324.59),
    "3-1-2-1": (255.14, 286.08, 194.24), "3-1-1-2": (215.14, 246.08, 154.24), "3-2-1-1": (246.08, 277.02, 185.18),
}  # fmt: skip
# Delta_time columns of Tables 3.5 (UAV #2) and 3.7 (UAV #3).
TABLE_3_5 = {
    "1-3-2-1": (0.13935, 0.2964, 0.35765), "1-3-1-2": (0.28309, 0.39548, 0.44126), "1-1-3-2": (-0.10794, 0.13935, 0.22925),
    "1-1-2-3": (-0.30371, 0.025707, 0.13935), "1-2-3-1": (0.13935, 0.2964, 0.35765), "1-2-1-3": (0.20593, 0.34153, 0.39548),
    "2-1-3-1": (0.39548, 0.18165, 0.35765), "2-1-1-3": (0.20593, -0.20904, 0.13935), "2-3-1-1": (0.13935, -0.37047, 0.06058),
    "3-1-2-1": (0.39548, 0.2964, 0.079569), "3-1-1-2": (0.28309, 0.13935, -0.20904), "3-2-1-1": (0.13935, -0.076475, -0.68308),
}  # fmt: skip
TABLE_3_7 = {
    "1-3-2-1": (0.48159, 0.55407, 0.61765), "1-3-1-2": (0.40704, 0.5, 0.57857), "1-1-3-2": (0.38097, 0.48159, 0.56557),
    "1-1-2-3": (0.19519, 0.35736, 0.48159), "1-2-3-1": (0.48159, 0.55407, 0.61765), "1-2-1-3": (0.23871, 0.38541, 0.5),
    "2-1-3-1": (0.5, 0.32314, 0.61765), "2-1-1-3": (0.23871, -0.26428, 0.48159), "2-3-1-1": (0.48159, 0.28896, 0.60698),
    "3-1-2-1": (0.5, 0.55407, 0.34322), "3-1-1-2": (0.40704, 0.48159, 0.17289), "3-2-1-1": (0.48159, 0.53949, 0.31109),
}  # fmt: skip


def test_example_4_tables_3_2_to_3_7():
    table = sdfast.scenario_rows(example("example4.toml"))
    seen = 0
    for start, seq, tp, delta in zip(table["start"], table["sequence"], table["tp"], table["delta"]):
        key = "-".join(map(str, seq))
        for uav, (tps, deltas) in enumerate(((TABLE_3_2, TABLE_3_5), (TABLE_3_3, TABLE_3_7))):
            assert tp[uav] == pytest.approx(tps[key][start - 1], abs=0.006), (uav, start, key)
            assert delta[uav] == pytest.approx(deltas[key][start - 1], abs=6e-5), (uav, start, key)
        seen += 1
    assert seen == 36


def test_example_4_summary():
    mission = example("example4.toml")
    assert mission.scenario_count == 36
    np.testing.assert_array_equal(sdfast.standby_points(mission), [[0, 1000], [0, -1000]])
    res = sdfast.evaluate(mission)
    (u2, u3), form = res.uavs, res.formation
    assert round(u2.stats.t0, 3) == 154.237 and round(u3.stats.t0, 2) == 127.57
    assert round(100 * u2.stats.delta_avg, 2) == 13.99 and round(100 * u3.stats.delta_avg, 2) == 42.90
    assert u2.stats.scenarios == 36 and u2.stats.pathological == 0
    # The formation waits for its last UAV: never faster than any of its UAVs.
    assert form.t0 >= max(u2.stats.t0, u3.stats.t0) and form.tp_mean >= max(u2.stats.tp_mean, u3.stats.tp_mean)


@pytest.mark.parametrize(
    ("accel", "expected"),
    [
        (None, [(352.75, 194.24, 44.9), (285.88, 167.57, 41.4)]),
        (3.0, [(378.95, 212.95, 43.81), (311.05, 188.64, 39.35)]),
    ],
)
def test_example_3_with_and_without_acceleration(accel, expected):
    mission = dataclasses.replace(example("example3.toml"), acceleration=accel)
    table = sdfast.scenario_rows(mission)
    i = next(k for k, s in enumerate(table["sequence"]) if s.tolist() == [2, 3, 4, 1])
    for uav, (tp, t0, pct) in enumerate(expected):
        assert table["tp"][i, uav] == pytest.approx(tp, abs=0.006)
        assert table["t0"][uav] == pytest.approx(t0, abs=0.006)
        # The thesis rounds Delta from the rounded times.
        digits = 1 if pct in (44.9, 41.4) else 2
        assert round(100 * (round(tp, 2) - round(t0, 2)) / round(tp, 2), digits) == pct


def test_sufficient_speed_examples_1_and_2():
    slots = np.array([[0.0, 1000.0], [1000.0, 1000.0], [1000.0, 0.0]])
    dist = lambda a, b: float(np.linalg.norm(a - b))
    # Example 1: S = (3, 3, 2, 1) with the SD point at the (equal-weight) geometric median.
    sd = sdfast.geometric_median(slots).x
    d_p = sum(dist(slots[a - 1], slots[b - 1]) for a, b in [(3, 3), (3, 2), (2, 1)])
    d_0 = sum(dist(slots[b - 1], sd) for b in (3, 2, 1))
    assert round(float(sdfast.sufficient_speed(d_p, d_0, leader_speed=5.0)), 2) == 288.48
    # Example 2: P3 = (500, 0), S = (2, 3, 2, 1, 1), SD = P1 (q_1 = 1/2).
    slots[2] = [500.0, 0.0]
    d_p = sum(dist(slots[a - 1], slots[b - 1]) for a, b in [(2, 3), (3, 2), (2, 1), (1, 1)])
    d_0 = sum(dist(slots[b - 1], slots[0]) for b in (3, 2, 1, 1))
    assert round(float(sdfast.sufficient_speed(d_p, d_0, leader_speed=5.0)), 2) == 23.94
    assert np.isinf(sdfast.sufficient_speed(1.0, 2.0, leader_speed=5.0))


def test_scenario_counts():
    assert sdfast.count_scenarios([1, 1, 2, 3]) == 36
    assert sdfast.count_scenarios([1, 2, 3]) == 18  # thesis Appendix A
    assert sdfast.count_scenarios([1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7]) == 681_080_400
    assert sdfast.count_scenarios(list(range(1, 41)), [1]) == math.factorial(40)
    assert sdfast.count_scenarios([1] * 20 + [2] * 20, [1, 2]) == 2 * math.comb(40, 20)


# ---------------------------------------------------------------- the engine against the brute force


@st.composite
def cost_problems(draw):
    m = draw(st.integers(1, 4))
    k = draw(st.integers(1, 3))
    commands = draw(st.lists(st.integers(1, m), min_size=1, max_size=6))
    starts = draw(st.none() | st.lists(st.integers(1, m), min_size=1, max_size=m))
    # Costs on a small grid with zeros, so ties and pathological scenarios occur.
    c = np.asarray(draw(hnp.arrays(np.int64, (k, m, m), elements=st.integers(0, 4))), dtype=float) * 10.0
    c0 = np.asarray(draw(hnp.arrays(np.int64, (k, m), elements=st.integers(0, 4))), dtype=float) * 10.0
    return c, c0, commands, starts


def check_delta_stats(st_, delta, regular):
    """Delta statistics and histogram (range -2..1) of one cost set against the brute force."""
    if not regular.any():
        assert st_.delta_avg is None and st_.delta_min is None
        return
    assert st_.delta_avg == pytest.approx(delta.mean(), abs=1e-12)
    assert st_.delta_min == pytest.approx(delta.min()) and st_.delta_max == pytest.approx(delta.max())
    counts, _ = np.histogram(delta, bins=st_.bin_edges)
    assert st_.histogram[0] == np.sum(delta < -2.0) and st_.histogram[-1] == np.sum(delta > 1.0)
    assert st_.histogram.sum() == regular.sum()
    # Bins agree but for values on a bin edge, where rounding may pick either side.
    on_edge = np.sum(np.min(np.abs(delta[:, None] - st_.bin_edges[None, :]), axis=1) < 1e-9)
    assert np.abs(st_.histogram[1:-1] - counts).sum() <= 2 * on_edge


@given(cost_problems())
def test_engine_matches_the_brute_force(problem):
    c, c0, commands, starts = problem
    m = c.shape[1]
    s = list(range(1, m + 1)) if starts is None else starts
    stats = sdfast.evaluate_scenarios(c, c0, commands, starts, bins=8, hist_range=(-2.0, 1.0))
    table = sdfast.scenario_table(c, c0, commands, starts)
    order = ref.scenarios(commands, s)
    assert [(a, tuple(b)) for a, b in zip(table["start"], table["sequence"])] == order
    assert sdfast.count_scenarios(commands, starts, n_formations=m) == len(order)
    for k, st_ in enumerate(stats.per_set()):
        tp, t0 = ref.scenario_times(c[k], c0[k], commands, s)
        np.testing.assert_allclose(table["tp"][:, k], tp)
        regular = tp > 0
        delta = (tp[regular] - t0) / tp[regular]
        assert st_.scenarios == len(tp) and st_.pathological == int(np.sum(~regular))
        assert st_.t0 == pytest.approx(t0)
        assert st_.tp_mean == pytest.approx(tp.mean()) and st_.tp_min == tp.min() and st_.tp_max == tp.max()
        assert st_.faster_share == pytest.approx(np.mean(t0 < tp))
        check_delta_stats(st_, delta, regular)
        assert sdfast.mean_tp(c[k], commands, starts) == pytest.approx(tp.mean(), rel=1e-12, abs=1e-12)


@given(cost_problems(), st.data())
def test_engine_with_approach_2_transition_costs_matches_the_brute_force(problem, data):
    c, _, commands, starts = problem
    k, m, _ = c.shape
    c0 = np.asarray(data.draw(hnp.arrays(np.int64, (k, m, m), elements=st.integers(0, 4))), dtype=float) * 10.0
    s = list(range(1, m + 1)) if starts is None else starts
    stats = sdfast.evaluate_scenarios(c, c0, commands, starts, bins=8, hist_range=(-2.0, 1.0))
    table = sdfast.scenario_table(c, c0, commands, starts)
    for j, st_ in enumerate(stats.per_set()):
        tp, t0 = ref.scenario_times(c[j], c0[j], commands, s)
        np.testing.assert_allclose(table["tp"][:, j], tp)
        np.testing.assert_allclose(table["t0"][:, j], t0)
        regular = tp > 0
        delta = (tp[regular] - t0[regular]) / tp[regular]
        np.testing.assert_allclose(table["delta"][regular, j], delta)
        assert st_.scenarios == len(tp) and st_.pathological == int(np.sum(~regular))
        assert st_.t0 == pytest.approx(t0.mean()) and (st_.t0_min, st_.t0_max) == (t0.min(), t0.max())
        assert st_.tp_mean == pytest.approx(tp.mean()) and st_.tp_min == tp.min() and st_.tp_max == tp.max()
        assert st_.faster_share == pytest.approx(np.mean(t0 < tp))
        check_delta_stats(st_, delta, regular)
    # A matrix whose rows repeat the standby vector is the vector case.
    vec = c0[:, 0, :]
    same = sdfast.evaluate_scenarios(c, np.repeat(vec[:, None, :], m, axis=1), commands, starts)
    for a, b in zip(same.per_set(), sdfast.evaluate_scenarios(c, vec, commands, starts).per_set()):
        assert a.t0 == pytest.approx(b.t0) and a.scenarios == b.scenarios
        if b.delta_avg is not None:
            assert a.delta_avg == pytest.approx(b.delta_avg, abs=1e-12)


def test_monte_carlo_with_approach_2_transition_costs():
    rng = np.random.default_rng(3)
    c, c0 = rng.uniform(0, 10, (2, 4, 4)), rng.uniform(0, 10, (2, 4, 4))
    commands = [1, 1, 2, 2, 3, 3, 4, 4, 1]
    exact = sdfast.evaluate_scenarios(c, c0, commands)
    mc = sdfast.evaluate_scenarios(c, c0, commands, sample=100_000, seed=1)
    for a, b in zip(mc.per_set(), exact.per_set()):
        assert not a.exact and abs(a.delta_avg - b.delta_avg) < 5 * a.delta_avg_se
        assert abs(a.tp_mean - b.tp_mean) < 5 * a.tp_mean_se


def test_exact_mean_without_enumeration_and_monte_carlo_error_bars():
    mission = example("example4.toml")
    exact = sdfast.evaluate(mission)
    np.testing.assert_allclose(sdfast.exact_mean_tp(mission), [u.stats.tp_mean for u in exact.uavs] + [exact.formation.tp_mean])
    mc = sdfast.evaluate(mission, sample=200_000, seed=7)
    assert mc.sampled and not mc.formation.exact
    for a, b in zip(mc.uavs + [mc.formation], exact.uavs + [exact.formation]):
        sa = a.stats if hasattr(a, "stats") else a
        sb = b.stats if hasattr(b, "stats") else b
        assert abs(sa.delta_avg - sb.delta_avg) < 5 * sa.delta_avg_se
        assert abs(sa.tp_mean - sb.tp_mean) < 5 * sa.tp_mean_se
    again = sdfast.evaluate(mission, sample=200_000, seed=7)
    assert again.formation.as_dict() == mc.formation.as_dict()
    assert sdfast.evaluate(mission, sample=200_000, seed=8).formation.delta_avg != mc.formation.delta_avg


def test_large_run_is_refused_with_the_count():
    c = np.ones((7, 7)) - np.eye(7)
    h = [1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7]
    with pytest.raises(ValueError, match="681080400 scenarios exceed max_scenarios=1000000: .*sample=N"):
        sdfast.evaluate_scenarios(c, np.ones(7), h, max_scenarios=1_000_000)
    sampled = sdfast.evaluate_scenarios(c, np.ones(7), h, sample=10_000)
    assert sampled.scenarios == 10_000 and sampled.delta_avg_se > 0
    assert sdfast.mean_tp(c, h) == pytest.approx(13 - 12 * 2 / 13 / 1, rel=0.2)


def test_progress_is_reported():
    calls = []
    c = np.arange(36.0).reshape(6, 6) % 7
    sdfast.evaluate_scenarios(c, np.ones(6), [1, 2, 3, 4, 5, 6, 6, 5], progress=lambda d, t: calls.append((d, t)))
    assert calls and calls[-1][0] == calls[-1][1] == sdfast.count_scenarios([1, 2, 3, 4, 5, 6, 6, 5])
    assert all(a[0] <= b[0] for a, b in zip(calls, calls[1:]))


@pytest.mark.parametrize(
    ("args", "kwargs", "exc", "text"),
    [
        ((np.ones((2, 2)), np.ones(2), [1, 3]), {}, ValueError, r"commands\[1\]: formation 3 does not exist"),
        ((np.ones((2, 2)), np.ones(2), [1, 2], [0]), {}, ValueError, r"starts\[0\]: formation 0 does not exist"),
        ((np.ones((2, 2)), np.ones(2), []), {}, ValueError, "commands: at least one"),
        ((np.ones((2, 2)), np.ones(2), "12"), {}, TypeError, "commands: expected a sequence"),
        ((np.ones((2, 2)), np.ones(2), [1, 1.5]), {}, TypeError, r"commands\[1\]"),
        ((np.ones((2, 3)), np.ones(2), [1]), {}, ValueError, "transition_costs: expected shape"),
        ((np.ones((2, 2)), np.ones(3), [1]), {}, ValueError, "standby_costs: expected shape"),
        ((-np.ones((2, 2)), np.ones(2), [1]), {}, ValueError, "transition_costs: every cost must be finite and >= 0"),
        ((np.ones((2, 2)), np.full(2, np.nan), [1]), {}, ValueError, "standby_costs: every cost"),
        ((np.ones((2, 2)), np.ones(2), [1]), {"bins": 0}, ValueError, "bins: expected 1..10,000,000 bins"),
        ((np.ones((2, 2)), np.ones(2), [1]), {"hist_range": (1, 0)}, ValueError, "hist_range"),
        ((np.ones((2, 2)), np.ones(2), [1]), {"sample": 0}, ValueError, "sample: expected a positive"),
        ((np.ones((2, 2)), np.ones(2), [1]), {"sample": 5, "seed": "x"}, TypeError, "seed: expected an integer"),
    ],
)
def test_bad_scenario_input(args, kwargs, exc, text):
    with pytest.raises(exc, match=text):
        sdfast.evaluate_scenarios(*args, **kwargs)


def test_table_refuses_too_many_rows():
    with pytest.raises(ValueError, match="exceed max_rows=10"):
        sdfast.scenario_table(np.ones((3, 3)), np.ones(3), [1, 2, 3], max_rows=10)


def _bits(stats: sdfast.ScenarioStats) -> list[bytes]:
    """Every field of a result as bytes: equal bits, not just equal values."""
    out = []
    for field in dataclasses.fields(stats):
        value = getattr(stats, field.name)
        out.append(field.name.encode() + np.asarray(value if value is not None else np.nan).tobytes())
    return out


def _assert_kernels_agree(run) -> None:
    """The default kernel and the reference (SDFAST_KERNEL=scalar) give the same bits."""
    columns = run()
    os.environ["SDFAST_KERNEL"] = "scalar"
    try:
        scalar = run()
    finally:
        del os.environ["SDFAST_KERNEL"]
    assert _bits(columns) == _bits(scalar)


@given(
    k=st.integers(1, 12),
    m=st.integers(2, 4),
    length=st.integers(2, 7),
    seed=st.integers(0, 2**32 - 1),
    zeros=st.floats(0.0, 0.5),
    window=st.sampled_from([(-1.0, 1.0, 40), (-0.1, 0.4, 7), (0.2, 0.2 + 1e-9, 5)]),
)
def test_columns_kernel_gives_the_scalar_bits(k, m, length, seed, zeros, window):
    # K cost sets with a standby vector go through the engine four at a time where the
    # processor has AVX2; SDFAST_KERNEL=scalar forces one at a time, the reference.
    rng = np.random.default_rng(seed)
    c = rng.uniform(0, 100, (k, m, m)) * (rng.random((k, m, m)) > zeros)
    c0 = rng.uniform(0, 100, (k, m)) * (rng.random((k, m)) > zeros)
    commands = [1 + i % m for i in range(length)]
    lo, hi, bins = window
    run = lambda: sdfast.evaluate_scenarios(c, c0, commands, bins=bins, hist_range=(lo, hi))  # noqa: E731
    _assert_kernels_agree(run)


@given(
    k=st.integers(1, 12),
    m=st.sampled_from([3, 4]),
    seed=st.integers(0, 2**32 - 1),
    spread=st.sampled_from([0.001, 0.1, 1.0, 10.0]),
    standby=st.floats(0.0, 3.0),
    window=st.sampled_from([(-1.0, 1.0, 1), (-1.0, 1.0, 3), (-1.0, 1.0, 40), (-0.5, 0.99, 2000),
                            (0.2, 0.2 + 1e-8, 50)]),
)
def test_columns_kernel_shortcuts_give_the_scalar_bits(k, m, seed, spread, standby, window):
    # Long runs (the last five of twelve commands: up to 60 orderings) with narrow or wide
    # spreads of t_p: runs in one bin or a few (counted by comparisons) or many (binned), at
    # the histogram's edges or inside, t_0 below, inside or above the run's t_p.
    rng = np.random.default_rng(seed)
    c = 10.0 + spread * rng.random((k, m, m))
    c0 = standby * 10.0 * (1.0 + spread * rng.random((k, m)))
    commands = [1 + i % m for i in range(12)]
    lo, hi, bins = window
    run = lambda: sdfast.evaluate_scenarios(c, c0, commands, bins=bins, hist_range=(lo, hi))  # noqa: E731
    _assert_kernels_agree(run)
