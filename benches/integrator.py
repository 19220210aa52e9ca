"""Integrator timings: sdfast against a vectorized NumPy arc integrator and scipy's solve_ivp
(restarted at every command change), on a 100 Hz autopilot whose turn-rate command changes at
every step. One process, medians of repeated runs.

    python benches/integrator.py [--repeat 3] [--json benches/results/integrator.json]
"""

from __future__ import annotations

import os

import numpy as np
import sdfast
from timing import bench_parser, median_time, save

DT, V = 0.01, 20.0




def numpy_arcs(u: np.ndarray) -> np.ndarray:
    """The exact constant-speed arc step, vectorized over UAVs (a fair NumPy alternative)."""
    b, n = u.shape
    x, y, psi = np.zeros(b), np.zeros(b), np.zeros(b)
    out = np.empty((b, n + 1, 3))
    out[:, 0] = 0.0
    for k in range(n):
        t = u[:, k] * DT
        half = np.sinc(t / (2 * np.pi))  # numpy's sinc is sin(pi x)/(pi x)
        x += V * DT * half * np.cos(psi + t / 2)
        y += V * DT * half * np.sin(psi + t / 2)
        psi += t
        out[:, k + 1, 0], out[:, k + 1, 1], out[:, k + 1, 2] = x, y, psi
    return out


def solve_ivp_flight(u: np.ndarray, rtol: float) -> np.ndarray:
    from scipy.integrate import solve_ivp

    state = np.zeros(3)
    for w in u:
        sol = solve_ivp(lambda t, s, w=w: [V * np.cos(s[2]), V * np.sin(s[2]), w], (0, DT), state, rtol=rtol, atol=rtol)
        state = sol.y[:, -1]
    return state


def main() -> None:
    args = bench_parser(__doc__, "integrator", repeat=3).parse_args()
    rng = np.random.default_rng(0)
    rows = []

    def row(case: str, tool: str, steps: int, seconds: float, note: str = "") -> None:
        rows.append({"case": case, "tool": tool, "uav_steps": steps, "seconds": seconds, "per_second": steps / seconds, "note": note})

    n = 60_000  # a 10-minute flight at 100 Hz
    for b in (1, 1000):
        u = rng.uniform(-0.3, 0.3, (b, n))
        case = f"{b} UAV{'s' if b > 1 else ''}, 10 min at 100 Hz"
        row(case, "sdfast", b * n, median_time(lambda: sdfast.integrate(np.zeros(3), u, dt=DT, speed=V), args.repeat),
            "every state kept (a new array)")  # fmt: skip
        if b == 1000:
            # The caller says which states to keep; the flight is the same.
            kept = {"the last state": dict(keep="last"), "every 100th state (1 Hz)": dict(keep=100),
                    "600 given times": dict(times=np.linspace(0.0, n * DT, 600))}  # fmt: skip
            for note, kw in kept.items():
                row(case, f"sdfast, {note}", b * n,
                    median_time(lambda kw=kw: sdfast.integrate(np.zeros(3), u, dt=DT, speed=V, **kw), args.repeat))  # fmt: skip
            buffer = np.empty((b, n + 1, 3))
            sdfast.integrate(np.zeros(3), u, dt=DT, speed=V, out=buffer)  # its pages faulted in once
            row(case, "sdfast, every state into out=", b * n,
                median_time(lambda: sdfast.integrate(np.zeros(3), u, dt=DT, speed=V, out=buffer), args.repeat),
                "a 1.44 GB buffer reused")  # fmt: skip
            row(case, "NumPy arc step, vectorized", b * n, median_time(lambda: numpy_arcs(u), 1))
    # solve_ivp restarts at each command change: a 1-minute flight, then per step.
    u1 = rng.uniform(-0.3, 0.3, 6000)
    exact = sdfast.integrate(np.zeros(3), u1, dt=DT, speed=V)[-1]
    try:
        for rtol in (1e-6, 1e-9):
            t = median_time(lambda: solve_ivp_flight(u1, rtol), 1)
            err = float(np.hypot(*(solve_ivp_flight(u1, rtol)[:2] - exact[:2])))
            row("1 UAV, 1 min at 100 Hz", f"solve_ivp rtol={rtol:g}", 6000, t, f"final position off by {err:.1e} m")
    except ImportError:
        pass
    row("1 UAV, 1 min at 100 Hz", "sdfast", 6000, median_time(lambda: sdfast.integrate(np.zeros(3), u1, dt=DT, speed=V), 20))
    best: dict[str, float] = {}
    for r in rows:
        if r["tool"].startswith("sdfast"):
            best[r["case"]] = max(best.get(r["case"], 0.0), r["per_second"])
    kept = [r["per_second"] for r in rows if r["tool"].startswith("sdfast, the last")]
    if kept:
        print(f"1,000 UAVs keeping the last state: {kept[0]:.3g} UAV-steps/s (target 1e8)")
    print(f"machine: {os.cpu_count()} cores; sdfast {sdfast.__version__}")
    print(f"{'case':<28}{'tool':<30}{'UAV-steps/s':>14}{'sdfast is':>11}  note")
    for r in rows:
        r["sdfast_speedup"] = best[r["case"]] / r["per_second"]
        print(f"{r['case']:<28}{r['tool']:<30}{r['per_second']:>14.3g}{r['sdfast_speedup']:>10.0f}x  {r['note']}")
    save(rows, args.json)


if __name__ == "__main__":
    main()
