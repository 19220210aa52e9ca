"""sdfast.turn_time: the segments, flown by the integrator, reach the moving slot; shapes,
bounds and bad input."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import sdfast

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
