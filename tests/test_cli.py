"""The sdfast command line: demo, run (text, --table, --json), python -m, and bad input
(exit code 2, one line on stderr)."""

import json
import subprocess
import sys
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
import sdfast
from sdfast.cli import main
from shared import one_error_line, run

EXAMPLE4 = str(resources.files("sdfast").joinpath("data", "example4.toml"))


def test_demo_prints_example_4_and_example_3(capsys):
    assert main(["demo"]) == 0
    out = capsys.readouterr().out
    res = sdfast.evaluate(sdfast.load_mission(EXAMPLE4))
    for u in res.uavs:
        assert f"{u.stats.t0:.2f}" in out and f"{100 * u.stats.delta_avg:.2f} %" in out
    assert "13.99 %" in out and "42.90 %" in out  # the thesis' Delta_avgT
    assert "1-3-2-1" in out and "179.21" in out and "91.64" in out  # rows of Tables 3.2
    assert "352.75" in out and "285.88" in out and "378.95" in out and "311.05" in out  # Example 3


def test_run_prints_the_summary_and_the_table(capsys):
    assert main(["run", EXAMPLE4]) == 0
    out = capsys.readouterr().out
    assert "all of 36 scenarios" in out and "formation" in out and "(0.0, 1000.0)" in out
    assert main(["run", EXAMPLE4, "--table"]) == 0
    table = capsys.readouterr().out
    assert table.count("\n") > out.count("\n") + 36 and "3-2-1-1" in table


def test_run_json_to_a_file_and_to_stdout(tmp_path):
    path = tmp_path / "out.json"
    assert main(["run", EXAMPLE4, "--json", str(path)]) == 0
    doc = json.loads(path.read_text())
    assert doc["scenarios"] == 36 and len(doc["uavs"]) == 2
    keys = {"t0", "tp_mean", "tp_min", "tp_max", "delta_avg", "delta_min", "delta_max", "faster_share", "pathological"}
    assert keys | {"name", "standby"} <= set(doc["uavs"][0]) and keys <= set(doc["formation"])
    assert "name" not in doc["formation"] and "standby" not in doc["formation"]
    assert doc["uavs"][0]["name"] == "UAV 2" and doc["uavs"][0]["standby"] == [0.0, 1000.0]
    assert round(100 * doc["uavs"][1]["delta_avg"], 2) == 42.90
    proc = run("run", EXAMPLE4, "--json", "-")
    assert proc.returncode == 0 and json.loads(proc.stdout) == doc


def test_run_samples_when_asked():
    proc = run("run", EXAMPLE4, "--sample", "50000", "--seed", "3", "--json", "-")
    doc = json.loads(proc.stdout)
    assert doc["sampled"] and doc["formation"]["samples"] == 50000 and doc["formation"]["delta_avg_se"] > 0


def test_python_dash_m_is_the_same_command():
    proc = run("demo")
    assert proc.returncode == 0 and "Thesis example 3" in proc.stdout and proc.stderr == ""
    assert run("--version").stdout.strip() == f"sdfast {sdfast.__version__}"


BAD_FILES = {
    "missing.toml": None,
    "syntax.toml": "leader_speed = = 5",
    "field.toml": 'leader_speed = 5.0\nmax_speed = 20.0\ncommands = [1, 2]\n[[uav]]\nslots = [[0, 1], [1, 2, 3]]\n',
    "speeds.toml": 'leader_speed = 20.0\nmax_speed = 20.0\ncommands = [1]\n[[uav]]\nslots = [[0, 1]]\n',
}


