"""The report sections of ``sdfast run`` beside the main summary: finite idle time, energy,
Markov commands, collision screening, slot assignment, flown switches and collision-free
reconfiguration (text and JSON)."""

from __future__ import annotations

import argparse
import functools
import math
from pathlib import Path
from collections.abc import Sequence
from typing import Any, TextIO

import numpy as np

from .analyses import (
    MissionResult,
    assignment_report,
    evaluate_energy,
    evaluate_idle,
    markov_report,
    screen_collisions,
)
from .analyses.avoidance import AvoidanceReport, avoidance_report
from .analyses.collisions import leg_label
from .continuous import ContinuousMission, ContinuousResult
from .mission import Mission


def _point(x: np.ndarray) -> str:
    return "(" + ", ".join(f"{v:.1f}" for v in x) + ")"


def _pct(v: float | None) -> str:
    return "-" if v is None else f"{100 * v:.2f} %"


def print_beside(shown: MissionResult, other: MissionResult, title: str, label: str, width: int, out: TextIO) -> None:
    """``shown``'s rows (t0, mean tp, Delta_avgT) under ``title``, with ``other``'s Delta_avgT
    beside each in a column ``label`` of ``width``."""
    print(f"\n  {title}", file=out)
    print(f"  {'':<12}{'t0 (s)':>9}{'mean tp (s)':>12}{'Delta_avgT':>12}   {label:>{width}}", file=out)
    for (name, s), (_, o) in zip(shown.rows(), other.rows()):
        print(f"  {name:<12}{s.t0:>9.2f}{s.tp_mean:>12.2f}{_pct(s.delta_avg):>12}   {_pct(o.delta_avg):>{width}}", file=out)


def print_flown(planned: MissionResult, flown: MissionResult, out: TextIO, model: Any = None,
                hold: MissionResult | None = None) -> None:  # fmt: skip
    """Delta_avgT from flown switch times, row by row, beside the planned ones (to the
    plans' ends) and, with ``hold``, the plans priced until they hold the slot (the rule
    the flights are priced by); ``model``: the 6-DOF flight model that flew them (None: the
    kinematic simulator)."""
    who = "the simulator" if model is None else f"JSBSim's {model.airframe} (6-DOF)"
    title = f"the same mission priced by flying every switch ({who} tracking each plan until it holds the slot)"
    print_beside(flown, planned, title, "planned Delta_avgT", 20, out)
    if hold is not None and hold.formation is not None and flown.formation is not None:
        s, h = flown.formation, hold.formation
        print(f"  planned until each plan holds its slot (the flights' rule): Delta_avgT {_pct(h.delta_avg)}, "
              f"flown {_pct(s.delta_avg)}", file=out)  # fmt: skip


def _engine(args: argparse.Namespace, part: str | None = None) -> dict[str, Any]:
    """The engine options of the command line: sample, limits, where the tasks run, and
    with ``--checkpoint DIR`` the checkpoint of this ``part`` of the run (``DIR/part``: each
    engine run of one command keeps its own)."""
    opts: dict[str, Any] = {
        "max_scenarios": args.max_scenarios,
        "sample": args.sample,
        "seed": args.seed,
        "executor": args.executor,
        "bins": getattr(args, "bins", 40),
        "workers": args.task_threads if getattr(args, "workers", None) is None else args.workers,
    }
    directory = getattr(args, "checkpoint", None)
    if directory is not None and part is not None:
        opts["checkpoint"] = Path(directory) / part
    if getattr(args, "tasks", None) is not None:
        opts["tasks"] = args.tasks
    return opts


def realism_sections(mission: Mission, args: argparse.Namespace) -> dict[str, Any]:
    """The sections whose inputs the mission has: idle, energy, markov, collisions."""
    out: dict[str, Any] = {}
    if mission.idle_time is not None:
        out["idle"] = evaluate_idle(mission, **_engine(args, "idle"))
    if mission.aircraft is not None:
        out["energy"] = evaluate_energy(mission, **_engine(args, "energy"))
    if mission.markov is not None:
        out["markov"] = markov_report(mission)
    if mission.safety_distance is not None:
        out["collisions"] = screen_collisions(mission)
    if mission.assignment != "fixed":
        out["assignment"] = assignment_report(mission, **_engine(args, "assignment"))
    if getattr(args, "avoid", False):
        out["avoidance"] = avoidance_report(mission)
    return out


