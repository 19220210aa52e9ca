"""The aircraft planner against an independent reference optimum: the committed switches of
tests/data/reference_switches.json (a multi-start optimal-control solver, tests/make_reference.py),
slot-to-slot and from random states. Every plan is flown again by NumPy; no bound exceeds the
reference's flyable plan; the plans' times stay near the reference's."""

from __future__ import annotations

import json
import math
import pathlib

import numpy as np
import pytest

import sdfast

CASES = json.loads((pathlib.Path(__file__).parent / "data" / "reference_switches.json").read_text())["cases"]


def plan(case: dict) -> sdfast.PlanResult:
    start = case["start"]
    return sdfast.plan_switch(start["position"], case["target"], start_heading=start["heading"],
                              start_speed=start["speed"], **case["envelope"])


@pytest.fixture(scope="module")
def plans() -> list[sdfast.PlanResult]:
    return [plan(c) for c in CASES]


def test_every_plan_flies_from_its_start_to_the_slot(plans):
    for case, p in zip(CASES, plans):
        env, start = case["envelope"], case["start"]
        end = sdfast.fly_segments(p.segments, leader_speed=env["leader_speed"], start_speed=start["speed"],
                                  start_heading=start["heading"])
        d = np.subtract(case["target"], start["position"])
        assert np.allclose(end.displacement[:2], d, atol=1e-6), (case["id"], end, d)
        live = p.segments[p.segments[:, 3] > 0]
        assert np.all(np.abs(live[:, 0]) <= env["omega_max"] * (1 + 1e-12)), case["id"]
        if env["heading"] == "matched":
            slot = min(max(env["leader_speed"], env["min_speed"]), env["max_speed"])
            turns = end.heading / (2 * math.pi)
            assert abs(turns - round(turns)) * 2 * math.pi < 1e-9, (case["id"], end)
            assert abs(end.speed - slot) < 1e-9, (case["id"], end)


def test_no_bound_exceeds_the_reference_plan(plans):
    # The reference's plan is flyable: a certified bound can never be above its time.
    for case, p in zip(CASES, plans):
        assert p.bound <= case["time"] * (1 + 1e-9), (case["id"], p.bound, case["time"])


@pytest.mark.parametrize("kind", ["slot", "state"])
def test_plans_are_as_fast_as_the_reference_at_the_median(plans, kind):
    ratio = np.array([p.time / c["time"] for c, p in zip(CASES, plans) if c["kind"] == kind])
    assert len(ratio) > 0
    assert np.median(ratio) <= 1.005, np.quantile(ratio, [0.5, 0.9, 1.0])


@pytest.mark.parametrize("kind", ["slot", "state"])
def test_plans_meet_the_reference_at_p95(plans, kind):
    # The quality bar, slot-to-slot and from random states (starts turned away from the
    # slot slow down in the first turn, then speed up; far behind, a full loop).
    ratio = np.array([p.time / c["time"] for c, p in zip(CASES, plans) if c["kind"] == kind])
    assert np.quantile(ratio, 0.95) <= 1.02, np.quantile(ratio, [0.9, 0.95, 1.0])
    assert ratio.max() <= 1.05, np.sort(ratio)[-3:]


def test_small_weaves_are_found_without_a_search_beside_the_planner(plans):
    # Slot-to-slot switches within 10 m: the small wiggles and weaves whose speed reverses
    # several times, found by the guesses that place the speed's reversals.
    near = [(p.time / c["time"], c["id"]) for c, p in zip(CASES, plans)
            if c["kind"] == "slot" and np.hypot(*np.subtract(c["target"], c["start"]["position"])) < 10.0]
    assert len(near) > 20
    assert max(near) <= (1.001, float("inf")), max(near)


def test_plans_faster_than_the_reference_fly_in_the_envelope(plans):
    # A plan that beats the reference is welcome only if it is flyable: its speeds stay in
    # the envelope all the way (the end was checked above).
    for case, p in zip(CASES, plans):
        if p.time >= case["time"] * 0.999:
            continue
        env, start = case["envelope"], case["start"]
        live = p.segments[np.any(p.segments != 0, axis=1)]
        v = start["speed"] + np.cumsum(np.where(live[:, 3] > 0, live[:, 1] * live[:, 3], live[:, 1]))
        assert np.all(v >= env["min_speed"] - 1e-9) and np.all(v <= env["max_speed"] + 1e-9), case["id"]


def test_far_behind_a_full_loop_is_the_plan():
    # Far behind the slot a whole turn at the full rate beats any weave: its time is the
    # turn's alone (delay + 2 pi / omega_max), the speed profile only places the UAV.
    kw = dict(leader_speed=15.0, max_speed=25.0, min_speed=12.0, acceleration=2.0, omega_max=0.5, delay=0.2)
    loop = kw["delay"] + 2 * math.pi / kw["omega_max"]
    d = np.array([-kw["leader_speed"] * loop + 2.0, -12.5])
    p = sdfast.plan_switch(np.zeros(2), d, **kw)
    assert p.word in ("L", "R")
    assert p.time == pytest.approx(loop, rel=1e-12)
    end = sdfast.fly_segments(p.segments, leader_speed=15.0, start_speed=15.0)
    assert np.allclose(end.displacement[:2], d, atol=1e-6)
    assert abs(end.speed - 15.0) < 1e-9 and abs(end.heading - round(end.heading / (2 * math.pi)) * 2 * math.pi) < 1e-9
    assert p.bound <= p.time


