"""Timing helpers shared by the side-by-side bench scripts."""

from __future__ import annotations

import argparse
import json

import statistics
import time
from collections.abc import Callable
from pathlib import Path


def median_time(fn: Callable[[], object], repeat: int) -> float:
    """Median wall time of ``repeat`` calls (the machine is shared: medians, not means)."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def bench_parser(doc: str, name: str, repeat: int | None = None) -> argparse.ArgumentParser:
    """The bench scripts' command line: the docstring's first line as description,
    ``--json`` (default ``benches/results/<name>.json``) and, with a default, ``--repeat``;
    scripts add their own options."""
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument("--json", type=Path, default=Path(__file__).parent / "results" / f"{name}.json")
    if repeat is not None:
        parser.add_argument("--repeat", type=int, default=repeat, help=f"timed runs per case (default {repeat})")
    return parser


def save(doc: object, path: Path) -> None:
    """Write a bench script's results as JSON and say where."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=2) + "\n")
    print(f"saved {path}")
