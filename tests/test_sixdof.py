"""Plans flown on JSBSim's 6-DOF aircraft (sdfast.sixdof, sdfast.envelope): quiet, clear
errors, tracking within the targets inside the identified envelope, separations that match
the recorded paths, flown costs, the command line, and deconflicted switches that keep their
safety distance when flown. Skipped where the jsbsim extra is not installed."""

from __future__ import annotations

import doctest
import os
import subprocess
import sys

import numpy as np
import pytest

jsbsim = pytest.importorskip("jsbsim")

import sdfast  # noqa: E402
import sdfast.envelope as envelope  # noqa: E402
import sdfast.sixdof as sixdof  # noqa: E402

# The j3cub mission's envelope (python/sdfast/data/j3cub.toml).
MISSION = sdfast.load_mission(sdfast.examples.path("j3cub"))
CUB = dict(leader_speed=MISSION.leader_speed, min_speed=MISSION.min_speed, max_speed=MISSION.max_speed,
           acceleration=MISSION.acceleration, omega_max=MISSION.omega_max, delay=MISSION.delay)  # fmt: skip
# The tracking and timing targets: 2 m, 2 % + 0.5 s.
TRACK = 2.0


@pytest.fixture(scope="module")
def cub_envelope() -> envelope.Envelope:
    return envelope.identify("J3Cub", points=4)


def test_the_cub_mission_is_inside_the_identified_envelope(cub_envelope):
    m = cub_envelope.model
    lo, hi = cub_envelope.trim_range
    assert lo <= m["min_speed"] < m["leader_speed"] < m["max_speed"] <= hi
    inside = (cub_envelope.speeds >= m["min_speed"]) & (cub_envelope.speeds <= m["max_speed"])
    # Conservative: every limit below what the airframe showed in its band.
    assert m["acceleration"][0] <= np.min(cub_envelope.turn_gain[inside])
    assert m["acceleration"][1] <= np.min(-cub_envelope.loss[inside])
    assert m["omega_max"] <= np.min(cub_envelope.sustained_turn[inside])
    assert m["climb_rate"] <= np.min(cub_envelope.climb[inside])
    response = cub_envelope.turn_response
    assert response["t63"] < response["t90"] < response["reversal_t90"]
    assert 0.0 < response["lag_delay"] < response["t63"] and 0.0 < response["lag"] < response["t90"]
    assert response["turn_onset"] == pytest.approx(9.80665 * response["roll_rate"] / m["leader_speed"])
    assert MISSION.omega_max <= m["omega_max"] and MISSION.acceleration <= min(m["acceleration"])
    assert MISSION.delay >= m["delay"] and MISSION.max_speed <= m["max_speed"]


def test_a_plan_of_the_identified_envelope_tracks_within_the_target(cub_envelope):
    model = dict(cub_envelope.model)
    model.pop("climb_rate")
    r = sixdof.fly_switch([0.0, 0.0], [-30.0, 40.0], **model)
    assert r.tracking_error[0] <= TRACK
    assert abs(r.arrival_time[0] - r.planned_hold[0]) <= 0.02 * r.planned_hold[0] + 0.5


def test_random_switches_track_within_two_metres_and_the_planned_time():
    rng = np.random.default_rng(7)
    a, b = rng.uniform(-50, 50, (4, 2)), rng.uniform(-50, 50, (4, 2))
    r = sixdof.fly_switch(a, b, **CUB)  # four followers and the leader, together
    assert np.all(r.tracking_error <= TRACK)
    assert np.all(np.abs(r.arrival_time - r.planned_hold) <= 0.02 * r.planned_hold + 0.5)
    assert np.all(r.planned_hold <= r.plan_time + 1e-9)
    alone = sixdof.fly_switch(a[2], b[2], **CUB)  # the aircraft do not interact
    assert alone.arrival_time[0] == r.arrival_time[2] and alone.tracking_error[0] == r.tracking_error[2]


def test_free_heading_plans_arrive_when_they_reach_the_slot():
    a, b = np.array([[-50.0, 50.0], [-50.0, -50.0]]), np.array([[-50.0, -50.0], [-100.0, -100.0]])
    r = sixdof.fly_switch(a, b, heading="free", record=True, **CUB)
    assert np.all(r.tracking_error <= TRACK)
    assert np.all(np.abs(r.arrival_time - r.planned_hold) <= 0.02 * r.planned_hold + 0.5)
    slot = b[:, None, :] + np.stack([CUB["leader_speed"] * r.times, 0 * r.times], axis=-1)[None]
    first = np.argmax(np.linalg.norm(r.paths[..., :2] - slot, axis=2) <= sixdof.HOLD["arrival_radius"], axis=1)
    assert np.allclose(r.times[first], r.arrival_time)


