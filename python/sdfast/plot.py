"""Figures (matplotlib, the optional extra ``plot``): mission formations and Delta histograms,
and simulated reconfiguration paths like the thesis' Figures 3.9-3.11."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ._files import write_atomically
from .errors import SdfastError
from .turn import turn_path

if TYPE_CHECKING:
    from .analyses import MissionResult, SwitchReport
    from .mission import Mission

#: The meaning of Delta_time, on every axis that shows it.
DELTA_LABEL = "Delta_time = 1 - t0/tp (%); > 0: the two-stage strategy is faster"


def _pyplot() -> Any:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise ImportError("plots need matplotlib: pip install 'sdfast[plot]'") from None
    return plt


def _slots(ax: Any, mission: Mission, sd: np.ndarray) -> None:
    """Every UAV's slots (labelled by formation) and SD point, and the leader, leader frame."""
    for i, name in enumerate(mission.names):
        p = mission.slots[i]
        line = ax.plot(p[:, 0], p[:, 1], "o", label=f"{name} slots")[0]
        for j, (x, y) in enumerate(p[:, :2]):
            ax.annotate(f"F{j + 1}", (x, y), textcoords="offset points", xytext=(4, 4), fontsize=8)
        ax.plot(sd[i, 0], sd[i, 1], "*", ms=14, color=line.get_color(), label=f"{name} SD ({mission.standby})")
    ax.plot(0, 0, "k^", ms=10, label="leader")
    projected = " (3-D slots drawn as x-y)" if mission.slots.shape[2] == 3 else ""
    ax.set_xlabel("x, along the leader's velocity (m)" + projected)
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)


def _save(plt: Any, fig: Any, path: str | Path, title: str) -> None:
    """Title the figure, lay it out below the title and write it atomically."""
    if title:
        fig.suptitle(title)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    write_atomically(Path(path), lambda tmp: fig.savefig(tmp, dpi=120))
    plt.close(fig)


def _legend_outside(ax: Any) -> None:
    """The legend below the axes, off the data."""
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2, frameon=False)


def plot_mission(
    mission: Mission,
    result: MissionResult,
    path: str | Path,
    idle: tuple[np.ndarray, np.ndarray] | None = None,
) -> None:
    """Formations and SD points (leader frame), and the Delta_time histogram of each UAV and
    the formation; with ``idle = (idle_times, deltas)`` ((T,), (T, N + 1)), Delta_avgT against
    the idle time. Scenarios outside the histograms' range are counted in a note."""
    plt = _pyplot()
    panels = 3 if idle is not None else 2
    fig, axes = plt.subplots(1, panels, figsize=(6.5 * panels, 6))
    ax1, ax2 = axes[0], axes[1]
    _slots(ax1, mission, np.array([u.standby for u in result.uavs]))
    ax1.set_title("Slots and standby points (leader frame)")
    _legend_outside(ax1)
    rows = result.rows()
    styles = ["-", "--", "-.", ":"]
    any_outside = False
    for k, (name, stats) in enumerate(rows):
        outside = int(stats.histogram[0] + stats.histogram[-1])  # the underflow and overflow bins
        any_outside |= outside > 0
        label = name + (f" ({outside} outside the range)" if outside else "")
        ax2.stairs(stats.histogram[1:-1], 100 * stats.bin_edges, label=label, linestyle=styles[k % len(styles)], linewidth=1.6)
    ax2.set_xlabel(DELTA_LABEL)
    ax2.set_ylabel("scenarios per bin")
    note = " (some outside the range: see the legend)" if any_outside else ""
    ax2.set_title(f"Delta_time over {result.scenarios} scenarios{note}", fontsize=10)
    ax2.axvline(0.0, color="k", lw=0.8)
    ax2.grid(True, alpha=0.3)
    _legend_outside(ax2)
    if idle is not None:
        times, deltas = idle
        ax3 = axes[2]
        for k, name in enumerate(list(mission.names) + ["formation"]):
            ax3.plot(times, 100 * deltas[:, k], styles[k % len(styles)], marker="o", ms=3, label=name)
        if mission.idle_time is not None:
            ax3.axvline(mission.idle_time, color="k", ls=":", lw=1, label="the mission's idle time")
        ax3.set_xlabel("idle time between commands (s)")
        ax3.set_ylabel("Delta_avgT (%), mean of Delta_time")
        ax3.set_title("Finite idle time: the return to standby is cut short", fontsize=10)
        ax3.grid(True, alpha=0.3)
        _legend_outside(ax3)
    fig.tight_layout()
    write_atomically(Path(path), lambda tmp: fig.savefig(tmp, dpi=120))
    plt.close(fig)


