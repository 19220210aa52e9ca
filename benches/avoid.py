"""Collision-free reconfiguration: sdfast.deconflict for 5, 10 and 20 UAVs (formation-scale
switches between random formations on a 40 m grid, 10 m safety distance), the thesis'
straight lines beside the aircraft model in the same run, with the share of its time spent
on the plans alone; and whole missions' avoidance reports. Medians over the switches.
Then the hard switches fixed slots make (swaps, rotations, reversals, mirrors; stacks and tilted
lines in 3-D) and random dense exchanges (a grid of 2.5 safety distances, slots permuted; the
aircraft also with a 3 m/s climb rate): planning time, refusals, makespan over its lower bound.
Run: python benches/avoid.py [switches]"""

from __future__ import annotations

import sys
import time

import numpy as np

import sdfast
from sdfast import examples

AIRCRAFT = dict(leader_speed=15.0, max_speed=25.0, min_speed=12.0, acceleration=2.0, omega_max=0.5, delay=0.2)
LINES = dict(leader_speed=15.0, max_speed=25.0)


def formation(rng: np.random.Generator, n: int) -> np.ndarray:
    """n slots on a 40 m grid behind and beside the leader (never on it)."""
    side = int(np.ceil(np.sqrt(n))) + 2
    cells = [(i, j) for i in range(side) for j in range(-side, side + 1) if (i, j) != (0, 0)]
    pick = rng.choice(len(cells), n, replace=False)
    return np.array([[-40.0 * cells[k][0], 40.0 * cells[k][1]] for k in pick])


def timed(f) -> tuple[float, object]:
    t0 = time.perf_counter()
    try:
        out = f()
    except sdfast.SdfastError as exc:
        out = exc
    return time.perf_counter() - t0, out


def main() -> None:
    switches = int(sys.argv[1]) if len(sys.argv) > 1 else 15
    rng = np.random.default_rng(28)
    print(f"deconflict, median of {switches} random switches (ms per switch)")
    print(f"{'UAVs':>5}{'lines':>10}{'aircraft':>10}{'its plans':>11}{'refused':>9}{'waited':>8}")
    for n in (5, 10, 20):
        cases = [(formation(rng, n), formation(rng, n)) for _ in range(switches)]
        line_t, air_t, plan_t, refused, waited = [], [], [], 0, 0
        for a, b in cases:
            t, _ = timed(lambda: sdfast.deconflict(a, b, safety_distance=10, **LINES))
            line_t.append(t)
            t, r = timed(lambda: sdfast.deconflict(a, b, safety_distance=10, **AIRCRAFT))
            air_t.append(t)
            if isinstance(r, Exception):
                refused += 1
            else:
                waited += int(np.any(r.delay > 0))
            t, _ = timed(lambda: sdfast.plan_switch(a, b, **AIRCRAFT))
            plan_t.append(t)
        ms = lambda v: 1e3 * float(np.median(v))  # noqa: E731
        print(f"{n:>5}{ms(line_t):>10.2f}{ms(air_t):>10.2f}{ms(plan_t):>11.2f}{refused:>9}{waited:>8}")
    print("\navoidance_report (whole mission, every switch of both approaches)")
    for name, limit in (("fixed_wing", 10.0), ("example4", 100.0), ("example4", 500.0)):
        m = sdfast.load_mission(examples.path(name))
        runs = [timed(lambda: sdfast.avoidance_report(m, limit)) for _ in range(3)]
        rep = runs[0][1]
        print(f"  {name:<11} {limit:>6g} m  {len(rep.switches):>3} switches  {np.median([t for t, _ in runs]):.3f} s")
    delta_table()


def ring(n: int, spacing: float) -> np.ndarray:
    radius = spacing / (2 * np.sin(np.pi / n))
    a = 2 * np.pi * np.arange(n) / n
    return np.stack([-50.0 - radius * (1 + np.cos(a)), radius * np.sin(a)], axis=1)


def hard_switches() -> list[tuple[str, np.ndarray, np.ndarray]]:
    column = lambda n: np.array([[-40.0 - 40 * i, 0.0] for i in range(n)])  # noqa: E731
    abreast = lambda n: np.array([[-40.0, 40 * (i - (n - 1) / 2)] for i in range(n)])  # noqa: E731
    out = [("swap abreast", abreast(2), abreast(2)[::-1]), ("swap in column", column(2), column(2)[::-1])]
    out += [(f"ring of {n} rotated", ring(n, 30), np.roll(ring(n, 30), -1, axis=0)) for n in (4, 6, 12)]
    out += [(f"column of {n} reversed", column(n), column(n)[::-1]) for n in (4, 8)]
    out += [(f"line of {n} mirrored", abreast(n), abreast(n)[::-1]) for n in (4, 8)]
    return out


