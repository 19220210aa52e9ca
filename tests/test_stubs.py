"""The hand-written type stubs of the extension match what it exports."""

import subprocess
import sys

import pytest


@pytest.mark.slow  # processes and a cold start (CI runs it)
def test_core_stub_matches_the_extension():
    proc = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "sdfast._core", "--ignore-missing-stub"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr


@pytest.mark.slow  # processes and a cold start (CI runs it)
def test_package_type_checks():
    proc = subprocess.run(
        [sys.executable, "-m", "mypy", "-p", "sdfast", "--ignore-missing-imports"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
