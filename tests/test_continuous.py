"""Missions with slot regions or a formation family: the loader, its messages, the evaluation
against the density API, and `sdfast run`'s output, JSON and plot."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
import sdfast
from shared import GOOD, one_error_line, run

SPEEDS = {"leader_speed": 5.0, "max_speed": 20.0}
REGIONS = {
    **SPEEDS,
    "horizon": 4,
    "start": [[200.0, 0.0], [-200.0, 150.0], [0.0, 50.0], [10.0, 10.0]],
    "samples": 20_000,
    "seed": 3,
    "uav": [
        {"name": "scout", "region": {"polygon": [[0, 0], [400, -100], [420, 0], [400, 100]]}},
        {"region": {"box": [[-300, 50], [-100, 250]]}},
        {"region": {"gaussian": {"mean": [0, 60], "sd": [30, 20], "lo": [-50, 0], "hi": [80, 120]}}},
        {"region": {"nodes": [[0, 0], [100, 0], [0, 100]], "weights": [1, 2, 1]}},
    ],
}
FAMILY = {**SPEEDS, "horizon": 5, "samples": 20_000, "family": {"base": [[0, 0], [-30, 30], [-30, -30]], "scale": [0.5, 2.0], "rotation": [-0.3, 0.3]}}


def mission(data):
    return sdfast.ContinuousMission.from_dict(data)


def test_a_region_mission_is_the_density_api_per_uav_and_for_the_formation():
    m = mission({**REGIONS, "standby": "time"})
    assert m.names == ("scout", "UAV 2", "UAV 3", "UAV 4") and [r.kind for r in m.regions] == ["polygon", "box", "gaussian", "nodes"]
    res = sdfast.evaluate_continuous(m)
    run_args = {"horizon": 4, "samples": 20_000, "seed": 3, "max_draws": 10**9, **SPEEDS}
    for u, region, start in zip(res.uavs, m.regions, m.start):
        sd = sdfast.standby_for(region, objective="time", **SPEEDS)
        direct = sdfast.evaluate_density(region, start=start, standby=sd.x, **run_args)
        assert np.array_equal(u.standby, sd.x) and u.standby_error == sd.cubature_error
        assert (u.t0_mean, u.tp_mean, u.delta_avg, u.faster_share) == (direct.t0_mean, direct.tp_mean, direct.delta_avg, direct.faster_share)
    sds = np.array([u.standby for u in res.uavs])
    f = sdfast.evaluate_formation_density(list(m.regions), start=m.start, standby=sds, **run_args)
    assert (res.formation.t0_mean, res.formation.delta_avg) == (f.t0_mean, f.delta_avg)
    assert np.array_equal(res.formation.delta_hist, f.delta_hist)
    # The formation waits for its slowest UAV: never faster than any one of them.
    assert all(res.formation.t0_mean >= u.t0_mean - 5 * res.formation.t0_error for u in res.uavs)


def test_the_distance_standby_is_the_spatial_median():
    m = mission(REGIONS)
    res = sdfast.evaluate_continuous(m)
    assert np.array_equal(res.uavs[0].standby, sdfast.standby_for(m.regions[0]).x)


def test_a_family_mission_is_the_family_api():
    m = mission(FAMILY)
    assert np.array_equal(m.start, m.family.base) and m.standby == "distance"
    res = sdfast.evaluate_continuous(m)
    sd = sdfast.standby_for_family(m.family, samples=20_000, **SPEEDS)
    assert np.allclose([u.standby for u in res.uavs], sd.x) and np.allclose([u.standby_error for u in res.uavs], sd.fun_se)
    f = sdfast.evaluate_family(m.family, horizon=5, samples=20_000, standby=sd.x, **SPEEDS)
    assert res.formation.delta_avg == f.delta_avg and res.formation.tp_mean == f.tp_mean
    # UAV 1 sits on the leader in every formation: nothing to fly, Delta undefined.
    assert res.uavs[0].t0_mean == 0.0 and math.isnan(res.uavs[0].delta_avg)
    # The two wing UAVs mirror each other: the same savings within their errors.
    a, b = res.uavs[1], res.uavs[2]
    assert abs(a.delta_avg - b.delta_avg) < 5 * math.hypot(a.delta_avg_se, b.delta_avg_se)


@pytest.mark.parametrize(
    "change, text",
    [
        ({"commands": [1, 2]}, "commands: not a key of a mission with slot regions"),
        ({"start": None}, "start: missing"),
        ({"start": [[0, 0]]}, "start: expected 4 points of 2 finite coordinates"),
        ({"horizon": 0}, "horizon: expected an integer >= 1"),
        ({"standby": "formation"}, 'standby: "formation" needs a family'),
        ({"standby": "fastest"}, "standby: expected one of distance, time, formation"),
        ({"samples": 10**9}, "samples: .* more than 1e\\+09 drawn slots"),
        ({"uav": [{"region": {"polygon": [[0, 0], [1, 1], [1, 0], [0, 1]]}}]}, "uav\\[0\\].region.polygon: vertices"),
        ({"uav": [{"region": {"polygon": [[0, 0], [1, 1], [1, 0]], "box": [[0, 0], [1, 1]]}}]}, "uav\\[0\\].region: expected one of"),
        ({"uav": [{"region": {"box": [[0, 0, 0], [1, 1]]}}]}, "uav\\[0\\].region.box: expected numbers"),
        ({"uav": [{"region": {"box": [[1, 0], [0, 1]]}}]}, "uav\\[0\\].region.box"),
        ({"uav": [{"region": {"gaussian": {"mean": [0, 0], "sd": [1, 1]}}}]}, "uav\\[0\\].region.gaussian: expected a table with mean, sd, lo and hi"),
        ({"uav": [{"region": {"nodes": [[0, 0], [1, 1]], "weights": [1]}}]}, "uav\\[0\\].region.nodes: weights"),
        ({"uav": [{"slots": [[0, 0]], "region": {"box": [[0, 0], [1, 1]]}}]}, "uav\\[0\\].slots: unknown key"),
        ({"uav": [{"name": "a"}, {"region": {"box": [[0, 0], [1, 1]]}}]}, "uav\\[0\\].region: missing"),
    ],
)
def test_bad_region_missions_name_the_field(change, text):
    data = {**REGIONS, **change}
    if change.get("start", 0) is None:
        del data["start"]
    elif "uav" in change and "start" not in change:
        data["start"] = [[0.0, 0.0]] * len(change["uav"])
    with pytest.raises(sdfast.MissionError, match=text):
        mission(data)


@pytest.mark.parametrize(
    "family, uav, text",
    [
        ({"base": [[0, 0]], "scale": [-1, 1]}, None, "family.scale: a scale must be >= 0"),
        ({"base": [[0, 0]], "rotation": [-4, 4]}, None, "family.rotation: the range spans more than a full turn"),
        ({"base": [[0, 0]], "spin": 1}, None, "family.spin: unknown key"),
        ({"scale": [1, 2]}, None, "family.base: missing"),
        ({"base": [[0, 0], [1, 1]]}, [{"name": "a"}], "uav: 1 UAVs, but family.base has 2 slots"),
        ({"base": [[0, 0]]}, [{"region": {"box": [[0, 0], [1, 1]]}}], "uav\\[0\\].region: with a \\[family\\] table the UAVs have names only"),
    ],
)
def test_bad_family_missions_name_the_field(family, uav, text):
    data = {**SPEEDS, "horizon": 2, "family": family}
    if uav is not None:
        data["uav"] = uav
    with pytest.raises(sdfast.MissionError, match=text):
        mission(data)


def test_each_loader_points_to_the_other(tmp_path):
    listed, drawn = tmp_path / "listed.toml", sdfast.examples.path("vfamily")
    listed.write_text(GOOD)
    with pytest.raises(sdfast.MissionError, match="regions or a family: load it with sdfast.ContinuousMission.from_toml"):
        sdfast.load_mission(drawn)
    with pytest.raises(sdfast.MissionError, match="no region or \\[family\\]: its slots are listed"):
        sdfast.ContinuousMission.from_toml(listed)
    assert sdfast.ContinuousMission.from_toml(drawn).n_uavs == 5


def test_sdfast_run_prints_json_and_plots(tmp_path):
    proc = run("run", "sector", "--sample", "20000", "--seed", "4")
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    assert "2 UAVs, slots drawn from regions" in out and "Monte Carlo of 20000 scenarios (seed 4)" in out
    assert "scout" in out and "formation   (last UAV to arrive)" in out and "exact expectations by cubature" in out
    doc = json.loads(run("run", "sector", "--sample", "20000", "--seed", "4", "--json", "-").stdout)["continuous"]
    m = dataclasses.replace(sdfast.ContinuousMission.from_toml(sdfast.examples.path("sector")), samples=20_000, seed=4)
    res = sdfast.evaluate_continuous(m)
    assert doc["kind"] == "regions" and doc["samples"] == 20_000 and [u["name"] for u in doc["uavs"]] == ["scout", "relay"]
    assert doc["uavs"][0]["t0_mean"] == res.uavs[0].t0_mean and doc["formation"]["delta_avg"] == res.formation.delta_avg
    assert sum(doc["formation"]["delta_hist"]) + doc["formation"]["delta_below"] == 20_000
    assert len(doc["formation"]["delta_edges"]) == len(doc["formation"]["delta_hist"]) + 1
    png = tmp_path / "v.png"
    proc = run("run", "vfamily", "--sample", "5000", "--standby", "distance", "--plot", str(png))
    assert proc.returncode == 0 and png.stat().st_size > 10_000 and "standby: distance" in proc.stdout
    assert "the standard error of its sample-average objective" in proc.stdout


@pytest.mark.parametrize(
    "args, text",
    [
        (["run", "sector", "--table"], "--table: not available for a mission with slot regions or a family"),
        (["run", "sector", "--omega-max", "0.5"], "omega_max: describes the aircraft model; set model = \"aircraft\" too"),
        (["run", "sector", "--standby", "formation"], "--standby: a mission with slot regions takes distance, time, got formation"),
        (["run", "vfamily", "--standby", "all"], "--standby: a mission with a family takes distance, time, formation, got all"),
        (["run", "sector", "--sample", "0"], "samples: expected an integer >= 1"),
        (["simulate", "sector", "--scenario", "1,1"], "sector: its slots are regions or a family; sdfast run evaluates"),
        (["sweep", "vfamily", "--vary", "max_speed=20,30"], "vfamily: its slots are regions or a family"),
    ],
)
def test_sdfast_run_refusals_are_one_line(args, text):
    assert text in one_error_line(run(*args))