def realism_json(sections: dict[str, Any]) -> dict[str, Any]:
    """The JSON keys of the sections present (see the README): each report's ``as_dict()``."""
    doc: dict[str, Any] = {}
    if "energy" in sections:
        doc["energy"] = sections["energy"].as_dict()["uavs"]
    if "idle" in sections:
        idle = sections["idle"].as_dict()
        doc["idle"], doc["idle_time"] = idle["entries"], idle["idle_time"]
    if "markov" in sections:
        mk = sections["markov"].as_dict()
        doc["markov"], doc["markov_model"] = mk["uavs"], mk["model"]
    if "collisions" in sections:
        doc["collisions"] = sections["collisions"].as_dict()
    if "assignment" in sections:
        doc["assignment"] = sections["assignment"].as_dict()
    if "avoidance" in sections:
        doc["avoidance"] = sections["avoidance"].as_dict()
    return doc


def print_realism(mission: Mission, sections: dict[str, Any], out: TextIO) -> None:
    """The idle, energy, Markov and collision sections, when present."""
    if "idle" in sections:
        idle = sections["idle"]
        print(f"\n  finite idle time: {idle.idle_time:g} s between commands (return flights cut short)", file=out)
        print(f"  {'':<12}{'Delta_avgT':>12}{'mean t0 (s)':>13}{'idle needed (s)':>17}", file=out)
        for name, s, need in zip(list(idle.names) + ["formation"], idle.stats, idle.idle_needed):
            print(f"  {name:<12}{_pct(s.delta_avg):>12}{s.t0:>13.2f}{need:>17.2f}", file=out)
        print("  idle needed: the longest return flight; from that idle time on, Delta_avgT is the long-idle one.", file=out)
    if "energy" in sections:
        rs = mission.return_speed
        how = "optimal speed" if rs == "optimal" else f"{mission.max_speed if rs is None else rs:g} m/s"
        print(f"\n  energy (eq. 3.21; idle {mission.idle_time:g} s, return flights at {how})", file=out)
        print(
            f"  {'':<12}{'A1 mean (kJ)':>14}{'A2 mean (kJ)':>14}{'Delta_avgP':>12}{'min Delta':>11}{'max Delta':>11}"
            f"{'A2 less':>9}",
            file=out,
        )
        for e in sections["energy"].uavs:
            print(
                f"  {e.name:<12}{e.approach1_mean / 1e3:>14.2f}{e.approach2_mean / 1e3:>14.2f}{_pct(e.delta_avg):>12}"
                f"{_pct(e.delta_min):>11}{_pct(e.delta_max):>11}{_pct(e.less_share):>9}",
                file=out,
            )
        print("  A1, A2: energy per scenario of each approach; Delta_power = (E1 - E2) / E1, > 0 where the", file=out)
        print("  two-stage strategy uses less; A2 less: share of scenarios where it does.", file=out)
    if "markov" in sections:
        mk = sections["markov"]
        pi = ", ".join(f"{p:.3f}" for p in mk.stationary)
        print(f"\n  Markov commands: stationary distribution ({pi}); SD points minimize {mk.objective}", file=out)
        print(f"  {'':<12}{'stay (s)':>10}{'one SD (s)':>12}{'SD per formation (s)':>22}   expected per command", file=out)
        for u in mk.uavs:
            print(f"  {u.name:<12}{u.stay:>10.2f}{u.single:>12.2f}{u.per_formation:>22.2f}", file=out)
        if mk.objective == "distance":
            print("  (the points minimize expected distance, so on time an SD point per formation can lose to one SD", file=out)
            print("  point; standby = \"time\" makes them minimize time)", file=out)
        spec = mission.markov
        if spec is not None and spec.steps is not None:
            print(f"  horizon: {spec.steps} commands from formation {spec.start}, {spec.samples} chains", file=out)
            print(f"  {'':<12}{'stay (s)':>10}{'one SD (s)':>12}{'per formation (s)':>19}{'Delta_time':>22}", file=out)
            rows = [(u.name, u.horizon) for u in mk.uavs] + [("formation", mk.formation_horizon)]
            for name, h in rows:
                assert h is not None
                delta = f"{_pct(h.delta_avg)} ± {100 * (h.delta_avg_se or 0):.2f} %"
                print(f"  {name:<12}{h.stay:>10.2f}{h.single:>12.2f}{h.per_formation:>19.2f}{delta:>22}", file=out)
            print("  expected seconds over the horizon; Delta_time (SD per formation, Monte Carlo ± one standard error)", file=out)
    if "collisions" in sections:
        c = sections["collisions"]
        least = f"{c.min_separation:.2f} m" if math.isfinite(c.min_separation) else "none (one UAV)"
        print(
            f"\n  collision screening: safety distance {c.safety_distance:g} m, {c.switches} switches; "
            f"least separation {least}; {len(c.conflicts)} below",
            file=out,
        )
        if c.by_objective is not None:
            counts = ", ".join(f"{v} with {k}" for k, v in c.by_objective.items())
            print(f"  assigned flights (interchangeable UAVs; UAV i: the one in slot i of the origin): {counts}", file=out)
        for k in c.conflicts[:20]:
            print(f"    {k.uavs[0]} / {k.uavs[1]}: {k.leg}, approach {k.approach}: {k.separation:.2f} m", file=out)
        if len(c.conflicts) > 20:
            print(f"    ... {len(c.conflicts) - 20} more (see --json)", file=out)
        if c.conflicts and "avoidance" not in sections:
            print("  --avoid plans every switch without them (departure delays, slower plans, detours)", file=out)
    if "assignment" in sections:
        print_assignment(sections["assignment"], out)
    if "avoidance" in sections:
        print_avoidance(sections["avoidance"], out)


