"""The ``sdfast`` command line. Bad input exits with code 2 and one line on stderr."""

from __future__ import annotations

import argparse
import sys
import tomllib
from collections.abc import Sequence
from importlib import resources
from typing import Any, NoReturn

import numpy as np

from . import __version__
from .median import geometric_median

EXAMPLES = (
    ("example4.toml", "Thesis example 4 (section 3.2.3)"),
    ("example3.toml", "Thesis example 3"),
)


class UsageError(Exception):
    """Bad command-line input: reported in one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise UsageError(message)


def _example(name: str) -> dict[str, Any]:
    text = resources.files("sdfast").joinpath("data", name).read_text(encoding="utf-8")
    return tomllib.loads(text)


def _format_point(x: np.ndarray) -> str:
    return "(" + ", ".join(f"{v:.3f}" for v in x) + ")"


def demo() -> None:
    """Print the standby (SD) positions of the thesis' example UAVs."""
    for name, title in EXAMPLES:
        mission = _example(name)
        slots = np.array([uav["slots"] for uav in mission["uav"]], dtype=float)  # (N, M, D)
        m = slots.shape[1]
        commands = np.asarray(mission["commands"]) - 1
        q = np.bincount(commands, minlength=m) / len(commands)
        res = geometric_median(slots, q)
        print(f"{title}: commands H = {tuple(mission['commands'])}, weights q = {tuple(q.tolist())}")
        print(f"  {'UAV':<8}{'SD position (m)':<26}{'at slot':<10}{'sum q|P - SD| (m)':>18}")
        for uav, x, vertex, fun in zip(mission["uav"], res.x, res.vertex, res.fun):
            at = str(vertex + 1) if vertex >= 0 else "-"
            print(f"  {uav['name']:<8}{_format_point(x):<26}{at:<10}{fun:>18.3f}")
        print()


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="sdfast", description="Standby positions for two-stage UAV formation reconfiguration.")
    parser.add_argument("--version", action="version", version=f"sdfast {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.add_parser("demo", help="SD positions of the thesis' example UAVs")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            raise UsageError("a command is required (try: sdfast demo, or sdfast --help)")
        if args.command == "demo":
            demo()
    except (UsageError, ValueError, TypeError, OSError) as exc:
        print(f"sdfast: error: {exc}", file=sys.stderr)
        return 2
    return 0