def _leg_label(r: SwitchReport) -> str:
    frm = "SD" if r.origin == 0 else f"F{r.origin}"
    to = "SD" if r.target == 0 else f"F{r.target}"
    return f"{r.uav}: {frm} -> {to}" + ("" if r.counts else " (idle time)")


def plot_scenario(
    mission: Mission,
    standby: np.ndarray,
    reports: list[SwitchReport],
    path: str | Path,
    *,
    title: str = "",
    turns: tuple[float, float] | None = None,
) -> None:
    """Leader-frame paths of every UAV for both approaches, side by side on shared axes: slots
    and SD points (``standby``, (N, D)) marked, each leg in its own colour with its
    formations in the legend, an arrow at its end and a dot at its start; dotted legs are
    return flights in idle time. With ``turns`` = (omega_max, delay), each counted leg's
    turn-aware path (:func:`sdfast.turn_path`) is drawn thin and dashed beside it. ``title``
    names the scenario and the UAV model."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(14, 7), sharex=True, sharey=True)
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, approach in zip(axes, (1, 2)):
        _slots(ax, mission, standby)
        legs = [r for r in reports if r.approach == approach and len(r.path) > 1]
        for k, r in enumerate(legs):
            colour = cycle[(k + len(mission.names)) % len(cycle)]
            p = r.path
            ax.plot(p[:, 0], p[:, 1], "-" if r.counts else ":", lw=1.2, color=colour, label=f"{k + 1}. {_leg_label(r)}")
            ax.plot(p[0, 0], p[0, 1], ".", ms=6, color=colour)
            if turns is not None and r.counts:
                i = mission.names.index(r.uav)
                target = standby[i] if r.target == 0 else mission.slots[i, r.target - 1]
                times = np.linspace(0.0, r.turn, 400)
                ideal = turn_path(p[0], target[:2], times, leader_speed=mission.leader_speed, max_speed=mission.max_speed,
                                  omega_max=turns[0], delay=turns[1])  # fmt: skip
                ax.plot(ideal[:, 0], ideal[:, 1], "--", lw=0.7, color=colour)
            tail = p[max(0, len(p) - 8)]
            ax.annotate("", xy=(p[-1, 0], p[-1, 1]), xytext=(tail[0], tail[1]), arrowprops={"arrowstyle": "->", "color": colour})
        ax.set_aspect("equal", adjustable="box")  # shared axes: the box adjusts, not the limits
        how = "slot to slot" if approach == 1 else "via the SD points (dotted: return in idle time)"
        if turns is not None:
            how += "; dashed: turn-aware path"
        ax.set_title(f"Approach {approach}: {how}", fontsize=10)
        _legend_outside(ax)
    _save(plt, fig, path, title)


def plot_safe_paths(mission: Mission, standby: np.ndarray, switches: list[Any], path: str | Path, *,
                    title: str = "") -> None:  # fmt: skip
    """Leader-frame paths of collision-free switches (:func:`avoid_scenario`), both approaches
    side by side: each UAV's flight in its own colour, a dot where it waits out a departure
    delay, a cross at a detour's point."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(14, 7), sharex=True, sharey=True)
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, approach in zip(axes, (1, 2)):
        _slots(ax, mission, standby)
        for sw in (s for s in switches if s.approach == approach):
            plan = sw.plan
            times = np.linspace(0.0, plan.makespan, 400)
            pts = plan.positions(times)
            for i in range(len(pts)):
                colour = cycle[i % len(cycle)]
                ax.plot(pts[i, :, 0], pts[i, :, 1], "-", lw=1.1, color=colour)
                if plan.delay[i] > 0:
                    ax.plot(pts[i, 0, 0], pts[i, 0, 1], "o", ms=8, mfc="none", color=colour)
                via = plan.via[i]
                if via is not None:
                    ax.plot(via[0], via[1], "x", ms=8, color=colour)
        ax.set_aspect("equal", adjustable="box")
        how = "slot to slot" if approach == 1 else "via the SD points"
        ax.set_title(f"Approach {approach}: {how} (circles: waited; crosses: detours and holding points)", fontsize=10)
        _legend_outside(ax)
    _save(plt, fig, path, title)


