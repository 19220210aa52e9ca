"""Collision-free reconfiguration: every safe plan is flown independently (NumPy for straight
lines and for the plans' pieces, the core's plan sampler for dense separation checks) and its
separation checked at every instant against the safety distance."""

import dataclasses
import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import sdfast
from sdfast import _core, examples
from sdfast.analyses.avoidance import avoidance_report, separated_standby
from sdfast.costs import aircraft_model
from sdfast.flight import position_at

FIXED_WING = dict(leader_speed=15.0, max_speed=25.0, min_speed=12.0, acceleration=2.0, omega_max=0.5, delay=0.2)
#: Sampling step (s) of the independent flights; chords of pieces whose acceleration is at
#: most A stray from them by A dt^2 / 8 (A < 13 m/s^2 here: under 2e-4 m).
DT = 0.01
SLACK = 1e-3


def _line_points(r: sdfast.Deconfliction, i: int, t: np.ndarray, accel: float | None, speeds: dict) -> np.ndarray:
    """NumPy flight of UAV i's route: straight legs (each rest to rest with an acceleration)
    and holds, after its delay."""
    out = np.repeat(r.start[i][None], len(t), axis=0).astype(float)
    t0, p = r.delay[i], r.start[i]
    for leg in r.route[i]:
        q, dur = leg[:-1], leg[-1]
        d = q - p
        dist = np.linalg.norm(d)
        h = np.clip(t - t0, 0.0, dur)
        if dist == 0 or dur == 0:
            share = np.ones_like(h)
        elif accel is None:
            share = h / dur
        else:
            peak = 0.5 * (accel * dur - np.sqrt(max((accel * dur) ** 2 - 4 * accel * dist, 0.0)))
            ramp = peak / accel
            s = np.where(h < ramp, 0.5 * accel * h**2,
                         np.where(h < dur - ramp, 0.5 * accel * ramp**2 + peak * (h - ramp),
                                  dist - 0.5 * accel * (dur - h) ** 2))  # fmt: skip
            share = s / dist
        sel = t >= t0
        out[sel] = p + share[sel, None] * d
        t0, p = t0 + dur, q
    return out


def _plan_points(r: sdfast.Deconfliction, t: np.ndarray) -> np.ndarray:
    """UAV paths (N, T, D) by the core's plan sampler (flight::points_at, not the avoidance
    module's), each shifted by its delay."""
    n, dim = r.start.shape
    out = np.empty((n, len(t), dim))
    for i in range(n):
        seg = r.segments[i][None]
        h = np.clip(t - r.delay[i], 0.0, None)
        rel = _core.plan_points_batch(np.ascontiguousarray(seg), np.array([r.start_speed]), np.zeros(1), r.leader_speed,
                                      np.ascontiguousarray(h))[0]  # fmt: skip
        out[i] = r.start[i] + rel[:, :dim]
    return out


def flown_separation(r: sdfast.Deconfliction, *, leader: bool, accel=None, speeds=None) -> float:
    """Least separation of the independent flights sampled every DT s (straight between samples:
    exact on those polylines), the leader at the origin included."""
    t = np.arange(0.0, r.makespan + 1.0, DT)
    if r.segments is None:
        paths = np.stack([_line_points(r, i, t, accel, speeds) for i in range(len(r.start))])
    else:
        paths = _plan_points(r, t)
    if leader:
        paths = np.concatenate([paths, np.zeros((1,) + paths.shape[1:])])
    return sdfast.min_separation(np.swapaxes(paths, 0, 1), t).min


def check(r: sdfast.Deconfliction, limit: float, *, leader: bool, accel=None, speeds=None) -> float:
    sep = flown_separation(r, leader=leader, accel=accel, speeds=speeds)
    assert sep >= limit - SLACK, (sep, r)
    # The certified bound holds, and is met: no flown instant is closer than it.
    assert r.min_separation >= limit, r
    assert r.min_separation <= sep + SLACK
    assert r.makespan >= r.free_makespan - 1e-9
    np.testing.assert_allclose(r.arrival.max(), r.makespan)
    return sep


