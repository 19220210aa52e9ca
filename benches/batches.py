"""Standby batches side by side: the distance batch (the geometric median) and the time-optimal
batch, in 2-D and 3-D, four sets in flight per thread and one set at a time, in one run.

    python benches/batches.py [--sets 100000] [--repeat 9] [--json benches/results/batches.json]

Each round times every case once, in turn (forward and backward in alternate rounds), so that
the machine's load (it is shared) and the order fall on all of them alike; the figures are
medians over the rounds; the ratio time / distance is the median over the rounds of the two
cases' ratio in the same round. The target: the time-optimal batch within 1.3x the distance
batch of the same shape.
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
            for k in range(args.repeat):
                # Forward and backward in turn: on this machine a case's time depends on the
                # case run before it, so each case follows each neighbour equally often.
                order = list(work.items())
                for name, f in order if k % 2 == 0 else order[::-1]:
                    start = time.perf_counter()
                    f()
                    times[name].append(time.perf_counter() - start)
        finally:
            os.environ.pop("SDFAST_KERNEL", None)
        for name in work:
            row = {"case": name, "kernel": kernel, "ms": 1e3 * statistics.median(times[name])}
            if name.endswith("time"):
                # Paired within each round (the load of the moment cancels), then the median.
                dist = times[name.replace("time", "distance")]
                row["ratio"] = statistics.median(t / s for t, s in zip(times[name], dist))
            rows.append(row)
    ms = {(r["case"], r["kernel"]): r["ms"] for r in rows}
    ratios = {r["case"]: r["ratio"] for r in rows if r["kernel"] == "lanes" and "ratio" in r}
    print(f"{args.sets} sets of 8 points, {os.cpu_count()} cores; medians of {args.repeat} rounds")
    print(f"{'case':14s} {'four in flight':>15s} {'one at a time':>14s} {'time / distance':>16s}")
    for name in work:
        note = f"{ratios[name]:15.2f}x" if name in ratios else ""
        print(f"{name:14s} {ms[(name, 'lanes')]:12.1f} ms {ms[(name, 'scalar')]:11.1f} ms {note}")
    save({"sets": args.sets, "repeat": args.repeat, "rows": rows}, args.json)


if __name__ == "__main__":
    main()