@pytest.mark.parametrize(
    ("args", "text"),
    [
        ([], "a command is required"),
        (["nonsense"], "invalid choice"),
        (["demo", "--bogus"], "unrecognized arguments"),
        (["run"], "the following arguments are required: mission"),
        (["run", "missing.toml"], "missing.toml: cannot read the mission file"),
        (["run", "syntax.toml"], "syntax.toml: not valid TOML"),
        (["run", "field.toml"], "uav[0].slots[1]: expected 2 numbers, got 3"),
        (["run", "speeds.toml"], "max_speed: must exceed leader_speed"),
        (["run", EXAMPLE4, "--max-scenarios", "10"], "36 scenarios exceed --max-scenarios 10: raise --max-scenarios, or pass --sample N"),
        (["run", EXAMPLE4, "--table", "--sample", "10"], "--table lists every scenario"),
        (["run", EXAMPLE4, "--sample", "0"], "sample: expected a positive"),
        (["run", EXAMPLE4, "--sample", "x"], "invalid int value"),
        (["run", EXAMPLE4, "--json", "/nonexistent/dir/out.json"], "--json: cannot write"),
        (["run", EXAMPLE4, "--avoid"], "--avoid: needs a safety distance"),
        (["run", EXAMPLE4, "--avoid", "--safety-distance", "-3"], "safety_distance: must be"),
        (["run", EXAMPLE4, "--avoid", "--safety-distance", "100", "--omega-max", "0.1"], 'set model = "aircraft"'),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, args, text):
    for name, body in BAD_FILES.items():
        if body is not None:
            (tmp_path / name).write_text(body)
    assert text in one_error_line(run(*args, cwd=tmp_path))


def test_sd_positions_in_demo_match_the_api(capsys):
    main(["demo"])
    out = capsys.readouterr().out
    sd = sdfast.standby_points(sdfast.load_mission(EXAMPLE4))
    assert all(f"({x:.1f}, {y:.1f})" in out for x, y in np.asarray(sd))


def test_run_compares_the_standby_choices(capsys):
    assert main(["run", EXAMPLE4, "--standby", "all"]) == 0
    out = capsys.readouterr().out
    assert "distance" in out and "time" in out and "formation" in out
    res = {c: sdfast.load_mission(EXAMPLE4) for c in ("distance",)}
    t = sdfast.standby_point(
        res["distance"].slots, res["distance"].weights, leader_speed=5.0, max_speed=20.0, objective="time"
    )
    assert f"({t.x[0][0]:.1f}, {t.x[0][1]:.1f})" in out
    proc = run("run", EXAMPLE4, "--standby", "all", "--json", "-")
    doc = json.loads(proc.stdout)
    assert doc["standby"] == "all" and set(doc["choices"]) == {"distance", "time", "formation"}
    assert doc["choices"]["time"]["standby"] == "time"
    assert doc["choices"]["time"]["uavs"][0]["t0"] < doc["choices"]["distance"]["uavs"][0]["t0"]
    doc = json.loads(run("run", EXAMPLE4, "--standby", "formation", "--json", "-").stdout)
    assert doc["standby"] == "formation"


def test_standby_from_the_file_and_bad_choices(tmp_path):
    text = Path(EXAMPLE4).read_text()
    path = tmp_path / "m.toml"
    path.write_text('standby = "time"\n' + text)
    doc = json.loads(run("run", str(path), "--json", "-").stdout)
    assert doc["standby"] == "time"
    assert "--table shows one standby choice" in one_error_line(run("run", EXAMPLE4, "--table", "--standby", "all"))
    assert "invalid choice" in one_error_line(run("run", EXAMPLE4, "--standby", "fastest"))


def test_simulate_prints_ideal_and_simulated_times(tmp_path):
    png = tmp_path / "paths.png"
    proc = run("simulate", EXAMPLE4, "--scenario", "1,1,3,2,1", "--delay", "0.2", "--plot", str(png))
    assert proc.returncode == 0, proc.stderr
    assert "179.21" in proc.stdout and "246.08" in proc.stdout  # ideal t_p of Tables 3.2/3.3
    assert "(idle time)" in proc.stdout and "Delta sim" in proc.stdout
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_run_plot(tmp_path):
    png = tmp_path / "run.png"
    assert run("run", EXAMPLE4, "--plot", str(png)).returncode == 0
    assert png.stat().st_size > 10_000


@pytest.mark.parametrize(
    ("args", "text"),
    [
        (["simulate", EXAMPLE4], "the following arguments are required: --scenario"),
        (["simulate", EXAMPLE4, "--scenario", "1,x"], "--scenario: expected formation numbers"),
        (["simulate", EXAMPLE4, "--scenario", "1"], "--scenario: expected a start and at least one command"),
        (["simulate", EXAMPLE4, "--scenario", "1,4"], "--scenario: formation 4 does not exist (the mission has formations 1..3)"),
        (["simulate", EXAMPLE4, "--scenario", "1,2", "--dt", "0"], "dt: must be finite and > 0"),
        (["simulate", EXAMPLE4, "--scenario", "1,2", "--dt", "1e300"], "dt: a step of 1e+300 s is longer than"),
        (["run", EXAMPLE4, "--plot", "x.png", "--standby", "all"], "--plot shows one standby choice"),
    ],
)
def test_bad_simulate_input(args, text):
    assert text in one_error_line(run(*args))


def test_ctrl_c_stops_a_long_run(tmp_path):
    import signal
    import time

    slots = ", ".join(f"[{x}, {y}]" for x, y in [(0, 100), (100, 100), (100, 0), (0, -100), (-100, 0), (50, 50), (-50, 80)])
    (tmp_path / "big.toml").write_text(
        "leader_speed = 5.0\nmax_speed = 20.0\ncommands = [1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7]\n"
        f"[[uav]]\nslots = [{slots}]\n"
    )
    proc = subprocess.Popen([sys.executable, "-m", "sdfast", "run", "big.toml", "--max-scenarios", "5000000000"],
                            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # Past start-up (about 0.3 s), well inside the 4.8-billion-scenario run (about 10-25 s): a
    # faster machine still has the signal land mid-run.
    time.sleep(1.5)
    start = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "interrupted" in err and "Traceback" not in err
    assert time.perf_counter() - start < 2.0 and "Delta_avgT" not in out


REALISM = str(resources.files("sdfast").joinpath("data", "realism.toml"))


def test_run_prints_and_saves_the_realism_sections(tmp_path, capsys):
    mission = sdfast.load_mission(REALISM)
    path = tmp_path / "out.json"
    assert main(["run", REALISM, "--json", str(path)]) == 0
    doc = json.loads(path.read_text())
    energy = sdfast.evaluate_energy(mission).uavs
    assert [e["name"] for e in doc["energy"]] == list(mission.names)
    for got, want in zip(doc["energy"], energy):
        assert {"approach1_mean", "approach2_mean", "delta_avg"} <= set(got)
        assert got["approach2_mean"] == pytest.approx(want.approach2_mean) and got["delta_avg"] == pytest.approx(want.delta_avg)
    idle = sdfast.evaluate_idle(mission)
    assert [e["name"] for e in doc["idle"]] == list(mission.names) + ["formation"] and doc["idle"][-1]["formation"]
    for got, s, need in zip(doc["idle"], idle.stats, idle.idle_needed):
        assert got["delta_avg"] == pytest.approx(s.delta_avg) and got["idle_needed"] == pytest.approx(need)
    mk = sdfast.markov_report(mission)
    for got, u in zip(doc["markov"], mk.uavs):
        assert got["name"] == u.name and got["per_formation"] == pytest.approx(u.per_formation)
        assert {"stay", "single", "per_formation", "standby_by_formation", "horizon"} <= set(got)
        assert np.shape(got["standby_by_formation"]) == (mission.n_formations, 2)
    col = sdfast.screen_collisions(mission)
    assert doc["collisions"]["min_separation"] == pytest.approx(col.min_separation)
    assert len(doc["collisions"]["conflicts"]) == len(col.conflicts) > 0
    first = doc["collisions"]["conflicts"][0]
    assert set(first) == {"uavs", "from", "to", "approach", "separation"} and first["approach"] in (1, 2)
    assert first["uavs"][0] in mission.names and first["uavs"][1] in (*mission.names, "leader") and 0 <= first["from"] <= 3
    assert ["UAV 2", "UAV 3"] in [c["uavs"] for c in doc["collisions"]["conflicts"]]
    assert main(["run", REALISM]) == 0
    out = capsys.readouterr().out
    for text in ("finite idle time: 70 s", "energy (eq. 3.21", "Markov commands", "collision screening"):
        assert text in out
    assert f"{100 * energy[0].delta_avg:.2f} %" in out


def test_run_plot_with_the_idle_curve(tmp_path):
    pytest.importorskip("matplotlib")
    png = tmp_path / "m.png"
    assert main(["run", REALISM, "--plot", str(png), "--sample", "2000"]) == 0
    assert png.stat().st_size > 10_000


@pytest.mark.parametrize(
    "extra, text",
    [
        ("[aircraft]\nweight = 1.0\n", "aircraft.wing_area: missing"),
        ("[aircraft]\nweight = 1.0\nwing_area = 1\nair_density = 1\ncd0 = 0.1\nspan_efficiency = 1\naspect_ratio = -2\n", "aircraft.aspect_ratio"),
        ("[aircraft]\nmass = 1.0\n", "aircraft.mass: unknown key"),
        ("idle_time = 10.0\nreturn_speed = \"optimal\"\n", "needs the [aircraft] table"),
        ("[markov]\ntransition = [[1.0, 0.0], [0.0, 1.0]]\n", "markov.transition: expected 3 x 3"),
        ("[markov]\ntransition = [[0.5, 0.5, 0.0], [0.5, 0.5, 0.0], [0.5, 0.6, 0.0]]\n", "markov.transition[2]: the row must sum to 1"),
        ("[markov]\ntransition = [[0.5, 0.5, 0.0], [0.5, 0.5, 0.0], [0.5, 0.5, 0.0]]\nsteps = 0\n", "markov.steps"),
        ("safety_distance = -3\n", "safety_distance"),
        ("[aircraft]\nweight = 40.0\nwing_area = 0.6\nair_density = 1.2\ncd0 = 0.03\nspan_efficiency = 0.9\naspect_ratio = 8\n", "idle_time: the energy needs"),
    ],
)
def test_bad_realism_input(tmp_path, extra, text):
    base = Path(EXAMPLE4).read_text()
    head, uavs = base.split("[[uav]]", 1)
    path = tmp_path / "m.toml"
    path.write_text(head + extra + "[[uav]]" + uavs)
    assert text in one_error_line(run("run", str(path)))


def test_simulate_screens_the_flights_when_a_safety_distance_is_set(capsys):
    assert main(["simulate", REALISM, "--scenario", "2,3,1", "--dt", "0.05"]) == 0
    out = capsys.readouterr().out
    assert "simulated flights: least separation" in out and "legs below 1500 m" in out


def test_run_avoid_prints_and_saves_the_safe_plans(tmp_path, capsys):
    path = tmp_path / "avoid.json"
    assert main(["run", "fixed_wing", "--avoid", "--safety-distance", "10", "--json", str(path)]) == 0
    out = capsys.readouterr().out
    assert "collision-free reconfiguration: safety distance 10 m" in out and "with avoidance" in out
    doc = json.loads(path.read_text())["avoidance"]
    rep = sdfast.avoidance_report(sdfast.load_mission(sdfast.examples.path("fixed_wing")), 10.0)
    assert doc["formation"]["avoidance"]["delta_avg"] == pytest.approx(rep.safe.delta_avg)
    assert doc["min_separation"] >= 10 and len(doc["switches"]) == len(rep.switches)
    sw = doc["switches"][0]
    assert {"from", "to", "approach", "makespan", "min_separation", "uavs"} <= set(sw)
    assert {"start", "target", "delay", "segments"} <= set(sw["uavs"][0])


def test_simulate_avoid_prints_and_draws_the_safe_plans(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    png = tmp_path / "safe.png"
    assert main(["simulate", "fixed_wing", "--scenario", "2,1,3", "--avoid", "--safety-distance", "10", "--plot", str(png)]) == 0
    out = capsys.readouterr().out
    assert "collision-free (10 m from every UAV and the leader; the aircraft model)" in out
    assert "2 -> 1" in out and "SD -> 3" in out and png.stat().st_size > 10_000
    assert "--avoid: needs a safety distance" in one_error_line(run("simulate", "fixed_wing", "--scenario", "2,1", "--avoid"))
