"""Short text reprs of plans and deconflictions: what a user reads at a prompt, with units
(the HTML reprs of Jupyter stay as they are)."""

from __future__ import annotations

from collections import Counter
from typing import Any

import numpy as np

#: Pieces of a plan shown one a row; a plan has at most 16.
PIECE_HEAD = f"  {'piece':<7}{'turn (rad/s)':>13}{'speed change (m/s^2)':>22}{'climb (m/s)':>13}{'duration (s)':>14}"


def _point(p: Any) -> str:
    return "(" + ", ".join(f"{v:.1f}" for v in np.asarray(p, dtype=float).reshape(-1)) + ")"


def pieces_text(segments: np.ndarray) -> list[str]:
    """The rows of a plan's used pieces in flight order (a piece of no duration is a jump of
    the speed, without an acceleration limit)."""
    rows = []
    for k, (w, a, c, dur) in enumerate(np.asarray(segments, dtype=float)):
        if k > 0 and dur == 0 and w == 0 and a == 0 and c == 0:
            continue  # padding
        name = f"{k + 1}" + (" jump" if dur == 0 else "")
        rows.append(f"  {name:<7}{w:>13.3f}{a:>22.3f}{c:>13.3f}{dur:>14.3f}")
    return rows


def plan_text(p: Any) -> str:
    """A :class:`sdfast.flight.PlanResult`: one plan as its time and pieces, a batch as the
    spread of its times and its words."""
    time = np.asarray(p.time, dtype=float)
    if time.ndim == 0:
        head = (f"PlanResult: {float(time):.3f} s until the UAV holds its slot (bound {float(p.bound):.3f} s, "
                f"gap {float(p.gap):.3f} s), word {p.word}; from {float(p.start_speed):.2f} m/s, "
                f"heading {float(p.start_heading):.3f} rad")  # fmt: skip
        return "\n".join([head, PIECE_HEAD, *pieces_text(p.segments)])
    words = Counter(np.asarray(p.word).reshape(-1).tolist())
    shown = ", ".join(f"{w} x{n}" for w, n in words.most_common(6)) + (", ..." if len(words) > 6 else "")
    gap = np.asarray(p.gap, dtype=float)
    return (f"PlanResult of {time.size} plans, shape {time.shape}: time {time.min():.3f}-{time.max():.3f} s "
            f"(mean {time.mean():.3f} s), gap up to {gap.max():.3f} s; words {shown}")  # fmt: skip


def deconfliction_text(d: Any) -> str:
    """A :class:`sdfast.Deconfliction`: the switch in two lines, then a row per UAV."""
    n = len(d.names)
    model = "aircraft model" if d.model == "aircraft" else "straight lines"
    pair = " / ".join(map(str, d.closest_pair))
    lines = [
        f"Deconfliction of {n} UAVs ({model}), safety distance {d.safety_distance:g} m"
        + (f" (planned {d.safety_distance + 2 * d.tracking_margin:g} m: a {d.tracking_margin:g} m tracking margin)"
           if d.tracking_margin > 0 else ""),
        f"  makespan {d.makespan:.2f} s ({d.free_makespan:.2f} s if all left at once); least separation "
        f"{d.min_separation:.2f} m, {pair} at {d.closest_time:.2f} s",
    ]
    width = max(len(s) for s in (*d.names, "UAV"))
    cells = [(_point(d.start[i]), _point(d.target[i])) for i in range(n)]
    pw = max(len(c) for pair_ in cells for c in pair_)
    word = d.model == "aircraft"
    head = (f"  {'UAV':<{width}}  {'start (m)':<{pw}}  {'target (m)':<{pw}}{'delay (s)':>10}{'flight (s)':>11}"
            f"{'arrival (s)':>12}{'  word' if word else ''}  waited for")  # fmt: skip
    lines.append(head)
    for i, name in enumerate(d.names):
        start, target = cells[i]
        waited = "-" if d.waited_for[i] is None else str(d.waited_for[i])
        detour = "" if d.via[i] is None else f"; via {_point(d.via[i])} m"
        w = f"  {d.word[i]:<4}" if word and d.word is not None else ""
        lines.append(f"  {name:<{width}}  {start:<{pw}}  {target:<{pw}}{d.delay[i]:>10.2f}{d.time[i]:>11.2f}"
                     f"{d.arrival[i]:>12.2f}{w}  {waited}{detour}")  # fmt: skip
    return "\n".join(lines)
