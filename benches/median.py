"""Geometric-median timings, sdfast side by side with the alternatives, in one process.

    python benches/median.py [--sets 100000] [--repeat 7] [--json benches/results/median.json]

Workloads (with their targets): 10^5 weighted sets of 8 points in 3-D to the default
tolerance (four sets in flight per thread, and one at a time with ``SDFAST_KERNEL=scalar``),
and one 4-point set per call from Python. Alternatives: the NumPy reference
(always) and, when installed, hdmedians (unweighted, looped) and scipy's Nelder-Mead (the
thesis' fminsearch). Slow alternatives run on a subset and are reported per set. Medians
over repeated runs; the machine is shared, so ratios matter more than absolute figures.
"""

from __future__ import annotations

import os
import platform
from collections.abc import Callable
from pathlib import Path

import numpy as np
import sdfast
from sdfast import reference
from timing import bench_parser, median_time, save


def per_call(fn: Callable[[], object], calls: int, repeat: int) -> float:
    def loop() -> None:
        for _ in range(calls):
            fn()

    return median_time(loop, repeat) / calls


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def main() -> None:
    parser = bench_parser(__doc__, "median", repeat=7)
    parser.add_argument("--sets", type=int, default=100_000)
    args = parser.parse_args()

    rng = np.random.default_rng(0)
    pts = rng.normal(size=(args.sets, 8, 3))
    w = rng.uniform(0.0, 1.0, size=(args.sets, 8))
    subset = 200
    rows: list[dict[str, object]] = []

    def row(workload: str, tool: str, seconds_per_set: float, note: str = "") -> None:
        rows.append({"workload": workload, "tool": tool, "seconds_per_set": seconds_per_set, "note": note})

    # Batch workload.
    sdfast.geometric_median(pts[:1000], w[:1000])  # warm up the thread pool
    t = median_time(lambda: sdfast.geometric_median(pts, w), args.repeat)
    row("batch 8x3 weighted", "sdfast", t / args.sets, f"{args.sets} sets in {t * 1e3:.1f} ms")
    t1 = median_time(lambda: sdfast.geometric_median(pts, w, workers=1), args.repeat)
    row("batch 8x3 weighted", "sdfast workers=1", t1 / args.sets, f"{args.sets} sets in {t1 * 1e3:.1f} ms")
    # The same batch one set at a time (the reference path; by default four sets in flight per
    # thread where the processor has AVX2).
    os.environ["SDFAST_KERNEL"] = "scalar"
    try:
        t = median_time(lambda: sdfast.geometric_median(pts, w), args.repeat)
        t1 = median_time(lambda: sdfast.geometric_median(pts, w, workers=1), args.repeat)
    finally:
        os.environ.pop("SDFAST_KERNEL", None)
    row("batch 8x3 weighted", "sdfast, one set at a time", t / args.sets, f"SDFAST_KERNEL=scalar: {t * 1e3:.1f} ms")
    row("batch 8x3 weighted", "sdfast, one set at a time, workers=1", t1 / args.sets,
        f"SDFAST_KERNEL=scalar: {t1 * 1e3:.1f} ms")
    t = median_time(lambda: [reference.geometric_median(pts[i], w[i]) for i in range(subset)], 3)
    row("batch 8x3 weighted", "sdfast.reference (NumPy)", t / subset, f"looped over {subset} sets")
    try:
        import hdmedians  # type: ignore[import-not-found]

        t = median_time(lambda: [hdmedians.geomedian(pts[i], axis=0) for i in range(20 * subset)], 3)
        row("batch 8x3 weighted", "hdmedians (unweighted)", t / (20 * subset), "looped; no weights")
    except ImportError:
        pass
    try:
        from scipy.optimize import minimize

        def nelder_mead(i: int) -> object:
            fun = lambda x: reference.objective(pts[i], w[i], x)
            return minimize(fun, pts[i].mean(axis=0), method="Nelder-Mead", options={"xatol": 1e-9, "fatol": 1e-12})

        t = median_time(lambda: [nelder_mead(i) for i in range(subset // 4)], 3)
        row("batch 8x3 weighted", "scipy Nelder-Mead", t / (subset // 4), "looped; the thesis' fminsearch")
    except ImportError:
        pass

    # Single-call workload.
    four = rng.normal(size=(4, 3))
    four_w = rng.uniform(0.1, 1.0, size=4)
    row("one 4x3 set per call", "sdfast", per_call(lambda: sdfast.geometric_median(four, four_w), 20_000, args.repeat))
    row(
        "one 4x3 set per call",
        "sdfast.reference (NumPy)",
        per_call(lambda: reference.geometric_median(four, four_w), 200, args.repeat),
    )

    base = {r["workload"]: r["seconds_per_set"] for r in rows if r["tool"] == "sdfast"}
    print(f"machine: {os.cpu_count()} cores, {cpu_model()}; numpy {np.__version__}; sdfast {sdfast.__version__}")
    print(f"{'workload':<24}{'tool':<28}{'per set':>12}{'vs sdfast':>12}  note")
    for r in rows:
        ratio = r["seconds_per_set"] / base[r["workload"]]  # type: ignore[operator]
        r["ratio_to_sdfast"] = ratio
        print(f"{r['workload']:<24}{r['tool']:<28}{r['seconds_per_set'] * 1e6:>9.3f} us{ratio:>11.1f}x  {r['note']}")
    save({"machine": cpu_model(), "cores": os.cpu_count(), "rows": rows}, args.json)


if __name__ == "__main__":
    main()
