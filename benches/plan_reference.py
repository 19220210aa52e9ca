"""The aircraft planner against the committed reference optimum (tests/data/reference_switches.json,
made by tests/make_reference.py with a multi-start optimal-control solver).

For every committed switch: the plan's time over the reference time, and the gaps
(reference - bound) / reference of the default and of the tight bound, as distributions by
distance band and by slot ahead or behind, for slot-to-slot switches and for switches from
random states. Then plans/s for both kinds.

    python benches/plan_reference.py [--json PATH]
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
import time

import numpy as np

import sdfast

DATA = pathlib.Path(__file__).resolve().parents[1] / "tests" / "data" / "reference_switches.json"


def plan_case(case: dict, bound: str = "fast") -> sdfast.PlanResult:
    env = dict(case["envelope"])
    start = case["start"]
    return sdfast.plan_switch(start["position"], case["target"], start_heading=start["heading"],
                              start_speed=start["speed"], bound=bound, **env)


def quantiles(x: np.ndarray) -> str:
    if len(x) == 0:
        return "-"
    q = np.quantile(x, [0.5, 0.9, 0.95, 1.0])
    return f"n {len(x):4d}  median {q[0]:.4f}  p90 {q[1]:.4f}  p95 {q[2]:.4f}  max {q[3]:.4f}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", help="write the figures here")
    args = ap.parse_args()
    cases = json.loads(DATA.read_text())["cases"]
    rows = []
    tight_seconds = 0.0
    for c in cases:
        p = plan_case(c)
        t0 = time.process_time()
        tight = plan_case(c, "tight").bound
        tight_seconds += time.process_time() - t0
        d = np.subtract(c["target"], c["start"]["position"])
        rows.append((c["kind"], float(np.hypot(*d)), d[0] >= 0, p.time / c["time"], (c["time"] - p.bound) / c["time"],
                     (c["time"] - tight) / c["time"]))  # fmt: skip
    kind = np.array([r[0] for r in rows])
    dist = np.array([r[1] for r in rows])
    ahead = np.array([r[2] for r in rows])
    ratio = np.array([r[3] for r in rows])
    gap = np.array([r[4] for r in rows])
    tight = np.array([r[5] for r in rows])
    out: dict = {}
    def table(title: str, x: np.ndarray, m: np.ndarray, bands: bool) -> None:
        print(f"== {title}")
        print(f"  all          {quantiles(x[m])}")
        for lo, hi in ((0, 10), (10, 40), (40, 100), (100, 250)) if bands else ():
            b = m & (dist >= lo) & (dist < hi)
            print(f"  |d| {lo:3d}-{hi:3d}  {quantiles(x[b])}")
        print(f"  ahead        {quantiles(x[m & ahead])}")
        print(f"  behind       {quantiles(x[m & ~ahead])}")

    for k in ("slot", "state"):
        m = kind == k
        print()
        table(f"{k}: plan time / reference time", ratio, m, True)
        table(f"{k}: bound gap (reference - bound) / reference", gap, m, False)
        table(f"{k}: tight bound's gap (bound=\"tight\")", tight, m, True)
        out[k] = {"ratio": quantiles(ratio[m]), "gap": quantiles(gap[m]), "tight gap": quantiles(tight[m])}
    print(f"\nplans better than the reference by > 0.1 %: {int(np.sum(ratio < 0.999))}; "
          f"worse by > 5 %: {int(np.sum(ratio > 1.05))}; bound above the reference: {int(np.sum(gap < -1e-9))}, "
          f"tight bound above it: {int(np.sum(tight < -1e-9))}")
    print(f"tight bound: {tight_seconds / len(cases):.3f} CPU s a plan (plan and tight bound, one core)")
    # Speed: the fixed-wing envelope, slot-to-slot and from random states, one batch each.
    rng = np.random.default_rng(1)
    n = 4000
    r = 200.0 ** rng.uniform(0, 1, n)
    a = rng.uniform(-np.pi, np.pi, n)
    d = np.stack([r * np.cos(a), r * np.sin(a)], axis=1)
    env = dict(leader_speed=15.0, max_speed=25.0, min_speed=12.0, acceleration=2.0, omega_max=0.5, delay=0.2)
    for label, extra in (("slot-to-slot", {}),
                         ("random states", {"start_heading": rng.uniform(-np.pi, np.pi, n),
                                            "start_speed": rng.uniform(12.0, 25.0, n)})):
        for heading in ("matched", "free"):
            times, cpu = [], []
            for _ in range(3):
                t0, c0 = time.perf_counter(), time.process_time()
                sdfast.plan_switch(np.zeros(2), d, heading=heading, **env, **extra)
                times.append(time.perf_counter() - t0)
                cpu.append(time.process_time() - c0)
            rate = n / float(np.median(times))
            # Per second of processor time (all threads): steadier than the wall clock on a
            # shared machine.
            per_cpu = n / float(np.median(cpu))
            print(f"{label:14s} {heading:8s} {rate:10.0f} plans/s  {per_cpu:8.0f} per CPU-second")
            out[f"{label} {heading} plans/s"] = rate
            out[f"{label} {heading} plans per CPU-second"] = per_cpu
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
