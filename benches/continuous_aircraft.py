"""Missions with slot regions or a family priced by the aircraft model: wall and CPU seconds
of `sdfast.evaluate_continuous` (standby points fitted to plan times, then the Monte Carlo
with every flight a plan), the distinct switches planned, and the formation's Delta_avgT
beside the same mission on the thesis' straight lines. Medians over --repeat runs.

    PYTHONPATH=python python benches/continuous_aircraft.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

import sdfast
from sdfast.density import box

FIXED_WING = dict(model="aircraft", omega_max=0.5, min_speed=12.0, acceleration=2.0, delay=0.2)


def missions() -> list[tuple[str, sdfast.ContinuousMission]]:
    fam = sdfast.ContinuousMission.from_toml(sdfast.examples.path("fixed_wing_family"))
    regions = sdfast.ContinuousMission(leader_speed=15.0, max_speed=25.0, horizon=10, start=[[-40.0, 40.0], [-40.0, -40.0]],
                                       regions=[box([-80.0, 20.0], [0.0, 80.0]), box([-80.0, -80.0], [0.0, -20.0])],
                                       **FIXED_WING)  # fmt: skip
    return [
        ("fixed_wing_family (formation)", fam),
        ("fixed_wing_family (time)", dataclasses.replace(fam, standby="time")),
        ("fixed_wing_family (distance)", dataclasses.replace(fam, standby="distance")),
        ("two boxes (time)", dataclasses.replace(regions, standby="time")),
        ("two boxes (distance)", regions),
    ]


def straight(m: sdfast.ContinuousMission) -> sdfast.ContinuousMission:
    return dataclasses.replace(m, model="thesis", omega_max=None, min_speed=None, acceleration=None, delay=0.0,
                               standby="distance" if m.regions is not None and m.standby == "formation" else m.standby)  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    print(f"{'mission':<32}{'samples':>8}{'wall s':>9}{'CPU s':>8}{'switches':>10}{'Delta aircraft':>20}{'Delta lines':>18}")
    for name, m in missions():
        walls, cpus = [], []
        for _ in range(args.repeat):
            w, c = time.perf_counter(), time.process_time()
            r = sdfast.evaluate_continuous(m)
            walls.append(time.perf_counter() - w)
            cpus.append(time.process_time() - c)
        lines = sdfast.evaluate_continuous(straight(m))
        f, g = r.formation, lines.formation
        print(f"{name:<32}{m.samples:>8}{np.median(walls):>9.2f}{np.median(cpus):>8.2f}{r.switches:>10}"
              f"{100 * f.delta_avg:>12.2f} ± {100 * f.delta_avg_se:.2f} %{100 * g.delta_avg:>10.2f} ± {100 * g.delta_avg_se:.2f} %")  # fmt: skip


if __name__ == "__main__":
    main()
