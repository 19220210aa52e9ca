"""The least-time reference tool itself, checked by what it cannot fake: closed forms, the
committed plans flown again by the independent flight, and envelopes that only grow."""

import json
import math
import os
from pathlib import Path

import make_reference as mr
import numpy as np
import pytest
import reference_optimum as ro

DATA = Path(__file__).resolve().parent / "data" / "reference_switches.json"
THOROUGH = os.environ.get("HYPOTHESIS_PROFILE") == "thorough"


def committed():
    return json.loads(DATA.read_text())["cases"]


# ----------------------------------------------------------------------------------------------
# The independent flight, against closed forms (no CasADi)


def spiral_end(z, psi, v, omega, u, dur, vl):
    """The exact leader-frame position after a piece: an antiderivative of (v + u s) e^{i(psi +
    omega s)} is e^{i(psi + omega s)} ((v + u s) / (i omega) + u / omega^2)."""
    if omega == 0.0:
        return z + (v * dur + 0.5 * u * dur**2) * np.exp(1j * psi) - vl * dur

    def F(s):
        return np.exp(1j * (psi + omega * s)) * ((v + u * s) / (1j * omega) + u / omega**2)

    return z + F(dur) - F(0.0) - vl * dur


def test_fly_matches_the_closed_form_piece_by_piece():
    pieces = [[0.0, 0.7, 0.2], [0.3, 0.5, 4.0], [-0.5, -1.0, 3.0], [0.0, 0.4, 2.0], [0.2, 0.0, 30.0]]
    start = {"position": [3.0, -4.0], "heading": 2.5, "speed": 14.0}
    z, psi, v = complex(3.0, -4.0), 2.5, 14.0
    for omega, u, dur in pieces:
        z = spiral_end(z, psi, v, omega, u, dur, 15.0)
        psi, v = psi + omega * dur, v + u * dur
    end = ro.fly(pieces, start, 15.0)
    assert abs(complex(end["x"], end["y"]) - z) < 1e-9
    assert end["psi"] == pytest.approx(psi, abs=1e-12) and end["V"] == pytest.approx(v, abs=1e-12)
    assert end["time"] == pytest.approx(39.2)
    assert end["v_min"] == pytest.approx(13.14) and end["v_max"] == pytest.approx(16.14)


def test_a_full_circle_with_no_leader_comes_back():
    end = ro.fly([[0.5, 0.0, 2 * math.pi / 0.5]], {"position": [1.0, 2.0], "heading": 0.3, "speed": 20.0}, 0.0)
    assert math.hypot(end["x"] - 1.0, end["y"] - 2.0) < 1e-10


def test_the_check_refuses_what_leaves_the_envelope():
    env = dict(mr.FIXED_WING, delay=0.2, heading="free")
    start = {"position": [0.0, 0.0], "heading": 0.0, "speed": 24.0}

    def passes(pieces, envelope=env):
        # Each plan is aimed at its own end, so only the one fault tested can fail it.
        end = ro.fly(pieces, start, 15.0)
        return ro.check(pieces, envelope, start, [end["x"], end["y"]])["ok"]

    good = [[0.0, 0.5, 0.2], [0.1, 0.0, 1.0]]
    assert passes(good)
    assert not passes([[0.0, 5.0, 0.2], [0.1, 0.0, 1.0]])  # speed rate
    assert not passes([[0.0, 2.0, 0.6], [0.1, 0.0, 1.0]])  # speed
    assert not passes([[0.1, 0.5, 0.2], [0.1, 0.0, 1.0]])  # turn during the delay
    assert not passes([[0.0, 0.5, 0.2], [0.6, 0.0, 1.0]])  # turn rate
    assert not passes(good, dict(env, heading="matched"))  # heading
    end = ro.fly(good, start, 15.0)
    assert not ro.check(good, env, start, [end["x"] + 2e-5, end["y"]])["ok"]  # end point


# ----------------------------------------------------------------------------------------------
# The committed plans (no CasADi: they are only read and flown)