def test_the_reference_is_the_plans_flight_and_the_separations_are_the_paths():
    a, b = np.array([[-50.0, 50.0], [-50.0, -50.0]]), np.array([[0.0, 50.0], [-100.0, -100.0]])
    r = sixdof.fly_switch(a, b, record=True, **CUB)
    t = r.times
    planned = sdfast.flight.plan_path(a, b, t, **CUB)  # leader frame
    assert np.allclose(r.reference[..., :2] - np.stack([CUB["leader_speed"] * t, 0 * t], axis=-1), planned, atol=1e-6)
    gap = np.linalg.norm(r.paths[:, :, :2] - r.reference[:, :, :2], axis=2)
    during = t[None, :] <= r.plan_time[:, None]
    assert np.allclose(np.max(np.where(during, gap, 0.0), axis=1), r.tracking_error)
    assert r.separation == pytest.approx(np.min(np.linalg.norm(r.paths[0] - r.paths[1], axis=1)))
    to_leader = np.min(np.linalg.norm(r.paths - r.leader_path[None], axis=2), axis=1)
    assert np.allclose(to_leader, r.leader_separation)


def test_slots_above_and_below_are_flown_with_the_plans_climb():
    a, b = np.array([[-50.0, 50.0, 0.0], [-50.0, -50.0, 10.0]]), np.array([[0.0, 50.0, 10.0], [-100.0, -100.0, 0.0]])
    r = sixdof.fly_switch(a, b, record=True, climb_rate=0.8, **CUB)
    assert np.all(r.tracking_error <= TRACK) and np.all(r.altitude_error <= TRACK)
    assert np.allclose(r.paths[:, -1, 2], b[:, 2], atol=TRACK)
    assert np.allclose(r.paths[:, 0, 2], a[:, 2])


def test_flights_are_quiet_and_write_no_files(tmp_path, capfd, monkeypatch):
    monkeypatch.chdir(tmp_path)
    capfd.readouterr()
    sixdof.fly_switch([0, 0], [10, 10], airframe="c172p", leader_speed=50, min_speed=46, max_speed=60,
                      acceleration=0.3, omega_max=0.09, delay=0.5)  # fmt: skip
    out, err = capfd.readouterr()
    assert out == "" and err == ""
    assert os.listdir(tmp_path) == []


def test_bad_airframes_and_states_are_refused_by_name():
    with pytest.raises(ValueError, match="airframe: no JSBSim aircraft 'NoSuchPlane'"):
        sixdof.fly_switch([0, 0], [10, 0], airframe="NoSuchPlane", **CUB)
    with pytest.raises(TypeError, match="airframe"):
        sixdof.FlightModel(3)
    with pytest.raises(ValueError, match="speed: the J3Cub cannot be trimmed .* at 150 m/s"):
        sixdof.fly_switch([0, 0], [10, 0], leader_speed=150, max_speed=160, omega_max=0.1)
    with pytest.raises(ValueError, match="target: expected start and target of one shape"):
        sixdof.fly_switch([[0, 0]], [[10, 0], [0, 10]], **CUB)
    with pytest.raises(ValueError, match="start in the slot state"):
        sixdof.fly_switch([0, 0], [10, 0], start_speed=30.0, **CUB)
    with pytest.raises(TypeError, match="record"):
        sixdof.fly_switch([0, 0], [10, 0], record="yes", **CUB)
    with pytest.raises(ValueError, match="altitude"):
        sixdof.fly_switch([0, 0], [10, 0], altitude=-5.0, **CUB)
    with pytest.raises(ValueError, match="flight_model: expected 'kinematic' or 'jsbsim"):
        sixdof.flight_model("xplane")
    with pytest.raises(TypeError, match="flight_model"):
        sdfast.flown_costs(MISSION, flight_model=4)
    with pytest.raises(ValueError, match="points"):
        envelope.identify("J3Cub", points=2)
    with pytest.raises(TypeError, match="points"):
        envelope.identify("J3Cub", points=3.0)
    with pytest.raises(TypeError, match="plan: expected a Deconfliction"):
        sixdof.fly_deconfliction("plan")
    lines = sdfast.deconflict([[-20, 0], [0, -20]], [[20, 0], [0, 20]], safety_distance=10, leader_speed=5, max_speed=10)
    with pytest.raises(ValueError, match="omega_max"):
        sixdof.fly_deconfliction(lines)


