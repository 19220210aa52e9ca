"""Standby batches side by side: the distance batch (the geometric median) and the time-optimal
batch, in 2-D and 3-D, four sets in flight per thread and one set at a time, in one run.

    python benches/batches.py [--sets 100000] [--repeat 9] [--json benches/results/batches.json]

Each round times every case once, in turn, so that the machine's load (it is shared) falls on
all of them alike; the figures are medians over the rounds. The target: the time-optimal batch
within 1.3x the distance batch of the same shape.
"""

from __future__ import annotations

import os
import statistics
import time
from collections.abc import Callable

import numpy as np
import sdfast
from timing import bench_parser, save

LEADER, TOP = 5.0, 20.0


def cases(sets: int) -> dict[str, Callable[[], object]]:
    rng = np.random.default_rng(0)
    out: dict[str, Callable[[], object]] = {}
    for d in (3, 2):
        pts = rng.normal(size=(sets, 8, d))
        w = rng.uniform(0.0, 1.0, size=(sets, 8))
        out[f"{d}-D distance"] = lambda p=pts, q=w: sdfast.geometric_median(p, q)
        out[f"{d}-D time"] = lambda p=pts, q=w: sdfast.standby_point(
            p, q, objective="time", leader_speed=LEADER, max_speed=TOP
        )
    return out


def main() -> None:
    parser = bench_parser(__doc__, "batches", repeat=9)
    parser.add_argument("--sets", type=int, default=100_000)
    args = parser.parse_args()
    work = cases(args.sets)
    for f in work.values():  # warm up the thread pool
        f()
    rows = []
    for kernel in ("lanes", "scalar"):
        if kernel == "scalar":
            os.environ["SDFAST_KERNEL"] = "scalar"
        times: dict[str, list[float]] = {name: [] for name in work}
        try:
            for _ in range(args.repeat):
                for name, f in work.items():
                    start = time.perf_counter()
                    f()
                    times[name].append(time.perf_counter() - start)
        finally:
            os.environ.pop("SDFAST_KERNEL", None)
        for name in work:
            rows.append({"case": name, "kernel": kernel, "ms": 1e3 * statistics.median(times[name])})
    ms = {(r["case"], r["kernel"]): r["ms"] for r in rows}
    print(f"{args.sets} sets of 8 points, {os.cpu_count()} cores; medians of {args.repeat} rounds")
    print(f"{'case':14s} {'four in flight':>15s} {'one at a time':>14s} {'time / distance':>16s}")
    for name in work:
        d = name.split()[0]
        ratio = ms[(name, "lanes")] / ms[(f"{d} distance", "lanes")]
        note = f"{ratio:15.2f}x" if name.endswith("time") else ""
        print(f"{name:14s} {ms[(name, 'lanes')]:12.1f} ms {ms[(name, 'scalar')]:11.1f} ms {note}")
    save({"sets": args.sets, "repeat": args.repeat, "rows": rows}, args.json)


if __name__ == "__main__":
    main()
