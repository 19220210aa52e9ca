"""Regression tests of input classes a hostile-input run found past the fuzz suite: Python
ints beyond 64 bits, requests whose memory is out of proportion, empty command lists,
messages naming an internal argument, and results that were not JSON-ready."""

import json

import numpy as np
import pytest

import sdfast

SQ = [[0.0, 1000.0], [1000.0, 1000.0], [1000.0, 0.0]]
S = {"leader_speed": 5.0, "max_speed": 20.0}


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: sdfast.geometric_median(SQ, max_iter=10**30), "max_iter: must be <= 4294967295, got an integer of 31 digits"),
        (lambda: sdfast.standby_point(SQ, [1, 1, 1], max_iter=2**32, **S), "max_iter: must be <= 4294967295"),
        (lambda: sdfast.count_scenarios([2, 2**64, 1]), "commands[1]: must be <= 9223372036854775807"),
        (lambda: sdfast.evaluate_scenarios(np.ones((3, 3)), np.ones(3), [1, 2, 3], sample=2**64), "sample: must be <="),
        (lambda: sdfast.evaluate_scenarios(np.ones((3, 3)), np.ones(3), [1, 2, 3], seed=-(2**70)), "seed: must be >="),
    ],
)
def test_python_ints_beyond_64_bits_are_refused_by_name(call, message):
    with pytest.raises(sdfast.SdfastError) as info:
        call()
    assert str(info.value).startswith(message), str(info.value)


def test_numpy_integers_pass_and_bools_are_refused():
    assert sdfast.geometric_median(SQ, max_iter=np.int64(50)).success
    with pytest.raises(TypeError, match="^max_iter: expected an integer, got bool"):
        sdfast.geometric_median(SQ, max_iter=True)


def test_histograms_out_of_proportion_are_refused_with_their_figure():
    with pytest.raises(sdfast.SdfastError, match=r"^bins: 10,000,000 bins x 3 cost sets need about 6.1 GiB .* 2 GiB budget"):
        sdfast.evaluate_scenarios(np.ones((3, 4, 4)), np.ones((3, 4)), [1, 2, 3, 4, 1, 2, 3], bins=10**7)
    # Fewer bins fit, in memory in proportion to them (the engine used to hold a histogram per
    # task of a chunk: 4.7 GB for 10^6 bins of 3 sets).
    few = sdfast.evaluate_scenarios(np.ones((3, 4, 4)), np.ones((3, 4)), [1, 2, 3, 4, 1, 2, 3], bins=10**4)
    assert few.histogram.shape == (3, 10**4 + 2)


def test_an_empty_command_list_returns_the_initial_state():
    out = sdfast.integrate([29.3, 135.5, -61.5], np.zeros(0), dt=0.01, speed=np.zeros(0))
    np.testing.assert_array_equal(out, [[29.3, 135.5, -61.5]])
    batch = sdfast.integrate(np.zeros((4, 3)), np.zeros((4, 0)), dt=0.01, speed=10.0)
    assert batch.shape == (4, 1, 3)


def test_move_time_messages_name_the_users_argument():
    # Far out and slow: the distances are finite, their times are not.
    slow = {"leader_speed": 0.0, "max_speed": 1e-10}
    far = [[1e300, 0.0], [-1e300, 0.0]]
    with pytest.raises(sdfast.SdfastError, match="^points: a move time beyond the float range"):
        sdfast.standby_point(far, [1, 1], objective="time", **slow)
    mission = sdfast.Mission(slots=[far], commands=[1, 2], **slow)
    with pytest.raises(sdfast.SdfastError, match="^slots: a move time beyond the float range"):
        sdfast.evaluate(mission)


def test_results_are_json_ready_at_any_scenario_count():
    # 5,000 commands of 10 formations: a count of about 5,000 digits, beyond the 4,300 that
    # Python converts to decimal by default.
    slots = [[[100.0 * k, 50.0 * (k % 3)] for k in range(10)]]
    mission = sdfast.Mission(slots=slots, commands=list(range(1, 11)) * 500, **S)
    res = sdfast.evaluate(mission, sample=200, seed=1)
    doc = json.loads(json.dumps(res.as_dict(), allow_nan=False))
    assert isinstance(doc["scenarios"], str) and len(doc["scenarios"]) > 4300
    assert doc["scenarios"] == sdfast.analyses.summary.json_value(mission.scenario_count)


def test_a_huge_sample_is_planned_without_listing_its_chunks():
    # 10^14 draws: 6 * 10^9 chunks of 16,384, which the planner used to list (97 GB and a
    # SIGABRT); the pieces are arithmetic now, about 10^8 draws each.
    plan = sdfast.plan_scenarios(np.ones((3, 3)), np.ones(3), [1, 2, 3], sample=10**14)
    assert plan.scenarios == 10**14
    assert 10**6 - 10**5 < len(plan.tasks) < 10**6 + 10**5
    with pytest.raises(sdfast.SdfastError, match="^tasks: .* more than the 16777216 a plan may hold"):
        sdfast.plan_scenarios(np.ones((3, 3)), np.ones(3), [1, 2, 3], sample=10**14, tasks=10**14)


