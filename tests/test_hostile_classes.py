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
