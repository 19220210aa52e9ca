"""The tight certified bound (``plan_switch(bound="tight")``) against the committed reference
optimum: never above a flyable plan (the reference's, the planner's, a smaller envelope's),
never below the fast bound, and close to the least time where the fast bound is loose (slots
behind, where the fastest flight weaves)."""

from __future__ import annotations

import numpy as np
import pytest

import sdfast
from test_plan_reference import CASES

FIXED_WING = dict(leader_speed=15.0, max_speed=25.0, min_speed=12.0, acceleration=2.0, omega_max=0.5, delay=0.2)


def planned(case: dict, bound: str) -> sdfast.PlanResult:
    start = case["start"]
    return sdfast.plan_switch(start["position"], case["target"], start_heading=start["heading"],
                              start_speed=start["speed"], bound=bound, **case["envelope"])


def behind(kind: str) -> list[dict]:
    return [c for c in CASES if c["kind"] == kind and c["target"][0] < c["start"]["position"][0]]


def check(cases: list[dict]) -> np.ndarray:
    """The tight bounds' gaps to the reference, after checking each is honest."""
    gaps = []
    for c in cases:
        fast, tight = planned(c, "fast"), planned(c, "tight")
        # The same plan; a bound between the fast one and every flyable plan's time.
        assert tight.time == fast.time and tight.word == fast.word, c["id"]
        assert fast.bound <= tight.bound <= min(tight.time, c["time"]) * (1 + 1e-9), (c["id"], tight.bound)
        gaps.append((c["time"] - tight.bound) / c["time"])
    return np.array(gaps)


def test_slots_behind_are_bounded_within_a_few_percent():
    # Every eighth committed slot-to-slot switch behind: the fast bound is 10-30 % below the
    # least time there, the tight one a few percent.
    cases = behind("slot")[::8]
    gaps = check(cases)
    fast = np.array([(c["time"] - planned(c, "fast").bound) / c["time"] for c in cases])
    assert np.median(fast) > 0.05 and np.median(gaps) < 0.02 and gaps.max() < 0.05, (np.median(fast), gaps)


def test_a_bigger_envelope_never_bounds_above_a_smaller_ones_plan():
    # Slots behind: the fast envelope's tight bound is at most the slower one's plan time.
    rng = np.random.default_rng(3)
    for _ in range(6):
        target = np.array([-rng.uniform(5, 120), rng.uniform(-40, 40)])
        big = sdfast.plan_switch([0, 0], target, bound="tight", **FIXED_WING)
        small = sdfast.plan_switch([0, 0], target, **dict(FIXED_WING, max_speed=22.0, omega_max=0.4))
        assert big.bound <= small.time * (1 + 1e-9), (target, big.bound, small.time)
        assert big.bound <= big.time


def test_a_batch_takes_the_tight_bound_for_each_plan():
    targets = np.array([[-30.0, 10.0], [-80.0, -25.0], [40.0, 5.0]])
    batch = sdfast.plan_switch(np.zeros(2), targets, bound="tight", **FIXED_WING)
    for t, b in zip(targets, batch.bound):
        assert b == sdfast.plan_switch([0, 0], t, bound="tight", **FIXED_WING).bound
    # 3-D: the climb's own time still bounds it; the horizontal part is tightened.
    p = sdfast.plan_switch([0, 0, 0], [-60.0, 20.0, 5.0], climb_rate=2.0, bound="tight", **FIXED_WING)
    fast = sdfast.plan_switch([0, 0, 0], [-60.0, 20.0, 5.0], climb_rate=2.0, **FIXED_WING)
    assert max(fast.bound, 2.5) <= p.bound <= p.time
    assert p.bound > 1.02 * fast.bound


def test_an_unknown_bound_is_refused_by_name():
    with pytest.raises(sdfast.SdfastError, match="^bound"):
        sdfast.plan_switch([0, 0], [-30, 0], bound="exact", **FIXED_WING)


@pytest.mark.slow
def test_every_committed_switch_is_bounded_honestly_and_tightly():
    for kind, p90 in (("slot", 0.02), ("state", 0.05)):
        gaps = check([c for c in CASES if c["kind"] == kind])
        assert np.median(gaps) <= 0.01 and np.quantile(gaps, 0.9) <= p90, (kind, np.median(gaps), np.quantile(gaps, 0.9))


def test_random_states_are_bounded_within_a_percent_at_the_median():
    # Every eighth committed switch from a random state: the start speed is arbitrary there,
    # and the per-piece speed caps alone let the speed jump between its ceiling and its floor
    # (1.6 % at the median over all of them); the speed profile solved along the closest
    # directions of the fan keeps the median within 1 %.
    gaps = check([c for c in CASES if c["kind"] == "state"][::8])
    assert np.median(gaps) <= 0.01 and np.quantile(gaps, 0.9) <= 0.05, (np.median(gaps), np.quantile(gaps, 0.9))
