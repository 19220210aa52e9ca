"""Missions with slot regions or a family priced by the aircraft model: the Monte Carlo
against plans of `sdfast.plan_switch` (exact for point masses, within standard errors for
densities drawn independently here), the standby points against the distance points, the
loader's refusals and `sdfast run` of the shipped family."""

from __future__ import annotations

import json

import numpy as np
import pytest
import sdfast
from sdfast.density import box, nodes
from shared import one_error_line, run

FIXED_WING = {"leader_speed": 15.0, "max_speed": 25.0, "min_speed": 12.0, "acceleration": 2.0, "omega_max": 0.5, "delay": 0.2}
PLANNER = {k: v for k, v in FIXED_WING.items()}


def aircraft_mission(**kw):
    args = {"horizon": 6, "model": "aircraft", **FIXED_WING, **kw}
    return sdfast.ContinuousMission(**args)


def plan_time(a, b):
    return float(sdfast.plan_switch(np.asarray(a, float), np.asarray(b, float), **PLANNER).time)


def test_one_point_mass_gives_the_planners_times_exactly():
    # One slot: every scenario is the same, t0 = L T(SD -> slot), tp = T(start -> slot) (then
    # the UAV holds it), so the Monte Carlo has no spread.
    slot, start = [-30.0, 70.0], [10.0, -20.0]
    m = aircraft_mission(start=[start], regions=[nodes([slot])], samples=50)
    r = sdfast.evaluate_continuous(m)
    u, f = r.uavs[0], r.formation
    t0, tp = 6 * plan_time([0, 0], np.subtract(slot, u.standby)), plan_time([0, 0], np.subtract(slot, start))
    assert u.standby.tolist() == slot and u.t0_mean == 0.0 and u.t0_error == 0.0
    assert u.tp_mean == pytest.approx(tp, rel=1e-12) and u.tp_error == pytest.approx(0.0, abs=1e-9)
    assert u.delta_avg == pytest.approx(1.0 - t0 / tp) and f.tp_mean == pytest.approx(tp, rel=1e-12)
    assert r.switches == 2  # SD -> slot (zero) and start -> slot; the rest repeat them


def test_point_masses_give_the_expected_plan_times_within_standard_errors():
    slots = np.array([[-40.0, 40.0], [40.0, 0.0], [-80.0, -40.0]])
    weights = np.array([0.5, 0.3, 0.2])
    sd = [-20.0, 10.0]
    m = aircraft_mission(start=[sd], regions=[nodes(slots, weights)], samples=4000, seed=2)
    r = sdfast.evaluate_continuous(m)
    u = r.uavs[0]
    times = np.array([[plan_time(a, b) for b in slots] for a in slots])
    from_sd = np.array([plan_time(u.standby, b) for b in slots])
    from_start = np.array([plan_time(sd, b) for b in slots])
    e_t0 = 6 * weights @ from_sd
    e_tp = weights @ from_start + 5 * weights @ times @ weights
    assert abs(u.t0_mean - e_t0) <= 4 * u.t0_error + 1e-9
    assert abs(u.tp_mean - e_tp) <= 4 * u.tp_error
    # The time-optimal point of point masses is the listed mission's (same nodes, same optimizer).
    timed = sdfast.evaluate_continuous(aircraft_mission(start=[sd], regions=[nodes(slots, weights)], samples=200, standby="time"))
    listed = sdfast.Mission(slots=slots[None], commands=[1, 1, 1, 1, 1, 2, 2, 2, 3, 3], model="aircraft", standby="time", **FIXED_WING)
    expected = lambda x: float(weights @ [plan_time(x, b) for b in slots])  # noqa: E731
    best = min(sdfast.standby_points(listed)[0], sdfast.geometric_median(slots, weights).x, key=expected)
    assert expected(timed.uavs[0].standby) == pytest.approx(expected(best), rel=1e-6)


def test_a_box_region_against_slots_drawn_and_planned_here():
    region = box([-60.0, 20.0], [60.0, 80.0])
    m = aircraft_mission(start=[[0.0, 50.0]], regions=[region], samples=1500, seed=5)
    r = sdfast.evaluate_continuous(m)
    u = r.uavs[0]
    drawn = np.random.default_rng(0).uniform([-60.0, 20.0], [60.0, 80.0], size=(300, 2))
    plans = sdfast.plan_switch(np.zeros(2), drawn - u.standby, **PLANNER)
    mc = u.t0_mean / 6
    se = np.hypot(u.t0_error / 6, np.std(plans.time) / np.sqrt(len(drawn)))
    assert abs(mc - np.mean(plans.time)) <= 4 * se
    # Approach 1 from the last slot costs more than waiting at the median on average here.
    assert u.tp_mean > u.t0_mean and 0.0 < u.delta_avg < 1.0


def test_standby_time_is_never_judged_worse_than_the_distance_points():
    fam = sdfast.family([[-40.0, 40.0], [-40.0, -40.0]], scale=(0.7, 1.3), rotation=(-0.3, 0.3))
    finer, w = fam.cubature(6, 12)
    runs = {s: sdfast.evaluate_continuous(aircraft_mission(start=fam.base, family=fam, samples=100, standby=s))
            for s in ("distance", "time")}  # fmt: skip
    for i in range(2):
        judged = {s: float(w @ [plan_time(runs[s].uavs[i].standby, b) for b in finer[:, i]]) for s in runs}
        assert judged["time"] <= judged["distance"] * (1 + 1e-9)


