"""The aircraft model's plans: plans per second (matched and free, 2 threads) and the
distribution of the gap between plan and certified bound at formation scale (|d| <= 4
turning radii), beside turn_time (constant speed, the thesis-side turn-aware time) in the
same run. Run: python benches/plan.py [n]"""

from __future__ import annotations

import sys
import time

import numpy as np

import sdfast

KW = dict(leader_speed=15.0, max_speed=25.0, min_speed=12.0, acceleration=2.0, omega_max=0.5, delay=0.2)
RADIUS = 25.0 / 0.5


def median_time(f, repeats: int = 5) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 4000
    rng = np.random.default_rng(7)
    r = 4 * RADIUS * np.sqrt(rng.random(n))
    a = rng.uniform(0, 2 * np.pi, n)
    d = np.stack([r * np.cos(a), r * np.sin(a)], axis=1)
    for heading in ("matched", "free"):
        p = sdfast.plan_switch(np.zeros(2), d, heading=heading, **KW)
        rel = p.gap / np.maximum(p.time, 1e-12)
        t = median_time(lambda: sdfast.plan_switch(np.zeros(2), d, heading=heading, **KW))
        tt = median_time(lambda: sdfast.turn_time(np.zeros(2), d, leader_speed=15.0, max_speed=25.0, omega_max=0.5,
                                                   heading=heading, delay=0.2))  # fmt: skip
        q = np.percentile(rel, [50, 95])
        print(f"{heading:>8}: plan_switch {n / t:10.0f} plans/s   turn_time {n / tt:10.0f} /s   "
              f"gap median {100 * q[0]:.2f} %  p95 {100 * q[1]:.2f} %  max {100 * rel.max():.2f} %")
    ahead = np.stack([np.linspace(1, 200, 200), np.zeros(200)], axis=1)
    p = sdfast.plan_switch(np.zeros(2), ahead, **KW)
    print(f"straight ahead 1-200 m: gap max {100 * np.max(p.gap / p.time):.3f} %")


if __name__ == "__main__":
    main()
