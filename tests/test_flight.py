"""The aircraft model's plans from Python: flown independently by NumPy they reach the slot;
their bounds never exceed another planner's flyable times; the closed forms hold."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import sdfast

FIXED_WING = dict(leader_speed=15.0, max_speed=25.0, min_speed=12.0, acceleration=2.0, omega_max=0.5, delay=0.2)
coord = st.floats(-150, 150, allow_nan=False)


@given(x=coord, y=coord, z=st.floats(-20, 20), three=st.booleans(), heading=st.sampled_from(["matched", "free"]),
       climb=st.sampled_from([None, 2.0]), accel=st.sampled_from([None, 2.0]))
def test_numpy_flight_reaches_the_slot(x, y, z, three, heading, climb, accel):
    target = [x, y, z] if three else [x, y]
    kw = dict(FIXED_WING, acceleration=accel, climb_rate=climb, heading=heading)
    p = sdfast.plan_switch(np.zeros(len(target)), target, **kw)
    end = sdfast.fly_segments(p.segments, leader_speed=15.0, start_speed=p.start_speed)
    scale = 1 + sum(abs(c) for c in target)
    assert np.allclose(end.displacement[: len(target)], target, rtol=0, atol=1e-6 * scale)
    assert math.isclose(p.segments[:, 3].sum(), p.time, rel_tol=1e-9, abs_tol=1e-12)
    assert 0 <= p.bound <= p.time and p.gap == pytest.approx(p.time - p.bound)
    if heading == "matched":
        assert abs(math.remainder(end.heading, 2 * math.pi)) < 1e-9 and end.speed == pytest.approx(15.0)


@given(x=coord, y=coord, heading=st.sampled_from(["matched", "free"]))
def test_bound_never_exceeds_a_constant_speed_plan(x, y, heading):
    # turn_time flies at max_speed from the start: flyable here when speed changes are instant.
    kw = dict(leader_speed=15.0, max_speed=25.0, omega_max=0.5, heading=heading)
    other = sdfast.turn_time([0, 0], [x, y], **kw).time
    p = sdfast.plan_switch([0, 0], [x, y], min_speed=12.0, delay=0.0, **kw)
    assert p.bound <= other * (1 + 1e-9)


def test_fixed_wing_cases_are_priced_by_slowing_down_or_weaving():
    behind = sdfast.plan_switch([0, 0], [-5, 0], **FIXED_WING)
    ahead = sdfast.plan_switch([0, 0], [5, 0], **FIXED_WING)
    side = sdfast.plan_switch([0, 0], [5, 0.6], **FIXED_WING)
    # Ahead: the straight closed form 2 sqrt(d / a) (the speed peaks at 18.2 m/s).
    assert ahead.time == pytest.approx(2 * math.sqrt(5 / 2), rel=1e-12) and ahead.word == "S"
    # Behind, slowing down in a straight line (15 -> 12 -> 15 m/s: ramps of 1.5 s cover 4.5 m,
    # the last 0.5 m at 3 m/s) is flyable but not least-time: a weave at low speed loses
    # ground faster (its heading error shortens the leader-frame advance).
    straight = 3.0 + 0.5 / 3.0
    assert behind.time < straight - 0.1 and behind.word in ("LRL", "RLR")
    assert behind.bound <= behind.time
    assert side.time - ahead.time < 0.5


def test_a_switch_the_speed_change_times_is_certified_at_that_time():
    # Starting at the top speed close to the slot, slowing at 0.6 m/s^2 to the slot speed
    # takes (25 - 15) / 0.6 s: the plan turns four times while it slows and arrives exactly
    # then, at its bound.
    p = sdfast.plan_switch([0.0, 0.0], [3.16, 3.34], start_heading=-1.14, start_speed=25.0, leader_speed=15.0,
                           max_speed=25.0, min_speed=12.0, acceleration=(1.0, 0.6), omega_max=0.5)
    change = (25.0 - 15.0) / 0.6
    assert p.time == pytest.approx(change, rel=1e-9) and p.bound == pytest.approx(p.time, rel=1e-9)
    assert p.word in ("LRLR", "RLRL")
    end = sdfast.fly_segments(p.segments, leader_speed=15.0, start_speed=25.0, start_heading=-1.14)
    assert np.allclose(end.displacement[:2], [3.16, 3.34], atol=1e-6) and abs(end.speed - 15.0) < 1e-9


def test_batches_broadcast_and_match_single_calls():
    rng = np.random.default_rng(1)
    targets = rng.uniform(-80, 80, size=(3, 4, 2))
    batch = sdfast.plan_switch([0, 0], targets, **FIXED_WING)
    assert batch.time.shape == (3, 4) and batch.segments.shape[:2] == (3, 4)
    one = sdfast.plan_switch([0, 0], targets[2, 1], **FIXED_WING)
    assert batch.time[2, 1] == one.time and batch.word[2, 1] == one.word


@pytest.mark.parametrize(
    "kw, name",
    [
        (dict(min_speed=30.0), "min_speed"),
        (dict(omega_max=math.inf), "omega_max"),
        (dict(acceleration=-1.0), "acceleration"),
        (dict(climb_rate=0.0), "climb_rate"),
        (dict(delay=-1.0), "delay"),
        (dict(heading="sideways"), "heading"),
    ],
)
def test_bad_values_name_the_argument(kw, name):
    with pytest.raises(ValueError, match=name):
        sdfast.plan_switch([0, 0], [10, 0], **dict(FIXED_WING, **kw))


def test_bad_shapes_and_types():
    with pytest.raises(ValueError, match="target"):
        sdfast.plan_switch([0, 0], [1, 2, 3, 4], **FIXED_WING)
    with pytest.raises(ValueError, match="target"):
        sdfast.plan_switch([0, 0], [1, 2, 3], **FIXED_WING)
    with pytest.raises(TypeError, match="omega_max"):
        sdfast.plan_switch([0, 0], [1, 2], **dict(FIXED_WING, omega_max="fast"))


TRACK = dict(leader_speed=15.0, max_speed=25.0, v_min=12.0, accel_max=2.0, omega_max=0.5, delay=0.2, dt=0.01,
             arrival_radius=1.0)  # fmt: skip


def test_the_simulator_flies_the_plan_and_holds_the_slot():
    rng = np.random.default_rng(5)
    starts, targets = rng.uniform(-80, 80, (200, 2)), rng.uniform(-80, 80, (200, 2))
    r = sdfast.simulate_switch(starts, targets, guidance="plan", **TRACK)
    assert r.arrived.all()
    # flown against planned: within 2 % + 0.5 s on formation-scale switches
    assert np.mean(np.abs(r.arrival_time - r.plan_time) <= 0.02 * r.plan_time + 0.5) >= 0.95


def test_plan_guidance_honours_v_min_and_arrives_on_heading():
    r = sdfast.simulate_switch([0, 0], [-5, 0], guidance="plan", **TRACK)
    assert r.arrived and r.speed.min() >= 12.0 - 1e-9 and r.speed.min() < 13.0
    i = np.searchsorted(r.t, r.arrival_time)
    assert abs(math.remainder(r.heading[i], 2 * math.pi)) <= 0.1 and abs(r.speed[i] - 15.0) <= 0.5
    assert np.hypot(*(r.leader[i] - [-5, 0])) <= 1.0


def test_plan_guidance_bad_settings_name_the_argument():
    with pytest.raises(ValueError, match="guidance"):
        sdfast.simulate_switch([0, 0], [5, 0], guidance="chase", **TRACK)
    with pytest.raises(ValueError, match="hold_time"):
        sdfast.simulate_switch([0, 0], [5, 0], guidance="plan", hold_time=-1.0, **TRACK)


@given(x=coord, y=coord, frac=st.lists(st.floats(0, 1.3), min_size=1, max_size=6))
def test_plan_path_agrees_with_the_numpy_flight(x, y, frac):
    kw = dict(FIXED_WING, omega_max=0.5)
    p = sdfast.plan_switch([1.0, 2.0], [x, y], **kw)
    times = np.sort(np.array(frac) * max(p.time, 1e-9))
    pts = sdfast.flight.plan_path([1.0, 2.0], [x, y], times, **kw)
    for t, q in zip(times, pts):
        want = np.array([1.0, 2.0]) + sdfast.flight.position_at(p.segments, t, leader_speed=15.0, start_speed=p.start_speed)[:2]
        assert np.allclose(q, want, atol=1e-6 * (1 + abs(x) + abs(y)))
