"""Hostile input gets a clear TypeError or ValueError naming the argument, never a panic, a
hang, a leaked exception of another type or an infinity passed off as an answer: one
regression test per example found so far."""

import math

import numpy as np
import pytest

import sdfast

SPEEDS = {"leader_speed": 5.0, "max_speed": 20.0}
C, C0, H = np.ones((3, 3)) - np.eye(3), np.ones(3), [1, 2, 3]


def refused(exc, match, fn, *args, **kwargs):
    with pytest.raises(exc, match=match):
        fn(*args, **kwargs)


def test_step_counts_beyond_memory_are_refused_up_front():
    # delay / dt beyond 2^63 once panicked on an index; 10^10 steps would take the machine.
    refused(ValueError, "^delay: .*steps", sdfast.integrate, [0, 0, 0], [0.1, 0.2], dt=1.0, speed=1.0, delay=1e19)
    refused(ValueError, "^delay: .*steps", sdfast.integrate, [0, 0, 0], [0.1, 0.2], dt=1e-8, speed=1.0, delay=100.0)
    kw = dict(omega_max=0.5, **SPEEDS)
    refused(ValueError, "^delay: ", sdfast.simulate_switch, [0, 0], [100, 0], delay=1e19, **kw)
    refused(ValueError, "^dt: .*steps", sdfast.simulate_switch, [0, 0], [100, 0], dt=1e-9, **kw)
    refused(ValueError, "^dt: .*steps", sdfast.simulate_switch, [0, 0], [1e8, 0], **kw)


def test_weights_and_coordinates_near_the_float_limit():
    # A weight of 1e308 once overflowed the centroid and hung the 1-D median.
    assert sdfast.geometric_median([[3.0]], [1e308]).x.tolist() == [3.0]
    assert sdfast.geometric_median([[3.0], [4.0]], [1e308, 1.0]).x.tolist() == [3.0]
    # An objective of about 2e308 cannot be represented: refused, not inf.
    refused(ValueError, "^points: .*float range", sdfast.geometric_median, [[0.0, 0], [1, 0], [0, 1]], [1e308] * 3)


def test_move_times_do_not_overflow_in_their_squares():
    big = sdfast.move_time([1e200, 1e200], **SPEEDS)
    assert math.isclose(big, 1e200 * sdfast.move_time([1.0, 1.0], **SPEEDS), rel_tol=1e-15)
    tiny = sdfast.move_time([3e-300, 4e-300], leader_speed=0.0, max_speed=1.0)
    assert math.isclose(tiny, 5e-300, rel_tol=1e-15)
    assert sdfast.move_time([-1e-300, 0.0], **SPEEDS) > 0
    assert math.isclose(sdfast.relative_speed([1e200, 1e200], **SPEEDS), sdfast.relative_speed([1, 1], **SPEEDS), rel_tol=1e-15)
    # The trapezoidal profile (not homogeneous): |d| / V + V / a with V the speed along +x.
    v = sdfast.relative_speed([1.0, 0.0], **SPEEDS)
    accel = sdfast.move_time([1e200, 0.0], acceleration=2.0, **SPEEDS)
    assert math.isclose(accel, 1e200 / v + v / 2.0, rel_tol=1e-12)
    refused(ValueError, "^displacements: .*float range", sdfast.move_time, [1e308, 1e308], leader_speed=0.0, max_speed=1e-10)


def test_python_values_of_every_kind_are_named():
    refused(ValueError, "^displacements: .*float range", sdfast.move_time, [10**400, 1], **SPEEDS)
    refused(ValueError, "^leader_speed: ", sdfast.move_time, [1.0, 2.0], leader_speed=10**400, max_speed=20.0)
    refused(TypeError, "^progress: ", sdfast.evaluate_scenarios, C, C0, H, progress=1)
    refused(TypeError, "^n_formations: ", sdfast.count_scenarios, [1, 2], n_formations="3")
    refused(TypeError, "^n_formations: ", sdfast.count_scenarios, [1, 1], n_formations=True)
    refused(TypeError, "^max_scenarios: ", sdfast.evaluate_scenarios, C, C0, H, max_scenarios="x")
    refused(TypeError, "^hist_range: ", sdfast.evaluate_scenarios, C, C0, H, hist_range=(1,))
    refused(TypeError, "^leader_speed: ", sdfast.sufficient_speed, [1.0], [0.5], leader_speed="x")
    refused(ValueError, "^weights: ", sdfast.geometric_median, [[0, 0], [1, 1], [2, 0]], [1, 2])