def test_a_crossing_waits_for_the_first_uav():
    kw = dict(leader_speed=0.0, max_speed=10.0)
    r = sdfast.deconflict([[-20, 0], [0, -20]], [[20, 0], [0, 20]], safety_distance=10, leader=False, **kw)
    assert r.delay[0] == 0 and r.delay[1] > 0 and r.waited_for == (None, "UAV 1")
    check(r, 10, leader=False, speeds=kw)
    # Without avoidance they meet at the origin at the same instant.
    free = sdfast.straight_separation(r.start, r.target, r.time)
    assert free.min < 1e-9
    json.dumps(r.as_dict())


def test_a_swap_is_planned_with_a_side_step():
    # Each target is the other's start: no wait clears it, so one UAV steps aside.
    kw = dict(leader_speed=0.0, max_speed=10.0)
    r = sdfast.deconflict([[0, 20], [0, -20]], [[0, -20], [0, 20]], safety_distance=10, leader=False, **kw)
    assert sum(len(legs) > 1 for legs in r.route) >= 1
    check(r, 10, leader=False, speeds=kw)
    np.testing.assert_allclose([legs[:, -1].sum() for legs in r.route], r.time)


def test_the_precondition_is_checked_first():
    with pytest.raises(sdfast.SdfastError, match="^start: UAV 1 and UAV 2 start 5.0"):
        sdfast.deconflict([[0, 20], [0, 25]], [[0, -20], [0, 40]], safety_distance=10, leader_speed=0, max_speed=10)
    with pytest.raises(sdfast.SdfastError, match="^target: UAV 1 and the leader end"):
        sdfast.deconflict([[0, 20]], [[3, 0]], safety_distance=10, leader_speed=0, max_speed=10)
    with pytest.raises(sdfast.SdfastError, match="safety_distance"):
        sdfast.deconflict([[0, 20]], [[30, 0]], safety_distance=-1, leader_speed=0, max_speed=10)
    with pytest.raises(sdfast.SdfastError, match="priority: expected each UAV index 0..1 once"):
        sdfast.deconflict([[0, 20], [0, -20]], [[9, 20], [9, -20]], safety_distance=10, leader_speed=0,
                          max_speed=10, priority=[0, 0])  # fmt: skip
    with pytest.raises(sdfast.SdfastError, match="min_speed"):
        sdfast.deconflict([[0, 20]], [[30, 20]], safety_distance=10, leader_speed=0, max_speed=10, omega_max=0.5,
                          min_speed=5)  # fmt: skip


def test_the_leader_in_the_way_is_passed_by_a_detour():
    kw = dict(leader_speed=5.0, max_speed=20.0)
    alone = sdfast.deconflict([[60, 0]], [[-60, 0]], safety_distance=15, leader=False, **kw)
    assert alone.via == (None,) and alone.min_separation == np.inf
    r = sdfast.deconflict([[60, 0]], [[-60, 0]], safety_distance=15, **kw)
    assert r.via[0] is not None and r.makespan > alone.makespan
    check(r, 15, leader=True, speeds=kw)
    accel = sdfast.deconflict([[60, 0]], [[-60, 0]], safety_distance=15, acceleration=3.0, **kw)
    check(accel, 15, leader=True, accel=3.0, speeds=kw)


def test_mirror_image_crossings_are_deconflicted():
    # Two UAVs behind the leader swap sides on mirror-image paths of equal time: left to
    # themselves they meet on the axis.
    start, target = np.array([[-40.0, 20], [-40, -20]]), np.array([[-70.0, -20], [-70, 20]])
    t = np.arange(0.0, 20.0, DT)
    free = sdfast.flight.plan_path(start, target, t, **FIXED_WING)
    assert sdfast.min_separation(np.swapaxes(free, 0, 1), t).min < 1.0
    r = sdfast.deconflict(start, target, safety_distance=10, **FIXED_WING)
    check(r, 10, leader=True)
    assert r.makespan > r.free_makespan and r.waited_for == (None, "UAV 1")


