"""Turn-aware move times: sdfast.turn_time (matched and free heading) beside the straight-line
sdfast.move_time on the same random switches, batched through Python on every core. One
process, medians of repeated runs.

    python benches/turn.py [--repeat 5] [--pairs 100000] [--json benches/results/turn.json]
"""

from __future__ import annotations

import numpy as np
import sdfast
from timing import bench_parser, median_time, save

SPEEDS = {"leader_speed": 5.0, "max_speed": 20.0}


def main() -> None:
    parser = bench_parser(__doc__, "turn", repeat=5)
    parser.add_argument("--pairs", type=int, default=100_000, help="switches per call (default 100000)")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    # Formations tens of metres apart, a 40 m turn radius: the turns are most of the switch.
    start, target = rng.uniform(-200, 200, (args.pairs, 2)), rng.uniform(-200, 200, (args.pairs, 2))
    cases = {
        "move_time (straight line)": lambda: sdfast.move_time(target - start, **SPEEDS),
        "turn_time, free heading": lambda: sdfast.turn_time(start, target, omega_max=0.5, heading="free", **SPEEDS),
        "turn_time, matched heading": lambda: sdfast.turn_time(start, target, omega_max=0.5, **SPEEDS),
        "turn_time, matched, delay 0.5 s": lambda: sdfast.turn_time(start, target, omega_max=0.5, delay=0.5, **SPEEDS),
    }
    rows = []
    print(f"{args.pairs} switches per call, median of {args.repeat}")
    for name, fn in cases.items():
        t = median_time(fn, args.repeat)
        rows.append({"case": name, "seconds": t, "per_second": args.pairs / t})
        print(f"  {name:34s} {t * 1e3:9.2f} ms  {args.pairs / t:12.3g} switches/s")
    ratio = rows[2]["seconds"] / rows[0]["seconds"]
    print(f"  matched heading costs {ratio:.0f} x the straight line")
    save({"pairs": args.pairs, "repeat": args.repeat, "rows": rows}, args.json)


if __name__ == "__main__":
    main()