def test_the_committed_set_is_the_generators():
    data = json.loads(DATA.read_text())
    cases = data["cases"]
    assert len(cases) >= 320 and len({c["id"] for c in cases}) == len(cases)
    for c in cases:
        drawn = mr.draw_case(data["seed"], c["id"])
        assert {k: c[k] for k in drawn} == drawn
    kinds = {(c["kind"], c["envelope"]["heading"]) for c in cases}
    assert kinds == {("slot", "matched"), ("slot", "free"), ("state", "matched"), ("state", "free")}
    uneven = sum(not np.isscalar(c["envelope"]["acceleration"]) for c in cases)
    assert 0.05 * len(cases) <= uneven <= 0.15 * len(cases)


def test_every_committed_plan_flies_to_its_target_in_the_envelope():
    for c in committed():
        res = ro.check(c["pieces"], c["envelope"], c["start"], c["target"])
        assert res["ok"], (c["id"], res)
        assert res["end_error"] <= ro.END_TOL and res["time"] == pytest.approx(c["time"], rel=1e-12)
        assert res["end_error"] == pytest.approx(c["end_error"], rel=1e-3, abs=1e-12)
        env = ro.envelope_of(c["envelope"])
        # Nothing covers the distance faster than flying straight away from the leader at top speed.
        dist = math.dist(c["start"]["position"], c["target"])
        assert c["time"] >= dist / (env["max_speed"] + env["leader_speed"])
        assert c["converged"] >= 1 and min(c["start_times"]) == c["time"]


# ----------------------------------------------------------------------------------------------
# The solver (CasADi): kept few and quick


def picks(count):
    """A few committed cases of different sorts, the same ones every run."""
    chosen, seen = [], set()
    for c in committed():
        sort = (c["kind"], c["envelope"]["heading"], np.isscalar(c["envelope"]["acceleration"]))
        if sort not in seen and math.dist(c["start"]["position"], c["target"]) > 5.0:
            seen.add(sort)
            chosen.append(c)
    return chosen[:count]


@pytest.mark.parametrize(("a_up", "a_down", "delay", "d"), [(2.0, 2.0, 0.0, 20.0), (1.0, 0.6, 0.2, 15.0)])
def test_straight_ahead_is_full_up_then_full_down(a_up, a_down, delay, d):
    pytest.importorskip("casadi")
    envelope = dict(mr.FIXED_WING, acceleration=[a_up, a_down], delay=delay, heading="matched")
    # Up at a_up to the peak, down at a_down: the speed gained is the same both ways.
    gain = math.sqrt(2.0 * d / (1.0 / a_up + 1.0 / a_down))
    assert 15.0 + gain < envelope["max_speed"]
    best = gain / a_up + gain / a_down
    start = {"position": [-7.0, 3.0], "heading": 0.0, "speed": 15.0}
    res = ro.solve(envelope, start, [-7.0 + d, 3.0], starts=4)
    assert res["check"]["ok"] and res["time"] == pytest.approx(best, rel=5e-3)
    # A flyable plan cannot beat the least time by more than its end tolerance allows.
    assert res["time"] >= best * (1 - 1e-3)
    assert res["check"]["v_max"] == pytest.approx(15.0 + gain, rel=5e-3)


def test_a_bigger_envelope_never_costs_time():
    pytest.importorskip("casadi")
    for c in picks(3):
        bigger = dict(c["envelope"], max_speed=c["envelope"]["max_speed"] + 5.0)
        res = ro.solve(bigger, c["start"], c["target"], starts=2, seed=1, guess=c["pieces"])
        assert res["check"]["ok"] and res["time"] <= c["time"] * (1 + 1e-9), c["id"]


def test_a_free_heading_never_costs_time():
    pytest.importorskip("casadi")
    c = next(c for c in picks(8) if c["envelope"]["heading"] == "matched")
    free = dict(c["envelope"], heading="free")
    res = ro.solve(free, c["start"], c["target"], starts=2, seed=1, guess=c["pieces"])
    assert res["check"]["ok"] and res["time"] <= c["time"] * (1 + 1e-9)


@pytest.mark.skipif(not THOROUGH, reason="re-solves committed cases from scratch: HYPOTHESIS_PROFILE=thorough")
def test_the_committed_times_come_back_from_scratch():
    pytest.importorskip("casadi")
    for c in picks(6):
        seed = mr.solve_seed(json.loads(DATA.read_text())["seed"], c["id"])
        res = ro.solve(c["envelope"], c["start"], c["target"], starts=c["attempted"], seed=seed)
        assert res["time"] == pytest.approx(c["time"], rel=1e-6), c["id"]
