"""What several test files share: a small mission file and the command-line runners."""

import subprocess
import sys

# Example 4's two UAVs as a mission file (the second one unnamed).
GOOD = """
leader_speed = 5.0
max_speed = 20.0
commands = [1, 1, 2, 3]
[[uav]]
name = "UAV 2"
slots = [[0, 1000], [1000, 1000], [1000, 0]]
[[uav]]
slots = [[0, -1000], [1000, -1000], [-1000, 0]]
"""


def run(*args, cwd=None):
    """``python -m sdfast ARGS`` in ``cwd``."""
    return subprocess.run([sys.executable, "-m", "sdfast", *args], capture_output=True, text=True, timeout=120, cwd=cwd)


def one_error_line(proc):
    """The one stderr line of a run refused with exit code 2 (and no traceback)."""
    assert proc.returncode == 2, proc.stdout + proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sdfast: error:"), proc.stderr
    assert "Traceback" not in proc.stderr
    return lines[0]