def test_requests_out_of_proportion_are_refused():
    refused(ValueError, "^bins: ", sdfast.evaluate_scenarios, C, C0, H, bins=10**12)
    refused(ValueError, "^workers: ", sdfast.evaluate_scenarios, C, C0, H, workers=10_000)


def test_mission_files_that_are_not_missions(tmp_path):
    p = tmp_path / "m.toml"
    p.write_bytes(b"leader_speed = 5.0\n# caf\xe9\n")
    refused(sdfast.MissionError, r"not UTF-8 text \(byte 24 is 0xe9\)", sdfast.load_mission, p)
    p.write_text("a = " + "[" * 100_000 + "]" * 100_000)
    refused(sdfast.MissionError, "nested too deeply", sdfast.load_mission, p)


def test_json_output_is_valid_json_and_files_are_written_whole(tmp_path, monkeypatch):
    import json

    from sdfast import cli

    out = tmp_path / "doc.json"
    cli._write_json({"x": math.inf, "y": [1.0, math.nan]}, str(out))
    assert json.loads(out.read_text()) == {"x": None, "y": [1.0, None]}
    assert [f.name for f in tmp_path.iterdir()] == ["doc.json"]

    def fail(tmp):
        tmp.write_text("half")
        raise KeyboardInterrupt

    from sdfast._files import write_atomically

    with pytest.raises(KeyboardInterrupt):
        write_atomically(out, fail)
    assert json.loads(out.read_text()) == {"x": None, "y": [1.0, None]}  # the old file, whole
    assert [f.name for f in tmp_path.iterdir()] == ["doc.json"]


def test_long_command_lists_are_counted_and_refused_quickly():
    import time

    start = time.perf_counter()
    refused(ValueError, r"^about 2\.3e286267 scenarios exceed max_scenarios", sdfast.evaluate_scenarios, C, C0, [1, 2, 3] * 200_000)
    assert time.perf_counter() - start < 30  # once minutes: an exact count nobody asked for
    from sdfast.scenario import count_text

    assert count_text(2**5000) == "about 1.4e1505"  # beyond Python's 4300-digit str limit
    assert count_text(10**15) == str(10**15)
    assert sdfast.count_scenarios([1, 1, 2, 3]) == 3 * 12


def test_points_of_many_coordinates_are_refused_not_ground_through():
    rng = np.random.default_rng(0)
    refused(ValueError, "^points: 3000 coordinates per point is more than 512", sdfast.geometric_median, rng.uniform(size=(5, 3000)))
    assert sdfast.geometric_median(rng.uniform(size=(5, 40))).success


def test_mission_times_beyond_the_float_range_are_refused():
    big = np.full((3, 3), 1e308)
    refused(ValueError, "^transition_costs: mission times", sdfast.evaluate_scenarios, big, np.ones(3), H)
    refused(ValueError, "^standby_costs: mission times", sdfast.evaluate_scenarios, C, np.full(3, 1e308), H)
    refused(ValueError, "^standby_costs: a mission time", sdfast.scenario_table, C, [0.0, 9e307, 9e307], H)


def test_errors_travel_between_processes():
    # A task's error must reach the process that waits for it (pools, clusters).
    import pickle

    for exc in (sdfast.SdfastError("x: y"), sdfast.MissionError("slots: z"), sdfast.InternalError("f: w")):
        back = pickle.loads(pickle.dumps(exc))
        assert type(back) is type(exc) and str(back) == str(exc)