def test_markov_standard_errors_beyond_the_float_range_are_none(tmp_path):
    # A tiny acceleration makes every time about 1e152: the squares of the times overflow, so
    # the standard error of their mean is undefined (it used to be inf or NaN in as_dict).
    from sdfast.examples import path as example_path

    text = example_path("realism").read_text().replace("max_speed = 20.0", "max_speed = 20.0\nacceleration = 1e-300")
    (tmp_path / "m.toml").write_text(text)
    report = sdfast.markov_report(sdfast.load_mission(tmp_path / "m.toml"))
    horizon = report.formation_horizon
    assert horizon is not None and 1e150 < horizon.stay_mc < 1e155 and horizon.stay_mc_se is None
    assert horizon.delta_avg_se is not None and np.isfinite(horizon.delta_avg_se)
    json.dumps(report.as_dict(), allow_nan=False)


def test_scenario_table_refuses_a_delta_beyond_the_float_range():
    c = np.full((3, 3), 1e-300)
    np.fill_diagonal(c, 0.0)
    with pytest.raises(sdfast.SdfastError, match="^standby_costs: Delta_time = 1 - t0/tp"):
        sdfast.scenario_table(c, np.full(3, 1e10), [1, 2, 3])
    # Huge but comparable costs keep their finite Delta.
    big = np.full((3, 3), 1e300)
    np.fill_diagonal(big, 0.0)
    table = sdfast.scenario_table(big, np.full(3, 1e300), [1, 2, 3])
    assert np.all(np.isfinite(table["delta"]))


@pytest.mark.parametrize("scale", [1e203, 1e300])
def test_time_standby_far_from_the_origin_keeps_a_finite_gap(scale):
    r = sdfast.standby_point(np.array(SQ) * scale, [1, 1, 1], objective="time", **S)
    unit = sdfast.standby_point(SQ, [1, 1, 1], objective="time", **S)
    assert r.success and np.isfinite(r.gap) and r.gap <= 1e-6 * r.time
    assert r.time == pytest.approx(unit.time * scale, rel=1e-9)


def test_a_tiny_acceleration_gives_the_finite_trapezoid_time():
    # 2 sqrt(d / a) with d / a = 1e600: finite as 2 sqrt(d) / sqrt(a) = 2e300.
    t = sdfast.move_time([[1e300, 0.0]], leader_speed=5.0, max_speed=20.0, acceleration=1e-300)
    assert t[0] == pytest.approx(2.0 * np.sqrt(1e300) / np.sqrt(1e-300), rel=1e-15)
    r = sdfast.standby_point([[1e300, 0.0], [0.0, 0.0]], [1, 3], objective="time", acceleration=1e-300, **S)
    assert np.isfinite(r.time)
    with pytest.raises(sdfast.SdfastError, match="^displacements: a move time beyond the float range"):
        sdfast.move_time([[1e300, 0.0]], leader_speed=5.0, max_speed=20.0, acceleration=5e-324)


def test_standby_time_of_subnormal_slots_is_the_scaled_time():
    # 2^-1064 is exact: the expected time is the unit set's times 2^-1064, to the last
    # subnormal bit (it was summed from subnormal terms, 1-2 % off).
    tiny = 2.0**-1064
    unit = sdfast.standby_point(SQ, [1, 2, 3], objective="time", **S)
    r = sdfast.standby_point(np.array(SQ) * tiny, [1, 2, 3], objective="time", **S)
    np.testing.assert_array_equal(r.x, unit.x * tiny)
    assert abs(r.time - unit.time * tiny) <= np.nextafter(0.0, 1.0)


def _power_exact(v, c):
    from fractions import Fraction as F
    import math

    ws = F(c["weight"]) / F(c["wing_area"])
    rho, v = F(c["air_density"]), F(v)
    induced = F(math.pi) * F(c["span_efficiency"]) * F(c["aspect_ratio"])
    return (F(c["cd0"]) * rho * v**3 / (2 * ws) + F(c["cd0l"]) * v + 2 * ws / (induced * rho * v)) * F(c["weight"])


@pytest.mark.parametrize(
    "extreme",
    [{"weight": 5e-324}, {"wing_area": 1e300}, {"weight": 1e-10, "wing_area": 1e300}, {"air_density": 1e-300}, {"cd0": 5e-324}, {}],
)
def test_power_required_is_eq_3_21_at_extreme_constants(extreme):
    c = {"weight": 40.0, "wing_area": 0.6, "air_density": 1.225, "cd0": 0.03, "span_efficiency": 0.9, "aspect_ratio": 8.0, "cd0l": 0.01, **extreme}
    for v in (1e-3, 15.0, 1e3):
        exact = _power_exact(v, c)
        if exact > 1e308:
            with pytest.raises(sdfast.SdfastError, match="^speed: the power at some speed is beyond the float range"):
                sdfast.power_required([v], **c)
            continue
        got = sdfast.power_required([v], **c)[0]
        assert abs(got - float(exact)) <= 4e-16 * float(exact) + 1e-320, (v, got, float(exact))
