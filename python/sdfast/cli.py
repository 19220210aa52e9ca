"""The ``sdfast`` command line. Bad input exits with code 2 and one line on stderr."""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import importlib.util
import json
import math
import os
import sys
import warnings
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, NoReturn, TextIO

import numpy as np

from . import __version__, examples
from .analyses import (
    SWEEPABLE,
    MissionResult,
    SweepResult,
    delta_vs_idle,
    evaluate,
    scenario_rows,
    screen_flights,
    simulate_scenario,
    sweep,
)
from ._files import write_atomically
from ._progress import Progress
from .analyses.avoidance import avoid_scenario, mission_standby
from .analyses.collisions import leg_label
from .cli_sections import _engine, _pct, _point, print_assignment, print_beside, print_continuous, print_flown, print_realism, print_sixdof, realism_json, realism_sections
from .costs import CostModel, aircraft_model, flown_costs, hold_costs, standby_points
from .errors import InternalError, MissionError
from .continuous import ContinuousMission, evaluate_continuous
from .kinematics import GUIDANCES
from .mission import MODEL_CHOICES, STANDBY_CHOICES, Mission, is_continuous, read_mission_file
from .stats import DEFAULT_MAX_SCENARIOS, ScenarioStats, count_text
from .turn import HEADINGS


class UsageError(Exception):
    """Bad command-line input: reported in one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise UsageError(message)


def _load(mission: str) -> Mission:
    """A mission file, or a shipped mission by name (``example4``), with listed slots."""
    found = _load_any(mission)
    if isinstance(found, ContinuousMission):
        raise UsageError(f"{mission}: its slots are regions or a family; sdfast run evaluates such missions")
    return found


def _load_any(mission: str) -> Mission | ContinuousMission:
    """A mission with listed slots, or one with slot regions or a family."""
    data = read_mission_file(examples.resolve(mission))
    return ContinuousMission.from_dict(data) if is_continuous(data) else Mission.from_dict(data)


def _writable(path: str | None, flag: str) -> None:
    """Check an output path before the work starts: its folder must exist."""
    if path is None or path == "-":
        return
    folder = Path(path).resolve().parent
    if not folder.is_dir():
        raise UsageError(f"{flag}: cannot write {path} (the folder {folder} does not exist)")
    if not os.access(folder, os.W_OK):
        raise UsageError(f"{flag}: cannot write {path} (the folder {folder} is not writable)")


def print_summary(m: Mission, res: MissionResult, title: str, out: TextIO) -> None:
    starts = m.starts if m.starts is not None else tuple(range(1, m.n_formations + 1))
    accel = f"acceleration {m.acceleration:g} m/s^2" if m.acceleration else "no acceleration"
    if m.omega_max is not None:
        accel += (f", turns at most {m.omega_max:g} rad/s (radius {m.max_speed / m.omega_max:g} m at max_speed), "
                  f"{m.heading} heading, delay {m.delay:g} s")  # fmt: skip
    if m.model == "aircraft":
        low = m.leader_speed if m.min_speed is None else m.min_speed
        climb = "" if m.climb_rate is None else f", climb at most {m.climb_rate:g} m/s"
        accel += f"; priced by the aircraft model (Earth speed {low:g}-{m.max_speed:g} m/s{climb})"
    else:
        accel += "; priced by the thesis' model"
    how = f"a sample of {res.uavs[0].stats.scenarios}" if res.sampled else "all"
    print(f"{title}: {m.n_uavs} UAVs, {m.n_formations} formations, commands H = {m.commands}, starts {starts}", file=out)
    print(
        f"leader {m.leader_speed:g} m/s, followers up to {m.max_speed:g} m/s, {accel}; "
        f"standby: {m.standby}; {how} of {res.scenarios} scenarios",
        file=out,
    )
    sampled = res.sampled
    avg_width = 20 if sampled else 12
    head = (
        f"  {'':<12}{'SD position (m)':<22}{'t0 (s)':>9}{'mean tp (s)':>12}{'Delta_avgT':>{avg_width}}"
        f"{'min Delta':>11}{'max Delta':>11}{'A2 faster':>11}{'t_p = 0':>9}"
    )
    print(head, file=out)

    def row(name: str, sd: str, s: ScenarioStats) -> None:
        avg = _pct(s.delta_avg) + (f" ± {100 * s.delta_avg_se:.2f} %" if s.delta_avg_se is not None else "")
        print(
            f"  {name:<12}{sd:<22}{s.t0:>9.2f}{s.tp_mean:>12.2f}{avg:>{avg_width}}{_pct(s.delta_min):>11}"
            f"{_pct(s.delta_max):>11}{_pct(s.faster_share):>11}{s.pathological:>9}",
            file=out,
        )

    points = [_point(u.standby) for u in res.uavs] + ["(last UAV to arrive)"]
    for where, (name, stats) in zip(points, res.rows()):
        row(name, where, stats)
    se = " (± one standard error)" if sampled else ""
    print(
        f"  t0: Approach 2's mission time (two-stage, via the SD points); tp: Approach 1's (staying put).\n"
        f"  Delta_time = (tp - t0) / tp, > 0 where the two-stage strategy is faster; Delta_avgT is its mean{se}.\n"
        f"  A2 faster: share of scenarios with t0 < tp; t_p = 0: scenarios in which no command moves\n"
        f"  the UAV, left out of the Delta statistics.",
        file=out,
    )


def print_table(m: Mission, t: dict[str, np.ndarray], out: TextIO) -> None:
    """Per-scenario rows ``t`` (of :func:`sdfast.scenario_rows`) like the thesis' Tables
    3.2-3.5: t_p and Delta_time per UAV and for the formation."""
    cols = list(m.names) + ["formation"]
    width = max(8, 2 * len(m.commands))
    print(f"  {'start':>5}  {'sequence':<{width}}" + "".join(f"{c + ' tp (s)':>18}{'Delta':>10}" for c in cols), file=out)
    for i in range(len(t["start"])):
        seq = "-".join(str(x) for x in t["sequence"][i])
        cells = "".join(
            f"{t['tp'][i, k]:>18.2f}" + (f"{_pct(t['delta'][i, k]):>10}" if np.isfinite(t["delta"][i, k]) else f"{'t_p = 0':>10}")
            for k in range(len(cols))
        )
        print(f"  {t['start'][i]:>5}  {seq:<{width}}{cells}", file=out)
    print("  t0 (Approach 2, the same in every row): " + ", ".join(f"{c} {v:.3f} s" for c, v in zip(cols, t["t0"])), file=out)
    print("  tp: Approach 1's mission time; Delta = (tp - t0) / tp, > 0 where the two-stage strategy is faster.", file=out)


def rows_json(t: dict[str, np.ndarray]) -> list[dict[str, Any]]:
    """The per-scenario rows for ``--json``: start, sequence, and per column (every UAV, then
    the formation) t_p, t_0 and Delta (a fraction; null where t_p = 0)."""
    t0 = np.broadcast_to(t["t0"], t["tp"].shape)
    return [
        {
            "start": int(t["start"][i]),
            "sequence": t["sequence"][i].tolist(),
            "tp": t["tp"][i].tolist(),
            "t0": t0[i].tolist(),
            "delta": [float(d) if math.isfinite(d) else None for d in t["delta"][i]],
        }
        for i in range(len(t["start"]))
    ]


def progress_of(args: argparse.Namespace) -> Progress:
    """The run's progress display (one per command; silent unless it is running)."""
    if getattr(args, "progress", None) is None:
        args.progress = Progress()
    return args.progress