UNEVEN = dict(leader_speed=15.0, max_speed=25.0, min_speed=12.0, acceleration=[1.0, 0.6], omega_max=0.5)


def flies_to(p: sdfast.PlanResult, start: dict, d, env: dict) -> None:
    end = sdfast.fly_segments(p.segments, leader_speed=env["leader_speed"], start_speed=start["speed"],
                              start_heading=start["heading"])  # fmt: skip
    assert np.allclose(end.displacement[:2], d, atol=1e-6), (end, d)
    if env.get("heading", "matched") == "matched":
        assert abs(end.speed - env["leader_speed"]) < 1e-9
        assert abs(end.heading - round(end.heading / (2 * math.pi)) * 2 * math.pi) < 1e-9


@pytest.mark.parametrize(
    ("start", "target", "delay"),
    [  # Former misses of the random sweep (benches/word_sets.py): the planner took twice the time.
        ({"position": [6.970871153433421, -23.883886472176897], "heading": -0.9073507663973492, "speed": 24.715962996042727},
         [44.2239451914365, -40.83641933962214], 0.0),
        ({"position": [42.23568485189989, -41.50637416271772], "heading": -0.8009376814069271, "speed": 23.577363713045333},
         [63.460897554158784, -38.76641215515067], 0.2),
    ],
)
def test_when_the_speed_change_sets_the_time_the_plan_takes_no_longer(start, target, delay):
    # Slowing from near the top speed to the slot's at 0.6 m/s^2 takes T0 = (v0 - 15) / 0.6,
    # and nothing is earlier; four pieces (turns, or turns and straights) fill exactly T0.
    env = dict(UNEVEN, delay=delay)
    p = sdfast.plan_switch(start["position"], target, start_heading=start["heading"], start_speed=start["speed"], **env)
    t0 = (start["speed"] - env["leader_speed"]) / 0.6
    assert p.time == pytest.approx(t0, rel=1e-9) and p.bound <= p.time * (1 + 1e-12)
    flies_to(p, start, np.subtract(target, start["position"]), env)


def test_free_heading_finds_the_small_turn_a_larger_circle_hides():
    # A slight right turn, then straight on at full speed: the guess made at the rising
    # profile's mean speed is a near-loop, the falling profile's is the small turn. The plan
    # is now within 0.2 % of its certified bound (it took 36 % longer).
    env = dict(leader_speed=15.0, max_speed=25.0, min_speed=12.0, acceleration=2.0, omega_max=0.5, heading="free")
    start = {"position": [-15.215874591437938, 4.93389507571419], "heading": -0.718930213358774, "speed": 23.103916804205102}
    target = [-2.08800642814332, -65.49659381842213]
    p = sdfast.plan_switch(start["position"], target, start_heading=start["heading"], start_speed=start["speed"], **env)
    assert p.time <= p.bound * 1.002
    flies_to(p, start, np.subtract(target, start["position"]), env)


SWEEP = pathlib.Path(__file__).parents[1] / "benches" / "results" / "word_sets.jsonl"
# Cases of the 10^4-switch sweep (benches/word_sets.py) whose plans were more than 5 % slower
# than the reference's before the four-piece words at the change time, the cross-seeded
# free-heading guesses and the free turn-turn words.
FORMER_MISSES = [367, 379, 1172, 1259, 1657, 2047, 2059, 2259, 2273, 2279, 2710, 2823, 2973, 3292, 4099, 4432,
                 4658, 5257, 5450, 6064, 6459, 6466, 6739, 7379, 8952, 9089, 9376]  # fmt: skip


def test_former_misses_of_the_sweep_meet_the_reference():
    rows = {r["index"]: r for r in map(json.loads, SWEEP.read_text().splitlines())}
    for i in FORMER_MISSES:
        r = rows[i]
        st = r["start"]
        p = sdfast.plan_switch(st["position"], r["target"], start_heading=st["heading"], start_speed=st["speed"],
                               **r["envelope"])  # fmt: skip
        assert p.time <= 1.005 * r["ref_time"], (i, p.time, r["ref_time"])
        assert p.bound <= r["ref_time"] * (1 + 1e-9)
        flies_to(p, st, np.subtract(r["target"], st["position"]), r["envelope"])


# Word-set sweep cases (benches/word_sets.py) whose words were once missing: a fast start close
# to the slot slowing down through a short turn and a long opposite one (7299, 2199, free), a
# loop with a short straight far behind holding min_speed (4130, a held extremal), a turned-away
# start slowing first (4604). Each plan reaches the stored reference's time and flies.
SWEEP = pathlib.Path(__file__).parents[1] / "benches" / "results" / "word_sets.jsonl"
SWEEP_CASES = (7299, 2199, 4130, 4604)


def test_sweep_cases_once_missed_reach_the_reference():
    import reference_optimum as ro

    rows = {}
    with SWEEP.open() as f:
        for line in f:
            r = json.loads(line)
            if r["index"] in SWEEP_CASES:
                rows[r["index"]] = r
    assert sorted(rows) == sorted(SWEEP_CASES)
    for i, r in rows.items():
        p = plan(r)
        assert p.time <= r["ref_time"] * (1 + 1e-3), (i, p.time, r["ref_time"])
        pieces = [[float(om), float(u), float(dur)] for om, u, _, dur in p.segments if dur > 0]
        assert ro.check(pieces, r["envelope"], r["start"], r["target"])["ok"], i
