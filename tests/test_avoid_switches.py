"""The switches fixed slots make all the time (swaps, rotations of a ring, reversals of a
column, mirrors of a line abreast), each planned on the straight-line and the aircraft model
and flown by an independent sampler of the returned plans (every 0.01 s, exact on the
polylines between samples): the safety distance is kept, nothing is refused, and the
makespan lies between its lower bound and the bound of the stated guarantee."""

import numpy as np
import pytest

import sdfast
from test_avoid import FIXED_WING, check

R = 10.0
LINES = dict(leader_speed=15.0, max_speed=25.0)


def ring(n: int, spacing: float) -> np.ndarray:
    """n UAVs on a circle behind the leader, neighbours `spacing` m apart."""
    radius = spacing / (2 * np.sin(np.pi / n))
    a = 2 * np.pi * np.arange(n) / n
    return np.stack([-2 * R - radius * (1 + np.cos(a)) - 30, radius * np.sin(a)], axis=1)


def column(n: int, spacing: float) -> np.ndarray:
    return np.array([[-40.0 - spacing * i, 0.0] for i in range(n)])


def abreast(n: int, spacing: float) -> np.ndarray:
    return np.array([[-40.0, spacing * (i - (n - 1) / 2)] for i in range(n)])


def switches():
    yield "abreast swap", abreast(2, 40), abreast(2, 40)[::-1]
    yield "column swap", column(2, 40), column(2, 40)[::-1]
    diagonal = np.array([[-40.0, -20.0], [-80.0, 20.0]])
    yield "diagonal swap", diagonal, diagonal[::-1]
    for n, spacing in [(3, 30), (4, 30 * np.sqrt(2)), (6, 40), (8, 30), (12, 30)]:
        yield f"ring of {n} rotated", ring(n, spacing), np.roll(ring(n, spacing), -1, axis=0)
    for n in (3, 4, 6, 8):
        yield f"column of {n} reversed", column(n, 40), column(n, 40)[::-1]
    for n in (4, 6, 8):
        yield f"line abreast of {n} mirrored", abreast(n, 40), abreast(n, 40)[::-1]


CASES = list(switches())
MODELS = {"lines": LINES, "trapezoid": dict(LINES, acceleration=2.0), "aircraft": FIXED_WING}


def moving_time(r: sdfast.Deconfliction) -> float:
    """The stated bound on the makespan: the UAVs' flying times summed (holds excluded)."""
    total = 0.0
    for i, legs in enumerate(r.route):
        points = np.vstack([r.start[i], legs[:, :-1]])
        moves = np.linalg.norm(np.diff(points, axis=0), axis=1) > 0
        total += legs[moves, -1].sum()
    return total


@pytest.mark.parametrize("model", list(MODELS))
@pytest.mark.parametrize("name,start,target", CASES, ids=[c[0] for c in CASES])
def test_hard_switches_are_planned_and_flown_safely(name, start, target, model):
    kw = MODELS[model]
    r = sdfast.deconflict(start, target, safety_distance=R, **kw)
    accel = kw.get("acceleration") if model != "aircraft" else None
    check(r, R, leader=True, accel=accel, speeds=kw)
    # Every UAV arrives at its target, and its route's legs add up to its time.
    assert r.lower_bound == r.free_makespan
    np.testing.assert_allclose([legs[-1, :-1] for legs in r.route], target, atol=1e-9)
    np.testing.assert_allclose([legs[:, -1].sum() for legs in r.route], r.time, rtol=1e-12)
    assert r.lower_bound - 1e-9 <= r.makespan <= moving_time(r) + 1e-6


def test_a_swap_steps_aside_off_the_swap_line():
    # A target on the other's start: no wait clears it, so a UAV steps aside, holds off the
    # swap line by more than the safety distance, and goes on once the way is clear.
    # (It holds there only if the other has not passed by the time it arrives.)
    start = abreast(2, 40)
    r = sdfast.deconflict(start, start[::-1], safety_distance=R, **LINES)
    stepped = [i for i, v in enumerate(r.via) if v is not None]
    assert stepped
    for i in stepped:
        off = abs(r.via[i][0] - start[i][0])  # the swap line is x = const
        assert off > R, r.via