def print_assignment(rep: Any, out: TextIO, switches: bool = False) -> None:
    """The formation with interchangeable UAVs beside fixed slots; with ``switches``, who
    takes which slot in every switch."""
    print(f"\n  interchangeable UAVs: every switch assigned for the least {rep.objective}", file=out)
    print(f"  {'formation':<22}{'t0 (s)':>9}{'mean tp (s)':>12}{'Delta_avgT':>12}{'A2 faster':>11}", file=out)
    for label, s in (("fixed slots", rep.fixed), (f"assigned ({rep.objective})", rep.formation)):
        print(f"  {label:<22}{s.t0:>9.2f}{s.tp_mean:>12.2f}{_pct(s.delta_avg):>12}{_pct(s.faster_share):>11}", file=out)
    points = ", ".join(_point(p) for p in rep.standby)
    print(f"  standby set (m): {points}", file=out)
    if switches:
        print(f"  {'switch':<10}{'makespan (s)':>14}  slot k of the first formation -> slot of the second", file=out)
        for sw in rep.switches:
            moves = ", ".join(f"{k + 1}->{int(j) + 1}" for k, j in enumerate(sw.perm))
            print(f"  {f'{sw.origin} -> {sw.target}':<10}{sw.makespan:>14.2f}  {moves}", file=out)


def print_avoidance(rep: AvoidanceReport, out: TextIO) -> None:
    """The formation with collision-free switches beside the free ones, and the switches
    that had to wait or detour."""
    least = f"{rep.min_separation:.2f} m" if math.isfinite(rep.min_separation) else "none (one UAV)"
    margin = max((sw.plan.tracking_margin for sw in rep.switches), default=0.0)
    planned = f" (planned with a {margin:g} m tracking margin)" if margin > 0 else ""
    print(f"\n  collision-free reconfiguration: safety distance {rep.safety_distance:g} m{planned} from every UAV and the "
          f"leader, {len(rep.switches)} switches planned; least separation {least}", file=out)  # fmt: skip
    print(f"  {'formation':<22}{'t0 (s)':>9}{'mean tp (s)':>12}{'Delta_avgT':>12}{'A2 faster':>11}", file=out)
    for label, s in (("without avoidance", rep.free), ("with avoidance", rep.safe)):
        print(f"  {label:<22}{s.t0:>9.2f}{s.tp_mean:>12.2f}{_pct(s.delta_avg):>12}{_pct(s.faster_share):>11}", file=out)
    slowed = [sw for sw in rep.switches if sw.plan.makespan > sw.plan.free_makespan + 1e-9]
    print(f"  {len(slowed)} of {len(rep.switches)} switches are slower with avoidance (the slowest first):", file=out)

    for sw in sorted(slowed, key=lambda sw: sw.plan.free_makespan - sw.plan.makespan)[:5]:
        p = sw.plan
        waits = int(np.sum(p.delay > 0))
        detours = sum(v is not None for v in p.via)
        print(f"    {leg_label(sw.origin, sw.target)}, approach {sw.approach}: makespan {p.free_makespan:.2f} -> "
              f"{p.makespan:.2f} s ({waits} waited, {detours} detoured or stepped aside)", file=out)  # fmt: skip


