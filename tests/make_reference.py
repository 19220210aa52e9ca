"""Regenerate the committed reference switch plans (tests/data/reference_switches.json).

    python tests/make_reference.py [--out PATH] [--cases N] [--seed S] [--starts K]

Each case is drawn from its own generator seeded by (seed, index), so the first cases of a
short run are the first cases of the full set. One process on purpose: the solves are small
and run one after the other, which keeps the file the same from run to run.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference_optimum as ro  # noqa: E402

DEFAULT_OUT = Path(__file__).resolve().parent / "data" / "reference_switches.json"

FIXED_WING = {"leader_speed": 15.0, "max_speed": 25.0, "min_speed": 12.0, "acceleration": 2.0, "omega_max": 0.5}
# The fixed wing with the J3Cub's uneven speed rates.
FIXED_WING_UNEVEN = dict(FIXED_WING, acceleration=[1.0, 0.6])
J3CUB = {
    "leader_speed": 27.0,
    "max_speed": 35.0,
    "min_speed": 24.0,
    "acceleration": [1.0, 0.6],
    "omega_max": 0.3,
    "delay": 0.2,
}


def draw_case(seed: int, i: int) -> dict:
    """Case i: envelope, start and target. Every draw happens for every case, so that which
    branch a case takes does not shift the draws after it."""
    rng = np.random.default_rng([seed, i])
    delay = [0.0, 0.2][int(rng.integers(2))]
    is_slot = bool(rng.random() < 0.5)
    matched = bool(rng.random() < 0.75)
    dist = math.exp(rng.uniform(math.log(1.0), math.log(200.0)))
    angle = rng.uniform(0.0, 2.0 * math.pi)
    position = rng.uniform(-50.0, 50.0, 2)
    heading = math.pi - rng.uniform(0.0, 2.0 * math.pi)  # uniform over (-pi, pi]
    speed_draw = rng.random()
    # About one case in ten has uneven speed rates: half of those the J3Cub-like envelope.
    if i % 10 == 9:
        envelope = dict(J3CUB) if (i // 10) % 2 == 0 else dict(FIXED_WING_UNEVEN, delay=delay)
    else:
        envelope = dict(FIXED_WING, delay=delay)
    envelope["heading"] = "matched" if matched else "free"
    env = ro.envelope_of(envelope)
    if is_slot:
        start_heading, speed = 0.0, env["slot_speed"]
    else:
        start_heading = heading
        speed = env["min_speed"] + speed_draw * (env["max_speed"] - env["min_speed"])
    start = {"position": [float(position[0]), float(position[1])], "heading": start_heading, "speed": speed}
    target = [float(position[0] + dist * math.cos(angle)), float(position[1] + dist * math.sin(angle))]
    return {"id": i, "kind": "slot" if is_slot else "state", "envelope": envelope, "start": start, "target": target}


def solve_seed(seed: int, i: int) -> int:
    """The seed of case i's random starts."""
    return seed * 100003 + i


def solve_case(case: dict, seed: int, starts: int) -> dict | None:
    res = ro.solve(case["envelope"], case["start"], case["target"], starts=starts, seed=solve_seed(seed, case["id"]))
    if res["time"] is None:
        return None
    return dict(
        case,
        time=res["time"],
        pieces=res["pieces"],
        converged=res["converged"],
        attempted=res["attempted"],
        start_times=res["start_times"],
        end_error=res["check"]["end_error"],
    )


def write(path: Path, meta: dict, cases: list[dict]) -> None:
    """One case a line: the file stays diffable; json writes floats as repr, so in full."""
    body = ",\n".join(json.dumps(c, allow_nan=False) for c in cases)
    head = json.dumps(meta, allow_nan=False)[:-1]
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(f'{head}, "cases": [\n{body}\n]}}\n')
    os.replace(tmp, path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT)
    ap.add_argument("--cases", type=int, default=320)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--starts", type=int, default=ro.STARTS)
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    cases, skipped, i = [], [], 0
    while len(cases) < args.cases:
        case = solve_case(draw_case(args.seed, i), args.seed, args.starts)
        if case is None:
            skipped.append(i)  # no start passed the check: leave a gap in the ids
            print(f"case {i}: no start passed the check, skipped", file=sys.stderr)
        else:
            cases.append(case)
        i += 1
        elapsed = time.perf_counter() - t0
        if i == 1:
            print(f"one case: {elapsed:.2f} s; {args.cases} cases: about {elapsed * args.cases / 60:.1f} min", file=sys.stderr)
        if len(cases) % 20 == 0 and case is not None:
            rate = elapsed / i
            left = (args.cases - len(cases)) * rate
            print(f"{len(cases)}/{args.cases} cases, {rate:.2f} s a case, {left / 60:.1f} min left", file=sys.stderr)
    meta = {
        "about": "least-time switch plans from tests/reference_optimum.py; regenerate with tests/make_reference.py",
        "seed": args.seed,
        "intervals": ro.N,
        "substeps": ro.SUBSTEPS,
        "starts": args.starts,
        "skipped": skipped,
    }
    write(args.out, meta, cases)
    print(f"wrote {len(cases)} cases to {args.out} in {(time.perf_counter() - t0) / 60:.1f} min", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
