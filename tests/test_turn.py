"""sdfast.turn_time: the segments, flown by the integrator, reach the moving slot; shapes,
bounds and bad input."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import sdfast
from sdfast import reference

KW = {"leader_speed": 5.0, "max_speed": 20.0, "omega_max": 0.5}


def fly(start, segments, speed):
    """The segments flown one by one by sdfast.integrate (exact for a constant command)."""
    state = np.array([start[0], start[1], 0.0])
    for rate, duration in segments:
        if duration > 0:
            state = sdfast.integrate(state, [rate], dt=duration, speed=speed)[-1]
    return state


@given(
    start=st.tuples(st.floats(-300, 300), st.floats(-300, 300)),
    target=st.tuples(st.floats(-300, 300), st.floats(-300, 300)),
    heading=st.sampled_from(["matched", "free"]),
    delay=st.sampled_from([0.0, 0.7]),
    leader=st.floats(0.0, 15.0),
)
def test_the_segments_flown_reach_the_moving_slot(start, target, heading, delay, leader):
    kw = {**KW, "leader_speed": leader}
    r = sdfast.turn_time(start, target, heading=heading, delay=delay, **kw)
    assert r.segments.shape == ((4, 2) if delay > 0 else (3, 2))
    # The time solves V t = L within 1e-9 of the path's length.
    assert math.isclose(r.segments[:, 1].sum(), r.time, rel_tol=1e-9, abs_tol=1e-9)
    end = fly(start, r.segments, kw["max_speed"])
    # Earth frame: the slot has moved on with the leader.
    slot = np.array(target) + [leader * r.time, 0.0]
    assert np.hypot(*(end[:2] - slot)) <= 1e-6 * (1 + kw["max_speed"] * r.time)
    if heading == "matched" and r.time > 0:
        assert abs(math.remainder(end[2], 2 * math.pi)) <= 1e-7
    assert r.time >= r.straight_time * (1 - 1e-12)


def test_free_is_a_lower_bound_and_fast_turns_give_the_straight_line():
    rng = np.random.default_rng(0)
    a, b = rng.uniform(-200, 200, (500, 2)), rng.uniform(-200, 200, (500, 2))
    matched = sdfast.turn_time(a, b, **KW)
    free = sdfast.turn_time(a, b, heading="free", **KW)
    assert matched.time.shape == (500,) and matched.segments.shape == (500, 3, 2)
    assert np.all(free.time <= matched.time * (1 + 1e-12))
    assert np.all(free.straight_time <= free.time * (1 + 1e-12))
    fast = sdfast.turn_time(a, b, **{**KW, "omega_max": math.inf})
    assert np.allclose(fast.time, fast.straight_time, rtol=1e-12)
    assert np.all(np.isin(fast.word, ["S", "LS", "RS", "LSL", "RSR", "LSR", "RSL", ""]))


def test_too_close_behind_costs_a_loop():
    # The UAV cannot slow down: one metre ahead of its slot it flies a full circle first.
    r = sdfast.turn_time([1.0, 0.0], [0.0, 0.0], **{**KW, "leader_speed": 13.0})
    radius = 20.0 / 0.5
    assert r.time == pytest.approx((2 * math.pi * radius - 1.0) / 7.0, rel=1e-9)
    assert r.segments[0, 1] * 20.0 == pytest.approx(2 * math.pi * radius, rel=1e-12)


def test_words_read_as_flown():
    assert sdfast.turn_time([0, 0], [0, 0], **KW).word == ""
    assert sdfast.turn_time([0, 0], [100, 0], **KW).word == "S"
    behind = sdfast.turn_time([0, 0], [-100, 0], heading="free", **KW)
    assert behind.word in ("LS", "RS") and behind.segments[0, 0] == pytest.approx(0.5 if behind.word == "LS" else -0.5)
    # Mirror image: the same time, left and right swapped (an S-bend: LSL and RSR tie from
    # heading 0 to heading 0, both turning a full circle).
    up, down = sdfast.turn_time([0, 0], [150, 60], **KW), sdfast.turn_time([0, 0], [150, -60], **KW)
    assert up.word in ("LSR", "RSL")
    assert up.time == pytest.approx(down.time, rel=1e-12)
    assert down.word == up.word.translate(str.maketrans("LR", "RL"))


@pytest.mark.parametrize(
    ("kwargs", "exc", "match"),
    [
        ({"heading": "any"}, ValueError, "^heading: "),
        ({"omega_max": 0.0}, ValueError, "^omega_max: "),
        ({"delay": -1.0}, ValueError, "^delay: "),
        ({"delay": "x"}, TypeError, "^delay: "),
        ({"start": [0, 0, 0]}, ValueError, "^start: "),
        ({"target": [[1, 2]] * 3, "start": [[0, 0]] * 2}, ValueError, "^target: "),
        ({"target": [np.nan, 0]}, ValueError, "^target: "),
        ({"max_speed": 5.0}, ValueError, "^max_speed: "),
    ],
)
def test_bad_input_is_named(kwargs, exc, match):
    args = {"start": [0.0, 0.0], "target": [10.0, 5.0], **KW, **kwargs}
    with pytest.raises(exc, match=match):
        sdfast.turn_time(**args)


@settings(max_examples=40)
@given(
    d=st.tuples(st.floats(-300, 300), st.floats(-300, 300)),
    leader=st.floats(0.0, 15.0),
    delay=st.sampled_from([0.0, 0.6]),
)
def test_matched_times_agree_with_the_reference(d, leader, delay):
    # sdfast.reference: the classic normalized Dubins formulas and a brute-force root search
    # (a grid of 3000 times: a coarser one misses the narrow windows where a CCC word exists).
    # Slots within the core's arrival tolerance (1e-9 of the turn radius) count as reached,
    # where the exact model needs a full loop to come back level with them.
    assume(math.hypot(*d) > 1e-6)
    want = reference.turn_time(np.array(d), leader, 20.0, 0.5, delay)
    got = sdfast.turn_time([0.0, 0.0], d, leader_speed=leader, max_speed=20.0, omega_max=0.5, delay=delay)
    if got.time < want - 1e-6 * want:
        # The reference's time grid can miss a narrow window of a word: then the core's path,
        # flown arc by arc, must end on the slot, level with the leader, at the time it gives.
        end, heading = fly_arcs(got.segments, 20.0)
        assert np.allclose(end - [leader * got.time, 0.0], d, atol=1e-6) and abs(math.remainder(heading, 2 * math.pi)) < 1e-9
    else:
        assert got.time == pytest.approx(want, rel=1e-7, abs=1e-9)


def fly_arcs(segments, speed):
    """Earth-frame end point and heading after (turn rate, duration) pieces at ``speed`` from
    the origin on heading 0, by the exact arc formulas."""
    x = y = heading = 0.0
    for rate, duration in segments:
        if rate == 0:
            x, y = x + speed * duration * math.cos(heading), y + speed * duration * math.sin(heading)
        else:
            turned = heading + rate * duration
            x += speed / rate * (math.sin(turned) - math.sin(heading))
            y -= speed / rate * (math.cos(turned) - math.cos(heading))
            heading = turned
    return np.array([x, y]), heading


def turning_mission(**extra):
    rng = np.random.default_rng(11)
    slots = rng.uniform(-150, 150, size=(2, 3, 2))
    return sdfast.Mission(slots=slots, leader_speed=5.0, max_speed=20.0, commands=(1, 2, 3, 3), **{"omega_max": 0.3, **extra})


def test_missions_price_every_flight_with_turns():
    from sdfast import costs

    for heading in ("matched", "free"):
        mission = turning_mission(heading=heading, delay=0.4)
        slots = mission.slots
        c = costs.transition_costs(mission)
        sd = costs.standby_points(mission)
        c0 = costs.standby_costs(mission, sd)
        kw = {"leader_speed": 5.0, "max_speed": 20.0, "omega_max": 0.3, "heading": heading, "delay": 0.4}
        for i in range(2):
            for a in range(3):
                assert c[i, a, a] == 0.0
                for b in range(3):
                    assert c[i, a, b] == sdfast.turn_time(slots[i, a], slots[i, b], **kw).time
                    if heading == "matched" and a != b:
                        assert c[i, a, b] == pytest.approx(
                            reference.turn_time(slots[i, b] - slots[i, a], 5.0, 20.0, 0.3, 0.4), rel=1e-7
                        )
                assert c0[i, a] == sdfast.turn_time(sd[i], slots[i, a], **kw).time
        # The scenario statistics are the engine's on those costs.
        result = sdfast.evaluate(mission)
        for i, uav in enumerate(result.uavs):
            stats = sdfast.evaluate_scenarios(c[i], c0[i], list(mission.commands))
            assert uav.stats.delta_avg == pytest.approx(stats.delta_avg, rel=1e-12)
            assert uav.stats.tp_mean == pytest.approx(stats.tp_mean, rel=1e-12)


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        ({"idle_time": 30.0, "return_speed": "optimal", "aircraft": sdfast.Aircraft(40.0, 0.6, 1.225, 0.03, 0.9, 8.0)},
         "^omega_max: .*optimal"),
        ({"acceleration": 2.0}, "^omega_max: .*acceleration"),
        ({"assignment": "bottleneck"}, "^omega_max: .*assignment"),
        ({"heading": "sideways"}, "^heading: "),
        ({"delay": -1.0}, "^delay: "),
        ({"omega_max": 0.0}, "^omega_max: "),
    ],
)
def test_turning_missions_refuse_what_is_not_turn_aware_yet(extra, match):
    with pytest.raises(ValueError, match=match):
        turning_mission(**extra)
    with pytest.raises(ValueError, match="^omega_max: heading and delay"):
        sdfast.Mission(slots=np.zeros((1, 2, 2)) + [[0, 0], [1, 1]], leader_speed=5.0, max_speed=20.0, commands=(1, 2),
                       heading="free")  # fmt: skip


def test_run_shows_the_straight_line_pricing_beside(capsys):
    from sdfast.cli import main

    assert main(["run", "example4", "--omega-max", "0.05", "--delay", "0.5"]) == 0
    out = capsys.readouterr().out
    assert "turns at most 0.05 rad/s (radius 400 m at max_speed), matched heading, delay 0.5 s" in out
    assert "priced without turns" in out and "turn-aware Delta_avgT" in out
    assert main(["run", "example4", "--omega-max", "0.05", "--json", "-"]) == 0
    import json

    doc = json.loads(capsys.readouterr().out)
    plain = sdfast.evaluate(sdfast.load_mission(sdfast.examples.path("example4")))
    assert main(["run", "example4", "--omega-max", "0.05", "--standby", "all"]) == 0
    assert "the same choices priced without turns" in capsys.readouterr().out
    assert main(["run", "example4", "--omega-max", "0.05", "--standby", "all", "--json", "-"]) == 0
    every = json.loads(capsys.readouterr().out)
    assert every["straight_line"]["distance"]["formation"]["delta_avg"] == pytest.approx(plain.formation.delta_avg, rel=1e-12)
    assert doc["straight_line"]["formation"]["delta_avg"] == pytest.approx(plain.formation.delta_avg, rel=1e-12)
    assert doc["formation"]["delta_avg"] != pytest.approx(plain.formation.delta_avg, rel=1e-3)


def test_no_simulated_switch_beats_the_free_heading_time():
    # Flown at constant speed under the guidance law, a switch to a slot beyond the turning
    # circles (|d| >= 4 r) arrives within the arrival radius no sooner than the turn-aware
    # free-heading time less the radius' share, radius / (V - V_l), and a step. (Closer in, a
    # pursuit can pass within the radius long before an exact intercept: docs/model.md.)
    rng = np.random.default_rng(0)
    flown_count = 0
    while flown_count < 60:
        a, b = rng.uniform(-300, 300, 2), rng.uniform(-300, 300, 2)
        if np.hypot(*(b - a)) < 4 * 40.0:
            continue
        kw = {"leader_speed": rng.uniform(0, 12), "max_speed": 20.0, "omega_max": 0.5}
        delay = float(rng.choice([0.0, 0.3]))
        flown = sdfast.simulate_switch(a, b, delay=delay, dt=0.01, v_min=20.0, record=False, **kw)
        free = sdfast.turn_time(a, b, heading="free", delay=delay, **kw)
        if flown.arrived:
            flown_count += 1
            assert flown.arrival_time >= free.time - 5.0 / (20.0 - kw["leader_speed"]) - 0.01


def test_turn_aware_standby_points_are_never_worse_than_where_they_start():
    rng = np.random.default_rng(5)
    slots = rng.uniform(-120, 120, size=(4, 3, 2))
    q = np.array([0.5, 0.3, 0.2])
    r = sdfast.turn_standby(slots, q, **KW)
    assert r.x.shape == (4, 2) and r.time.shape == (4,)
    for i in range(4):
        def expected(x, i=i):
            return float(q @ sdfast.turn_time(x, slots[i], **KW).time)

        assert r.time[i] == pytest.approx(expected(r.x[i]), rel=1e-12)
        assert r.time[i] <= expected(r.start[i]) * (1 + 1e-12)
        for slot in slots[i]:
            assert r.time[i] <= expected(slot) * (1 + 1e-12)
    mission = turning_mission(standby="time")
    from sdfast import costs

    points = costs.standby_points(mission)
    refined = sdfast.turn_standby(mission.slots, mission.weights, leader_speed=5.0, max_speed=20.0, omega_max=0.3)
    assert np.array_equal(points, refined.x)
    with pytest.raises(ValueError, match="^points: "):
        sdfast.turn_standby(np.zeros((3, 3)), **KW)


def test_returns_cut_short_by_the_idle_time_end_on_their_arcs():
    from sdfast import costs

    slots = np.array([[[0.0, 0.0], [600.0, 0.0]], [[0.0, 300.0], [-400.0, 300.0]]])
    mission = sdfast.Mission(slots=slots, leader_speed=5.0, max_speed=20.0, commands=(1, 2), idle_time=10.0,
                             omega_max=0.1)  # fmt: skip
    sd = np.array([[900.0, 0.0], [-400.0, 600.0]])
    flights = costs.return_flights(mission, sd, 10.0)
    # Straight ahead from (600, 0): no turn, 10 s at 20 m/s against the leader's 5.
    assert flights.reach[0, 1] == pytest.approx([600.0 + 15.0 * 10.0, 0.0], abs=1e-9)
    # From (-400, 300) to (-400, 600), 300 m to the left: 10 s along its turn-aware path (exact
    # arcs of radius 200 m), the leader frame sliding back by 5 m/s.
    path = sdfast.turn_time([-400.0, 300.0], [-400.0, 600.0], leader_speed=5.0, max_speed=20.0, omega_max=0.1)
    x, y, h, left = -400.0, 300.0, 0.0, 10.0
    for rate, duration in path.segments:
        step = min(duration, left)
        left -= step
        if rate == 0:
            x, y = x + 20.0 * step * np.cos(h), y + 20.0 * step * np.sin(h)
        else:
            h1 = h + rate * step
            x, y, h = x + 20.0 / rate * (np.sin(h1) - np.sin(h)), y + 20.0 / rate * (np.cos(h) - np.cos(h1)), h1
    assert flights.time[1, 1] > 10.0 and path.word[0] == "L"
    assert flights.reach[1, 1] == pytest.approx([x - 50.0, y], abs=1e-6)
    assert all(math.isfinite(s.delta_avg) for s in sdfast.evaluate_idle(mission).stats)


def test_collision_screening_follows_the_arcs():
    # Approach 1's switch 1 -> 2 screened along the turn-aware arcs, against the same paths
    # sampled independently (and far more densely) with sdfast.turn_path.
    slots = np.array([[[0.0, 0.0], [-50.0, 80.0]], [[0.0, 60.0], [40.0, -30.0]]])
    plain = sdfast.Mission(slots=slots, leader_speed=5.0, max_speed=20.0, commands=(1, 2), safety_distance=1e6)
    turning = dataclasses.replace(plain, omega_max=0.1)

    def switch_1_2(result):
        return next(c.separation for c in result.conflicts if (c.approach, c.origin, c.target) == (1, 1, 2))

    kw = {"leader_speed": 5.0, "max_speed": 20.0, "omega_max": 0.1}
    longest = max(sdfast.turn_time(slots[i, 0], slots[i, 1], **kw).time for i in range(2))
    times = np.linspace(0, longest, 40001)
    a = sdfast.turn_path(slots[0, 0], slots[0, 1], times, **kw)
    b = sdfast.turn_path(slots[1, 0], slots[1, 1], times, **kw)
    dense = float(np.min(np.hypot(*(a - b).T)))
    assert switch_1_2(sdfast.screen_collisions(turning)) == pytest.approx(dense, abs=5e-3)
    assert switch_1_2(sdfast.screen_collisions(plain)) != pytest.approx(dense, abs=1.0)  # the arcs matter