# What each engine run of a command prices, for the progress line.
PARTS = {"scenarios": "pricing the scenarios", "straight_line": "pricing the scenarios without turns",
         "flown": "pricing the flown switches' scenarios", "hold": "pricing the plans to holding their slots"}  # fmt: skip


def _evaluate(mission: Mission, args: argparse.Namespace, part: str = "scenarios", costs: CostModel | None = None) -> MissionResult:
    """One engine run of the command (``part``: its folder of ``--checkpoint``)."""
    opts = _engine(args, part)
    by_task = any(opts.get(k) is not None for k in ("executor", "checkpoint", "tasks"))
    progress = progress_of(args)
    progress.stage(PARTS.get(part, f"pricing the scenarios ({part.replace('_', ' ').replace('-', ', standby ')})"))
    return evaluate(mission, costs, progress=progress.engine("tasks" if by_task else "scenarios"), **opts)


def _evaluate_flown(mission: Mission, args: argparse.Namespace) -> MissionResult:
    """The mission priced by flying every switch (the simulator tracking each plan)."""
    if mission.model != "aircraft":
        raise UsageError('--flown: flies the aircraft model\'s plans; the mission needs model = "aircraft" (or --model aircraft)')
    progress_of(args).stage("flying every switch of the aircraft model")
    return _evaluate(mission, args, "flown", flown_costs(mission, flight_model=_flight_model(args)))


def _flight_model(args: argparse.Namespace) -> Any:
    """``--flight-model``: None (the kinematic simulator) or a 6-DOF flight model."""
    from .sixdof import flight_model

    return flight_model(getattr(args, "flight_model", None))


def print_choices(mission: Mission, results: dict[str, MissionResult], out: TextIO) -> None:
    """The standby choices side by side: SD points, t0 and Delta_avgT per UAV and formation."""
    names = list(mission.names) + ["formation"]
    print(f"  {'':<12}" + "".join(f"{c:>42}" for c in results), file=out)
    print(f"  {'':<12}" + "".join(f"{'SD position':>20}{'t0 (s)':>10}{'Delta_avgT':>12}" for _ in results), file=out)
    for i, name in enumerate(names):
        cells = ""
        for res in results.values():
            where = _point(res.uavs[i].standby) if i < len(res.uavs) else ""
            s = res.rows()[i][1]
            cells += f"{where:>20}{s.t0:>10.2f}{_pct(s.delta_avg):>12}"
        print(f"  {name:<12}{cells}", file=out)


