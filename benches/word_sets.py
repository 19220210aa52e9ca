"""Word-set sufficiency: does the aircraft planner ever miss a faster plan?

On random switches drawn like the committed reference set (tests/make_reference.py's
``draw_case``, but with another seed, so none is a committed case) each case is planned by
``sdfast.plan_switch``, then solved by the independent multi-start optimal-control reference
(tests/reference_optimum.py) with a few of its starts plus the planner's own plan as a warm
start. The reference's best plan passes an independent flight check, so its time is an upper
estimate of the least time: a plan slower than it is a miss of the planner's word set (its
candidate plan shapes), and a bound above it is a wrong certificate.

    python benches/word_sets.py [--cases N] [--start I] [--starts K] [--seed S] [--out PATH]
    python benches/word_sets.py --summary [--replan] [--out PATH]

``--replan`` plans every stored case again with the planner as it is now and compares it with
the stored reference time (the reference does not change; about a minute for 10^4 cases).

One JSON line per case is appended to ``--out`` as it is done; a rerun skips the cases already
in the file (same seed and starts), so an interrupted run resumes where it stopped.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

import sdfast

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
import make_reference as mr  # noqa: E402
import reference_optimum as ro  # noqa: E402

DEFAULT_OUT = ROOT / "benches" / "results" / "word_sets.jsonl"
SEED = 1  # the committed set uses make_reference.py's default, seed 0
STARTS = 4  # reference starts besides the warm start (its guidance-law flights): ~0.25 s a case
ENVELOPES = {"fixed_wing": mr.FIXED_WING, "fixed_wing_uneven": mr.FIXED_WING_UNEVEN, "j3cub": mr.J3CUB}


def envelope_name(env: dict) -> str:
    for name, base in ENVELOPES.items():
        if all(env.get(k) == v for k, v in base.items() if k != "delay"):
            return f"{name} delay {env.get('delay', 0.0):g}"
    return "other"


def as_pieces(plan: sdfast.PlanResult) -> list[list[float]]:
    """The plan's segments (omega, u, climb, duration) as the reference's [omega, u, duration]."""
    return [[float(om), float(u), float(dur)] for om, u, _, dur in np.asarray(plan.segments) if dur > 0]


def run_case(i: int, seed: int, starts: int) -> dict:
    case = mr.draw_case(seed, i)
    env, start, target = case["envelope"], case["start"], case["target"]
    t0 = time.perf_counter()
    plan = sdfast.plan_switch(start["position"], target, start_heading=start["heading"],
                              start_speed=start["speed"], **env)
    plan_s = time.perf_counter() - t0
    guess = as_pieces(plan)
    t0 = time.perf_counter()
    ref = ro.solve(env, start, target, starts=starts, seed=mr.solve_seed(seed, i), guess=guess)
    ref_s = time.perf_counter() - t0
    d = np.subtract(target, start["position"])
    return {
        "index": i, "seed": seed, "starts": starts, "kind": case["kind"], "heading": env["heading"],
        "envelope_name": envelope_name(env), "envelope": env, "start": start, "target": target,
        "d": float(np.hypot(*d)), "ahead": bool(d[0] >= 0), "word": str(plan.word),
        "plan_time": float(plan.time), "bound": float(plan.bound),
        "plan_check": ro.check(guess, env, start, target)["ok"],
        "ref_time": ref["time"], "ratio": None if ref["time"] is None else float(plan.time) / ref["time"],
        "ref_converged": ref["converged"], "ref_attempted": ref["attempted"],
        "plan_seconds": plan_s, "ref_seconds": ref_s,
    }


def load(path: Path) -> list[dict]:
    if not path.exists():
        return []
    last = {}
    for line in path.read_text().splitlines():
        try:
            r = json.loads(line)
        except json.JSONDecodeError:  # a line cut short by a stopped run: that case reruns
            continue
        last[(r["seed"], r["starts"], r["index"])] = r  # a rerun of a case replaces it
    return sorted(last.values(), key=lambda r: (r["seed"], r["starts"], r["index"]))


def run(args) -> int:
    done = {r["index"] for r in load(args.out) if r["seed"] == args.seed and r["starts"] == args.starts}
    todo = [i for i in range(args.start, args.start + args.cases) if i not in done]
    print(f"{len(todo)} cases to run ({args.cases - len(todo)} already in {args.out}); "
          f"seed {args.seed}, {args.starts} starts + the plan as a warm start", file=sys.stderr, flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    with args.out.open("a") as f:
        for n, i in enumerate(todo, 1):
            row = run_case(i, args.seed, args.starts)
            f.write(json.dumps(row, allow_nan=False) + "\n")
            f.flush()
            if row["ratio"] is not None and row["ratio"] > 1.05:
                print(f"case {i}: plan {row['plan_time']:.4f} s, reference {row['ref_time']:.4f} s "
                      f"(ratio {row['ratio']:.4f})", file=sys.stderr, flush=True)
            if n % 100 == 0 or n == len(todo):
                rate = (time.perf_counter() - t0) / n
                print(f"{n}/{len(todo)} cases, {rate:.3f} s a case, {(len(todo) - n) * rate / 60:.1f} min left",
                      file=sys.stderr, flush=True)
    return 0


def quantiles(x: np.ndarray) -> str:
    if len(x) == 0:
        return "n     0"
    q = np.quantile(x, [0.5, 0.95, 0.99, 1.0])
    return f"n {len(x):5d}  median {q[0]:.5f}  p95 {q[1]:.5f}  p99 {q[2]:.5f}  max {q[3]:.5f}"


def replanned(rows: list[dict]) -> list[dict]:
    """The rows with the plan time, bound, word and ratio of the current planner."""
    out = []
    for r in rows:
        st = r["start"]
        p = sdfast.plan_switch(st["position"], r["target"], start_heading=st["heading"], start_speed=st["speed"],
                               **r["envelope"])  # fmt: skip
        t = float(p.time)
        ratio = t / r["ref_time"] if r["ref_time"] else None
        out.append({**r, "plan_time": t, "bound": float(p.bound), "word": str(p.word), "ratio": ratio})
    return out


def summary(args) -> int:
    rows = load(args.out)
    if args.replan:
        rows = replanned(rows)
        print("(replanned with the current planner; reference times as stored)")
    seeds = sorted({(r["seed"], r["starts"]) for r in rows})
    print(f"{args.out}: {len(rows)} cases (seed, starts: {seeds})")
    ok = [r for r in rows if r["ref_time"] is not None]
    print(f"with a passing reference plan: {len(ok)}; planner plans failing the reference's check: "
          f"{sum(not r['plan_check'] for r in rows)}")
    if not ok:
        return 0
    ratio = np.array([r["ratio"] for r in ok])
    kind = np.array([r["kind"] for r in ok])
    heading = np.array([r["heading"] for r in ok])
    envelope = np.array([r["envelope_name"] for r in ok])
    print("plan time / reference time")
    print(f"  all                         {quantiles(ratio)}")
    for arr in (kind, heading, envelope):
        for value in sorted(set(arr)):
            print(f"  {value:27s} {quantiles(ratio[arr == value])}")
    for k in sorted(set(kind)):
        for h in sorted(set(heading)):
            print(f"  {k + ' ' + h:27s} {quantiles(ratio[(kind == k) & (heading == h)])}")
    print(f"misses: plan > 1.005 x reference: {int(np.sum(ratio > 1.005))}; > 1.05 x: {int(np.sum(ratio > 1.05))}")
    for value in sorted(set(envelope)):
        m = envelope == value
        print(f"  {value:27s} > 1.005 x: {np.sum(ratio[m] > 1.005):4d}; > 1.05 x: {np.sum(ratio[m] > 1.05):4d}")
    print(f"plans faster than the reference by > 0.1 %: {int(np.sum(ratio < 0.999))}")
    above = [r for r in ok if r["bound"] > r["ref_time"] * (1 + 1e-9)]
    print(f"bounds above the reference time: {len(above)}")
    for r in above:
        print(f"  case {r['index']}: bound {r['bound']:.6f} s, reference {r['ref_time']:.6f} s")
    print("10 worst cases (plan / reference):")
    for r in sorted(ok, key=lambda r: -r["ratio"])[:10]:
        print(f"  case {r['index']:5d}  ratio {r['ratio']:.5f}  plan {r['plan_time']:.4f} s ({r['word']})  "
              f"reference {r['ref_time']:.4f} s  {r['kind']} {r['heading']}  {r['envelope_name']}  "
              f"|d| {r['d']:.1f} m {'ahead' if r['ahead'] else 'behind'}")
    secs = np.array([r["ref_seconds"] + r["plan_seconds"] for r in rows])
    print(f"seconds a case: mean {secs.mean():.3f}, total {secs.sum() / 60:.1f} min")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=10000)
    ap.add_argument("--start", type=int, default=0)
    ap.add_argument("--starts", type=int, default=STARTS)
    ap.add_argument("--seed", type=int, default=SEED)
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT)
    ap.add_argument("--summary", action="store_true", help="print the figures of --out and stop")
    ap.add_argument("--replan", action="store_true", help="with --summary: plan every case again with the current planner")
    args = ap.parse_args(argv)
    return summary(args) if args.summary else run(args)


if __name__ == "__main__":
    raise SystemExit(main())
