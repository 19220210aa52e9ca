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
    refused(ValueError, r"^max_scenarios: about 2\.3e286267 scenarios exceed max_scenarios", sdfast.evaluate_scenarios, C, C0, [1, 2, 3] * 200_000)
    assert time.perf_counter() - start < 30  # once minutes: an exact count nobody asked for
    from sdfast.stats import count_text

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


@pytest.mark.parametrize("offset", [1e6, 1e9, 1e12, 1e14])
def test_certificates_hold_far_from_the_origin(offset):
    # Four points near (1e15, 1e15) with unit spread once got a gap of 1e-16 for a point 5 %
    # worse than the optimum: the points were scaled before they were centred. Far from the
    # origin x can only be returned to an ulp of the offset; the gap must say so.
    from sdfast import reference

    rng = np.random.default_rng(7)
    for _ in range(20):
        local = rng.normal(size=(4, 2))
        far = offset + local
        local = far - offset  # the same points, exactly, near the origin
        q = np.full(4, 0.25)
        near = sdfast.standby_point(local, objective="time", **SPEEDS)
        got = sdfast.standby_point(far, objective="time", **SPEEDS)
        excess = reference.expected_time(local, q, got.x - offset, **SPEEDS) - near.time
        assert excess <= got.gap + near.gap + 1e-15
        assert got.success
        median_near = sdfast.geometric_median(local)
        median_far = sdfast.geometric_median(far)
        fun_at_x = float(np.sum(np.linalg.norm(local - (median_far.x - offset), axis=1)))
        assert fun_at_x - median_near.fun <= median_far.gap + median_near.gap + 1e-14
        assert abs(fun_at_x - median_far.fun) <= median_far.gap + 1e-14


@pytest.mark.parametrize("magnitude", [1e-300, 1e-200, 1e200, 1e300])
def test_medians_at_extreme_magnitudes_scale_back(magnitude):
    # Points at 1e154-1e300 once gave fun = inf (squared distances overflowed), points at
    # 1e-297 fun = 0 (they underflowed); the objective is representable in both.
    unit = np.random.default_rng(3).normal(size=(6, 3))
    small = sdfast.geometric_median(unit)
    got = sdfast.geometric_median(unit * magnitude)
    assert math.isclose(got.fun, small.fun * magnitude, rel_tol=1e-12)
    assert np.allclose(got.x / magnitude, small.x, rtol=1e-9, atol=1e-9)
    t_small = sdfast.standby_point(unit, objective="time", **SPEEDS)
    t_big = sdfast.standby_point(unit * magnitude, objective="time", **SPEEDS)
    assert math.isclose(t_big.time, t_small.time * magnitude, rel_tol=1e-12)
    # A spread of 1e-190 about a point at 1e-180: scaled up inside, not lost in squares.
    cluster = sdfast.geometric_median(1e-180 + unit * 1e-190)
    assert math.isclose(cluster.fun, small.fun * 1e-190, rel_tol=1e-6)


def test_ratios_and_histograms_beyond_the_float_range_are_refused():
    # 1 - t0/tp with t0/tp = 1e600 was reported as Delta = -inf; a histogram over +-1e308
    # had NaN and infinite edges.
    tiny = np.full((3, 3), 1e-300) - 1e-300 * np.eye(3)
    refused(ValueError, "^standby_costs: Delta_time", sdfast.evaluate_scenarios, tiny, np.full(3, 1e300), H)
    refused(ValueError, "^hist_range: ", sdfast.evaluate_scenarios, C, C0, H, hist_range=(-1e308, 1e308))
    refused(ValueError, "^hist_range: ", sdfast.evaluate_scenarios, C, C0, H, hist_range=(0.0, 1e-300))
    edges = sdfast.evaluate_scenarios(C, C0, H, bins=4, hist_range=(-1e12, 1.0)).bin_edges
    assert np.all(np.isfinite(edges)) and np.all(np.diff(edges) > 0)


def test_long_markov_horizons_are_summed_not_tabulated():
    # steps = 10^9 once built a (10^9, M) table and drew 10^14 commands.
    t = np.array([[0.2, 0.5, 0.3], [0.5, 0.2, 0.3], [0.4, 0.4, 0.2]])
    short = sdfast.formation_distributions(t, 2, 50).sum(axis=0)
    assert np.allclose(sdfast.formation_visits(t, 2, 50), short, rtol=1e-13)
    long = sdfast.formation_visits(t, 1, 10**9)
    assert np.allclose(long / 10**9, sdfast.stationary_distribution(t), rtol=1e-6)
    refused(ValueError, "^steps: .*GB", sdfast.formation_distributions, t, 1, 10**9)
    # Squaring alone raised rounding to the power of the horizon (the fuzz suite found visits
    # of inf at 4e19 commands): rows are restored to their sums after every product.
    for huge in (2**62, 39048629503597362051, 2**1022):
        assert np.allclose(sdfast.formation_visits(t, 1, huge) / huge, sdfast.stationary_distribution(t), rtol=1e-12)
    refused(ValueError, "^steps: at most 2\\^1023", sdfast.formation_visits, t, 1, 10**400)
    mission = sdfast.load_mission(sdfast.examples.path("realism"))
    import dataclasses

    long_chain = dataclasses.replace(mission, markov=dataclasses.replace(mission.markov, steps=10**9))
    refused(ValueError, "^steps: .*commands to draw", sdfast.markov_report, long_chain)