def print_sixdof(rows: list[dict[str, Any]], names: Sequence[str], out: TextIO) -> None:
    """The switches of a scenario flown on the 6-DOF model (:func:`sdfast.sixdof.fly_scenario`),
    per UAV, and the scenario's times and Delta per UAV, planned and flown."""
    write = functools.partial(print, file=out)
    write(f"  {'UAV':<10}{'approach':>9}  {'switch':<10}{'plan (s)':>9}{'holds (s)':>10}{'flown (s)':>10}"
          f"{'track (m)':>10}{'to leader (m)':>14}")  # fmt: skip
    sums = {name: [0.0, 0.0, 0.0, 0.0] for name in names}
    for row in rows:
        f = row["flight"]
        frm = "SD" if row["origin"] == 0 else str(row["origin"])
        for j, name in enumerate(names):
            flown = f"{f.arrival_time[j]:.2f}" if math.isfinite(f.arrival_time[j]) else "no hold"
            write(f"  {name:<10}{row['approach']:>9}  {frm + ' -> ' + str(row['target']):<10}{f.plan_time[j]:>9.2f}"
                  f"{f.planned_hold[j]:>10.2f}{flown:>10}{f.tracking_error[j]:>10.2f}{f.leader_separation[j]:>14.2f}")  # fmt: skip
            k = 0 if row["approach"] == 1 else 2
            sums[name][k] += f.plan_time[j]
            sums[name][k + 1] += f.arrival_time[j]
        sep = f"{f.separation:.2f} m" if math.isfinite(f.separation) else "none (one UAV)"
        write(f"  {'':<10}{row['approach']:>9}  {frm + ' -> ' + str(row['target']):<10}least separation {sep}, "
              f"wall {f.wall_time:.2f} s")  # fmt: skip
    write()
    write(f"  {'UAV':<10}{'t_p plan':>10}{'t_p flown':>10}{'t_0 plan':>10}{'t_0 flown':>10}{'Delta plan':>12}{'Delta flown':>12}")
    for name, (tp, tpf, t0, t0f) in sums.items():
        d = [_pct((a - b) / a) if a > 0 and math.isfinite(a) and math.isfinite(b) else "-" for a, b in ((tp, t0), (tpf, t0f))]
        write(f"  {name:<10}{tp:>10.2f}{tpf:>10.2f}{t0:>10.2f}{t0f:>10.2f}{d[0]:>12}{d[1]:>12}")
    write("  plan: the plan's time; holds: when the plan itself holds the slot (1 m, 0.5 m/s, 0.1 rad for 1 s);")
    write("  flown: when the 6-DOF aircraft holds it; track: largest distance to the plan while it is flown (s, m).")


def _pm(value: float, error: float, unit: str = "", scale: float = 1.0) -> str:
    """``value ± error`` (``-`` for an undefined value)."""
    if not math.isfinite(value):
        return "-"
    return f"{scale * value:.2f} ± {scale * error:.2f}{unit}"


def print_continuous(m: ContinuousMission, res: ContinuousResult, title: str, out: TextIO) -> None:
    """Standby points and expected savings of a mission with slot regions or a family."""
    how = "regions (independently per UAV)" if res.kind == "regions" else "a formation family (all UAVs at once)"
    print(f"{title}: {m.n_uavs} UAVs, slots drawn from {how}, every command an independent draw; horizon {m.horizon} commands", file=out)
    aircraft = m.model == "aircraft"
    priced = ""
    if aircraft:
        low = m.leader_speed if m.min_speed is None else m.min_speed
        priced = (f"; priced by the aircraft model (Earth speed {low:g}-{m.max_speed:g} m/s, turn rate "
                  f"{m.omega_max:g} rad/s, heading {m.heading}; {res.switches} distinct switches planned)")  # fmt: skip
    print(
        f"leader {m.leader_speed:g} m/s, followers up to {m.max_speed:g} m/s; standby: {m.standby}; "
        f"Monte Carlo of {m.samples} scenarios (seed {m.seed}){priced}",
        file=out,
    )
    print(f"  {'':<12}{'SD position (m)':<22}{'SD error':>10}{'E t0 (s)':>18}{'E tp (s)':>18}{'Delta_avgT':>20}{'A2 faster':>20}", file=out)
    rows = [(u.name, _point(u.standby), f"{u.standby_error:.2g}", u) for u in res.uavs]
    for name, where, err, r in [*rows, ("formation", "(last UAV to arrive)", "", res.formation)]:
        print(
            f"  {name:<12}{where:<22}{err:>10}{_pm(r.t0_mean, r.t0_error):>18}{_pm(r.tp_mean, r.tp_error):>18}"
            f"{_pm(r.delta_avg, r.delta_avg_se, ' %', 100):>20}{_pm(r.faster_share, r.faster_share_se, ' %', 100):>20}",
            file=out,
        )
    exact = "UAV rows: exact expectations by cubature ± their error estimates; " if res.kind == "regions" and not aircraft else ""
    sd_error = "the cubature error of its objective" if res.kind == "regions" else "the standard error of its sample-average objective"
    if aircraft and m.standby != "distance":
        sd_error = "the change of its expected plan time from the nodes it was fitted on to finer ones"
    print(
        f"  E t0: Approach 2's expected mission time (via the SD points); E tp: Approach 1's (staying put).\n"
        f"  {exact}Monte Carlo rows ± one standard error. SD error: {sd_error}.\n"
        f"  Delta_avgT: mean of Delta_time = 1 - t0/tp; A2 faster: share of scenarios with t0 < tp.",
        file=out,
    )
