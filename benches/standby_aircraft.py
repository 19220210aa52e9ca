"""The standby optimizers under the aircraft model on the shipped fixed-wing mission:
``standby = "time"``, ``"formation"`` and the assignment's standby set (bottleneck), wall
time and CPU time (medians) and the expected times they reach, priced by the full planner.

    python benches/standby_aircraft.py [--repeat 3]
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

import sdfast
from sdfast.costs import standby_costs

from timing import bench_parser, median_time, save


def main() -> None:
    args = bench_parser(__doc__, "standby_aircraft", repeat=3).parse_args()
    base = sdfast.load_mission(sdfast.examples.path("fixed_wing"))
    rows = {}
    for name, mission, run in [
        ("standby = time", dataclasses.replace(base, standby="time"), sdfast.standby_points),
        ("standby = formation", dataclasses.replace(base, standby="formation"), sdfast.standby_points),
        ("standby set (bottleneck)", dataclasses.replace(base, assignment="bottleneck"), sdfast.standby_set),
    ]:
        out = run(mission)
        points = out if isinstance(out, np.ndarray) else out.points
        t = median_time(lambda: run(mission), args.repeat)
        # CPU seconds as well: the machine is shared, and two threads' CPU time halved is the
        # wall time of an idle machine.
        cpu = []
        for _ in range(args.repeat):
            c0 = time.process_time()
            run(mission)
            cpu.append(time.process_time() - c0)
        if isinstance(out, np.ndarray):
            # Each UAV's expected plan time from its points, averaged over the UAVs.
            value = float(np.mean(standby_costs(mission, points) @ mission.weights))
        else:
            value = float(out.objective)
        rows[name] = {"seconds": t, "cpu_seconds": float(np.median(cpu)), "value": value}
        print(f"{name:>26}: {t:7.3f} s  ({np.median(cpu):.3f} CPU s)   objective {value:.6f}")
    save({"cases": rows}, args.json)


if __name__ == "__main__":
    main()