def test_separations_near_the_float_limit():
    # Relative positions near 1e200 once overflowed in their squares (inf reported).
    t = np.array([0.0, 1.0])
    p = np.zeros((2, 2, 2))
    p[:, 0, 0], p[:, 1, 0], p[:, 1, 1] = 1e200, -1e200, [0.0, 1e200]
    assert math.isclose(sdfast.min_separation(p, t).distance[0, 1], 2e200, rel_tol=1e-15)
    crossing = np.zeros((2, 2, 1))
    crossing[:, 1, 0] = [1e308, -1e308]  # passes through the other UAV half-way
    sep = sdfast.min_separation(crossing, t)
    assert sep.distance[0, 1] == 0.0 and sep.time[0, 1] == 0.5


LONG_CALLS = {
    # 9e7 steps of a switch that never arrives (several seconds).
    "flight": "sdfast.simulate_switch([0, 0], [1e9, 0], leader_speed=5.0, max_speed=20.0, omega_max=0.5, "
              "dt=0.01, time_limit=9e5, record=False)",
    # 2e4 samples of 300 UAVs: 9e8 segment minima.
    "separation": "sdfast.min_separation(np.random.default_rng(0).normal(size=(20_000, 300, 2)))",
}


@pytest.mark.parametrize("call", sorted(LONG_CALLS))
def test_ctrl_c_stops_long_calls_without_chunks(call):
    # One long flight has no chunks to pause between: it ran to its end before Ctrl-C counted.
    import signal
    import subprocess
    import sys
    import time

    code = f"import numpy as np, sdfast\nprint('ready', flush=True)\n{LONG_CALLS[call]}\nprint('finished')"
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout.readline() == "ready\n"
    time.sleep(0.8)
    start = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert "KeyboardInterrupt" in err and "finished" not in out
    assert time.perf_counter() - start < 1.5


def test_flights_with_limits_out_of_proportion():
    import tomllib

    kw = dict(omega_max=0.5, max_speed=20.0)
    # Barely faster than the leader: the default time limit is 10^9 s and more; refused up
    # front rather than flown for hours.
    refused(ValueError, "^dt: .*steps", sdfast.simulate_switch, [0, 0], [100, 0], leader_speed=20.0 - 1e-6, **kw)
    # A step longer than the whole switch is no simulation.
    refused(ValueError, "^dt: a step of 1e\\+300 s", sdfast.simulate_switch, [0, 0], [100, 0], leader_speed=5.0, dt=1e300, **kw)
    # A long idle time once set every return flight's time limit: 10^11 steps refused. The
    # return stops, as a switch does, once it would have given up on its own.
    data = tomllib.loads(sdfast.examples.path("realism").read_text())
    data["idle_time"] = 1e9
    legs = sdfast.simulate_scenario(sdfast.Mission.from_dict(data), 1, [2, 3], omega_max=0.5)
    assert all(math.isfinite(leg.simulated) for leg in legs)
    assert all(leg.arrived for leg in legs)


def test_integrate_commands_of_the_wrong_shape_are_named():
    # An empty or mismatched u once raised IndexError. No commands: the flight is its start.
    assert sdfast.integrate([1.0, 2.0, 0.5], [], dt=0.1, speed=1.0).tolist() == [[1.0, 2.0, 0.5]]
    refused(ValueError, "^(u|state0): ", sdfast.integrate, [[0, 0, 0]] * 3, np.zeros((2, 4)), dt=0.1, speed=1.0)


def test_subnormal_weights_give_the_answer_of_their_ratios():
    # Weights of 5e-324 once underflowed in the expected time (reported as 0 s).
    points = [[0.0, 0.0], [100.0, 0.0], [0.0, 100.0], [300.0, 300.0]]
    for objective in ("time", "distance"):
        tiny = sdfast.standby_point(points, [5e-324, 1e-323, 5e-324, 5e-324], objective=objective, **SPEEDS)
        plain = sdfast.standby_point(points, [1.0, 2.0, 1.0, 1.0], objective=objective, **SPEEDS)
        assert np.allclose(tiny.x, plain.x, rtol=1e-9) and math.isclose(tiny.time, plain.time, rel_tol=1e-9)