def test_every_fixed_wing_switch_is_safe_when_flown():
    m = sdfast.load_mission(examples.path("fixed_wing"))
    kw = aircraft_model(m)
    for a in range(m.n_formations):
        for b in range(m.n_formations):
            if a != b:
                r = sdfast.deconflict(m.slots[:, a], m.slots[:, b], safety_distance=10, **kw)
                check(r, 10, leader=True)


def test_positions_are_the_numpy_flight_of_the_segments():
    r = sdfast.deconflict([[-40.0, 20], [-40, -20]], [[-90.0, -20], [-90, 20]], safety_distance=10, **FIXED_WING)
    times = np.array([0.0, 0.7, 2.5, 6.0, r.makespan + 2])
    got = r.positions(times)
    for i in range(2):
        for k, t in enumerate(times):
            rows = r.segments[i][np.any(r.segments[i] != 0, axis=1)]
            want = r.start[i] + position_at(rows, max(t - r.delay[i], 0.0), leader_speed=15.0, start_speed=15.0)[:2]
            np.testing.assert_allclose(got[i, k], want, atol=1e-6)


def test_3d_crossings_keep_the_distance_in_space():
    start = np.array([[-40.0, 20, 0], [-40, -20, 5]])
    target = np.array([[-90.0, -20, 5], [-90, 20, 0]])
    r = sdfast.deconflict(start, target, safety_distance=10, climb_rate=2.0, **FIXED_WING)
    check(r, 10, leader=True)


@st.composite
def formations(draw, n_max=4, spread=120.0, gap=16.0):
    """Start and target slots of 2..n_max UAVs, pairwise and from the leader at least ``gap``
    apart (behind or beside the leader, where followers fly), drawn from a seeded generator."""
    n = draw(st.integers(2, n_max))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    sets = []
    for _ in range(2):
        pts: list[np.ndarray] = []
        while len(pts) < n:
            p = rng.uniform([-spread, -spread], [20.0, spread])
            if np.linalg.norm(p) >= gap and all(np.linalg.norm(p - q) >= gap for q in pts):
                pts.append(p)
        sets.append(np.array(pts))
    return sets[0], sets[1]


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(formations())
def test_random_formations_fly_safely_under_the_aircraft_model(ends):
    start, target = ends
    try:
        r = sdfast.deconflict(start, target, safety_distance=10, **FIXED_WING)
    except sdfast.SdfastError as exc:
        # Only a path that passes another UAV's start or target in every plan searched.
        assert "no plan found within the search budget" in str(exc)
        return
    check(r, 10, leader=True)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(formations(n_max=6, spread=400.0, gap=40.0), st.sampled_from([None, 4.0]))
def test_random_formations_fly_safely_on_straight_lines(ends, accel):
    start, target = ends
    kw = dict(leader_speed=10.0, max_speed=30.0)
    try:
        r = sdfast.deconflict(start, target, safety_distance=30, acceleration=accel, **kw)
    except sdfast.SdfastError as exc:
        assert "no plan found within the search budget" in str(exc)
        return
    check(r, 30, leader=True, accel=accel, speeds=kw)


def test_separated_standby_points():
    p = separated_standby(np.array([[0.0, 50], [1.0, 50], [2.0, 3.0]]), 10.0)
    d = np.linalg.norm(p[:, None] - p[None], axis=-1) + np.eye(3) * 1e9
    assert d.min() >= 10 and np.linalg.norm(p, axis=1).min() >= 10
    clear = np.array([[0.0, 50], [0.0, -50]])
    np.testing.assert_array_equal(separated_standby(clear, 10.0), clear)