def test_flown_costs_on_the_6dof_model_match_the_kinematic_flights(tmp_path):
    # The j3cub mission's first two UAVs and three formations.
    text = sdfast.examples.path("j3cub").read_text().split("[[uav]]")[0].replace("commands = [1, 1, 1, 2, 2, 3, 4, 5]", "commands = [1, 2, 3]")
    for uav in MISSION.slots[:2, :3]:
        text += f"[[uav]]\nslots = {uav.tolist()}\n"
    (tmp_path / "small.toml").write_text(text)
    small = sdfast.load_mission(tmp_path / "small.toml")
    kinematic = sdfast.flown_costs(small)
    six = sdfast.flown_costs(small, flight_model="jsbsim:J3Cub")
    planned = sdfast.time_costs(small)
    assert np.all(np.abs(six.transition - kinematic.transition) <= 0.02 * kinematic.transition + 0.5)
    assert np.all(np.abs(six.standby - kinematic.standby) <= 0.02 * kinematic.standby + 0.5)
    assert np.all(six.transition <= planned.transition + 0.5)
    # Priced by the same rule (until each plan holds its slot), planned and flown agree: the
    # formation's Delta_avgT within a point.
    hold = sdfast.hold_costs(small)
    delta = [sdfast.evaluate(small, c).formation.delta_avg for c in (hold, six)]
    assert abs(delta[0] - delta[1]) <= 0.01, delta


def test_safe_plans_flown_keep_the_safety_distance_given_the_margin():
    """The avoidance planner's margin covers the tracking error: switches deconflicted with
    a tracking margin of half the tracking target (plans at the safety distance plus the
    target), flown on the 6-DOF model, stray less than the margin and keep the safety distance
    between the UAVs and to the leader."""
    safety = 10.0
    slots = MISSION.slots[..., :2]
    for i, j in ((0, 2), (1, 2), (2, 1), (4, 2)):
        plan = sdfast.deconflict(slots[:, i], slots[:, j], safety_distance=safety, tracking_margin=TRACK / 2, **CUB)
        assert plan.min_separation >= safety + TRACK
        flown = sixdof.fly_deconfliction(plan, min_speed=CUB["min_speed"])
        assert float(np.max(flown.tracking_error)) <= plan.tracking_margin
        least = min(flown.separation, float(np.min(flown.leader_separation)))
        assert least >= safety, (i, j, least)
        # Two aircraft each within their tracking error of the certified flights.
        assert least >= plan.min_separation - 2.0 * float(np.max(flown.tracking_error)) - 1e-9
        assert np.all(np.isfinite(flown.arrival_time))


def test_the_command_line_flies_on_the_6dof_model(tmp_path):
    def run(*args: str) -> subprocess.CompletedProcess:
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
        return subprocess.run([sys.executable, "-m", "sdfast", *args], cwd=tmp_path, capture_output=True, text=True,
                              timeout=300, env=env)  # fmt: skip

    ok = run("simulate", "j3cub", "--scenario", "3,4", "--flight-model", "jsbsim:J3Cub")
    assert ok.returncode == 0, ok.stderr
    assert "flown on JSBSim's J3Cub (6-DOF)" in ok.stdout and "least separation" in ok.stdout
    for args, says in ((("run", "j3cub", "--flight-model", "jsbsim"), "add --flown"),
                       (("simulate", "j3cub", "--scenario", "1,2", "--flight-model", "jsbsim:Nope"), "airframe"),
                       (("simulate", "j3cub", "--scenario", "1,2", "--flight-model", "x"), "flight_model")):  # fmt: skip
        bad = run(*args)
        assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and says in bad.stderr, bad.stderr
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("module", [sixdof, envelope], ids=["sixdof", "envelope"])
def test_docstring_examples_run_as_shown(module):
    flags = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
    finder, runner = doctest.DocTestFinder(exclude_empty=True), doctest.DocTestRunner(optionflags=flags)
    out: list[str] = []
    for test in finder.find(module, module.__name__):
        runner.run(test, out=out.append)
    assert runner.failures == 0, "".join(out)
