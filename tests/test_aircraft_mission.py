"""Missions priced by the aircraft model: the combinations the thesis' model refused now
run, standby points are optimized for the model that prices them, and the thesis' numbers
stay the default."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest

import sdfast
from sdfast.costs import standby_costs, standby_points, transition_costs

FIXED_WING = sdfast.load_mission(sdfast.examples.path("fixed_wing"))


def formation_time(mission: sdfast.Mission, points: np.ndarray) -> float:
    return float(mission.weights @ standby_costs(mission, points).max(axis=0))


def test_transitions_are_plan_times():
    c = transition_costs(FIXED_WING)
    i, a, b = 2, 0, 3
    kw = dict(leader_speed=15.0, max_speed=25.0, min_speed=12.0, acceleration=2.0, omega_max=0.5, delay=0.2)
    plan = sdfast.plan_switch(FIXED_WING.slots[i, a], FIXED_WING.slots[i, b], **kw)
    assert c[i, a, b] == plan.time
    assert np.all(np.diagonal(c, axis1=1, axis2=2) == 0)


@pytest.mark.parametrize(
    "changes",
    [
        dict(),  # turns, min_speed and acceleration together
        dict(heading="free"),
        dict(acceleration=None),
        dict(idle_time=3.0),
        pytest.param(dict(standby="time"), marks=pytest.mark.slow),
        pytest.param(dict(standby="formation"), marks=pytest.mark.slow),
    ],
)
def test_every_combination_runs(changes):
    m = dataclasses.replace(FIXED_WING, **changes)
    res = sdfast.evaluate(m)
    assert res.model == "aircraft" and res.as_dict()["model"] == "aircraft"
    assert np.isfinite(res.formation.delta_avg)


def test_three_d_layers_with_a_climb_limit():
    slots = FIXED_WING.slots
    layers = np.concatenate([slots, 10.0 * np.arange(slots.shape[0])[:, None, None].repeat(slots.shape[1], 1)], axis=2)
    layers[:, 1::2, 2] *= -1  # alternate formations change layer
    m = dataclasses.replace(FIXED_WING, slots=layers, climb_rate=2.0)
    res = sdfast.evaluate(m)
    c = transition_costs(m)
    # A change of 20 m of altitude at 2 m/s takes at least 10 s.
    dz = np.abs(layers[:, :, None, 2] - layers[:, None, :, 2])
    assert np.all(c >= dz / 2.0 - 1e-9)
    assert np.isfinite(res.formation.delta_avg)


@pytest.mark.slow
def test_standby_points_are_optimized_for_the_pricing_model():
    distance = standby_points(dataclasses.replace(FIXED_WING, standby="distance"))
    timed = standby_points(dataclasses.replace(FIXED_WING, standby="time"))
    formation = standby_points(dataclasses.replace(FIXED_WING, standby="formation"))
    q = FIXED_WING.weights
    per_uav = lambda pts: standby_costs(FIXED_WING, pts) @ q  # noqa: E731
    assert np.all(per_uav(timed) <= per_uav(distance) + 1e-9)
    assert formation_time(FIXED_WING, formation) <= formation_time(FIXED_WING, distance) + 1e-9


def test_the_thesis_model_stays_the_default():
    m = sdfast.load_mission(sdfast.examples.path("example4"))
    assert m.model == "thesis"
    res = sdfast.evaluate(m)
    assert res.uavs[0].stats.delta_avg == pytest.approx(0.1399, abs=5e-5)
    assert res.uavs[1].stats.delta_avg == pytest.approx(0.4290, abs=5e-5)


@pytest.mark.parametrize(
    "changes, match",
    [
        (dict(omega_max=None, heading="matched", delay=0.0), "omega_max"),
        (dict(model="glider"), "model"),
        (dict(model="thesis"), "min_speed"),
        (dict(min_speed=30.0), "min_speed"),
        (dict(climb_rate=-1.0), "climb_rate"),
    ],
)
def test_bad_model_settings_name_the_field(changes, match):
    with pytest.raises(sdfast.MissionError, match=match):
        dataclasses.replace(FIXED_WING, **changes)


def test_cli_says_which_model_priced_the_run():
    out = subprocess.run([sys.executable, "-m", "sdfast", "run", "fixed_wing"], capture_output=True, text=True, check=True)
    assert "priced by the aircraft model" in out.stdout
    doc = subprocess.run([sys.executable, "-m", "sdfast", "run", "example4", "--json", "-"], capture_output=True,
                         text=True, check=True)  # fmt: skip
    assert json.loads(doc.stdout)["model"] == "thesis"


def test_flown_costs_agree_with_planned_ones():
    planned = sdfast.evaluate(FIXED_WING)
    flown = sdfast.evaluate(FIXED_WING, sdfast.flown_costs(FIXED_WING))
    for (_, p), (_, f) in zip(planned.rows(), flown.rows()):
        assert abs(f.delta_avg - p.delta_avg) < 0.02
        # a flown switch arrives within 2 % + 0.5 s of its plan: so do the mission times
        assert abs(f.tp_mean - p.tp_mean) <= 0.02 * p.tp_mean + 0.5 * len(FIXED_WING.commands)


def test_flown_costs_need_the_aircraft_model():
    with pytest.raises(sdfast.MissionError, match="aircraft"):
        sdfast.flown_costs(sdfast.load_mission(sdfast.examples.path("example4")))


def test_cli_flown_prints_and_writes_both():
    out = subprocess.run([sys.executable, "-m", "sdfast", "run", "fixed_wing", "--flown"], capture_output=True,
                         text=True, check=True)  # fmt: skip
    assert "priced by flying every switch" in out.stdout
    doc = subprocess.run([sys.executable, "-m", "sdfast", "run", "fixed_wing", "--flown", "--json", "-"],
                         capture_output=True, text=True, check=True)  # fmt: skip
    data = json.loads(doc.stdout)
    assert data["flown"]["formation"]["delta_avg"] == pytest.approx(data["formation"]["delta_avg"], abs=0.02)
    bad = subprocess.run([sys.executable, "-m", "sdfast", "run", "example4", "--flown"], capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "--flown" in bad.stderr


def test_assignment_under_the_aircraft_model_is_the_brute_force_optimum():
    import itertools

    from sdfast.costs import assigned, move_times

    m = dataclasses.replace(FIXED_WING, assignment="bottleneck")
    a, b = m.slots[:, 3], m.slots[:, 1]
    c = move_times(m, b[None, :, :] - a[:, None, :])
    res = assigned(m, a, b)
    key = lambda p: (max(c[i, p[i]] for i in range(4)), sum(c[i, p[i]] for i in range(4)))  # noqa: E731
    best = min(itertools.permutations(range(4)), key=key)
    assert res.makespan == pytest.approx(key(best)[0]) and res.total == pytest.approx(key(best)[1])


def test_collisions_are_screened_along_the_plans():
    res = sdfast.screen_collisions(dataclasses.replace(FIXED_WING, safety_distance=10.0))
    assert np.isfinite(res.as_dict()["min_separation"]) and res.switches > 0


AIRCRAFT = sdfast.Aircraft(weight=40.0, wing_area=0.6, air_density=1.225, cd0=0.03, span_efficiency=0.9, aspect_ratio=8.0)


def test_plan_energy_is_power_times_time_at_each_speed():
    from sdfast.flight import plan_energy

    # 40 m ahead with instant speed changes: jump to 25 m/s, 40 / 10 = 4 s, jump back.
    p = sdfast.plan_switch([0, 0], [40, 0], leader_speed=15.0, max_speed=25.0, min_speed=12.0, omega_max=0.5)
    assert p.time == pytest.approx(4.0)
    assert plan_energy(p.segments, 15.0, AIRCRAFT.power) == pytest.approx(float(AIRCRAFT.power(np.array([25.0]))[0]) * 4.0)
    assert plan_energy(p.segments, 15.0, AIRCRAFT.power, until=1.0) == pytest.approx(float(AIRCRAFT.power(np.array([25.0]))[0]))


@pytest.mark.parametrize("return_speed", [None, 20.0, "optimal"])
def test_energy_under_the_aircraft_model(return_speed):
    m = dataclasses.replace(FIXED_WING, acceleration=None, aircraft=AIRCRAFT, idle_time=5.0, return_speed=return_speed)
    res = sdfast.evaluate_energy(m).as_dict()
    assert all(np.isfinite(u["delta_avg"]) for u in res["uavs"])


def test_simulated_scenarios_fly_the_plans():
    reports = sdfast.simulate_scenario(FIXED_WING, 1, [4, 2, 5], omega_max=0.5, delay=0.2, arrival_radius=1.0)
    counted = [r for r in reports if r.counts and r.ideal > 0]
    assert counted and all(r.arrived for r in counted)
    # the cost model's time of a leg is its plan's; the flight holds the slot within 2 % + 0.5 s
    assert all(abs(r.simulated - r.turn) <= 0.02 * r.turn + 0.5 and r.turn == pytest.approx(r.ideal) for r in counted)


def test_the_plan_map_gives_flyable_times_near_the_full_planner():
    # The optimizers' plan map: on a walk of nearby switches every time is a flyable plan's
    # (never below the full planner's certified bound), and nearly all are the full planner's.
    from sdfast.costs import plan_times

    rng = np.random.default_rng(3)
    d = np.cumsum(rng.normal(0.0, 0.3, (400, 2)), axis=0) + [-60.0, 30.0]
    timer = plan_times(FIXED_WING)
    mapped = timer.times(np.ascontiguousarray(d))
    kw = dict(leader_speed=15.0, max_speed=25.0, min_speed=12.0, acceleration=2.0, omega_max=0.5, delay=0.2)
    full = sdfast.plan_switch(np.zeros(2), d, **kw)
    assert np.all(mapped >= full.bound - 1e-9)
    assert np.mean(np.abs(mapped / full.time - 1) <= 1e-6) >= 0.97
    # The same calls in the same order give the same times (the threads do not matter).
    assert np.array_equal(plan_times(FIXED_WING).times(np.ascontiguousarray(d)), mapped)
    # Called again, the switches re-solve the words of the anchors around them.
    again = timer.times(np.ascontiguousarray(d))
    assert np.all(again >= full.bound - 1e-9)
    assert np.mean(np.abs(again / full.time - 1) <= 1e-6) >= 0.97


def test_the_aircraft_standby_set_is_priced_by_the_full_planner():
    # The standby set's search prices switches by the plan map; what it reports is the full
    # planner's expected makespan of the chosen points.
    from sdfast.interchangeable import expected_makespan

    mission = dataclasses.replace(FIXED_WING, assignment="bottleneck")
    chosen = sdfast.standby_set(mission)
    assert chosen.objective == expected_makespan(mission, chosen.points)[0]
    assert chosen.objective <= min(chosen.starts.values()) * (1 + 1e-6)


@pytest.mark.parametrize("shape", [(3, 1), (3, 4)])
def test_the_plan_map_refuses_displacements_of_the_wrong_dimension(shape):
    from sdfast.costs import plan_times

    with pytest.raises(ValueError, match=r"^displacements: expected shape \(N, 2\) or \(N, 3\)"):
        plan_times(FIXED_WING).times(np.zeros(shape))


def test_the_plan_map_refuses_a_negative_reach():
    from sdfast.costs import plan_times

    with pytest.raises(ValueError, match=r"^reach: "):
        plan_times(FIXED_WING, reach=-1.0)