@pytest.fixture(scope="module")
def fixed_wing_report():
    m = sdfast.load_mission(examples.path("fixed_wing"))
    return m, avoidance_report(m, 10.0)


def test_the_mission_report_prices_safe_flights(fixed_wing_report):
    m, rep = fixed_wing_report
    assert rep.min_separation >= 10
    assert {s.approach for s in rep.switches} == {1, 2}
    for s in rep.switches:
        assert s.plan.makespan >= s.plan.free_makespan - 1e-9
    # Approach 1's formation times are the safe makespans.
    free = sdfast.evaluate(m).formation
    assert rep.free.delta_avg == pytest.approx(free.delta_avg, abs=1e-12)
    assert rep.safe.t0 >= rep.free.t0 - 1e-9
    doc = json.loads(json.dumps(rep.as_dict()))
    sw = doc["switches"][0]
    assert set(sw) >= {"from", "to", "approach", "makespan", "min_separation", "uavs"}
    assert set(sw["uavs"][0]) >= {"start", "target", "delay", "segments"}


def test_a_tiny_move_of_the_slots_barely_changes_the_result(fixed_wing_report):
    m, rep = fixed_wing_report
    rng = np.random.default_rng(3)
    moved = dataclasses.replace(m, slots=m.slots + rng.uniform(-1e-7, 1e-7, m.slots.shape))
    again = avoidance_report(moved, 10.0)
    assert abs(again.safe.delta_avg - rep.safe.delta_avg) < 1e-6


def test_straight_line_missions_in_the_thesis_model():
    m = sdfast.load_mission(examples.path("example4"))
    for limit in (100.0, 500.0):
        rep = avoidance_report(m, limit)
        assert rep.min_separation >= limit and rep.model == "thesis"
        for s in rep.switches:
            accel = m.acceleration
            check(s.plan, limit, leader=True, accel=accel, speeds=dict(leader_speed=m.leader_speed, max_speed=m.max_speed))


def test_refusals_name_what_to_change():
    m = sdfast.load_mission(examples.path("example4"))
    with pytest.raises(sdfast.MissionError, match="safety_distance: not set"):
        avoidance_report(m)
    with pytest.raises(sdfast.MissionError, match='model = "aircraft"'):
        avoidance_report(dataclasses.replace(m, omega_max=0.1), 100.0)


def test_interchangeable_uavs_fly_the_assigned_slots_safely():
    m = sdfast.load_mission(examples.path("shapes"))
    for objective in ("bottleneck", "capt"):
        rep = avoidance_report(dataclasses.replace(m, assignment=objective), 500.0)
        free = sdfast.evaluate(dataclasses.replace(m, assignment=objective), sdfast.assignment_costs(
            dataclasses.replace(m, assignment=objective))).formation  # fmt: skip
        assert rep.free.delta_avg == pytest.approx(free.delta_avg, abs=1e-12)
        for s in rep.switches:
            check(s.plan, 500.0, leader=True, speeds=dict(leader_speed=m.leader_speed, max_speed=m.max_speed))


