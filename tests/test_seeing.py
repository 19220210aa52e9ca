"""Seeing a plan: plans and deconflictions sampled in time (leader and Earth frames), their
plots and reprs, and one way to name a UAV in results, messages and switch labels."""

import math
import re

import numpy as np
import pytest

import sdfast
from sdfast.flight import plan_path, position_at

FIXED_WING = dict(leader_speed=15.0, max_speed=25.0, min_speed=12.0, acceleration=2.0, omega_max=0.5, delay=0.2)
CROSS = ([[-40.0, 20.0], [-40.0, -20.0], [-80.0, 40.0], [-80.0, -40.0]], [[-70.0, -20.0], [-70.0, 20.0], [-40.0, 40.0], [-40.0, -40.0]])


def earth_velocity(track, k):
    """The Earth-frame velocity at sample k of an Earth-frame track, by central differences."""
    p, t = track.position, track.time
    return (p[..., k + 1, :2] - p[..., k - 1, :2]) / (t[k + 1] - t[k - 1])


@pytest.mark.parametrize(("start", "target"), [([-80.0, 80.0], [-120.0, -120.0]), ([0.0, 0.0], [-5.0, 0.0]), ([0.0, 0.0], [40.0, 3.0])])
def test_a_plan_track_joins_its_start_and_slot(start, target):
    plan = sdfast.plan_switch(start, target, **FIXED_WING)
    t = np.linspace(0.0, plan.time, 41)
    track = plan.track(t)
    np.testing.assert_allclose(track.position[0], start, atol=1e-9)
    np.testing.assert_allclose(track.position[-1], target, atol=1e-6)
    # The core's path and the NumPy flight of the pieces agree with it.
    np.testing.assert_allclose(track.position, plan_path(start, target, t, **FIXED_WING), atol=1e-9)
    for k in (7, 20, 33):
        flown = position_at(plan.segments, t[k], leader_speed=15.0, start_speed=plan.start_speed)
        np.testing.assert_allclose(track.position[k], np.add(start, flown[:2]), atol=1e-6)
    # Matched heading: on the leader's heading at the slot speed; always in the envelope.
    assert track.heading[-1] == pytest.approx(0.0, abs=1e-9) and track.speed[-1] == pytest.approx(15.0)
    assert np.all(track.speed >= 12.0 - 1e-9) and np.all(track.speed <= 25.0 + 1e-9)


def test_headings_and_speeds_are_the_earth_velocity():
    plan = sdfast.plan_switch([-80.0, 80.0], [-120.0, -120.0], **FIXED_WING)
    earth = plan.track(np.linspace(0.0, plan.time, 4001), frame="earth")
    leader = plan.track(earth.time)
    np.testing.assert_allclose(earth.position[:, 0] - leader.position[:, 0], 15.0 * earth.time, atol=1e-9)
    np.testing.assert_array_equal(earth.heading, leader.heading)
    for k in range(1, 4000, 97):
        v = earth_velocity(earth, k)
        want = earth.speed[k] * np.array([math.cos(earth.heading[k]), math.sin(earth.heading[k])])
        np.testing.assert_allclose(v, want, atol=2e-3 * earth.speed[k])


def test_a_batch_of_plans_is_tracked_in_its_shape():
    plans = sdfast.plan_switch(np.zeros((2, 3, 2)), [[-40.0, 30.0], [5.0, 0.6], [30.0, -20.0]], **FIXED_WING)
    track = plans.track([0.0, 1.0, 50.0])
    assert track.position.shape == (2, 3, 3, 2) and track.heading.shape == (2, 3, 3)
    one = sdfast.plan_switch([0.0, 0.0], [5.0, 0.6], **FIXED_WING).track([0.0, 1.0, 50.0])
    np.testing.assert_allclose(track.position[1, 1], one.position, atol=1e-12)
    np.testing.assert_allclose(track.speed[0, 1], one.speed, atol=1e-12)


def test_times_are_checked_by_name():
    plan = sdfast.plan_switch([0.0, 0.0], [5.0, 0.6], **FIXED_WING)
    with pytest.raises(sdfast.SdfastError, match="^times: must be >= 0 and ascending"):
        plan.track([1.0, 0.5])
    with pytest.raises(sdfast.SdfastError, match="^frame: expected one of leader, earth"):
        plan.track([1.0], frame="body")