def plot_sweep(result: Any, path: str | Path) -> None:
    """Delta_avgT of the formation (the last UAV to arrive) against the first varied
    parameter, one line per value of the second (the others, if any, in the labels)."""
    plt = _pyplot()
    names = result.parameters
    first, rest = names[0], names[1:]
    lines: dict[tuple[float, ...], list[tuple[float, float]]] = {}
    for point, res in zip(result.points, result.results):
        key = tuple(point[n] for n in rest)
        s = res.rows()[-1][1]
        lines.setdefault(key, []).append((point[first], np.nan if s.delta_avg is None else 100 * s.delta_avg))
    fig, ax = plt.subplots(figsize=(7, 5))
    for key, xy in lines.items():
        xs, ys = zip(*xy)
        label = ", ".join(f"{n} = {v:g}" for n, v in zip(rest, key)) or None
        ax.plot(xs, ys, marker="o", label=label)
    ax.set_xlabel(first)
    ax.set_ylabel("Delta_avgT of the formation (%)")
    ax.set_title("Mean saving of the two-stage strategy", fontsize=10)
    ax.grid(True, alpha=0.3)
    if rest:
        ax.legend(fontsize=8)
    fig.tight_layout()
    write_atomically(Path(path), lambda tmp: fig.savefig(tmp, dpi=120))
    plt.close(fig)


def plot_continuous(mission: Any, result: Any, path: str | Path) -> None:
    """A mission with slot regions or a family (:class:`sdfast.ContinuousMission`): each UAV's
    region (shaded polygon or box; Gaussians and nodes as cubature nodes sized by weight) or a
    cloud of the family's slots, the SD points and the starts (x-y, leader frame), and the
    formation's Delta_time histogram from the Monte Carlo."""
    plt = _pyplot()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(13, 6))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    if mission.family is not None:
        drawn = mission.family.sample(np.random.default_rng(mission.seed), 300)
    for i, (name, u) in enumerate(zip(mission.names, result.uavs)):
        color = colors[i % len(colors)]
        if mission.family is not None:
            ax1.plot(drawn[:, i, 0], drawn[:, i, 1], ".", ms=2, alpha=0.4, color=color, label=f"{name} slots (300 draws)")
        else:
            region = mission.regions[i]
            if region.kind in ("polygon", "box"):
                if region.kind == "polygon":
                    outline = region.parts[0]
                else:
                    (x0, y0), (x1, y1) = region.parts[0][:2], region.parts[1][:2]
                    outline = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
                ax1.fill(outline[:, 0], outline[:, 1], alpha=0.25, color=color, label=f"{name} region ({region.kind})")
            else:
                points, weights = region.cubature(1 if region.kind == "gaussian" else 0)
                ax1.scatter(points[:, 0], points[:, 1], s=2000 * weights, alpha=0.4, color=color, label=f"{name} region ({region.kind})")
        ax1.plot(*u.standby[:2], "*", ms=14, color=color, mec="k", label=f"{name} SD ({mission.standby})")
        ax1.plot(*mission.start[i, :2], "s", ms=6, color=color, mec="k")
    ax1.plot(0, 0, "k^", ms=10, label="leader (squares: starts)")
    ax1.set_xlabel("x, along the leader's velocity (m)" + (" (3-D drawn as x-y)" if mission.start.shape[1] == 3 else ""))
    ax1.set_ylabel("y (m)")
    ax1.set_aspect("equal", adjustable="datalim")
    ax1.grid(True, alpha=0.3)
    ax1.set_title("Slot regions and standby points (leader frame)")
    _legend_outside(ax1)
    f = result.formation
    ax2.stairs(f.delta_hist, 100 * f.delta_edges, fill=True, alpha=0.5, label="formation (last UAV to arrive)")
    ax2.axvline(0.0, color="k", lw=0.8)
    ax2.axvline(100 * f.delta_avg, color="r", ls="--", lw=1, label=f"Delta_avgT = {100 * f.delta_avg:.2f} %")
    below = f" ({f.delta_below} below -100 %)" if f.delta_below else ""
    ax2.set_title(f"Delta_time over {result.samples} Monte Carlo scenarios of {result.horizon} commands{below}", fontsize=10)
    ax2.set_xlabel(DELTA_LABEL)
    ax2.set_ylabel("scenarios per bin")
    ax2.grid(True, alpha=0.3)
    _legend_outside(ax2)
    fig.tight_layout()
    write_atomically(Path(path), lambda tmp: fig.savefig(tmp, dpi=120))
    plt.close(fig)


def _circle(ax: Any, centre: np.ndarray, radius: float, **style: Any) -> None:
    a = np.linspace(0.0, 2.0 * np.pi, 121)
    ax.plot(centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a), **style)


def _turning_circles(ax: Any, point: np.ndarray, heading: float, radius: float, colour: str) -> None:
    """The two circles a UAV at ``point`` flying ``heading`` turns on at its full turn rate
    (left and right of it), drawn at that instant."""
    if not np.isfinite(radius):
        return
    left = np.array([-np.sin(heading), np.cos(heading)])
    for side in (1.0, -1.0):
        _circle(ax, point[:2] + side * radius * left, radius, ls=":", lw=0.8, color=colour)


