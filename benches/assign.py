"""Slot-assignment timings: sdfast.assign against scipy's linear_sum_assignment (looped; sum
objective only, no bottleneck) and lap's lapjv, in one process.

    python benches/assign.py [--repeat 5] [--json benches/results/assign.json]

Workloads (with their targets): one 8 x 8 bottleneck assignment per call (<= 3 µs); a batch
of 10^5 8 x 8 bottleneck problems (<= 0.1 s on 2 cores); one 64 x 64 (<= 100 µs). The
alternatives get the same time matrices (sdfast.move_time), computed outside their timing.
"""

from __future__ import annotations

import os
import timeit

import numpy as np
from timing import bench_parser, median_time, save

import sdfast

SPEEDS = {"leader_speed": 5.0, "max_speed": 20.0}


def per_call(fn, number: int, repeat: int) -> float:
    return float(np.median(timeit.repeat(fn, number=number, repeat=repeat))) / number


def main() -> None:
    args = bench_parser(__doc__, "assign", repeat=5).parse_args()
    rng = np.random.default_rng(0)
    rows = []

    def row(case: str, tool: str, seconds: float, unit: str) -> None:
        rows.append({"case": case, "tool": tool, "seconds": seconds, "unit": unit})

    try:
        from scipy.optimize import linear_sum_assignment
    except ImportError:
        linear_sum_assignment = None
    try:
        import lap
    except ImportError:
        lap = None

    for n, number in ((8, 20_000), (64, 500)):
        a, b = rng.uniform(-500, 500, (n, 2)), rng.uniform(-500, 500, (n, 2))
        c = sdfast.move_time(b[None] - a[:, None], **SPEEDS)
        case = f"one {n} x {n} per call"
        for objective in ("bottleneck", "sum"):
            fn = lambda o=objective: sdfast.assign(a, b, objective=o, **SPEEDS)  # noqa: E731
            row(case, f"sdfast ({objective})", per_call(fn, number, args.repeat), "s/call")
        if linear_sum_assignment is not None:
            row(case, "scipy linear_sum_assignment (sum)", per_call(lambda: linear_sum_assignment(c), number, args.repeat), "s/call")
        if lap is not None:
            row(case, "lap.lapjv (sum)", per_call(lambda: lap.lapjv(c), number, args.repeat), "s/call")

    sets = 100_000
    a, b = rng.uniform(-500, 500, (sets, 8, 2)), rng.uniform(-500, 500, (sets, 8, 2))
    sdfast.assign(a[:10], b[:10], **SPEEDS)  # warm up the thread pool
    case = "10^5 8 x 8 problems"
    row(case, f"sdfast (bottleneck), {os.cpu_count()} threads", median_time(lambda: sdfast.assign(a, b, **SPEEDS), args.repeat), "s")
    row(case, "sdfast (bottleneck), 1 thread", median_time(lambda: sdfast.assign(a, b, workers=1, **SPEEDS), args.repeat), "s")
    c = sdfast.move_time(b[:, None, :, :] - a[:, :, None, :], **SPEEDS)
    if linear_sum_assignment is not None:
        row(case, "scipy linear_sum_assignment looped (sum)", median_time(lambda: [linear_sum_assignment(m) for m in c], 1), "s")
    if lap is not None:
        row(case, "lap.lapjv looped (sum)", median_time(lambda: [lap.lapjv(m) for m in c], 1), "s")

    print(f"machine: {os.cpu_count()} cores; sdfast {sdfast.__version__}")
    print(f"{'case':<24}{'tool':<46}{'time':>14}")
    for r in rows:
        t = r["seconds"]
        shown = f"{t * 1e6:.2f} µs/call" if r["unit"] == "s/call" else f"{t * 1e3:.1f} ms"
        print(f"{r['case']:<24}{r['tool']:<46}{shown:>14}")
    save(rows, args.json)


if __name__ == "__main__":
    main()