def hard_switches_3d() -> list[tuple[str, np.ndarray, np.ndarray]]:
    stack = lambda n: np.array([[-40.0, 0.0, 15.0 * i] for i in range(n)])  # noqa: E731
    tilted = lambda n: np.array([[-40.0, 12.0 * (i - (n - 1) / 2), 12.0 * i] for i in range(n)])  # noqa: E731
    out = [(f"stack of {n} reversed", stack(n), stack(n)[::-1]) for n in (2, 4, 8)]
    out += [(f"tilted line of {n} mirrored", tilted(n), tilted(n)[::-1]) for n in (4, 8)]
    return out


def dense(rng: np.random.Generator, n: int, limit: float) -> tuple[np.ndarray, np.ndarray]:
    """n UAVs on a grid of 2.5 safety distances behind the leader, sent to a permutation."""
    side = int(np.ceil(np.sqrt(n)))
    grid = np.array([[-2.5 * limit * (1 + i), 2.5 * limit * (j - side / 2)] for i in range(side) for j in range(side)])
    a = grid[rng.choice(len(grid), n, replace=False)]
    return a, a[rng.permutation(n)]


def scale() -> None:
    print("\nhard switches at 10 m (ms to plan; makespan / lower bound / free makespan, s)")
    for name, a, b in hard_switches():
        row = f"  {name:<22}"
        for kw in (LINES, AIRCRAFT):
            t, r = timed(lambda: sdfast.deconflict(a, b, safety_distance=10, **kw))
            row += (f"{1e3 * t:9.1f} ms {r.makespan:7.2f} / {r.lower_bound:6.2f} / {r.free_makespan:6.2f}"
                    if not isinstance(r, Exception) else f"{1e3 * t:9.1f} ms refused{'':17}")  # fmt: skip
        print(row)
    print("\n3-D hard switches at 10 m, aircraft without / with a 3 m/s climb rate (ms to plan; makespan / lower bound)")
    for name, a, b in hard_switches_3d():
        row = f"  {name:<26}"
        for climb in (None, 3.0):
            t, r = timed(lambda: sdfast.deconflict(a, b, safety_distance=10, climb_rate=climb, **AIRCRAFT))
            row += (f"{1e3 * t:9.1f} ms {r.makespan:7.2f} / {r.lower_bound:6.2f}"
                    if not isinstance(r, Exception) else f"{1e3 * t:9.1f} ms refused{'':8}")  # fmt: skip
        print(row)
    print("\nrandom dense exchanges at 2.5 safety distances (10 m)")
    climbing = dict(AIRCRAFT, climb_rate=3.0)
    for n, kw, label, count in ((10, AIRCRAFT, "aircraft", 10), (20, AIRCRAFT, "aircraft", 5), (50, AIRCRAFT, "aircraft", 5),
                                (10, climbing, "climbing", 10), (20, climbing, "climbing", 5), (50, climbing, "climbing", 5),
                                (10, LINES, "lines", 10), (20, LINES, "lines", 10), (50, LINES, "lines", 10),
                                (100, LINES, "lines", 10)):  # fmt: skip
        # The same switches for every model of one size.
        rng = np.random.default_rng(39 + n)
        runs = [timed(lambda: sdfast.deconflict(*dense(rng, n, 10.0), safety_distance=10, **kw)) for _ in range(count)]
        refused = sum(isinstance(r, Exception) for _, r in runs)
        ratio = [r.makespan / r.lower_bound for _, r in runs if not isinstance(r, Exception)]
        over = f"makespan / lower bound median {np.median(ratio):5.2f}, max {max(ratio):5.2f}" if ratio else ""
        print(f"  {n:>4} UAVs {label:<9} median {1e3 * np.median([t for t, _ in runs]):9.2f} ms  "
              f"refused {refused}/{count}  {over}")


def delta_table() -> None:
    """The formation's Delta_avgT with and without avoidance, in both models."""
    import dataclasses

    print("\nDelta_avgT of the formation without / with avoidance (t0 with avoidance)")
    aircraft = {"example4": dict(model="aircraft", omega_max=0.2), "shapes": dict(model="aircraft", omega_max=0.2),
                "fixed_wing": {}}  # fmt: skip
    for name, limits in (("example4", (100.0, 500.0)), ("shapes", (100.0, 500.0)), ("fixed_wing", (10.0, 20.0))):
        base = sdfast.load_mission(examples.path(name))
        thesis = dataclasses.replace(base, model="thesis", omega_max=None, min_speed=None, delay=0.0)
        for label, m in (("thesis", thesis), ("aircraft", dataclasses.replace(base, **aircraft[name]))):
            for limit in limits:
                try:
                    r = sdfast.avoidance_report(m, limit)
                    row = f"{100 * r.free.delta_avg:6.2f} % / {100 * r.safe.delta_avg:6.2f} %   t0 {r.safe.t0:8.2f} s"
                except sdfast.MissionError as exc:
                    row = f"refused: {exc}"
                print(f"  {name:<11}{label:<9}{limit:>6g} m   {row}")


if __name__ == "__main__":
    main()
    scale()
