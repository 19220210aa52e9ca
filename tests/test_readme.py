"""The README runs as written: every ```python block, on its own in a fresh interpreter in an
empty directory, with the values its ``# -> `` comments show; every ``sdfast ...`` command of
its ```sh blocks and inline code, from a fresh directory; its CI command and its realism
mission are the project's own."""

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()

# Each python block is run with a checker in front: a line `EXPR  # -> EXPECTED` (and an
# optional `  # remark` after it) becomes a check that EXPR equals EXPECTED to the decimals
# EXPECTED is written with.
CHECKER = r'''
import math
import numpy as np

def _close(got, want):
    """Equal to the decimals each number of the README is written with (a float's shortest
    repr is how it was written: 828.9 to 0.05, 32.26 to 0.005; integers exactly)."""
    if isinstance(want, (tuple, list)):
        got = list(got) if isinstance(got, (tuple, list, np.ndarray)) else got
        return isinstance(got, list) and len(got) == len(want) and all(_close(g, w) for g, w in zip(got, want))
    if isinstance(want, (bool, str, type(None))):
        return got == want
    if isinstance(want, int):
        return not isinstance(got, float) and got == want
    text = repr(want)
    decimals = len(text.split(".")[1]) if "." in text and "e" not in text else 0
    return abs(float(got) - want) <= 0.5 * 10.0 ** -decimals * (1 + 1e-9)

def _check(line, got, text):
    want = eval(text, {"inf": math.inf, "nan": math.nan})
    if not _close(got, want):
        raise AssertionError(f"README line {line}: got {got!r}, the README says {text}")
'''


def python_blocks() -> list[tuple[int, str]]:
    out = []
    for m in re.finditer(r"```python\n(.*?)```", README, re.DOTALL):
        out.append((README[: m.start()].count("\n") + 2, m.group(1)))
    return out


def with_checks(first_line: int, code: str) -> str:
    lines = []
    for k, line in enumerate(code.splitlines()):
        if "  # -> " in line:
            expr, _, rest = line.partition("  # -> ")
            expected = rest.split("  #")[0].strip()
            lines.append(f"_check({first_line + k}, ({expr.strip()}), {expected!r})")
        else:
            lines.append(line)
    return CHECKER + "\n".join(lines) + "\n"


@pytest.mark.parametrize(("line", "code"), python_blocks(), ids=lambda v: str(v) if isinstance(v, int) else "")
def test_python_block_runs_as_written(tmp_path, line, code):
    assert "  # -> " in code, f"README line {line}: a python block shows no output to check"
    proc = subprocess.run(
        [sys.executable, "-c", with_checks(line, code)], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, proc.stderr[-3000:]


def sdfast_commands() -> list[str]:
    """Every `sdfast ...` command line of the ```sh blocks, and every inline one with arguments."""
    out = []
    for block in re.findall(r"```sh\n(.*?)```", README, re.DOTALL):
        for line in block.splitlines():
            command = line.split("#")[0].strip()
            for part in command.split("&&"):
                if part.strip().startswith("sdfast"):
                    out.append(part.strip())
    for span in re.findall(r"`(sdfast [^`]+)`", README):
        if re.match(r"sdfast (demo|examples|run \S+|simulate \S+)", span):
            out.append(span)
    return list(dict.fromkeys(out))


@pytest.mark.parametrize("command", sdfast_commands())
def test_sdfast_command_runs_as_written(tmp_path, command):
    args = command.split()[1:]
    proc = subprocess.run(
        [sys.executable, "-m", "sdfast", *args], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, f"{command}: {proc.stderr[-2000:]}"


def test_the_readme_shows_commands_and_blocks():
    assert len(python_blocks()) >= 4 and len(sdfast_commands()) >= 8


def test_ci_runs_the_readme_test_command():
    command = 'pip install ".[test]" && python -m pytest && cargo test'
    assert command in README and command in (ROOT / ".ci" / "run").read_text()


def test_realism_example_is_the_shipped_mission():
    section = README.split("## Mission realism", 1)[1]
    block = re.findall(r"```toml\n(.*?)```", section, re.DOTALL)[0]
    shipped = (ROOT / "python" / "sdfast" / "data" / "realism.toml").read_text()
    assert tomllib.loads(block) == tomllib.loads(shipped)
