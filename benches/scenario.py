"""Scenario-engine timings: sdfast's exhaustive engine against the NumPy brute force in
`sdfast.reference` and a `more_itertools.distinct_permutations` loop, in one process.

    python benches/scenario.py [--repeat 3] [--kernels] [--json benches/results/scenario.json]

The full target case (H = (1,1,2,2,3,3,4,4,5,5,6,6,7), 7 starts, 681,080,400 scenarios) runs
with sdfast only; the alternatives run on a smaller H and are reported per scenario. With
``--kernels``, K = 1, 2, 4 and 11 cost sets on the full case with the scalar kernel
(``SDFAST_KERNEL=scalar``) and the default one, side by side (several minutes).
"""

from __future__ import annotations

import os

import numpy as np
import sdfast
from sdfast import reference
from timing import bench_parser, median_time, save


def more_itertools_total(c: np.ndarray, commands: list[int]) -> float:
    """The alternative a user would write: a Python loop over distinct permutations, every
    start, summing Approach 1's times (formations numbered from 1)."""
    from more_itertools import distinct_permutations

    total = 0.0
    for s in range(len(c)):
        for perm in distinct_permutations(x - 1 for x in commands):
            prev, tp = s, 0.0
            for x in perm:
                tp += c[prev, x]
                prev = x
            total += tp
    return total


def kernel_rows(repeat: int) -> list[dict]:
    """K random cost sets (10 UAVs and the formation at K = 11) on the full case, each kernel."""
    rng = np.random.default_rng(0)
    big = [1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7]
    n = sdfast.count_scenarios(big)
    rows = []
    for k in (1, 2, 4, 11):
        c = rng.uniform(10, 100, size=(k, 7, 7))
        for x in c:
            np.fill_diagonal(x, 0)
        c0 = rng.uniform(10, 60, size=(k, 7))
        for kernel in ("scalar", "columns"):
            if kernel == "scalar":
                os.environ["SDFAST_KERNEL"] = "scalar"
            try:
                t = median_time(lambda: sdfast.evaluate_scenarios(c, c0, big), repeat)
            finally:
                os.environ.pop("SDFAST_KERNEL", None)
            rows.append({"k": k, "kernel": kernel, "seconds": t, "scenarios_per_second": n / t,
                         "cost_set_scenarios_per_second": k * n / t})
            print(f"  K = {k:2d} {kernel:8s} {t:8.2f} s  {n / t:10.3g} scenarios/s  {k * n / t:10.3g} cost-set scenarios/s")
    return rows


def main() -> None:
    parser = bench_parser(__doc__, "scenario", repeat=3)
    parser.add_argument("--kernels", action="store_true", help="the K table, scalar and columns kernels")
    args = parser.parse_args()
    if args.kernels:
        print(f"H13, 7 starts, medians of {args.repeat}")
        save({"kernels": kernel_rows(args.repeat)}, args.json.with_name("scenario_kernels.json"))
        return
    rng = np.random.default_rng(0)
    rows = []

    def row(case: str, tool: str, scenarios: int, seconds: float) -> None:
        rows.append({"case": case, "tool": tool, "scenarios": scenarios, "seconds": seconds, "per_second": scenarios / seconds})

    big = [1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7]
    c = rng.uniform(10, 100, size=(7, 7))
    np.fill_diagonal(c, 0)
    c0 = rng.uniform(10, 60, size=7)
    n = sdfast.count_scenarios(big)
    sdfast.evaluate_scenarios(c, c0, [1, 2, 3])  # warm up the thread pool
    row("H13, 7 starts", "sdfast", n, median_time(lambda: sdfast.evaluate_scenarios(c, c0, big), args.repeat))
    # A one-UAV mission on the same H: one engine pass (K = 1) through the cost model.
    slots = rng.uniform(-1000, 1000, size=(1, 7, 2))
    mission = sdfast.Mission(slots=slots, leader_speed=5.0, max_speed=20.0, commands=big)
    row("H13 mission, 1 UAV", "sdfast", n, median_time(lambda: sdfast.evaluate(mission), args.repeat))
    small = [1, 1, 2, 2, 3, 3, 4, 5, 6]
    n = sdfast.count_scenarios(small, n_formations=7)
    row("H9, 7 starts", "sdfast", n, median_time(lambda: sdfast.evaluate_scenarios(c, c0, small), args.repeat))
    row(
        "H9, 7 starts",
        "sdfast.reference (NumPy brute force)",
        n,
        median_time(lambda: reference.scenario_times(c, c0, small, list(range(1, 8))), 1),
    )
    try:
        row("H9, 7 starts", "more_itertools loop", n, median_time(lambda: more_itertools_total(c, small), 1))
    except ImportError:
        pass
    base = {r["case"]: r["per_second"] for r in rows if r["tool"] == "sdfast"}
    print(f"machine: {os.cpu_count()} cores; sdfast {sdfast.__version__}")
    print(f"{'case':<20}{'tool':<38}{'scenarios':>12}{'seconds':>10}{'scenarios/s':>14}{'sdfast is':>11}")
    for r in rows:
        r["sdfast_speedup"] = base[r["case"]] / r["per_second"]
        print(
            f"{r['case']:<20}{r['tool']:<38}{r['scenarios']:>12}{r['seconds']:>10.3f}"
            f"{r['per_second']:>14.3g}{r['sdfast_speedup']:>10.0f}x"
        )
    save(rows, args.json)


if __name__ == "__main__":
    main()