def _check_drawable(result: object) -> None:
    """A TypeError unless ``result`` is a plan or a deconfliction."""
    from .avoid import Deconfliction
    from .flight import PlanResult

    if not isinstance(result, (PlanResult, Deconfliction)):
        raise TypeError(f"result: expected an sdfast.PlanResult or sdfast.Deconfliction, got {type(result).__name__}")


def plot_plan(result: Any, path: str | Path | None = None, *, samples: int = 400, title: str = "",
              ax: Any = None) -> Any:  # fmt: skip
    """Draw a plan (:func:`sdfast.plan_switch`, one or a batch) or a deconfliction
    (:func:`sdfast.deconflict`) in the leader frame: the leader, each start (circle) and slot
    (square), the path flown, the turning circles at the start and at the slot (dotted: the
    full turn rate at the start and slot speeds), and for a deconfliction the safety distance
    around the closest pair where they come closest (dashed) and a dot where a UAV waits.

    Parameters
    ----------
    result : PlanResult or Deconfliction
    path : str or Path, optional
        A PNG file to write (whole or not at all).
    samples : int, keyword-only
        Times the paths are sampled at.
    title : str, keyword-only
        The figure's title (with ``path``).
    ax : matplotlib Axes, optional, keyword-only
        Draw into these axes instead of a new figure.

    Returns
    -------
    matplotlib Axes

    Raises
    ------
    TypeError
        ``result`` is neither a PlanResult nor a Deconfliction, or ``samples`` not an integer.
    SdfastError (a ValueError)
        ``samples`` outside [2, 10^6].
    ImportError
        matplotlib is not installed (the extra ``plot``).

    Examples
    --------
    >>> import sdfast
    >>> plan = sdfast.plan_switch([-80, 80], [-120, -120], leader_speed=15, max_speed=25, omega_max=0.5)
    >>> ax = sdfast.plot_plan(plan)
    >>> [line.get_label() for line in ax.lines if not line.get_label().startswith("_")]
    ['plan', 'leader']
    """
    _check_drawable(result)
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)):
        raise TypeError(f"samples: expected an integer, got {type(samples).__name__}")
    if not 2 <= samples <= 10**6:
        raise SdfastError(f"samples: must be in [2, 1000000], got {samples}")
    plt = _pyplot()
    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(8, 7))
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    plan_like = hasattr(result, "bound")
    end = float(np.max(result.time)) if plan_like else float(result.makespan)
    track = result.track(np.linspace(0.0, end, samples))
    pos = track.position.reshape((-1,) + track.position.shape[-2:])
    start = np.asarray(result.start, dtype=float).reshape(-1, pos.shape[-1])
    target = np.asarray(result.target, dtype=float).reshape(-1, pos.shape[-1])
    names = track.names or (tuple(f"plan {k + 1}" for k in range(len(pos))) if len(pos) > 1 else ("plan",))
    if plan_like:
        speed0 = np.broadcast_to(result.start_speed, np.shape(result.time)).reshape(-1)
        heading0 = np.broadcast_to(result.start_heading, np.shape(result.time)).reshape(-1)
        omega, slot = float(result.omega_max), float(np.min(speed0))
    else:
        speed0 = np.full(len(pos), result.start_speed)
        heading0 = np.zeros(len(pos))
        omega = result.omega_max if result.model == "aircraft" else np.inf
        slot = float(result.start_speed)
    for k in range(len(pos)):
        colour = cycle[k % len(cycle)]
        ax.plot(pos[k, :, 0], pos[k, :, 1], "-", lw=1.3, color=colour, label=names[k])
        ax.plot(*start[k, :2], "o", ms=8, mfc="none", color=colour)
        ax.plot(*target[k, :2], "s", ms=8, mfc="none", color=colour)
        _turning_circles(ax, start[k], float(heading0[k]), float(speed0[k]) / omega, colour)
        _turning_circles(ax, target[k], 0.0, slot / omega, colour)
        if not plan_like and result.delay[k] > 0:
            ax.plot(*start[k, :2], ".", ms=10, color=colour)
    if not plan_like:
        at = result.track([result.closest_time]).position[:, 0]
        for who in result.closest_pair:
            centre = np.zeros(2) if who == "leader" else at[track.names.index(who)]
            _circle(ax, centre, result.safety_distance / 2.0, ls="--", lw=1.0, color="0.3")
    ax.plot(0, 0, "k^", ms=10, label="leader")
    ax.set_xlabel("x, along the leader's velocity (m)")
    ax.set_ylabel("y, to the leader's left (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    note = "o start, square slot, dotted: turning circles at the full turn rate"
    if not plan_like:
        note += f", dashed: {result.safety_distance:g} m apart at the closest approach"
    ax.set_title(note, fontsize=9)
    ax.legend(fontsize=8, loc="best")
    if own and path is not None:
        _save(plt, fig, path, title)
    return ax
