"""Runs in pieces on a Dask LocalCluster against the in-process run, in one script.

    python benches/cluster.py [--repeat 3] [--json benches/results/cluster.json]

The exhaustive H13 x 7 starts run (681,080,400 scenarios, one cost set, 7 tasks of about
10^8 scenarios) in-process on every core, then on a LocalCluster of 1 worker process (the
task's threads on every core) and of 2 processes (one thread each); then the overhead per task
(a small problem cut into 200 tasks, on the cluster against one after another in-process),
and from it an estimate for a 10^12-scenario run on 64 cores.
"""

from __future__ import annotations

import os

import numpy as np
from timing import bench_parser, median_time, save

import sdfast
import sdfast.dask

H13 = [1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7]


def main() -> None:
    args = bench_parser(__doc__, "cluster", repeat=3).parse_args()
    rng = np.random.default_rng(0)
    c, c0 = rng.uniform(1, 30, (7, 7)), rng.uniform(1, 30, 7)
    cores = os.cpu_count() or 1
    plan = sdfast.plan_scenarios(c, c0, H13)
    n = plan.scenarios
    rows = []
    local = median_time(lambda: sdfast.evaluate_scenarios(c, c0, H13), args.repeat)
    rows.append({"case": "H13 x 7 starts", "how": f"in-process, {cores} threads", "seconds": local})
    small = sdfast.plan_scenarios(c, c0, [1, 2, 3, 4, 5, 6, 7], tasks=200)
    small_local = median_time(lambda: small.run(), args.repeat)
    for processes in (1, 2):
        client = sdfast.dask.local_cluster(processes)
        threads = sdfast.dask.threads_per_task(processes)
        try:
            sdfast.dask.run_plan(client, small, progress=False)  # warm the workers up
            t = median_time(lambda: sdfast.dask.run_plan(client, plan, workers=threads, progress=False), args.repeat)
            rows.append({"case": "H13 x 7 starts", "how": f"LocalCluster, {processes} process(es) x {threads} thread(s)", "seconds": t})
            ts = median_time(lambda: sdfast.dask.run_plan(client, small, workers=threads, progress=False), args.repeat)
            rows.append({"case": f"{len(small.tasks)} tiny tasks", "how": f"LocalCluster, {processes} process(es)", "seconds": ts})
        finally:
            cluster = client.cluster
            client.close()
            cluster.close()
    rows.append({"case": f"{len(small.tasks)} tiny tasks", "how": "in-process, one after another", "seconds": small_local})
    per_task = max(0.0, (rows[-2]["seconds"] - small_local) / len(small.tasks))
    rate = n / local / cores  # scenarios per second per core, in-process
    estimate = 1e12 / (rate * 64) + (1e12 / 1e8) * per_task / 64
    print(f"machine: {cores} cores; {n:,} scenarios in {len(plan.tasks)} tasks")
    for r in rows:
        ratio = f"{r['seconds'] / local:6.2f} x in-process" if r["case"].startswith("H13") else ""
        print(f"  {r['case']:<18}{r['how']:<44}{r['seconds']:9.3f} s  {ratio}")
    print(f"  overhead per task on the cluster: {1e3 * per_task:.2f} ms")
    print(f"  estimate, 10^12 scenarios on 64 such cores (10^4 tasks): {estimate / 60:.1f} min")
    save({"rows": rows, "per_task_s": per_task, "estimate_64_cores_1e12_s": estimate}, args.json)


if __name__ == "__main__":
    main()