@pytest.mark.parametrize("model", [FIXED_WING, {"leader_speed": 5.0, "max_speed": 20.0}])
def test_a_deconfliction_track_flies_the_certified_paths(model):
    d = sdfast.deconflict(*CROSS, safety_distance=10.0, **model)
    t = np.linspace(0.0, d.makespan, 2001)
    track = d.track(t)
    assert track.names == d.names == ("UAV 1", "UAV 2", "UAV 3", "UAV 4")
    np.testing.assert_array_equal(track.position, d.positions(t))
    earth = d.track(t, frame="earth")
    for k in range(1, 2000, 53):
        for i in range(4):
            kink = np.any(np.abs(t[k] - np.array([d.delay[i], d.arrival[i]])) < 2 * (t[1] - t[0]))
            if d.via[i] is None and not kink:
                v = earth_velocity(earth, k)[i]
                want = earth.speed[i, k] * np.array([math.cos(earth.heading[i, k]), math.sin(earth.heading[i, k])])
                np.testing.assert_allclose(v, want, atol=5e-3 * earth.speed[i, k] + 1e-6)
    # Waiting, a UAV holds its slot: the leader's heading at the slot speed.
    waiting = t < d.delay[1]
    assert np.all(track.heading[1, waiting] == 0.0)
    assert np.allclose(track.speed[1, waiting], d.start_speed)


def test_fly_segments_says_what_it_returns():
    plan = sdfast.plan_switch([-80.0, 80.0], [-120.0, -120.0], **FIXED_WING)
    end = sdfast.fly_segments(plan.segments, leader_speed=15.0, start_speed=plan.start_speed)
    np.testing.assert_allclose(end.displacement[:2], np.subtract([-120.0, -120.0], [-80.0, 80.0]), atol=1e-6)
    assert end.time == pytest.approx(plan.time) and end.speed == pytest.approx(15.0)
    assert re.match(r"^FlownEnd: displacement \(.*\) m from the start \(leader frame\) after [\d.]+ s; heading .* rad, speed .* m/s$", repr(end))


def test_plan_reprs_are_short_with_units():
    plan = sdfast.plan_switch([-80.0, 80.0], [-120.0, -120.0], **FIXED_WING)
    lines = repr(plan).splitlines()
    used = int(np.sum(plan.segments[:, 3] > 0))
    assert len(lines) == 2 + used
    assert f"{plan.time:.3f} s" in lines[0] and plan.word in lines[0] and "m/s" in lines[0]
    assert "(rad/s)" in lines[1] and "(m/s^2)" in lines[1] and "(s)" in lines[1]
    batch = sdfast.plan_switch(np.zeros((12, 2)), np.linspace([-50.0, -50.0], [50.0, 60.0], 12), **FIXED_WING)
    text = repr(batch)
    assert "\n" not in text and text.startswith("PlanResult of 12 plans") and f"{np.max(batch.time):.3f} s" in text


def test_deconfliction_reprs_are_a_row_per_uav():
    d = sdfast.deconflict(*CROSS, safety_distance=10.0, **FIXED_WING)
    lines = repr(d).splitlines()
    assert len(lines) == 3 + 4
    assert "safety distance 10 m" in lines[0] and f"makespan {d.makespan:.2f} s" in lines[1]
    for i, row in enumerate(lines[3:]):
        assert row.split()[:2] == ["UAV", str(i + 1)] and f"{d.arrival[i]:.2f}" in row and d.word[i] in row


def test_report_reprs_are_short_with_units():
    mission = sdfast.load_mission(sdfast.examples.path("example4"))
    res = sdfast.evaluate(mission)
    text = repr(res)
    assert len(text.splitlines()) <= 12
    assert f"t0 {res.formation.t0:.6g} s" in text and f"delta_avg {100 * res.formation.delta_avg:.2f} %" in text
    assert "UAV 2: " in text and "UAV 3: " in text
    screen = sdfast.screen_collisions(sdfast.load_mission(sdfast.examples.path("realism")))
    assert f"min_separation: {screen.min_separation:.6g} m" in repr(screen)


