"""The figures of the documentation, drawn from code at build time (``mkdocs build`` runs this
through docs/hooks.py) into docs/figures/: nothing drawn by hand is committed."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

import sdfast
from sdfast.plot import plot_mission, plot_plan, plot_scenario

OUT = Path(__file__).resolve().parent / "figures"


def tutorial() -> None:
    mission = sdfast.load_mission(sdfast.examples.path("example4"))
    result = sdfast.evaluate(mission)
    plot_mission(mission, result, OUT / "tutorial-mission.png")
    legs = sdfast.simulate_scenario(mission, 1, [2, 3, 1], omega_max=0.5)
    standby = np.array([u.standby for u in result.uavs])
    plot_scenario(mission, standby, legs, OUT / "tutorial-flight.png", title="Example 4, scenario 1 | 2-3-1, omega_max 0.5 rad/s")


def plans() -> None:
    """The aircraft guide's figure: one plan, and a deconfliction of four UAVs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fixed_wing = dict(leader_speed=15, max_speed=25, min_speed=12, acceleration=2, omega_max=0.5, delay=0.2)
    plan = sdfast.plan_switch([-80, 80], [-120, -120], **fixed_wing)
    crossing = sdfast.deconflict([[-40, 20], [-40, -20], [-80, 40], [-80, -40]], [[-70, -20], [-70, 20], [-40, 40], [-40, -40]],
                                 safety_distance=10, **fixed_wing)  # fmt: skip
    fig, axes = plt.subplots(1, 2, figsize=(14, 7))
    plot_plan(plan, ax=axes[0])
    plot_plan(crossing, ax=axes[1])
    axes[0].set_title(f"plan_switch: {plan.word}, {plan.time:.2f} s (dotted: turning circles)", fontsize=10)
    axes[1].set_title(f"deconflict: {crossing.makespan:.2f} s, least separation {crossing.min_separation:.2f} m "
                      "(dashed: 10 m apart)", fontsize=10)  # fmt: skip
    fig.tight_layout()
    fig.savefig(OUT / "plans.png", dpi=110)
    plt.close(fig)


def _median_time(call, repeats: int = 5) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def growth() -> None:
    """How each workload's cost grows with its size, measured on the machine that builds the
    docs (medians of 5; a small-size picture of the shape, not the benchmarks' figures)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rng = np.random.default_rng(0)
    curves: dict[str, tuple[list[float], list[float]]] = {}
    sizes = [10**3, 10**4, 10**5]
    curves["geometric_median batch (sets of 8 in 3-D, one thread)"] = (
        [float(n) for n in sizes],
        [_median_time(lambda n=n: sdfast.geometric_median(rng.normal(size=(n, 8, 3)), workers=1)) for n in sizes],
    )
    costs = rng.random((3, 6, 6)) + 1.0
    c0 = rng.random((3, 6)) + 1.0
    commands = [[1, 2, 3, 4, 5, 6] + [1, 2, 3, 4, 5, 6][:k] for k in (0, 2, 4)]
    counts = [float(sdfast.count_scenarios(h)) for h in commands]
    curves["evaluate_scenarios, exhaustive (3 cost sets, one thread)"] = (
        counts,
        [_median_time(lambda h=h: sdfast.evaluate_scenarios(costs, c0, h, workers=1)) for h in commands],
    )
    steps = [10**3, 10**4, 10**5]
    curves["integrate (100 UAVs, every core)"] = (
        [100.0 * n for n in steps],
        [_median_time(lambda n=n: sdfast.integrate(np.zeros((100, 3)), np.zeros((100, n)), dt=0.01, speed=10.0)) for n in steps],
    )
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for label, (x, y) in curves.items():
        ax.loglog(x, y, "o-", label=label)
    ax.set_xlabel("work items (sets, scenarios, UAV-steps)")
    ax.set_ylabel("seconds (median of 5)")
    ax.set_title("How each workload's cost grows", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(OUT / "performance-growth.png", dpi=110)
    plt.close(fig)


def readme(path: Path) -> None:
    """The README's figure (committed, since a forge shows the README without building the
    site): Example 4's slots, SD points and histograms; ``python docs/figures.py --readme``
    draws it again."""
    mission = sdfast.load_mission(sdfast.examples.path("example4"))
    plot_mission(mission, sdfast.evaluate(mission), path)


if __name__ == "__main__":
    import sys

    if "--readme" in sys.argv:
        readme(Path(__file__).resolve().parent / "assets" / "example4.png")
    else:
        OUT.mkdir(exist_ok=True)
        tutorial()
        plans()
        growth()
