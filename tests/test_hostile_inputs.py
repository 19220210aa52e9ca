"""Regression tests of the last hostile inputs a hidden fuzz run found: integers beyond the
float range in mission files, a zero-length core dimension, a message naming an argument the
user did not pass, a degenerate scale in the conic program, and certificates at magnitudes
near the float limit with weights of opposite extremes."""

import math
import re
from decimal import Decimal, getcontext

import numpy as np
import pytest
from hypothesis import given, settings

from strategies import extreme_sets

import sdfast
from sdfast import cli

BIG = 10**400  # a TOML integer of 401 digits: no float holds it


def exact_objective(points, weights, x):
    """``sum_j w_j |P_j - x|`` in 60-digit decimals: no overflow, underflow or rounding."""
    getcontext().prec = 60
    total = Decimal(0)
    for p, w in zip(points, weights):
        total += Decimal(w) * sum((Decimal(a) - Decimal(b)) ** 2 for a, b in zip(p, x)).sqrt()
    return total


@pytest.mark.parametrize(
    ("example", "old", "new", "field"),
    [
        ("example4", "[0, 1000], [1000, 1000]", f"[0, {BIG}], [1000, 1000]", "uav[0].slots[0][1]"),
        ("example4", "leader_speed = 5.0", f"leader_speed = {BIG}", "leader_speed"),
        ("sector", "polygon = [[0, ", f"polygon = [[{BIG}, ", "uav[0].region.polygon[0][0]"),
    ],
)
def test_integers_beyond_the_float_range_in_mission_files(tmp_path, capsys, example, old, new, field):
    text = sdfast.examples.path(example).read_text()
    assert old in text
    path = tmp_path / "mission.toml"
    path.write_text(text.replace(old, new, 1))
    load = sdfast.ContinuousMission.from_toml if example == "sector" else sdfast.load_mission
    with pytest.raises(sdfast.MissionError, match=rf"^{re.escape(field)}: an integer of 401 digits is beyond the float range$"):
        load(path)
    assert cli.main(["run", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"sdfast: error: {field}: an integer of 401 digits is beyond the float range"]


def test_huge_integers_in_messages_are_shown_by_their_size(tmp_path):
    text = sdfast.examples.path("example4").read_text().replace("leader_speed = 5.0", f"leader_speed = {-(10**300)}")
    path = tmp_path / "mission.toml"
    path.write_text(text)
    with pytest.raises(sdfast.MissionError, match=r"^leader_speed: must be finite and >= 0, got a negative integer of 301 digits$"):
        sdfast.load_mission(path)


@pytest.mark.parametrize("shape", [(3, 2, 0), (1, 2, 0), (2, 3, 2, 0)])
def test_a_zero_length_core_dimension_is_refused_by_name(shape):
    with pytest.raises(sdfast.SdfastError, match=r"^points: points need at least one coordinate \(D = 0\)"):
        sdfast.geometric_median(np.zeros(shape))
    with pytest.raises(sdfast.SdfastError, match=r"^points: "):
        sdfast.standby_point(np.zeros(shape), objective="time", leader_speed=1.0, max_speed=2.0)


def test_empty_batches_still_answer_empty():
    r = sdfast.geometric_median(np.zeros((0, 3, 2)))
    assert r.x.shape == (0, 2) and r.fun.shape == (0,)


@pytest.mark.parametrize(
    "call",
    [
        lambda c, c0: sdfast.evaluate_scenarios(c, c0, [1, 2]),
        lambda c, c0: sdfast.scenario_table(c, c0, [1, 2]),
        lambda c, c0: sdfast.mean_tp(c, [1, 2]),
        lambda c, c0: sdfast.evaluate_scenarios(c, c0, [1, 2], tasks=2),
    ],
)
def test_too_many_formations_name_the_cost_matrix(call):
    m = sdfast.stats.MAX_FORMATIONS + 1
    with pytest.raises(sdfast.SdfastError, match=rf"^transition_costs: at most {m - 1} formations \(M\), got M = {m}$"):
        call(np.ones((m, m)), np.ones(m))
    small = sdfast.stats.MAX_FORMATIONS
    assert sdfast.evaluate_scenarios(np.ones((small, small)), np.ones(small), [1, 2]).scenarios == small * 2


@pytest.mark.parametrize(("at", "leader", "top"), [(1e-279, 1e-300, 1e-299), (3.0, 5.0, 20.0), (-1e300, 1.0, 2.0)])
def test_coincident_slots_cost_nothing(at, leader, top):
    r = sdfast.formation_standby([[[at]], [[at]]], [1.0], leader_speed=leader, max_speed=top)
    assert r.time == 0.0 and r.gap == 0.0 and r.success
    np.testing.assert_array_equal(r.x, [[at], [at]])


# Sets a hidden fuzz run met: distinct points that the vertex test merged, at the scale of
# a far point of negligible weight, returned with a gap of 0 that another point beats.
EXTREME_SETS = [
    (
        [[1.497220875802109e169, 5.614296044903656e168, -1.5265512932894235e169],
         [-1.903955587197693e304, -5.2817781997414646e303, -1.2636764962898514e304],
         [-1.1834158898619078e169, -1.4603637382054174e169, -1.483497504190772e169]],
        [0.5345837116652812, 5.06386042143229e-301, 0.9775983838126644],
    ),
    (
        [[-9.60814327754445e306], [-2.0422041937836225e200], [5.538996369163759e306], [4.1497907995495884e306],
         [2.8137948122714276e306], [-1.4658318066480732e200]],
        [9.6969430411673e-311, 0.8142360828291944, 6.6998877993479545e-301, 9.791569943384544e-301, 8.54823499432e-311,
         6.8259206747e-311],
    ),
]  # fmt: skip


@pytest.mark.parametrize(("points", "weights"), EXTREME_SETS)
def test_median_certificates_hold_with_weights_of_opposite_extremes(points, weights):
    r = sdfast.geometric_median(points, weights)
    exact = exact_objective(points, weights, r.x)
    assert abs(float(exact) - r.fun) <= 4 * np.finfo(float).eps * r.fun, (float(exact), r.fun)
    # No data point beats the certified lower bound fun - gap.
    best = min(exact_objective(points, weights, p) for p in points)
    assert float(best) >= r.fun - r.gap, (float(best), r.fun, r.gap)


def test_separations_at_a_knot_do_not_exceed_its_distance():
    # One end of a pair's relative motion at 1e300, the other near 1e140: in the far end's
    # units the near end's squares fell to subnormal floats and its length came out high
    # (by 38 % at 1.075e138).
    for near in (1.0752045518007759e138, 3.3e140, 7.1e150, 1e200):
        p = np.array([[[0.0, 0.0], [near, near]], [[0.0, 0.0], [1e300, 0.0]]])
        s = sdfast.min_separation(p)
        knot = math.hypot(near, near)
        assert s.distance[0, 1] <= knot, (near, s.distance[0, 1], knot)


# Found by the thorough profile: a small weight times a short distance underflowed in the
# working frame (the objective lost a term), and a dominant point merged with a light one
# near the float limit (the answer's objective overflowed while the median's did not).
FLOAT_LIMIT_CASES = [
    ([[1.43886742e275], [1.08808468e-10], [5.96640736e92], [-1.90014246e219]],
     [7.17473776e-311, 9.87093097e-101, 9.48838804e99, 9.22115519e-311]),
    ([[8.86112211e289], [7.32122637e26], [9.52487411e289], [-5.50799729e126]],
     [9.51107540e-311, 7.38576762e-1, 7.15248139e-1, 8.94473359e299]),
]  # fmt: skip


@pytest.mark.parametrize(("points", "weights"), FLOAT_LIMIT_CASES)
def test_median_certificates_hold_for_the_cases_found(points, weights):
    test_median_certificates_hold_near_the_float_limit.hypothesis.inner_test((np.array(points), np.array(weights)))


@settings(max_examples=200, deadline=None)
@given(extreme_sets())
def test_median_certificates_hold_near_the_float_limit(case):
    points, weights = case
    try:
        r = sdfast.geometric_median(points, weights)
    except sdfast.SdfastError as exc:  # an objective beyond the float range, named
        assert str(exc).startswith("points: "), exc
        return
    exact = exact_objective(points, weights, r.x)
    assert abs(float(exact) - r.fun) <= 1e-12 * r.fun + 1e-300, (float(exact), r.fun)
    best = min(exact_objective(points, weights, p) for p in points)
    assert float(best) >= (r.fun - r.gap) * (1 - 1e-12), (float(best), r.fun, r.gap)


AIRCRAFT = {"weight": 40.0, "wing_area": 0.6, "cd0": 0.03, "span_efficiency": 0.9, "aspect_ratio": 8.0}
EX4 = {"slots": [[[0.0, 1000.0], [1000.0, 1000.0], [1000.0, 0.0]], [[0.0, -1000.0], [1000.0, -1000.0], [-1000.0, 0.0]]],
       "commands": [1, 1, 2, 3], "leader_speed": 5.0, "max_speed": 20.0}  # fmt: skip


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: sdfast.density.gaussian([1.0, 2.0], [3.0, 4.0], lo=[-5.0, -5.0], hi=[5e150, 5e150]), "sd"),
        (lambda: sdfast.turn_time([0.0, 0.0], [[-50.0, 30.0]], omega_max=0.5, delay=1.2e307, leader_speed=5.0, max_speed=20.0), "target"),
        (lambda: sdfast.evaluate_energy(sdfast.Mission(**EX4, idle_time=70.0, aircraft=sdfast.Aircraft(air_density=5e-324, **AIRCRAFT))), "aircraft"),
        (lambda: sdfast.evaluate(sdfast.Mission(**{**EX4, "slots": np.array(EX4["slots"]) * 1e-300}), sample=300, seed=1), "slots"),
    ],
)
def test_messages_name_an_argument_of_the_call(call, name):
    # Found by the fuzz oracle once it checked the name against the entry point's arguments:
    # these named an internal argument (density, displacements, speed, standby_costs).
    with pytest.raises(sdfast.SdfastError, match=rf"^{name}: "):
        call()
