"""Figures (matplotlib, the optional extra ``plot``): mission formations and Delta histograms,
and simulated reconfiguration paths like the thesis' Figures 3.9-3.11."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from .analyses import MissionResult, SwitchReport
    from .mission import Mission


def _pyplot() -> Any:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise ImportError("plots need matplotlib: pip install 'sdfast[plot]'") from None
    return plt


def _slots(ax: Any, mission: Mission, sd: np.ndarray) -> None:
    for i, name in enumerate(mission.names):
        p = mission.slots[i]
        line = ax.plot(p[:, 0], p[:, 1], "o", label=f"{name} slots")[0]
        for j, (x, y) in enumerate(p[:, :2]):
            ax.annotate(f"F{j + 1}", (x, y), textcoords="offset points", xytext=(4, 4), fontsize=8)
        ax.plot(sd[i, 0], sd[i, 1], "*", ms=14, color=line.get_color(), label=f"{name} SD ({mission.standby})")
    ax.plot(0, 0, "k^", ms=10, label="leader")
    ax.set_xlabel("x, along the leader's velocity (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)


def plot_mission(
    mission: Mission,
    result: MissionResult,
    path: str | Path,
    idle: tuple[np.ndarray, np.ndarray] | None = None,
) -> None:
    """Formations and SD points (leader frame), and the Delta_time histogram of each UAV; with
    ``idle = (idle_times, deltas)`` ((T,), (T, N + 1)), Delta_avgT against the idle time."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3 if idle is not None else 2, figsize=(18 if idle is not None else 12, 5))
    ax1, ax2 = axes[0], axes[1]
    _slots(ax1, mission, np.array([u.standby for u in result.uavs]))
    ax1.set_title("Slots and standby points (leader frame)")
    ax1.legend(fontsize=8)
    for name, stats in result.rows():
        edges = stats.bin_edges
        centres = 0.5 * (edges[1:] + edges[:-1])
        ax2.step(100 * centres, stats.histogram[1:-1], where="mid", label=name)
    ax2.set_xlabel("Delta_time (%)")
    ax2.set_ylabel("scenarios")
    ax2.set_title(f"Delta_time over {result.scenarios} scenarios")
    ax2.legend(fontsize=8)
    if idle is not None:
        times, deltas = idle
        ax3 = axes[2]
        for k, name in enumerate(list(mission.names) + ["formation"]):
            ax3.plot(times, 100 * deltas[:, k], "-o", ms=3, label=name)
        if mission.idle_time is not None:
            ax3.axvline(mission.idle_time, color="k", ls=":", lw=1, label="the mission's idle time")
        ax3.set_xlabel("idle time between commands (s)")
        ax3.set_ylabel("Delta_avgT (%)")
        ax3.set_title("Finite idle time: the return to standby is cut short")
        ax3.grid(True, alpha=0.3)
        ax3.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_scenario(mission: Mission, standby: np.ndarray, reports: list[SwitchReport], path: str | Path) -> None:
    """Leader-frame paths of every UAV for both approaches, with slots and SD points
    (``standby``, (N, D)) marked."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    for ax, approach in zip(axes, (1, 2)):
        _slots(ax, mission, standby)
        for r in reports:
            if r.approach == approach and len(r.path) > 1:
                ax.plot(r.path[:, 0], r.path[:, 1], "-" if r.counts else ":", lw=1)
        ax.set_title(f"Approach {approach}: " + ("slot to slot" if approach == 1 else "via the SD points (dotted: idle time)"))
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