def _with_turns(mission: Mission, args: argparse.Namespace) -> Mission:
    """The mission with the command line's --omega-max, --heading, --delay, --model and
    --safety-distance, if given."""
    keys = ("omega_max", "heading", "delay", "model", "safety_distance")
    given = {k: getattr(args, k) for k in keys if getattr(args, k, None) is not None}
    if given.get("model") == "thesis" and mission.model != "thesis":
        # The thesis' model in place of the file's aircraft model: straight flights (the
        # file's turn limits, speed floor and climb rate describe the model set aside), with
        # the command line's own turn limits if it gives them.
        mission = straight_line(mission)
    return dataclasses.replace(mission, **given) if given else mission


def straight_line(mission: Mission) -> Mission:
    """The mission without turn limits, under the thesis' model: every flight on its straight
    leader-frame line."""
    return dataclasses.replace(mission, omega_max=None, heading="matched", delay=0.0, model="thesis",
                               min_speed=None, climb_rate=None)  # fmt: skip


def print_straight_line(turning: MissionResult, straight: MissionResult, out: TextIO) -> None:
    """Delta_avgT with turn-aware and with straight-line costs, row by row."""
    title = "the same mission priced without turns, by the thesis' model (every flight on its straight leader-frame line)"
    print_beside(straight, turning, title, "turn-aware Delta_avgT", 22, out)


def _check_count(mission: Mission, args: argparse.Namespace) -> None:
    """An exhaustive run larger than --max-scenarios is refused before it starts."""
    n = mission.scenario_count
    if args.sample is None and n > args.max_scenarios:
        raise UsageError(
            f"{count_text(n)} scenarios exceed --max-scenarios {args.max_scenarios}: raise --max-scenarios, "
            "or pass --sample N for a Monte Carlo estimate"
        )


def loaded_regions(mission: ContinuousMission) -> bool:
    return mission.regions is not None


def run_continuous(mission: ContinuousMission, args: argparse.Namespace) -> None:
    """``sdfast run`` of a mission with slot regions or a family."""
    for flag, given in (("--table", args.table), ("--executor", args.executor), ("--avoid", args.avoid),
                        ("--flown", args.flown), ("--safety-distance", args.safety_distance)):  # fmt: skip
        if given:
            raise UsageError(f"{flag}: not available for a mission with slot regions or a family")
    # The aircraft model's keys from the command line, as for a listed mission.
    turns = {k: getattr(args, k) for k in ("omega_max", "heading", "delay", "model") if getattr(args, k, None) is not None}
    if turns.get("model") == "thesis" and mission.model != "thesis":
        mission = dataclasses.replace(mission, model="thesis", omega_max=None, min_speed=None, acceleration=None,
                                      delay=0.0, climb_rate=None, heading="matched")  # fmt: skip
        turns.pop("model")
    if turns:
        try:
            mission = dataclasses.replace(mission, **turns)
        except MissionError as exc:
            raise UsageError(str(exc)) from None
    allowed = ("distance", "time") if loaded_regions(mission) else ("distance", "time", "formation")
    if args.standby is not None and args.standby not in allowed:
        raise UsageError(f"--standby: a mission with {'slot regions' if loaded_regions(mission) else 'a family'} takes "
                         f"{', '.join(allowed)}, got {args.standby}")  # fmt: skip
    changes: dict[str, Any] = {"seed": args.seed}
    if args.standby is not None:
        changes["standby"] = args.standby
    if args.sample is not None:
        changes["samples"] = args.sample
    mission = dataclasses.replace(mission, **changes)
    with progress_of(args).running() as progress:
        progress.stage(f"Monte Carlo over {mission.samples:,} drawn scenarios")
        res = evaluate_continuous(mission)
    if args.json is not None:
        _write_json({"continuous": res.as_dict()}, args.json)
        if args.json == "-":
            return
    print_continuous(mission, res, Path(args.mission).name, sys.stdout)
    if args.plot:
        from .plot import plot_continuous

        plot_continuous(mission, res, args.plot)
        print(f"  plot: {args.plot}")