def test_same_seed_same_result_and_the_family_draws_are_the_straight_lines():
    fam = sdfast.family([[-40.0, 40.0], [-40.0, -40.0]], scale=(0.8, 1.2))
    a = sdfast.evaluate_continuous(aircraft_mission(start=fam.base, family=fam, samples=300, seed=4))
    b = sdfast.evaluate_continuous(aircraft_mission(start=fam.base, family=fam, samples=300, seed=4))
    assert a.as_dict() == b.as_dict() and a.as_dict()["model"] == "aircraft"
    c = sdfast.evaluate_continuous(aircraft_mission(start=fam.base, family=fam, samples=300, seed=5))
    assert c.formation.t0_mean != a.formation.t0_mean


def test_family_cubature_integrates_the_scale_and_turn_exactly():
    fam = sdfast.family([[10.0, 0.0]], scale=(0.5, 1.5), rotation=(-0.4, 0.4))
    f, w = fam.cubature()
    assert w.sum() == pytest.approx(1.0) and f.shape == (18, 1, 2)
    # E[s cos t] * 10 for s ~ U[0.5, 1.5], t ~ U[-0.4, 0.4]: 10 * 1 * sin(0.4) / 0.4.
    assert w @ f[:, 0, 0] == pytest.approx(10 * np.sin(0.4) / 0.4, rel=1e-9)
    one = sdfast.family([[10.0, 0.0]])
    assert one.cubature()[0].shape == (1, 1, 2)
    for bad, text in (((0, 6), "scales: must be"), ((3, -1), "turns: must be"), ((10**9, 6), "scales: must be")):
        with pytest.raises(sdfast.SdfastError, match=text):
            fam.cubature(*bad)
    with pytest.raises(TypeError, match="scales"):
        fam.cubature("a")


@pytest.mark.parametrize(
    ("change", "text"),
    [
        ({"model": "thesis", "omega_max": 0.5}, 'omega_max: describes the aircraft model; set model = "aircraft"'),
        ({"omega_max": None}, 'model: "aircraft" needs omega_max'),
        ({"model": "jet"}, "model: expected one of thesis, aircraft"),
        ({"heading": "sideways"}, "heading: expected one of matched, free"),
        ({"omega_max": -1.0}, "omega_max: must be finite and > 0"),
        ({"min_speed": 30.0}, "min_speed"),
        ({"acceleration": "fast"}, "acceleration: expected a real number"),
    ],
)
def test_bad_aircraft_keys_name_the_field(change, text):
    kw = {"model": "aircraft", **FIXED_WING, **change}
    kw = {k: v for k, v in kw.items() if v is not None}
    with pytest.raises(sdfast.MissionError, match=text):
        sdfast.ContinuousMission(horizon=2, start=[[0.0, 0.0]], regions=[box([0, 0], [1, 1])], **{"leader_speed": 15.0, "max_speed": 25.0, **kw})


def test_the_aircraft_model_refuses_slots_it_cannot_fly_by_name():
    with pytest.raises(sdfast.SdfastError, match="density: the aircraft model flies 2-D or 3-D slots"):
        sdfast.evaluate_continuous(aircraft_mission(start=[[0.0] * 4], regions=[box([0] * 4, [1] * 4)], samples=10))
    with pytest.raises(sdfast.SdfastError, match="samples: .* planned switches"):
        sdfast.evaluate_continuous(aircraft_mission(start=[[0.0, 0.0]], regions=[box([0, 0], [1, 1])], samples=10**7, horizon=10))


def test_default_samples_follow_the_model():
    m = aircraft_mission(start=[[0.0, 0.0]], regions=[box([0, 0], [1, 1])])
    assert m.samples == 2000
    assert sdfast.ContinuousMission(leader_speed=15.0, max_speed=25.0, horizon=2, start=[[0.0, 0.0]], regions=[box([0, 0], [1, 1])]).samples == 100_000


def test_sdfast_run_of_the_shipped_family(tmp_path):
    out = run("run", "fixed_wing_family", "--sample", "60", "--json", str(tmp_path / "r.json"))
    assert out.returncode == 0, out.stderr
    assert "priced by the aircraft model" in out.stdout and "formation   (last UAV to arrive)" in out.stdout
    data = json.loads((tmp_path / "r.json").read_text())["continuous"]
    assert data["model"] == "aircraft" and data["samples"] == 60 and len(data["uavs"]) == 4
    bad = tmp_path / "bad.toml"
    bad.write_text(sdfast.examples.path("fixed_wing_family").read_text().replace("omega_max = 0.5", "omega_max = -0.5"))
    assert "omega_max" in one_error_line(run("run", str(bad)))


def test_sdfast_run_takes_the_model_flags_for_regions_and_families(tmp_path):
    # --model / --omega-max price a region mission by the aircraft model; --model thesis sets
    # the shipped family's aircraft model aside; what a region mission cannot do is refused.
    out = run("run", "sector", "--model", "aircraft", "--omega-max", "0.3", "--sample", "30", "--json", str(tmp_path / "a.json"))
    assert out.returncode == 0, out.stderr
    assert json.loads((tmp_path / "a.json").read_text())["continuous"]["model"] == "aircraft"
    out = run("run", "fixed_wing_family", "--model", "thesis", "--sample", "200", "--json", str(tmp_path / "t.json"))
    assert out.returncode == 0 and json.loads((tmp_path / "t.json").read_text())["continuous"]["model"] == "thesis"
    assert 'model: "aircraft" needs omega_max' in one_error_line(run("run", "sector", "--model", "aircraft"))
    for flag in ("--avoid", "--flown"):
        assert f"{flag}: not available for a mission with slot regions" in one_error_line(run("run", "sector", flag))
