"""A newcomer's path: shipped missions by name, CLI messages in CLI terms, simulate and run
agreeing on ideal times, the --json rows, readable output."""

import dataclasses
import json
import math

import numpy as np
import pytest
import sdfast
from sdfast.stats import count_text
from shared import GOOD, one_error_line, run


def test_shipped_missions_by_name(tmp_path):
    assert sdfast.examples.names() == ["example3", "example4", "fixed_wing", "fixed_wing_family", "j3cub", "realism", "sector", "shapes", "vfamily"]
    assert sdfast.examples.path("example4") == sdfast.examples.path("example4.toml")
    assert sdfast.load_mission(sdfast.examples.path("example4")).scenario_count == 36
    assert sdfast.examples.describe("example4").startswith("Thesis example 4")
    with pytest.raises(sdfast.SdfastError, match="no shipped mission 'example5'"):
        sdfast.examples.path("example5")
    listing = run("examples", cwd=tmp_path)
    assert listing.returncode == 0 and all(n in listing.stdout for n in sdfast.examples.names())
    copied = run("examples", "--copy", "m", cwd=tmp_path)
    assert copied.returncode == 0 and sorted(p.name for p in (tmp_path / "m").iterdir()) == [
        f"{name}.toml" for name in sdfast.examples.names()
    ]
    assert "exists already" in one_error_line(run("examples", "--copy", "m", cwd=tmp_path))
    # A shipped mission by name from an empty directory; a file of that name wins.
    assert "all of 36 scenarios" in run("run", "example4", cwd=tmp_path).stdout
    (tmp_path / "example4").write_text(GOOD.replace("[1, 1, 2, 3]", "[1, 2, 3]"))
    assert "all of 18 scenarios" in run("run", "example4", cwd=tmp_path).stdout
    assert "shipped mission" in run("run", "--help").stdout


def test_huge_counts_and_cli_hints(tmp_path):
    assert count_text(36) == "36" and count_text(10**15) == str(10**15)
    assert count_text(43 * 10**428 + 7) == "about 4.3e429"
    mission = tmp_path / "big.toml"
    mission.write_text(GOOD.replace("[1, 1, 2, 3]", str([1, 2, 3] * 100)))
    line = one_error_line(run("run", str(mission)))
    n = 3 * math.factorial(300) // math.factorial(100) ** 3  # 3 starts, 100 of each formation
    digits = len(str(n)) - 1
    assert f"about {str(n)[0]}.{str(n)[1]}e{digits} scenarios exceed --max-scenarios" in line and "--sample N" in line
    assert "max_scenarios=" not in line and "sample=N" not in line


def test_mission_file_messages(tmp_path):
    path = tmp_path / "m.toml"
    path.write_text(GOOD.replace("[[0, 1000], [1000, 1000], [1000, 0]]", "[[0, 1000], [1000, 1000]]"))
    assert "uav[0].slots: 2 slots, but the mission has 3 formations" in one_error_line(run("run", str(path)))
    path.write_text(GOOD + 'standby = "time"\n')
    line = one_error_line(run("run", str(path)))
    assert "uav[1].standby: unknown key" in line and "before the first [[uav]] table" in line


def test_output_paths_are_checked_before_the_work(tmp_path):
    for flag in ("--plot", "--json"):
        proc = run("run", "example4", flag, str(tmp_path / "missing" / "out"))
        assert f"{flag}: cannot write" in one_error_line(proc) and proc.stdout == ""
    proc = run("simulate", "example4", "--scenario", "1,2", "--plot", str(tmp_path / "missing" / "p.png"))
    assert "--plot: cannot write" in one_error_line(proc) and proc.stdout == ""
    assert "--scenario: formation 7" in one_error_line(run("simulate", "example4", "--scenario", "1,7"))