def test_interchangeable_uavs_with_a_finite_idle_time_fly_from_where_their_return_flights_are():
    # The fixed-wing slots with interchangeable UAVs on straight lines, 10 m apart at least.
    m = dataclasses.replace(sdfast.load_mission(examples.path("fixed_wing")), assignment="bottleneck", model="thesis",
                            omega_max=None, min_speed=None, delay=0.0)  # fmt: skip
    speeds = dict(leader_speed=m.leader_speed, max_speed=m.max_speed)
    long = avoidance_report(m, 10.0)
    deltas = []
    for idle in (1e6, 8.0, 4.0):
        rep = avoidance_report(dataclasses.replace(m, idle_time=idle), 10.0)
        # Without avoidance the report's free row is the assignment's own costs at that idle time.
        free = sdfast.evaluate(m, sdfast.assignment_costs(m, idle_time=idle)).formation
        assert rep.free.delta_avg == pytest.approx(free.delta_avg, abs=1e-12)
        for s in rep.switches:
            check(s.plan, 10.0, leader=True, accel=m.acceleration, speeds=speeds)
        # Approach 2's switches leave from where the safe return flights are at the command.
        backs = {s.origin: s.plan for s in rep.switches if s.approach == 2 and s.target == 0}
        for s in rep.switches:
            if s.approach == 2 and s.origin > 0 and s.target > 0:
                np.testing.assert_allclose(s.plan.start, backs[s.origin].positions([idle])[:, 0], atol=1e-9)
        deltas.append(rep.safe.delta_avg)
    # Long enough to reach the standby set: the long-idle plan; shorter: less saved.
    assert deltas[0] == pytest.approx(long.safe.delta_avg, abs=1e-9)
    assert deltas[0] > deltas[1] > deltas[2]


def test_standby_points_keep_clear_of_each_other_the_leader_and_the_other_slots():
    from sdfast.analyses.avoidance import mission_standby
    from sdfast.costs import standby_points

    m = sdfast.load_mission(examples.path("fixed_wing"))
    sd0 = standby_points(m)
    sd = mission_standby(m, sd0, 20.0)
    n = len(sd)
    for i in range(n):
        others = np.concatenate([np.delete(sd, i, axis=0), np.zeros((1, 2))] + [m.slots[j] for j in range(n) if j != i])
        assert np.linalg.norm(others - sd[i], axis=1).min() >= 20.0
    # The constrained search never does worse than the repair it starts from.
    keep_off = [np.concatenate([m.slots[j] for j in range(n) if j != i]) for i in range(n)]
    repaired = separated_standby(sd0, 20.0, keep_off=keep_off)

    def expected(points):
        return sum(float(m.weights @ sdfast.move_time(m.slots[i] - points[i], leader_speed=15.0, max_speed=25.0))
                   for i in range(n))  # fmt: skip

    assert m.standby == "distance"
    dist = lambda p: sum(float(m.weights @ np.linalg.norm(m.slots[i] - p[i], axis=1)) for i in range(n))  # noqa: E731
    assert dist(sd) <= dist(repaired) + 1e-9 and expected(sd) > 0


@pytest.mark.parametrize(("model", "limit"), [("thesis", 45.0), ("aircraft", 20.0)])
def test_formation_standby_under_the_constraint_lowers_the_formations_time(model, limit):
    from sdfast.analyses.avoidance import mission_standby
    from sdfast.costs import move_times, standby_points

    m = dataclasses.replace(sdfast.load_mission(examples.path("fixed_wing")), standby="formation")
    if model == "thesis":
        m = dataclasses.replace(m, model="thesis", omega_max=None, min_speed=None, delay=0.0)
    n = m.n_uavs
    sd0 = standby_points(m)
    keep_off = [np.concatenate([m.slots[j] for j in range(n) if j != i]) for i in range(n)]
    repaired = separated_standby(sd0, limit, keep_off=keep_off)
    assert not np.allclose(repaired, sd0)  # the unconstrained points break the constraint

    def formation_time(points):  # priced by the full planner, not the search's plan map
        return float(m.weights @ move_times(m, m.slots - points[:, None, :]).max(axis=0))

    sd = mission_standby(m, sd0, limit)
    for i in range(n):
        others = np.concatenate([np.delete(sd, i, axis=0), np.zeros((1, 2)), keep_off[i]])
        assert np.linalg.norm(others - sd[i], axis=1).min() >= limit
    assert formation_time(sd) < formation_time(repaired) - 1e-3
    # The per-UAV search ("time") is not what the formation objective does.
    timed = mission_standby(dataclasses.replace(m, standby="time"), sd0, limit)
    assert formation_time(sd) <= formation_time(timed) + 1e-6
