"""What a user meets past the first hour: documented commands that run, listings and tables
that read as the docs say, progress on long runs (labelled, and alive when piped), and
optional packages checked before the work."""

import importlib.util
import io
import re
import time

import numpy as np
import pytest

import sdfast
from sdfast import cli
from sdfast._progress import Progress


def test_model_thesis_overrides_an_aircraft_mission(capsys):
    # The aircraft guide: `--model thesis|aircraft` overrides the file.
    assert cli.main(["run", "fixed_wing", "--model", "thesis"]) == 0
    out = capsys.readouterr().out
    assert "priced by the thesis' model" in out
    mission = sdfast.load_mission(sdfast.examples.path("fixed_wing"))
    assert mission.model == "aircraft" and mission.min_speed is not None
    # The same numbers as the file priced without its aircraft fields.
    plain = sdfast.evaluate(cli.straight_line(mission))
    assert f"{plain.formation.t0:.2f}" in out


def test_examples_listing_separates_names_from_descriptions(capsys):
    assert cli.main(["examples"]) == 0
    lines = capsys.readouterr().out.splitlines()[1:]
    names = sdfast.examples.names()
    assert len(lines) == len(names)
    for name, line in zip(names, lines):
        m = re.match(r"^  (\S+) {2,}(\S.*)$", line)
        assert m is not None and m.group(1) == name, line
        assert m.group(2) == sdfast.examples.describe(name)


def test_simulate_says_why_pursuit_can_beat_the_least_time(capsys):
    assert cli.main(["simulate", "example4", "--scenario", "1,2,3", "--delay", "0.2", "--arrival-radius", "7"]) == 0
    out = capsys.readouterr().out
    assert "Pursuit arrives within 7 m of the slot, at any heading" in out
    assert "ends on the slot with the leader's heading" in out


def test_a_plan_without_climb_rate_climbs_evenly_as_documented():
    p = sdfast.plan_switch([0.0, 0.0, 0.0], [-40.0, 30.0, 10.0], leader_speed=15.0, max_speed=25.0, min_speed=12.0,
                           acceleration=2.0, omega_max=0.5, delay=0.2)  # fmt: skip
    used = p.segments[:, 3] > 0
    np.testing.assert_allclose(p.segments[used, 2], 10.0 / p.time, rtol=1e-12)
    assert float(np.sum(p.segments[:, 2] * p.segments[:, 3])) == pytest.approx(10.0, rel=1e-12)


class Piped(io.StringIO):
    def isatty(self):
        return False


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_piped_progress_prints_a_labelled_line_now_and_then():
    stream = Piped()
    progress = Progress(stream, every=0.05)
    with progress.running():
        progress.stage("pricing the scenarios")
        progress.engine("scenarios")(25, 100)
        time.sleep(0.3)
    lines = stream.getvalue().splitlines()
    assert len(lines) >= 2
    assert all(re.fullmatch(r"sdfast: pricing the scenarios: 25 % \(25/100 scenarios\), \d+ s", ln) for ln in lines), lines


def test_terminal_progress_is_one_line_cleared_at_the_end(monkeypatch):
    monkeypatch.setattr("sdfast._progress.QUIET_FOR", 0.0)
    stream = Terminal()
    progress = Progress(stream, every=0.02)
    with progress.running():
        progress.stage("flying scenario 1 | 2")
        time.sleep(0.15)
    text = stream.getvalue()
    assert "\n" not in text and "flying scenario 1 | 2, 0 s" in text
    assert text.endswith("\r\x1b[K")


def test_a_piped_cli_run_reports_what_it_runs(monkeypatch, capsys):
    monkeypatch.setenv("SDFAST_PROGRESS_EVERY", "0.01")
    assert cli.main(["run", "fixed_wing", "--json", "-"]) == 0
    err = capsys.readouterr().err.splitlines()
    # A line now and then, each naming the stage it is in (a slow machine reaches the later
    # stages between two lines as well).
    assert err and all(ln.startswith("sdfast: ") for ln in err), err
    assert any(ln.startswith("sdfast: pricing the scenarios") for ln in err), err


def test_missing_matplotlib_is_reported_before_the_run(monkeypatch, capsys, tmp_path):
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "matplotlib" else real(name, *a))
    calls = []
    monkeypatch.setattr(cli, "evaluate", lambda *a, **k: calls.append(a))
    assert cli.main(["run", "example4", "--plot", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ['sdfast: error: --plot: needs matplotlib, which is not installed (pip install "sdfast[plot]")']
    assert calls == []