def test_uavs_are_named_alike_in_results_and_messages():
    d = sdfast.deconflict([[-20.0, 0.0], [0.0, -20.0]], [[20.0, 0.0], [0.0, 20.0]], safety_distance=10.0, leader=False,
                          leader_speed=5.0, max_speed=20.0)  # fmt: skip
    assert d.waited_for == (None, "UAV 1") and set(d.closest_pair) == {"UAV 1", "UAV 2"}
    assert [u["name"] for u in d.as_dict()["uavs"]] == ["UAV 1", "UAV 2"]
    named = sdfast.deconflict([[-20.0, 0.0], [0.0, -20.0]], [[20.0, 0.0], [0.0, 20.0]], safety_distance=10.0,
                              leader=False, leader_speed=5.0, max_speed=20.0, names=["east", "north"])  # fmt: skip
    assert named.waited_for == (None, "east") and named.track([0.0]).names == ("east", "north")
    with pytest.raises(sdfast.SdfastError, match="^start: UAV 1 and UAV 2 start 5.0"):
        sdfast.deconflict([[0.0, 0.0], [5.0, 0.0]], [[50.0, 0.0], [50.0, 50.0]], safety_distance=10.0, leader=False,
                          leader_speed=5.0, max_speed=20.0)  # fmt: skip
    # Names that read like the defaults are not renamed twice.
    with pytest.raises(sdfast.SdfastError, match="^start: UAV 2 and UAV 3 start 5.0"):
        sdfast.deconflict([[0.0, 0.0], [5.0, 0.0]], [[50.0, 0.0], [50.0, 50.0]], safety_distance=10.0, leader=False,
                          leader_speed=5.0, max_speed=20.0, names=["UAV 2", "UAV 3"])  # fmt: skip
    with pytest.raises(sdfast.SdfastError, match="^names: expected 4 strings, one per UAV"):
        sdfast.deconflict(*CROSS, safety_distance=10.0, names=["a"], **FIXED_WING)
    with pytest.raises(sdfast.SdfastError, match="^names: the names must be distinct"):
        sdfast.deconflict([[-20.0, 0.0], [0.0, -20.0]], [[20.0, 0.0], [0.0, 20.0]], safety_distance=10.0,
                          leader_speed=5.0, max_speed=20.0, names=["a", "a"])  # fmt: skip


def test_screening_lists_approach_2_by_its_legs_once_each():
    mission = sdfast.load_mission(sdfast.examples.path("realism"))
    screen = sdfast.screen_collisions(mission)
    keys = [(c.uavs, c.origin, c.target, c.approach) for c in screen.conflicts]
    assert len(keys) == len(set(keys))
    for c in screen.conflicts:
        assert (c.origin == 0) != (c.target == 0) if c.approach == 2 else c.origin and c.target
        assert c.leg == f"{c.origin or 'SD'} -> {c.target or 'SD'}"


def test_cli_switch_labels_agree_across_sections(capsys):
    from sdfast import cli

    assert cli.main(["run", "fixed_wing", "--avoid", "--safety-distance", "10"]) == 0
    out = capsys.readouterr().out
    legs = re.findall(r"(\w+) -> (\w+), approach (\d)", out)
    assert legs
    for origin, target, approach in legs:
        if approach == "2":
            assert "SD" in (origin, target), (origin, target)


@pytest.mark.parametrize("which", ["plan", "deconfliction"])
def test_plots_of_plans_are_written(tmp_path, which):
    pytest.importorskip("matplotlib")
    from sdfast.plot import plot_plan

    if which == "plan":
        result = sdfast.plan_switch([-80.0, 80.0], [-120.0, -120.0], **FIXED_WING)
    else:
        result = sdfast.deconflict(*CROSS, safety_distance=10.0, **FIXED_WING)
    path = tmp_path / f"{which}.png"
    ax = plot_plan(result, path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(ax.lines) >= 3 * (1 if which == "plan" else 4)


def test_plot_plan_refuses_what_it_cannot_draw():
    from sdfast.plot import plot_plan

    plan = sdfast.plan_switch([-80.0, 80.0], [-120.0, -120.0], **FIXED_WING)
    with pytest.raises(TypeError, match="^result: expected an sdfast.PlanResult"):
        plot_plan("not a plan")
    with pytest.raises(TypeError, match="^samples: expected an integer"):
        plot_plan(plan, samples=2.5)
    for bad in (1, 10**7):
        with pytest.raises(sdfast.SdfastError, match="^samples: must be in"):
            plot_plan(plan, samples=bad)