def run(args: argparse.Namespace) -> None:
    _writable(args.json, "--json")
    _writable(args.plot, "--plot")
    loaded = _load_any(args.mission)
    if isinstance(loaded, ContinuousMission):
        return run_continuous(loaded, args)
    mission = _with_turns(loaded, args)
    _check_count(mission, args)
    if args.avoid and mission.safety_distance is None:
        raise UsageError("--avoid: needs a safety distance (safety_distance in the mission, or --safety-distance)")
    if args.standby == "all":
        with progress_of(args).running():
            results = {c: _evaluate(dataclasses.replace(mission, standby=c), args, c) for c in STANDBY_CHOICES}
            plain = None
            if mission.omega_max is not None:
                plain = {c: _evaluate(straight_line(dataclasses.replace(mission, standby=c)), args, f"straight_line-{c}")
                         for c in STANDBY_CHOICES}  # fmt: skip
        if args.json is not None:
            doc: dict[str, Any] = {"standby": "all", "choices": {c: r.as_dict() for c, r in results.items()}}
            if plain is not None:
                doc["straight_line"] = {c: {k: v for k, v in r.as_dict().items() if k in ("uavs", "formation")}
                                        for c, r in plain.items()}  # fmt: skip
            _write_json(doc, args.json)
            if args.json == "-":
                return
        print_summary(mission, results["distance"], Path(args.mission).name, sys.stdout)
        print(file=sys.stdout)
        print("  standby choices side by side (distance: the thesis; time and formation: least expected time)")
        print_choices(mission, results, sys.stdout)
        if plain is not None:
            print("\n  the same choices priced without turns (every flight on its straight leader-frame line)")
            print_choices(mission, plain, sys.stdout)
        if any(v is not None for v in (mission.idle_time, mission.aircraft, mission.markov, mission.safety_distance)):
            print("  (idle, energy, Markov and collision sections: run with one --standby choice)")
        return
    if args.standby is not None:
        mission = dataclasses.replace(mission, standby=args.standby)
    with progress_of(args).running() as progress:
        res = _evaluate(mission, args)
        straight = None if mission.omega_max is None else _evaluate(straight_line(mission), args, "straight_line")
        flown = _evaluate_flown(mission, args) if args.flown else None
        hold = _evaluate(mission, args, "hold", hold_costs(mission)) if args.flown else None
        progress.stage("the idle, energy, Markov, assignment and collision sections")
        sections = realism_sections(mission, args)
        progress.stage("listing the scenarios")
        table = scenario_rows(mission) if args.table else None
    if args.json is not None:
        doc = {**res.as_dict(), **realism_json(sections)}
        if straight is not None:
            doc["straight_line"] = {k: v for k, v in straight.as_dict().items() if k in ("uavs", "formation")}
        if flown is not None:
            doc["flown"] = {k: v for k, v in flown.as_dict().items() if k in ("uavs", "formation")}
            assert hold is not None  # with --flown
            doc["planned_hold"] = {k: v for k, v in hold.as_dict().items() if k in ("uavs", "formation")}
        if table is not None:
            doc.update(row_columns=[*mission.names, "formation"], rows=rows_json(table))
        _write_json(doc, args.json)
        if args.json == "-":
            return
    print_summary(mission, res, Path(args.mission).name, sys.stdout)
    if straight is not None:
        print_straight_line(res, straight, sys.stdout)
    if flown is not None:
        print_flown(res, flown, sys.stdout, _flight_model(args), hold)
    print_realism(mission, sections, sys.stdout)
    if table is not None:
        print(file=sys.stdout)
        print_table(mission, table, sys.stdout)
        if "assignment" in sections:
            print_assignment(sections["assignment"], sys.stdout, switches=True)
    if args.plot:
        from .plot import plot_mission

        curve = None
        if "idle" in sections:
            top = max(float(sections["idle"].idle_needed.max()), mission.idle_time or 0.0) * 1.25
            times = np.linspace(0.0, top, 26)
            curve = (times, delta_vs_idle(mission, times, sample=args.sample, seed=args.seed))
        plot_mission(mission, res, args.plot, idle=curve)
        print(f"  plot: {args.plot}")


def _finite(doc: Any) -> Any:
    """``doc`` with every NaN or infinity as None: JSON has no such numbers."""
    if isinstance(doc, float):
        return doc if math.isfinite(doc) else None
    if isinstance(doc, dict):
        return {k: _finite(v) for k, v in doc.items()}
    if isinstance(doc, (list, tuple)):
        return [_finite(v) for v in doc]
    return doc


def _write_json(doc: dict[str, object], target: str) -> None:
    text = json.dumps(_finite(doc), indent=2, allow_nan=False)
    if target == "-":
        print(text)
        return
    try:
        write_atomically(Path(target), lambda tmp: tmp.write_text(text + "\n", encoding="utf-8"))
    except OSError as exc:
        raise UsageError(f"--json: cannot write {target} ({exc.strerror or exc})") from None


def _scenario(text: str, m: int) -> list[int]:
    try:
        values = [int(v) for v in text.split(",")]
    except ValueError:
        raise UsageError(f"--scenario: expected formation numbers separated by commas, got {text!r}") from None
    if len(values) < 2:
        raise UsageError("--scenario: expected a start and at least one command, e.g. 1,3,2,1")
    bad = [v for v in values if not 1 <= v <= m]
    if bad:
        raise UsageError(f"--scenario: formation {bad[0]} does not exist (the mission has formations 1..{m})")
    return values