def test_only_what_cannot_be_flown_is_refused():
    start = abreast(2, 40)
    near = start.copy()
    near[1] = near[0] + [0.0, R / 2]
    with pytest.raises(sdfast.SdfastError, match="^target: UAV 1 and UAV 2 end 5.0"):
        sdfast.deconflict(start, near, safety_distance=R, **LINES)
    with pytest.raises(sdfast.SdfastError, match="^start: UAV 1 and UAV 2 start 5.0"):
        sdfast.deconflict(near, start, safety_distance=R, **LINES)


def test_the_earliest_plan_is_kept():
    # A crossing clears by waiting; a plan with side steps takes longer, so the direct one
    # stays: the makespan is the wait plus the flight, not a side step's.
    kw = dict(leader_speed=0.0, max_speed=10.0)
    r = sdfast.deconflict([[-20, 0], [0, -20]], [[20, 0], [0, 20]], safety_distance=R, leader=False, **kw)
    assert r.via == (None, None)
    np.testing.assert_allclose(r.makespan, r.delay[1] + r.time[1])


def dense_exchange(seed: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """n UAVs on a grid of 2.5 safety distances behind the leader, sent to a permutation."""
    rng = np.random.default_rng(seed)
    side = int(np.ceil(np.sqrt(n)))
    grid = np.array([[-2.5 * R * (1 + i), 2.5 * R * (j - side / 2)] for i in range(side) for j in range(side)])
    start = grid[rng.choice(len(grid), n, replace=False)]
    return start, start[rng.permutation(n)]


@pytest.mark.parametrize(("model", "n"), [("lines", 10), ("lines", 20), ("lines", 50), ("trapezoid", 12)])
def test_random_dense_exchanges_on_straight_lines_are_never_refused(model, n):
    # The lane plan always exists on straight lines: every exchange is planned, flown safely
    # by the sampler, and arrives within the stated bound.
    kw = MODELS[model]
    for seed in range(3):
        start, target = dense_exchange(seed, n)
        r = sdfast.deconflict(start, target, safety_distance=R, **kw)
        check(r, R, leader=True, accel=kw.get("acceleration"), speeds=kw)
        assert r.lower_bound - 1e-9 <= r.makespan <= moving_time(r) + 1e-6
        np.testing.assert_allclose([legs[-1, :-1] for legs in r.route], target, atol=1e-9)


def test_a_3d_dense_exchange_on_lines_is_planned():
    # Altitude layers: the similarity plan (expand, exchange, contract) covers 3-D switches.
    rng = np.random.default_rng(1)
    flat, _ = dense_exchange(3, 16)
    start = np.c_[flat, rng.choice([0.0, 2.5 * R], len(flat))]
    target = start[rng.permutation(len(start))]
    r = sdfast.deconflict(start, target, safety_distance=R, **LINES)
    check(r, R, leader=True, speeds=LINES)
    assert r.makespan <= moving_time(r) + 1e-6


@pytest.mark.parametrize("n", [10, 20, pytest.param(50, marks=pytest.mark.slow)])
def test_random_dense_exchanges_under_the_aircraft_model_are_never_refused(n):
    # The aircraft's lane plan (five phases along and across the track) always exists for
    # flat switches: every exchange is planned, flown safely by the sampler, and arrives
    # at its targets in the slot state.
    kw = MODELS["aircraft"]
    for seed in range(2):
        start, target = dense_exchange(seed, n)
        r = sdfast.deconflict(start, target, safety_distance=R, **kw)
        check(r, R, leader=True, speeds=kw)
        np.testing.assert_allclose([legs[-1, :-1] for legs in r.route], target, atol=1e-9)
        # An independent flight of each UAV's pieces ends on its target in the slot state.
        for a, b, segments in zip(start, target, r.segments):
            end = sdfast.fly_segments(segments, leader_speed=15.0, start_speed=15.0)
            np.testing.assert_allclose(a + end.displacement[:2], b, atol=1e-6)
            assert abs(end.speed - 15.0) < 1e-9 and abs(np.sin(end.heading)) < 1e-9


def test_chained_legs_end_in_the_slot_state_under_free_heading():
    # A side step or detour is two plans; the first ends where the second starts, in the slot
    # state, even when the switch's heading is free: the flown pieces reach every target.
    kw = dict(MODELS["aircraft"], heading="free")
    start = abreast(2, 40)
    r = sdfast.deconflict(start, start[::-1], safety_distance=R, **kw)
    check(r, R, leader=True, speeds=kw)
    assert any(v is not None for v in r.via)
    for a, b, segments in zip(start, start[::-1], r.segments):
        end = sdfast.fly_segments(segments, leader_speed=15.0, start_speed=15.0)
        np.testing.assert_allclose(a + end.displacement[:2], b, atol=1e-6)


def stack(n: int, spacing: float) -> np.ndarray:
    """n UAVs stacked `spacing` m apart in altitude, one point of the plane behind the leader."""
    return np.array([[-40.0, 0.0, spacing * i] for i in range(n)])


def switches_3d():
    yield "stack of 2 swapped", stack(2, 15), stack(2, 15)[::-1]
    yield "stack of 4 reversed", stack(4, 15), stack(4, 15)[::-1]
    tilted = np.c_[abreast(4, 12), 12.0 * np.arange(4)]
    yield "tilted line of 4 mirrored", tilted, tilted[::-1]
    yield "stack of 3 to a column", stack(3, 15), np.c_[column(3, 15), np.zeros(3)]
    yield "column of 3 reversed", np.c_[column(3, 15), np.full(3, 12.0)], np.c_[column(3, 15), np.full(3, 12.0)][::-1]


CASES_3D = list(switches_3d())


@pytest.mark.parametrize("climb_rate", [None, 3.0])
@pytest.mark.parametrize("name,start,target", CASES_3D, ids=[c[0] for c in CASES_3D])
def test_3d_switches_under_the_aircraft_model_are_planned_and_flown_safely(name, start, target, climb_rate):
    # Stacks and tilted lines put targets on other UAVs' starts in the plane and in altitude:
    # the level plan (altitude levels in the orders the ends need, changed halfway at points
    # apart in the plane when no one order serves both) always exists.
    kw = dict(FIXED_WING, climb_rate=climb_rate)
    r = sdfast.deconflict(start, target, safety_distance=R, **kw)
    check(r, R, leader=True, speeds=kw)
    np.testing.assert_allclose([legs[-1, :-1] for legs in r.route], target, atol=1e-9)
    np.testing.assert_allclose([legs[:, -1].sum() for legs in r.route], r.time, rtol=1e-12)
    for a, b, segments in zip(start, target, r.segments):
        end = sdfast.fly_segments(segments, leader_speed=15.0, start_speed=15.0)
        np.testing.assert_allclose(a + end.displacement, b, atol=1e-6)
        assert abs(end.speed - 15.0) < 1e-9 and abs(np.sin(end.heading)) < 1e-9
        if climb_rate is not None:
            # Every piece climbs within the climb rate.
            assert np.all(np.abs(segments[:, 2]) <= climb_rate * (1 + 1e-9))


@pytest.mark.parametrize("n", [10, 20])
def test_a_climb_rate_never_makes_a_flat_exchange_later(n):
    # A bigger envelope never costs time: with a climb rate the level plan joins the
    # candidates (UAVs whose flights come near each other at different altitudes), and on
    # a flat switch every other candidate is the same.
    for seed in range(2):
        start, target = dense_exchange(seed, n)
        flat = sdfast.deconflict(start, target, safety_distance=R, **MODELS["aircraft"])
        kw = dict(MODELS["aircraft"], climb_rate=3.0)
        climbing = sdfast.deconflict(start, target, safety_distance=R, **kw)
        check(climbing, R, leader=True, speeds=kw)
        assert climbing.makespan <= flat.makespan + 1e-9
