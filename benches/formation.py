"""Formation-level standby points: the conic program (sdfast.formation_standby, Clarabel)
beside the smoothed descent it replaced and, where installed, scipy's SLSQP on the same
epigraph problem and cvxpy, in one run (medians; objective excess over the conic optimum).

    python benches/formation.py [--repeat 7]
"""

from __future__ import annotations

import numpy as np

import sdfast
from sdfast import _core

from timing import bench_parser, median_time, save

LEADER, TOP = 15.0, 25.0
CASES = [(5, 7), (10, 7), (50, 20)]


def problem(n: int, m: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    slots = (rng.random((n, m, 2)) - 0.5) * 40.0 * np.sqrt(n)
    q = rng.random(m)
    return slots, q / q.sum()


def descent(slots: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, float]:
    start = np.ascontiguousarray(slots[:, 0, :])
    r = _core.standby_formation(slots, q, (LEADER, TOP), start, True)
    return r["x"], float(r["fun"])


def slsqp(slots: np.ndarray, q: np.ndarray):
    """scipy's SLSQP on ``min q't  s.t.  t_b >= tau(P_ib - x_i)`` (the epigraph), from the
    slots of the first formation; None when scipy is missing."""
    try:
        from scipy.optimize import minimize
    except ImportError:
        return None
    n, m, d = slots.shape

    def split(z):
        return z[: n * d].reshape(n, d), z[n * d :]

    def cons(z):
        x, t = split(z)
        tau = sdfast.move_time(slots - x[:, None, :], leader_speed=LEADER, max_speed=TOP)  # (n, m)
        return (t[None, :] - tau).ravel()

    x0 = slots[:, 0, :]
    t0 = sdfast.move_time(slots - x0[:, None, :], leader_speed=LEADER, max_speed=TOP).max(axis=0)
    z0 = np.concatenate([x0.ravel(), t0])
    res = minimize(lambda z: float(q @ split(z)[1]), z0, method="SLSQP", constraints=[{"type": "ineq", "fun": cons}],
                   options={"maxiter": 500, "ftol": 1e-10})  # fmt: skip
    x, _ = split(res.x)
    return x


def cvxpy_solve(slots: np.ndarray, q: np.ndarray):
    try:
        import cvxpy as cp
    except ImportError:
        return None
    n, m, d = slots.shape
    k = TOP**2 - LEADER**2
    x, t = cp.Variable((n, d)), cp.Variable(m)
    cons = []
    for i in range(n):
        for b in range(m):
            dv = slots[i, b] - x[i]
            cons.append(cp.norm(cp.hstack([TOP * dv[0], np.sqrt(k) * dv[1]])) <= k * t[b] - LEADER * dv[0])
    cp.Problem(cp.Minimize(q @ t), cons).solve()
    return x.value


def main() -> None:
    args = bench_parser(__doc__, "formation", repeat=7).parse_args()
    rows = []
    for n, m in CASES:
        slots, q = problem(n, m, seed=n * 100 + m)
        conic = sdfast.formation_standby(slots, q, leader_speed=LEADER, max_speed=TOP)
        best = conic.time
        entry = {"uavs": n, "formations": m, "conic_s": median_time(lambda: sdfast.formation_standby(slots, q, leader_speed=LEADER, max_speed=TOP), args.repeat),
                 "conic_time": best, "conic_gap": conic.gap, "conic_status": conic.status}  # fmt: skip
        if n * m <= 100:
            entry["descent_s"] = median_time(lambda: descent(slots, q), max(3, args.repeat // 2))
            entry["descent_excess"] = descent(slots, q)[1] / best - 1
        for name, solve in (("slsqp", slsqp), ("cvxpy", cvxpy_solve)):
            if n * m > 140:
                continue
            x = solve(slots, q)
            if x is None:
                continue
            entry[f"{name}_s"] = median_time(lambda: solve(slots, q), 3)
            entry[f"{name}_excess"] = sdfast.formation_time(slots, q, x, leader_speed=LEADER, max_speed=TOP) / best - 1
        rows.append(entry)
        shown = "  ".join(f"{k} {v * 1e3:.3f} ms" if k.endswith("_s") else f"{k} {v:.2e}" if isinstance(v, float) else f"{k} {v}"
                          for k, v in entry.items())  # fmt: skip
        print(shown)
    save({"rows": rows}, args.json)


if __name__ == "__main__":
    main()