def simulate(args: argparse.Namespace) -> None:
    """Fly one scenario for every UAV with both approaches; simulated against ideal times."""
    _writable(args.plot, "--plot")
    mission = _load(args.mission)
    if args.standby is not None:
        mission = dataclasses.replace(mission, standby=args.standby)
    start, *sequence = _scenario(args.scenario, mission.n_formations)
    if args.avoid:
        return simulate_avoid(mission, start, sequence, args)
    model = _flight_model(args)
    if model is not None:
        return simulate_sixdof(mission, start, sequence, model, Path(args.mission).name)
    omega = args.omega_max if args.omega_max is not None else (mission.omega_max or 0.5)
    delay = args.delay if args.delay is not None else mission.delay
    args.omega_max, args.delay = omega, delay
    with progress_of(args).running() as progress:
        progress.stage(f"flying scenario {start} | {'-'.join(map(str, sequence))}")
        reports = simulate_scenario(
            mission,
            start,
            sequence,
            omega_max=omega,
            delay=delay,
            dt=args.dt,
            arrival_radius=args.arrival_radius,
            guidance=args.guidance,
        )
    label = f"{start} | " + "-".join(map(str, sequence))
    print(f"{Path(args.mission).name}: scenario {label}; turn rate <= {args.omega_max:g} rad/s, delay {args.delay:g} s, "
          f"step {args.dt:g} s, arrival within {args.arrival_radius:g} m; standby: {mission.standby}")
    planned = (args.guidance or ("plan" if mission.model == "aircraft" else "pursuit")) == "plan"
    column = "plan (s)" if planned else "turns (s)"
    print(f"  {'UAV':<10}{'approach':>9}  {'switch':<10}{'ideal (s)':>11}{column:>10}{'simulated (s)':>15}{'extra':>9}")
    for r in reports:
        sim = f"{r.simulated:.2f}" if r.arrived else "no arrival"
        extra = f"{r.simulated - r.ideal:+.2f}" if r.arrived else "-"
        note = "" if r.counts else "  (idle time)"
        print(f"  {r.uav:<10}{r.approach:>9}  {leg_label(r.origin, r.target):<10}{r.ideal:>11.2f}{r.turn:>10.2f}{sim:>15}{extra:>9}{note}")
    if mission.safety_distance is not None:
        c = screen_flights(reports, args.dt, mission.safety_distance)
        least = f"{c.min_separation:.2f} m" if math.isfinite(c.min_separation) else "none (one UAV)"
        print(f"  simulated flights: least separation {least}; {len(c.conflicts)} legs below {c.safety_distance:g} m")
        for k in c.conflicts:
            print(f"    {k.uavs[0]} / {k.uavs[1]}: {k.leg}, approach {k.approach}: {k.separation:.2f} m")
    print()
    print(f"  {'UAV':<10}{'t_p ideal':>11}{'t_p sim':>10}{'t_0 ideal':>11}{'t_0 sim':>10}{'Delta ideal':>13}{'Delta sim':>11}")
    for name in mission.names:
        mine = [r for r in reports if r.uav == name and r.counts]
        tp = [sum(r.ideal for r in mine if r.approach == 1), sum(r.simulated for r in mine if r.approach == 1)]
        t0 = [sum(r.ideal for r in mine if r.approach == 2), sum(r.simulated for r in mine if r.approach == 2)]
        delta = [_pct((a - b) / a) if a > 0 and np.isfinite(a) and np.isfinite(b) else "-" for a, b in zip(tp, t0)]
        print(f"  {name:<10}{tp[0]:>11.2f}{tp[1]:>10.2f}{t0[0]:>11.2f}{t0[1]:>10.2f}{delta[0]:>13}{delta[1]:>11}")
    least = "plan: the aircraft model's plan time (sdfast.plan_switch)" if planned else "turns: the least time at this turn limit"
    print(f"  ideal: the times the scenario engine prices; {least}")
    print("  and delay, arriving in formation; sim: the UAV model flown under the guidance law (s).")
    if planned:
        print("  The plans are flown until the UAV holds its slot: position, slot speed and heading.")
    else:
        print(f"  Pursuit arrives within {args.arrival_radius:g} m of the slot, at any heading: a simulated time can be")
        ends = "with the leader's heading" if mission.heading == "matched" else "from any heading"
        print(f"  below the least time in formation, which ends on the slot {ends}.")
    print("  Delta = (t_p - t_0) / t_p, > 0 where the two-stage strategy is faster; idle-time legs do not count.")
    if args.plot:
        from .plot import plot_scenario

        title = f"scenario {label}; turn rate <= {args.omega_max:g} rad/s, delay {args.delay:g} s (dashed: turn-aware paths)"
        plot_scenario(mission, standby_points(mission), reports, args.plot, title=title, turns=(args.omega_max, args.delay))
        print(f"  plot: {args.plot}")


def simulate_sixdof(mission: Mission, start: int, sequence: list[int], model: Any, name: str) -> None:
    """``simulate --flight-model jsbsim[:AIRFRAME]``: every switch of the scenario flown on the
    6-DOF aircraft, all UAVs together with the leader, both approaches."""
    from .sixdof import fly_scenario

    if mission.model != "aircraft":
        raise UsageError('--flight-model: flies the aircraft model\'s plans; the mission needs model = "aircraft" (or --model aircraft)')
    kw = {k: v for k, v in aircraft_model(mission).items() if v is not None}
    rows = fly_scenario(mission.slots[..., :2], standby_points(mission)[:, :2], start, sequence, model, **kw)
    label = f"{start} | " + "-".join(map(str, sequence))
    print(f"{name}: scenario {label} flown on JSBSim's {model.airframe} (6-DOF), standby: {mission.standby}")
    print_sixdof(rows, mission.names, sys.stdout)