def test_simulate_ideal_times_are_the_engines():
    # Any command sequence: each leg's ideal time is the cost model's, acceleration included.
    mission = dataclasses.replace(sdfast.load_mission(sdfast.examples.path("example4")), acceleration=3.0)
    c = sdfast.time_costs(mission)
    for start, sequence in ((1, [1, 3, 2]), (3, [2, 1, 1])):
        legs = sdfast.simulate_scenario(mission, start, sequence, omega_max=1.0, dt=0.05)
        seq = [start, *sequence]
        for u, name in enumerate(mission.names):
            mine = [r for r in legs if r.uav == name and r.counts]
            want_tp = sum(c.transition[u, a - 1, b - 1] for a, b in zip(seq, seq[1:]))
            want_t0 = sum(c.standby[u, b - 1] for b in sequence)
            assert sum(r.ideal for r in mine if r.approach == 1) == pytest.approx(want_tp, rel=1e-12)
            assert sum(r.ideal for r in mine if r.approach == 2) == pytest.approx(want_t0, rel=1e-12)


def test_a_full_scenario_matches_its_row():
    mission = dataclasses.replace(sdfast.load_mission(sdfast.examples.path("example4")), acceleration=3.0)
    rows = sdfast.scenario_rows(mission)
    legs = sdfast.simulate_scenario(mission, 1, [1, 3, 2, 1], omega_max=1.0, dt=0.05)
    i = next(k for k in range(len(rows["start"])) if rows["start"][k] == 1 and rows["sequence"][k].tolist() == [1, 3, 2, 1])
    for u, name in enumerate(mission.names):
        mine = [r for r in legs if r.uav == name and r.counts]
        assert sum(r.ideal for r in mine if r.approach == 1) == pytest.approx(rows["tp"][i, u], rel=1e-12)
        assert sum(r.ideal for r in mine if r.approach == 2) == pytest.approx(rows["t0"][u], rel=1e-12)


def test_json_rows_with_table(tmp_path):
    doc = json.loads(run("run", "example4", "--table", "--json", "-").stdout)
    assert doc["row_columns"] == ["UAV 2", "UAV 3", "formation"] and len(doc["rows"]) == 36
    rows = sdfast.scenario_rows(sdfast.load_mission(sdfast.examples.path("example4")))
    first = doc["rows"][3]
    assert first["start"] == rows["start"][3] and first["sequence"] == rows["sequence"][3].tolist()
    np.testing.assert_allclose(first["tp"], rows["tp"][3])
    np.testing.assert_allclose(first["delta"], rows["delta"][3])
    assert doc["uavs"][0]["bin_edges"][7] == -0.65  # rounded edges
    assert len(doc["uavs"][0]["histogram"]) == len(doc["uavs"][0]["bin_edges"]) + 1  # under- and overflow


def test_human_output_speaks_percent_and_units():
    out = run("run", "example4", "--table").stdout
    assert "mean tp (s)" in out and "Delta_time = (tp - t0) / tp" in out and "20.59 %" in out
    realism = run("run", "realism").stdout
    assert "minimize expected distance" in realism and "idle needed: the longest return flight" in realism
    sampled = run("run", "example4", "--sample", "2000").stdout.splitlines()
    rows = [line for line in sampled if line.startswith("  UAV") or line.startswith("  formation")]
    assert len({line.index("%") for line in rows}) == 1  # the ± column lines up


def test_plots_of_3d_slots_say_they_are_projected(tmp_path):
    slots = np.array([[[0.0, 100.0, 0.0], [100.0, 100.0, 50.0]], [[0.0, -100.0, 0.0], [100.0, -100.0, -50.0]]])
    mission = sdfast.Mission(slots=slots, leader_speed=5.0, max_speed=20.0, commands=(1, 2))
    from sdfast.plot import plot_mission

    plot_mission(mission, sdfast.evaluate(mission), tmp_path / "m.png")
    assert (tmp_path / "m.png").stat().st_size > 10_000
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    from sdfast.plot import _slots

    _slots(ax, mission, sdfast.standby_points(mission))
    assert "3-D slots drawn as x-y" in ax.get_xlabel()
    plt.close(fig)
