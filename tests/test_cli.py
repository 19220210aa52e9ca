"""The sdfast command line: the demo, python -m, and bad input (exit 2, one line on stderr)."""

import subprocess
import sys

import numpy as np
import pytest

import sdfast
from sdfast.cli import main


def run(*args):
    return subprocess.run([sys.executable, "-m", "sdfast", *args], capture_output=True, text=True, timeout=60)


def test_demo_prints_the_thesis_standby_points(capsys):
    assert main(["demo"]) == 0
    out = capsys.readouterr().out
    # Example 4: q = (0.5, 0.25, 0.25): both SD points are slot 1 (computed, then compared).
    slots = np.array([[[0, 1000], [1000, 1000], [1000, 0]], [[0, -1000], [1000, -1000], [-1000, 0]]], dtype=float)
    sd = sdfast.geometric_median(slots, [0.5, 0.25, 0.25]).x
    assert f"UAV 2   ({sd[0][0]:.3f}, {sd[0][1]:.3f})" in out
    assert f"UAV 3   ({sd[1][0]:.3f}, {sd[1][1]:.3f})" in out
    assert "Thesis example 4" in out and "Thesis example 3" in out
    assert out.count("(0.000, 1000.000)") == 2 and out.count("(0.000, -1000.000)") == 2


def test_python_dash_m_is_the_same_command():
    proc = run("demo")
    assert proc.returncode == 0 and "Thesis example 3" in proc.stdout and proc.stderr == ""
    assert run("--version").stdout.strip() == f"sdfast {sdfast.__version__}"


@pytest.mark.parametrize("args", [[], ["nonsense"], ["demo", "--bogus"]])
def test_bad_command_lines_exit_2_with_one_line(args):
    proc = run(*args)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sdfast: error:")
    assert "Traceback" not in proc.stderr