def simulate_avoid(mission: Mission, start: int, sequence: list[int], args: argparse.Namespace) -> None:
    """``simulate --avoid``: the scenario's collision-free plans, switch by switch."""
    if args.safety_distance is not None:
        mission = dataclasses.replace(mission, safety_distance=args.safety_distance)
    if mission.safety_distance is None:
        raise UsageError("--avoid: needs a safety distance (safety_distance in the mission, or --safety-distance)")
    switches = avoid_scenario(mission, start, sequence)
    label = f"{start} | " + "-".join(map(str, sequence))
    print(f"{Path(args.mission).name}: scenario {label}, collision-free ({mission.safety_distance:g} m from every UAV and "
          f"the leader; {'the aircraft model' if mission.model == 'aircraft' else 'straight lines'})")  # fmt: skip
    print(f"  {'approach':>9}  {'switch':<10}{'free (s)':>10}{'safe (s)':>10}{'least (m)':>11}  waits (s)")
    for sw in switches:
        p = sw.plan
        waits = ", ".join(f"{n} {d:.2f}" for n, d in zip(mission.names, p.delay) if d > 0) or "-"
        least = f"{p.min_separation:.2f}" if math.isfinite(p.min_separation) else "-"
        print(f"  {sw.approach:>9}  {leg_label(sw.origin, sw.target):<10}{p.free_makespan:>10.2f}{p.makespan:>10.2f}{least:>11}  {waits}")
    if args.plot:
        from .plot import plot_safe_paths

        sd = mission_standby(mission, standby_points(mission), float(mission.safety_distance))
        plot_safe_paths(mission, sd, switches, args.plot,
                        title=f"scenario {label}, collision-free")  # fmt: skip
        print(f"  plot: {args.plot}")


def _vary(text: str) -> tuple[str, list[float]]:
    """``NAME=a:b:n`` (n values from a to b) or ``NAME=v1,v2,...`` (``inf`` allowed)."""
    name, sep, spec = text.partition("=")
    name = name.strip()
    if not sep or not spec:
        raise UsageError(f"--vary: expected NAME=VALUES, e.g. leader_speed=3:8:11 or idle_time=30,60,inf; got {text!r}")
    if name not in SWEEPABLE:
        raise UsageError(f"--vary: {name!r} is not a number a sweep can vary (one of {', '.join(SWEEPABLE)})")
    try:
        if ":" in spec:
            lo, hi, n = spec.split(":")
            count = int(n)
            if count < 1:
                raise ValueError
            values = [float(v) for v in np.linspace(float(lo), float(hi), count)]
        else:
            values = [float(v) for v in spec.split(",")]
    except ValueError:
        raise UsageError(f"--vary: {name}: expected START:STOP:COUNT or comma-separated numbers, got {spec!r}") from None
    if any(math.isnan(v) for v in values):
        raise UsageError(f"--vary: {name}: NaN is not a value")
    return name, values


def print_sweep(m: Mission, res: SweepResult, title: str, out: TextIO) -> None:
    """One line per point: the values, the formation's t0, mean t_p and Delta_avgT, and each
    UAV's Delta_avgT."""
    print(f"{title}: {len(res.points)} points over {', '.join(res.parameters)}; the formation is ready when its last UAV arrives", file=out)
    names = list(res.parameters)
    head = "".join(f"{n:>16}" for n in names) + f"{'t0 (s)':>10}{'mean tp (s)':>13}{'Delta_avgT':>12}"
    head += "".join(f"{u + ' Delta':>16}" for u in m.names)
    print("  " + head, file=out)
    for point, r in zip(res.points, res.results):
        f = r.rows()[-1][1]
        line = "".join(f"{point[n]:>16g}" for n in names) + f"{f.t0:>10.2f}{f.tp_mean:>13.2f}{_pct(f.delta_avg):>12}"
        line += "".join(f"{_pct(u.stats.delta_avg):>16}" for u in r.uavs)
        print("  " + line, file=out)
    print("  Delta_avgT: mean of Delta_time = (tp - t0) / tp over the scenarios, > 0 where the two-stage strategy is faster.", file=out)


def sweep_command(args: argparse.Namespace) -> None:
    _writable(args.json, "--json")
    _writable(args.plot, "--plot")
    mission = _load(args.mission)
    _check_count(mission, args)
    grid: dict[str, list[float]] = {}
    for text in args.vary:
        name, values = _vary(text)
        if name in grid:
            raise UsageError(f"--vary: {name} is given twice")
        grid[name] = values
    with progress_of(args).running() as progress:
        progress.stage(f"sweeping {' x '.join(f'{len(v)} {k}' for k, v in grid.items())}")
        res = sweep(mission, grid, **_engine(args))
    if args.json is not None:
        _write_json(res.as_dict(), args.json)
        if args.json == "-":
            return
    print_sweep(mission, res, Path(args.mission).name, sys.stdout)
    if args.plot:
        from .plot import plot_sweep

        plot_sweep(res, args.plot)
        print(f"  plot: {args.plot}")


@contextlib.contextmanager
def _cluster(args: argparse.Namespace) -> Iterator[None]:
    """``--scheduler`` / ``--local-cluster``: a Dask client for the run, closed after it
    (which cancels what is still running); the tasks then go through its executor."""
    args.executor, args.task_threads = None, None
    address, processes = getattr(args, "scheduler", None), getattr(args, "local_cluster", None)
    if address is None and processes is None:
        yield
        return
    from . import dask as sdask  # the distributed extra

    if processes is not None:
        if processes < 1:
            raise UsageError(f"--local-cluster: expected at least one worker process, got {processes}")
        client = sdask.local_cluster(processes)
        args.task_threads = sdask.threads_per_task(processes)
    else:
        try:
            client = sdask.Client(address, timeout="10s")
        except (OSError, TimeoutError) as exc:
            raise UsageError(f"--scheduler: cannot reach {address} ({exc})") from None
    try:
        args.executor = client.get_executor(retries=2)
        yield
    finally:
        cluster = getattr(client, "cluster", None) if processes is not None else None
        client.close()
        if cluster is not None:
            cluster.close()


