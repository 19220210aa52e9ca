"""Safe plans kept when flown: every aircraft-model plan of the hard-switch suite (swaps,
rotated rings, reversed columns, mirrored lines) and of random dense exchanges is flown
through sdfast's plan tracking (the kinematic model with its delay, feedback on heading,
cross-track and along-track error, 0.01 s steps): each flight stays within the plan's
tracking margin of its plan, and the flights keep the safety distance between every pair
and from the leader at every step."""

import numpy as np
import pytest

import sdfast
from sdfast import _core
from sdfast.kinematics import uav_model
from test_avoid import FIXED_WING
from test_avoid_switches import CASES, CASES_3D, R, dense_exchange

DT = 0.01


def flown(r: sdfast.Deconfliction) -> tuple[np.ndarray, np.ndarray]:
    """Leader-frame positions (N, T, 2) of the tracked flights on a 0.01 s grid from the
    command to a second after the makespan, and the planned positions there. Each UAV holds
    its slot until its delay (exactly: it waits in the slot state), then tracks its segments
    and holds the target until the end (the arrival rule asks for the whole window)."""
    n = len(r.start)
    window = float(r.makespan) + 1.0
    hold = window + 1.0
    fw = FIXED_WING
    model = uav_model(DT, fw["delay"], fw["omega_max"], fw["min_speed"], fw["max_speed"], fw["acceleration"])
    out = _core.track_plan_batch(np.ascontiguousarray(r.start[:, :2], dtype=float), np.ascontiguousarray(r.target[:, :2], dtype=float),
                                 np.ascontiguousarray(r.segments), model, fw["leader_speed"], (0.5, 0.5, 0.1, hold, True),
                                 np.full(n, 2 * hold), True)  # fmt: skip
    tau = np.arange(0.0, window, DT)
    pos = np.empty((n, tau.size, 2))
    for i in range(n):
        s = np.asarray(out["samples"][i])  # t, Earth x, y, psi, v, omega
        assert s[-1, 0] >= window - r.delay[i] - DT, "the flight stopped before the window's end"
        local = np.maximum(tau - r.delay[i], 0.0)
        x = np.interp(local, s[:, 0], s[:, 1] - fw["leader_speed"] * s[:, 0])
        y = np.interp(local, s[:, 0], s[:, 2])
        waiting = tau < r.delay[i]
        pos[i, :, 0] = np.where(waiting, r.start[i, 0], x)
        pos[i, :, 1] = np.where(waiting, r.start[i, 1], y)
    return pos, r.positions(tau)


def least_separation(pos: np.ndarray) -> float:
    n = len(pos)
    pairs = [np.linalg.norm(pos[i] - pos[j], axis=-1).min() for i in range(n) for j in range(i)]
    return min(pairs + [np.linalg.norm(pos, axis=-1).min()])


def check_flown(r: sdfast.Deconfliction) -> None:
    pos, planned = flown(r)
    if planned.shape[-1] == 3:
        # The tracker flies the plane; altitude follows the planned climb rate exactly.
        pos = np.concatenate([pos, planned[..., 2:]], axis=-1)
    strayed = np.linalg.norm(pos - planned, axis=-1).max()
    assert strayed <= r.tracking_margin, (strayed, r.tracking_margin)
    # The margin is what the plans were made with: they keep the distance plus twice it.
    assert r.min_separation >= r.safety_distance + 2 * r.tracking_margin
    assert least_separation(pos) >= r.safety_distance, least_separation(pos)


@pytest.mark.parametrize("name,start,target", CASES, ids=[c[0] for c in CASES])
def test_hard_switches_flown_keep_the_safety_distance(name, start, target):
    r = sdfast.deconflict(start, target, safety_distance=R, **FIXED_WING)
    assert r.tracking_margin > 0
    check_flown(r)


@pytest.mark.parametrize("climb_rate", [None, 3.0])
@pytest.mark.parametrize("name,start,target", CASES_3D, ids=[c[0] for c in CASES_3D])
def test_3d_switches_flown_keep_the_safety_distance(name, start, target, climb_rate):
    r = sdfast.deconflict(start, target, safety_distance=R, climb_rate=climb_rate, **FIXED_WING)
    check_flown(r)


def test_random_dense_exchanges_flown_keep_the_safety_distance():
    rng = np.random.default_rng(4)
    for _ in range(6):
        # Six UAVs on a 3 x 2 grid 2.5 safety distances apart, sent to a shuffle of it.
        grid = np.array([[-40.0 - 2.5 * R * i, 2.5 * R * (j - 0.5)] for i in range(3) for j in range(2)])
        r = sdfast.deconflict(grid, grid[rng.permutation(len(grid))], safety_distance=R, **FIXED_WING)
        check_flown(r)


@pytest.mark.slow
def test_the_lane_plan_flown_keeps_the_safety_distance():
    # 50 UAVs: no side step clears these, so the aircraft's lane plan flies them.
    start, target = dense_exchange(0, 50)
    r = sdfast.deconflict(start, target, safety_distance=R, **FIXED_WING)
    assert all(len(legs) == 5 for legs in r.route), "the lane plan's five phases"
    check_flown(r)


def test_the_margin_is_the_users_and_says_so():
    start, target = np.array([[-40.0, 20.0], [-40.0, -20.0]]), np.array([[-40.0, -20.0], [-40.0, 20.0]])
    r = sdfast.deconflict(start, target, safety_distance=R, tracking_margin=1.5, **FIXED_WING)
    assert r.tracking_margin == 1.5 and r.min_separation >= R + 3.0
    assert "1.5 m tracking margin" in repr(r) and r.as_dict()["tracking_margin"] == 1.5
    lines = sdfast.deconflict(start, target, safety_distance=R, leader_speed=15.0, max_speed=25.0)
    assert lines.tracking_margin == 0.0 and "margin" not in repr(lines)
    with pytest.raises(sdfast.SdfastError, match="^tracking_margin"):
        sdfast.deconflict(start, target, safety_distance=R, tracking_margin=-1.0, **FIXED_WING)


def test_a_mission_file_sets_the_margin(tmp_path):
    text = sdfast.examples.path("fixed_wing").read_text()
    path = tmp_path / "margin.toml"
    path.write_text(text.replace('model = "aircraft"', 'model = "aircraft"\ntracking_margin = 0.5', 1))
    mission = sdfast.load_mission(path)
    assert mission.tracking_margin == 0.5
    report = sdfast.avoidance_report(mission, R)
    assert all(sw.plan.tracking_margin == 0.5 for sw in report.switches)
    assert report.min_separation >= R + 1.0
    path.write_text(text.replace('model = "aircraft"', 'model = "aircraft"\ntracking_margin = -1', 1))
    with pytest.raises(sdfast.MissionError, match="^tracking_margin"):
        sdfast.load_mission(path)
