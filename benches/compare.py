"""sdfast side by side with the alternatives a user would pick, in one process, with growth.

    pip install ".[bench]"      # scipy, more-itertools, geomad, geom-median (+ hdmedians: README)
    python benches/compare.py [--quick] [--json benches/results/compare.json]

Each workload runs with sdfast and each available alternative on the same inputs; the table
gives medians over repeated runs, the ratio to sdfast and, for medians, the accuracy reached
(mean relative excess of the objective over sdfast's certified optimum). Slow alternatives run
on a subset and are reported per unit of work. Missing optional packages are skipped and named.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

import numpy as np
import sdfast
from integrator import DT, V, numpy_arcs, solve_ivp_flight
from median import cpu_model
from scenario import more_itertools_total
from sdfast import reference
from timing import bench_parser, median_time, save

Row = dict[str, Any]


def excess(points: np.ndarray, weights: np.ndarray, xs: np.ndarray, best: np.ndarray) -> float:
    """Mean relative excess of f(xs) over the certified optimum values `best`."""
    f = np.sum(weights * np.linalg.norm(points - xs[:, None, :], axis=-1), axis=-1)
    return float(np.mean((f - best) / best))


def median_rows(sets: int, repeat: int, skipped: list[str]) -> list[Row]:
    rng = np.random.default_rng(0)
    pts = rng.normal(size=(sets, 8, 3))
    w = rng.uniform(0.0, 1.0, size=(sets, 8))
    ones = np.ones_like(w)
    rows: list[Row] = []
    res = sdfast.geometric_median(pts, w)
    best_w = res.fun
    best_1 = sdfast.geometric_median(pts).fun
    sub = 400

    def add(tool: str, seconds: float, per: int, xs: np.ndarray | None, weighted: bool, note: str = "") -> None:
        acc = None
        if xs is not None:
            n = len(xs)
            acc = excess(pts[:n], (w if weighted else ones)[:n], xs, (best_w if weighted else best_1)[:n])
        rows.append({"workload": "median: 1e5 sets of 8 points in 3-D", "tool": tool, "seconds_per_unit": seconds / per,
                     "unit": "set", "accuracy": acc, "note": note})

    add("sdfast (weighted)", median_time(lambda: sdfast.geometric_median(pts, w), repeat), sets, res.x, True)
    os.environ["SDFAST_KERNEL"] = "scalar"
    try:
        add("sdfast (weighted), one set at a time (SDFAST_KERNEL=scalar)",
            median_time(lambda: sdfast.geometric_median(pts, w), repeat), sets, res.x, True)
    finally:
        os.environ.pop("SDFAST_KERNEL", None)
    add("sdfast (unweighted)", median_time(lambda: sdfast.geometric_median(pts), repeat), sets,
        sdfast.geometric_median(pts).x, False)
    try:
        import geomad  # type: ignore[import-not-found]

        x32 = np.ascontiguousarray(np.transpose(pts, (0, 2, 1))[:, None].astype(np.float32))  # (m, 1, p, n)
        run = lambda: geomad.nangeomedian_pcm(x32, maxiters=1000, eps=1e-7, num_threads=os.cpu_count())
        xs = np.asarray(run(), dtype=float).reshape(sets, 3)
        add("geomad (batched, float32, unweighted)", median_time(run, repeat), sets, xs, False)
    except ImportError:
        skipped.append("geomad")
    try:
        import hdmedians  # type: ignore[import-not-found]

        run = lambda: np.array([np.asarray(hdmedians.geomedian(pts[i], axis=0)) for i in range(10 * sub)])
        add("hdmedians (looped, unweighted)", median_time(run, 3), 10 * sub, run(), False)
    except ImportError:
        skipped.append("hdmedians")
    try:
        from geom_median.numpy import compute_geometric_median  # type: ignore[import-not-found]

        def gm() -> np.ndarray:
            return np.array([compute_geometric_median(pts[i], w[i], eps=1e-12, maxiter=1000).median for i in range(sub)])

        add("geom-median (looped, smoothed Weiszfeld)", median_time(gm, 3), sub, gm(), True)
    except ImportError:
        skipped.append("geom-median")
    try:
        from scipy.optimize import minimize

        def nm() -> np.ndarray:
            return np.array([
                minimize(lambda x, i=i: reference.objective(pts[i], w[i], x), pts[i].mean(axis=0), method="Nelder-Mead",
                         options={"xatol": 1e-10, "fatol": 1e-12, "maxiter": 20_000}).x
                for i in range(sub // 8)
            ])

        add("scipy Nelder-Mead (the thesis' fminsearch)", median_time(nm, 1), sub // 8, nm(), True)
    except ImportError:
        skipped.append("scipy")
    ref = lambda: np.array([reference.geometric_median(pts[i], w[i]) for i in range(sub // 4)])
    add("sdfast.reference (NumPy)", median_time(ref, 1), sub // 4, ref(), True)

    four, four_w = rng.normal(size=(4, 3)), rng.uniform(0.1, 1.0, size=4)

    def single(tool: str, fn: Callable[[], object], calls: int) -> None:
        t = median_time(lambda: [fn() for _ in range(calls)], repeat)
        rows.append({"workload": "median: one weighted 4-point set per call", "tool": tool, "seconds_per_unit": t / calls,
                     "unit": "call", "accuracy": None, "note": ""})

    single("sdfast", lambda: sdfast.geometric_median(four, four_w), 20_000)
    try:
        from geom_median.numpy import compute_geometric_median

        single("geom-median", lambda: compute_geometric_median(four, four_w, eps=1e-12, maxiter=1000), 500)
    except ImportError:
        pass
    single("sdfast.reference (NumPy)", lambda: reference.geometric_median(four, four_w), 100)
    return rows


def scenario_rows(repeat: int, skipped: list[str], quick: bool) -> list[Row]:
    rng = np.random.default_rng(1)
    c = rng.uniform(10, 100, size=(7, 7))
    np.fill_diagonal(c, 0)
    c0 = rng.uniform(10, 60, size=7)
    rows: list[Row] = []

    def add(workload: str, tool: str, n: int, seconds: float) -> None:
        rows.append({"workload": workload, "tool": tool, "seconds_per_unit": seconds / n, "unit": "scenario",
                     "accuracy": None, "note": f"{n} scenarios"})

    big = [1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7]
    add("scenarios: H13, 7 starts", "sdfast", sdfast.count_scenarios(big),
        median_time(lambda: sdfast.evaluate_scenarios(c, c0, big), repeat))
    # A mission's cost sets (10 UAVs and the formation) in one pass: four at a time in one
    # register against one at a time (the reference kernel, which gives the same bits).
    k_case = [1, 1, 2, 2, 3, 3, 4, 5, 6] if quick else big
    ck = rng.uniform(10, 100, size=(11, 7, 7))
    for x in ck:
        np.fill_diagonal(x, 0)
    ck0 = rng.uniform(10, 60, size=(11, 7))
    workload = f"scenarios x 11 cost sets: H{len(k_case)}, 7 starts"
    n = sdfast.count_scenarios(k_case, n_formations=7)
    add(workload, "sdfast (cost sets four at a time)", n,
        median_time(lambda: sdfast.evaluate_scenarios(ck, ck0, k_case), repeat))
    os.environ["SDFAST_KERNEL"] = "scalar"
    try:
        add(workload, "sdfast, one cost set at a time (SDFAST_KERNEL=scalar)", n,
            median_time(lambda: sdfast.evaluate_scenarios(ck, ck0, k_case), repeat))
    finally:
        os.environ.pop("SDFAST_KERNEL", None)
    small = [1, 1, 2, 2, 3, 3, 4, 5, 6]
    n = sdfast.count_scenarios(small, n_formations=7)
    add("scenarios: H9, 7 starts", "sdfast", n, median_time(lambda: sdfast.evaluate_scenarios(c, c0, small), repeat))
    add("scenarios: H9, 7 starts", "sdfast.reference (NumPy brute force)", n,
        median_time(lambda: reference.scenario_times(c, c0, small, list(range(1, 8))), 1))
    try:
        t = median_time(lambda: more_itertools_total(c, small), 1)
        add("scenarios: H9, 7 starts", "more_itertools.distinct_permutations loop", n, t)
    except ImportError:
        skipped.append("more-itertools")
    return rows


def integrator_rows(repeat: int, steps: int, skipped: list[str]) -> list[Row]:
    rng = np.random.default_rng(2)
    rows: list[Row] = []

    def add(workload: str, tool: str, n: int, seconds: float, note: str = "") -> None:
        rows.append({"workload": workload, "tool": tool, "seconds_per_unit": seconds / n, "unit": "UAV-step",
                     "accuracy": None, "note": note})

    for b in (1, 1000):
        u = rng.uniform(-0.3, 0.3, (b, steps))
        wl = f"integrator: {b} UAV(s), {steps * DT / 60:g} min at 100 Hz"
        add(wl, "sdfast", b * steps, median_time(lambda: sdfast.integrate(np.zeros(3), u, dt=DT, speed=V), repeat))
        if b == 1000:
            add(wl, "NumPy exact arc step, vectorized", b * steps, median_time(lambda: numpy_arcs(u), 1))
        else:
            short = u[0, :600]
            exact = sdfast.integrate(np.zeros(3), short, dt=DT, speed=V)[-1]
            try:
                t = median_time(lambda: solve_ivp_flight(short, 1e-6), 1)
                err = float(np.hypot(*(solve_ivp_flight(short, 1e-6)[:2] - exact[:2])))
                add(wl, "scipy solve_ivp, restarted per command", 600, t, f"final position {err:.0e} m off")
            except ImportError:
                skipped.append("scipy")
            r = reference.integrate(np.zeros(3), short[:60], DT, np.full(60, V), substeps=20)
            err = float(np.hypot(*(r[-1, :2] - sdfast.integrate(np.zeros(3), short[:60], dt=DT, speed=V)[-1, :2])))
            t = median_time(lambda: reference.integrate(np.zeros(3), short[:60], DT, np.full(60, V), substeps=20), 1)
            add(wl, "sdfast.reference (NumPy RK4, 20 substeps)", 60, t, f"final position {err:.0e} m off")
    return rows


def growth(repeat: int) -> list[Row]:
    """Cost per unit as the problem grows: sets of M points, scenarios with L commands, UAVs."""
    rng = np.random.default_rng(3)
    rows: list[Row] = []
    for m in (4, 8, 16, 32, 64):
        pts, w = rng.normal(size=(20_000, m, 3)), rng.uniform(0.1, 1, size=(20_000, m))
        t = median_time(lambda: sdfast.geometric_median(pts, w), repeat)
        rows.append({"kernel": "median", "size": f"M = {m}", "units": 20_000, "seconds_per_unit": t / 20_000})
    c = rng.uniform(10, 100, size=(7, 7))
    for length in (8, 9, 10, 11, 12, 13):
        h = [1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7][:length]
        n = sdfast.count_scenarios(h, n_formations=7)
        t = median_time(lambda: sdfast.evaluate_scenarios(c, np.ones(7), h), repeat)
        rows.append({"kernel": "scenarios", "size": f"L = {length}", "units": n, "seconds_per_unit": t / n})
    for b in (1, 10, 100, 1000):
        u = rng.uniform(-0.3, 0.3, (b, 6000))
        t = median_time(lambda: sdfast.integrate(np.zeros(3), u, dt=DT, speed=V), repeat)
        rows.append({"kernel": "integrator", "size": f"{b} UAVs", "units": b * 6000, "seconds_per_unit": t / (b * 6000)})
    return rows


def main() -> None:
    parser = bench_parser(__doc__, "compare")
    parser.add_argument("--quick", action="store_true", help="smaller inputs, fewer repeats")
    args = parser.parse_args()
    repeat = 3 if args.quick else 7
    skipped: list[str] = []
    rows = median_rows(20_000 if args.quick else 100_000, repeat, skipped)
    rows += scenario_rows(1 if args.quick else 3, skipped, args.quick)
    rows += integrator_rows(1 if args.quick else 3, 6000 if args.quick else 60_000, skipped)
    grow = growth(1 if args.quick else 3)

    print(f"machine: {os.cpu_count()} cores, {cpu_model()}; numpy {np.__version__}; sdfast {sdfast.__version__}")
    best: dict[str, float] = {}
    for r in rows:
        if r["tool"].startswith("sdfast") and not r["tool"].startswith("sdfast.reference"):
            best.setdefault(r["workload"], r["seconds_per_unit"])
    current = None
    for r in rows:
        if r["workload"] != current:
            current = r["workload"]
            print(f"\n{current}")
            print(f"  {'tool':<46}{'per ' + r['unit']:>14}{'vs sdfast':>11}{'accuracy':>11}  note")
        r["ratio_to_sdfast"] = r["seconds_per_unit"] / best[r["workload"]]
        acc = "" if r["accuracy"] is None else f"{r['accuracy']:.0e}"
        print(f"  {r['tool']:<46}{r['seconds_per_unit'] * 1e6:>11.4g} us{r['ratio_to_sdfast']:>10.1f}x{acc:>11}  {r['note']}")
    print("\ngrowth (cost per unit; constant means linear in the problem size)")
    for r in grow:
        print(f"  {r['kernel']:<12}{r['size']:<12}{r['units']:>12}{r['seconds_per_unit'] * 1e9:>12.2f} ns/unit")
    if skipped:
        print(f"\nnot installed, skipped: {', '.join(sorted(set(skipped)))}")
    doc = {"machine": cpu_model(), "cores": os.cpu_count(), "rows": rows, "growth": grow, "skipped": sorted(set(skipped))}
    save(doc, args.json)


if __name__ == "__main__":
    main()