def demo() -> None:
    """The thesis' Example 4 mission with its tables, then Example 3's scenario 1 | 2-3-4-1."""
    m4 = _load("example4")
    print_summary(m4, evaluate(m4), "Thesis example 4 (section 3.2.3)", sys.stdout)
    print()
    print_table(m4, scenario_rows(m4), sys.stdout)
    print()
    m3 = _load("example3")
    sd = standby_points(m3)
    print("Thesis example 3: start 1, commands 2-3-4-1, equal weights")
    for name, accel in (("no acceleration", None), ("acceleration 3 m/s^2", 3.0)):
        t = scenario_rows(dataclasses.replace(m3, acceleration=accel))
        i = next(k for k, q in enumerate(t["sequence"]) if q.tolist() == [2, 3, 4, 1])
        for u, uav in enumerate(m3.names):
            print(
                f"  {name:<22}{uav:<8} SD {_point(sd[u]):<18} t_p {t['tp'][i, u]:8.2f} s   "
                f"t_0 {t['t0'][u]:8.2f} s   Delta_time {100 * t['delta'][i, u]:6.2f} %"
            )


def list_examples(args: argparse.Namespace) -> None:
    """The shipped missions, a line each; with --copy, copied into a folder."""
    if args.copy is not None:
        try:
            written = examples.copy(args.copy)
        except OSError as exc:
            raise UsageError(f"--copy: cannot write into {args.copy} ({exc.strerror or exc})") from None
        except ValueError as exc:
            raise UsageError(f"--copy: {str(exc).split(': ', 1)[1]}") from None
        for path in written:
            print(f"  {path}")
        return
    print("Shipped missions (sdfast run NAME uses one; sdfast examples --copy DIR copies them):")
    width = max(map(len, examples.names())) + 2
    for name in examples.names():
        print(f"  {name:<{width}}{examples.describe(name)}")


def _cluster_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument("--bins", type=int, default=40, metavar="N", help="bins of the Delta_time histograms (default 40)")
    p.add_argument("--workers", type=int, metavar="N", help="threads per engine run (default: every core; -1: every core)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--scheduler", metavar="ADDRESS", help="run the scenario tasks on a running Dask cluster (tcp://HOST:8786)")
    g.add_argument("--local-cluster", type=int, metavar="N", help="start a Dask LocalCluster of N worker processes for the run")


