"""Slot densities: a polygon's standby point (closed form, cubature, and scipy on a sample)
and the Monte Carlo of a 10-UAV formation family (sdfast beside NumPy), in one run.
Medians of repeated runs.

    python benches/density.py [--repeat 5] [--scenarios 10000000] [--json benches/results/density.json]
"""

from __future__ import annotations

import numpy as np
import sdfast
from sdfast import reference as ref
from timing import bench_parser, median_time, save

SPEEDS = {"leader_speed": 5.0, "max_speed": 20.0}
# A non-symmetric pentagon (a sector-like search area), metres.
PENTAGON = np.array([[0.0, 0.0], [300.0, -80.0], [420.0, 40.0], [250.0, 160.0], [60.0, 90.0]])
# A V of ten UAVs, 30 m apart, scaled 0.5-2x and turned +-0.3 rad at every command.
V10 = np.array([[-30.0 * ((k + 1) // 2), 30.0 * ((k + 1) // 2) * (1 if k % 2 else -1)] for k in range(10)])


def polygon_rows(repeat: int) -> list[dict]:
    from scipy.optimize import minimize

    region = sdfast.density.polygon(PENTAGON)
    exact = sdfast.standby_for(region, tol=1e-9)
    nodes, weights = region.cubature(6)
    drawn = nodes[np.random.default_rng(0).choice(len(weights), 100_000, p=weights)]

    def error(x: np.ndarray) -> float:
        return float(np.linalg.norm(x - exact.x) / np.linalg.norm(exact.x))

    cases = {
        "sdfast.standby_for (closed form, tol 1e-9)": lambda: sdfast.standby_for(region, tol=1e-9).x,
        "cubature level 6 + sdfast.geometric_median": lambda: sdfast.geometric_median(*region.cubature(6)).x,
        "sdfast.standby_for, time objective (cubature, tol 1e-6)": lambda: sdfast.standby_for(region, objective="time", **SPEEDS).x,
        "scipy Nelder-Mead on 10^5 uniform draws": lambda: minimize(
            lambda x: np.linalg.norm(drawn - x, axis=1).mean(), PENTAGON.mean(axis=0), method="Nelder-Mead",
            options={"xatol": 1e-9, "fatol": 1e-12, "maxiter": 10_000},
        ).x,
    }  # fmt: skip
    rows = []
    for name, fn in cases.items():
        t = median_time(fn, repeat)
        rows.append({"case": name, "seconds": t, "relative_error": None if "time" in name else error(fn())})
    return rows


def family_rows(scenarios: int, repeat: int) -> list[dict]:
    fam = sdfast.family(V10, scale=(0.5, 2.0), rotation=(-0.3, 0.3))
    sd = sdfast.standby_for_family(fam, objective="time", samples=100_000, **SPEEDS).x
    run = {"horizon": 10, "standby": sd, "max_draws": 10**10, **SPEEDS}
    ours = median_time(lambda: sdfast.evaluate_family(fam, samples=scenarios, **run), repeat)
    small = 100_000
    theirs = median_time(
        lambda: ref.family_mission_times(V10, fam.scale, fam.rotation, V10, sd, 10, small, np.random.default_rng(1), **SPEEDS),
        max(1, repeat // 2),
    ) * (scenarios / small)
    regions = [sdfast.density.polygon(PENTAGON - PENTAGON.mean(axis=0) + p) for p in V10]
    independent = median_time(
        lambda: sdfast.evaluate_formation_density(regions, start=V10, standby=V10, horizon=10, samples=scenarios // 10, max_draws=10**10, **SPEEDS),
        repeat,
    ) * 10  # fmt: skip
    return [
        {"case": "sdfast.evaluate_family", "scenarios": scenarios, "seconds": ours},
        {"case": "NumPy (reference.family_mission_times), scaled from 10^5", "scenarios": scenarios, "seconds": theirs},
        {"case": "sdfast.evaluate_formation_density, 10 polygons, scaled from 1/10", "scenarios": scenarios, "seconds": independent},
    ]


def main() -> None:
    parser = bench_parser(__doc__, "density", repeat=5)
    parser.add_argument("--scenarios", type=int, default=10**7, help="Monte Carlo scenarios (default 10^7)")
    args = parser.parse_args()
    poly = polygon_rows(max(args.repeat, 5))
    print("standby point of a uniform pentagon (spatial median unless noted), median of runs")
    for r in poly:
        err = "" if r["relative_error"] is None else f"  relative error {r['relative_error']:.1e}"
        print(f"  {r['case']:58s} {r['seconds'] * 1e3:10.3f} ms{err}")
    fam = family_rows(args.scenarios, args.repeat)
    print(f"Monte Carlo: {args.scenarios} scenarios of 10 commands for a 10-UAV family, median of {args.repeat}")
    for r in fam:
        print(f"  {r['case']:58s} {r['seconds']:10.2f} s  {r['scenarios'] / r['seconds']:10.3g} scenarios/s")
    print(f"  sdfast is {fam[1]['seconds'] / fam[0]['seconds']:.0f} x NumPy")
    save({"repeat": args.repeat, "polygon": poly, "family": fam}, args.json)


if __name__ == "__main__":
    main()