MISSION_HELP = "mission file (TOML), or the name of a shipped mission (see: sdfast examples)"


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="sdfast", description="Standby positions for two-stage UAV formation reconfiguration.")
    parser.add_argument("--version", action="version", version=f"sdfast {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.add_parser("demo", help="the thesis' Example 4 mission and Example 3's scenario")
    e = sub.add_parser("examples", help="list the shipped missions (example3, example4, realism, ...), or copy them")
    e.add_argument("--copy", metavar="DIR", help="copy the shipped missions into DIR")
    p = sub.add_parser("run", help="compare Approach 1 and Approach 2 over every scenario of a mission file")
    p.add_argument("mission", help=MISSION_HELP)
    p.add_argument("--table", action="store_true", help="print one row per scenario")
    p.add_argument("--json", metavar="PATH", help="write the results as JSON ('-' for stdout)")
    p.add_argument("--max-scenarios", type=int, default=DEFAULT_MAX_SCENARIOS, metavar="N", help="refuse larger exhaustive runs")
    p.add_argument("--sample", type=int, metavar="N", help="Monte Carlo over N uniform scenarios instead")
    p.add_argument("--seed", type=int, default=0, help="seed of --sample (default 0)")
    p.add_argument("--checkpoint", metavar="DIR", help="keep every finished task in DIR; run again with it to resume after a crash")
    p.add_argument("--tasks", type=int, metavar="N", help="cut each engine run into about N tasks (default: about 10^8 scenarios each)")
    p.add_argument(
        "--standby",
        choices=[*STANDBY_CHOICES, "all"],
        help="how standby points are chosen (overrides the file; 'all' compares the choices)",
    )
    p.add_argument("--plot", metavar="PATH", help="draw the formations, SD points and Delta histograms (PNG)")
    p.add_argument("--omega-max", type=float, metavar="RAD_S", help="turn-rate limit: turn-aware times (overrides the file)")
    p.add_argument("--heading", choices=HEADINGS, help="with --omega-max: arrive on the leader's heading (matched) or any (free)")
    p.add_argument("--delay", type=float, metavar="S", help="with --omega-max: actuator delay before a turn, s")
    p.add_argument("--flown", action="store_true", help="also price every switch by flying it (aircraft model): flown Delta beside planned")
    p.add_argument("--flight-model", metavar="MODEL",
                   help="with --flown: kinematic (default) or jsbsim[:AIRFRAME], a JSBSim 6-DOF aircraft (sdfast[jsbsim])")  # fmt: skip
    p.add_argument("--avoid", action="store_true", help="plan every switch without collisions (the mission's safety_distance) and price it")
    p.add_argument("--safety-distance", type=float, metavar="M", help="safety distance for collision screening and --avoid, m (overrides the file)")
    p.add_argument("--model", choices=MODEL_CHOICES, help="price flights by the thesis' model or the aircraft model (overrides the file)")
    _cluster_flags(p)
    w = sub.add_parser("sweep", help="evaluate a mission at every point of a grid of its numbers")
    w.add_argument("mission", help=MISSION_HELP)
    w.add_argument(
        "--vary",
        action="append",
        required=True,
        metavar="NAME=VALUES",
        help=f"a number to vary ({', '.join(SWEEPABLE)}): START:STOP:COUNT or v1,v2,... (inf: unset); repeat for a grid",
    )
    w.add_argument("--json", metavar="PATH", help="write the rows as JSON ('-' for stdout)")
    w.add_argument("--plot", metavar="PATH", help="draw Delta_avgT against the first parameter (PNG)")
    w.add_argument("--max-scenarios", type=int, default=DEFAULT_MAX_SCENARIOS, metavar="N", help="refuse larger exhaustive runs")
    w.add_argument("--sample", type=int, metavar="N", help="Monte Carlo over N uniform scenarios per point instead")
    w.add_argument("--seed", type=int, default=0, help="seed of --sample (default 0)")
    _cluster_flags(w)
    q = sub.add_parser("simulate", help="fly one scenario with the UAV model (turn-rate limit, delay)")
    q.add_argument("mission", help=MISSION_HELP + "; 2-D slots")
    q.add_argument("--scenario", required=True, help="start, then the commands: e.g. 1,1,3,2,1")
    q.add_argument("--omega-max", type=float, help="turn-rate limit, rad/s (default the mission's, else 0.5)")
    q.add_argument("--delay", type=float, help="actuator delay, s (default the mission's, else 0)")
    q.add_argument("--guidance", choices=GUIDANCES,
                   help="pursuit, or fly the aircraft model's plans (default for model = \"aircraft\")")  # fmt: skip
    q.add_argument("--dt", type=float, default=0.01, help="autopilot step, s (default 0.01)")
    q.add_argument("--arrival-radius", type=float, default=5.0, help="arrival distance, m (default 5)")
    q.add_argument("--standby", choices=STANDBY_CHOICES, help="how standby points are chosen (overrides the file)")
    q.add_argument("--plot", metavar="PATH", help="draw the leader-frame paths (PNG)")
    q.add_argument("--flight-model", metavar="MODEL",
                   help="kinematic (default) or jsbsim[:AIRFRAME]: fly the plans on a JSBSim 6-DOF aircraft (sdfast[jsbsim])")  # fmt: skip
    q.add_argument("--avoid", action="store_true", help="plan the scenario's switches without collisions (the safe plans, not the simulator)")
    q.add_argument("--safety-distance", type=float, metavar="M", help="with --avoid: safety distance, m (overrides the file)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    # The command line reports in its own words: numpy's warnings would come before them.
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return _main(argv)


def _needs(args: argparse.Namespace) -> None:
    """The optional packages the command line asks for, checked before any work: a missing
    one is reported at once, not after a long run."""
    wanted = [("--plot", "matplotlib", "plot")] if getattr(args, "plot", None) else []
    if getattr(args, "local_cluster", None) or getattr(args, "scheduler", None):
        wanted.append(("--local-cluster" if getattr(args, "local_cluster", None) else "--scheduler", "distributed", "distributed"))
    for flag, module, extra in wanted:
        if importlib.util.find_spec(module) is None:
            raise UsageError(f'{flag}: needs {module}, which is not installed (pip install "sdfast[{extra}]")')


def _main(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            raise UsageError("a command is required (try: sdfast demo, or sdfast --help)")
        _needs(args)
        if args.command == "demo":
            demo()
        elif args.command == "examples":
            list_examples(args)
        elif args.command == "simulate":
            simulate(args)
        elif args.command == "run":
            if args.table and args.sample is not None:
                raise UsageError("--table lists every scenario; it cannot be combined with --sample")
            if args.table and args.standby == "all":
                raise UsageError("--table shows one standby choice; pick one with --standby")
            if args.flight_model is not None and not args.flown:
                raise UsageError("--flight-model: says what flies the switches of --flown; add --flown")
            if args.plot and args.standby == "all":
                raise UsageError("--plot shows one standby choice; pick one with --standby")
            with _cluster(args):
                run(args)
        elif args.command == "sweep":
            with _cluster(args):
                sweep_command(args)
    except BrokenPipeError:
        # The reader went away (e.g. `| head`): stop quietly, as other command-line tools do.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except (UsageError, ValueError, TypeError, OSError, ImportError) as exc:
        print(f"sdfast: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("sdfast: interrupted", file=sys.stderr)
        return 130
    except InternalError as exc:
        print(f"sdfast: {exc}", file=sys.stderr)
        return 70
    return 0
