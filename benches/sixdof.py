"""sdfast's plans flown on JSBSim's 6-DOF aircraft (needs sdfast[jsbsim]): the identified
envelopes of the J3Cub and the c172p; the tracking error and flown against planned time of
random formation-scale switches inside the J3Cub's identified envelope and outside it (the
envelope the kinematic model alone would allow); deconflicted switches of the j3cub mission
flown (the separations kept); the j3cub mission's formation Delta_avgT planned, flown on the
kinematic model and on the 6-DOF model; and the wall times.
Run: python benches/sixdof.py [switches]   (writes benches/results/sixdof.json)"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

import sdfast
import sdfast.envelope as envelope
import sdfast.sixdof as sixdof

# The j3cub mission's envelope (python/sdfast/data/j3cub.toml): inside the identified one.
CUB = dict(leader_speed=30.0, min_speed=26.0, max_speed=35.0, acceleration=0.2, omega_max=0.12, delay=0.6)
# What the kinematic model alone would accept for a J3Cub: faster turns and speed changes, a
# short delay (each flown on the same autopilot).
OUTSIDE = {
    "omega 0.25, accel 0.6, delay 0.2": dict(leader_speed=27.0, min_speed=24.0, max_speed=35.0, acceleration=0.6,
                                             omega_max=0.25, delay=0.2),
    "omega 0.15, accel 0.6, delay 0.2": dict(leader_speed=27.0, min_speed=24.0, max_speed=35.0, acceleration=0.6,
                                             omega_max=0.15, delay=0.2),
    "omega 0.25, accel 0.2, delay 0.6": dict(leader_speed=30.0, min_speed=26.0, max_speed=35.0, acceleration=0.2,
                                             omega_max=0.25, delay=0.6),
}  # fmt: skip


def switches(rng: np.random.Generator, count: int, scale: float = 50.0) -> tuple[np.ndarray, np.ndarray]:
    """Formation-scale switches: start and target uniform in the square of +-scale m."""
    return rng.uniform(-scale, scale, (count, 2)), rng.uniform(-scale, scale, (count, 2))


def formation(rng: np.random.Generator, n: int, spacing: float = 50.0) -> np.ndarray:
    """n slots on a grid of ``spacing`` behind and beside the leader (never on it), as the
    avoidance bench's formations."""
    side = int(np.ceil(np.sqrt(n))) + 2
    cells = [(i, j) for i in range(side) for j in range(-side, side + 1) if (i, j) != (0, 0)]
    pick = rng.choice(len(cells), n, replace=False)
    return np.array([[-spacing * cells[k][0], spacing * cells[k][1]] for k in pick])


def flown_stats(model: dict, a: np.ndarray, b: np.ndarray) -> dict:
    """Fly each switch alone with the leader: tracking error, flown against planned."""
    track, late, within, ratio, walls, alt = [], [], [], [], [], []
    for s, t in zip(a, b):
        r = sixdof.fly_switch(s, t, **model)
        track.append(float(r.tracking_error[0]))
        alt.append(float(r.altitude_error[0]))
        dt = float(r.arrival_time[0] - r.planned_hold[0])
        late.append(dt)
        within.append(bool(abs(dt) <= 0.02 * r.planned_hold[0] + 0.5))
        ratio.append(float(r.arrival_time[0] / r.plan_time[0]) if r.plan_time[0] > 0 else 1.0)
        walls.append(r.wall_time)
    q = [50, 95, 100]
    finite = np.isfinite(late)
    return {
        "tracking_error_m": dict(zip(("median", "p95", "max"), np.percentile(track, q).round(2).tolist())),
        "altitude_error_m_max": round(max(alt), 2),
        "share_within_2m": round(float(np.mean(np.array(track) <= 2.0)), 3),
        "held": round(float(np.mean(finite)), 3),
        "flown_minus_planned_hold_s": dict(zip(("p5", "median", "p95"), np.percentile(np.array(late)[finite], [5, 50, 95]).round(2).tolist())) if finite.any() else None,
        "share_within_2pct_0.5s": round(float(np.mean(within)), 3),
        "flown_over_plan_time": dict(zip(("p5", "median", "p95"), np.percentile(np.array(ratio)[finite], [5, 50, 95]).round(3).tolist())) if finite.any() else None,
        "wall_s_median": round(float(np.median(walls)), 3),
    }  # fmt: skip


def main() -> None:
    count = int(sys.argv[1]) if len(sys.argv) > 1 else 40
    rng = np.random.default_rng(40)
    out: dict = {"switches": count}
    for airframe in ("J3Cub", "c172p"):
        t0 = time.perf_counter()
        env = envelope.identify(airframe, points=8)
        out[f"envelope_{airframe}"] = {
            "trim_range": env.trim_range, "speeds": env.speeds.round(2).tolist(), "gain": env.gain.round(3).tolist(),
            "loss": env.loss.round(3).tolist(), "turn_gain": env.turn_gain.round(3).tolist(),
            "turn_loss": env.turn_loss.round(3).tolist(), "sustained_turn": env.sustained_turn.round(3).tolist(),
            "climb": env.climb.round(2).tolist(), "turn_response": {k: round(v, 3) for k, v in env.turn_response.items()},
            "model": env.model, "wall_s": round(time.perf_counter() - t0, 1),
        }  # fmt: skip
        print(airframe, json.dumps(out[f"envelope_{airframe}"]["model"]), flush=True)
    # The J3Cub's turn response at 30 m/s against the size of the turn: a rate-limited roll.
    out["turn_response_J3Cub_30"] = {f"{w:g}": {k: round(v, 3) for k, v in envelope._turn_response("J3Cub", 30.0, 300.0, w).items()}
                                     for w in (0.07, 0.14, 0.25, 0.35)}  # fmt: skip
    print("turn response", json.dumps(out["turn_response_J3Cub_30"]), flush=True)
    a, b = switches(rng, count)
    out["inside_cub"] = flown_stats(CUB, a, b)
    print("inside", json.dumps(out["inside_cub"]), flush=True)
    identified = {k: v for k, v in out["envelope_J3Cub"]["model"].items() if k != "climb_rate"}
    out["identified_J3Cub"] = flown_stats(identified, a, b)
    print("identified", json.dumps(out["identified_J3Cub"]), flush=True)
    for name, model in OUTSIDE.items():
        out[f"outside {name}"] = flown_stats(model, a[: count // 2], b[: count // 2])
        print("outside", name, json.dumps(out[f"outside {name}"]), flush=True)
    mission = sdfast.load_mission(sdfast.examples.path("j3cub"))
    slots = mission.slots[..., :2]
    four = [sixdof.fly_switch(slots[:, i], slots[:, j], **CUB) for i in range(5) for j in range(5) if i != j]
    out["formation_switch_4_uavs"] = {
        "wall_s": dict(zip(("median", "max"), [round(float(np.median([f.wall_time for f in four])), 3), round(max(f.wall_time for f in four), 3)])),
        "tracking_error_m_max": round(max(float(f.tracking_error.max()) for f in four), 2),
        "least_separation_m": round(min(f.separation for f in four), 2),
        "least_leader_separation_m": round(min(float(f.leader_separation.min()) for f in four), 2),
    }  # fmt: skip
    print("formation switches", json.dumps(out["formation_switch_4_uavs"]), flush=True)
    safe = []
    for safety, margin in ((10.0, 2.0), (10.0, 0.0)):
        for i in range(5):
            for j in range(5):
                if i == j:
                    continue
                plan = sdfast.deconflict(slots[:, i], slots[:, j], safety_distance=safety, tracking_margin=margin / 2, **CUB)
                f = sixdof.fly_deconfliction(plan, min_speed=CUB["min_speed"])
                safe.append({"safety": safety, "margin": margin, "planned": round(plan.min_separation, 2),
                             "flown": round(min(f.separation, float(f.leader_separation.min())), 2),
                             "track": round(float(f.tracking_error.max()), 2)})  # fmt: skip
    # Random 5-UAV switches between formations on a 50 m grid, as the avoidance bench's.
    grid, refused = [], 0
    while len(grid) < 10:
        try:
            plan = sdfast.deconflict(formation(rng, 5), formation(rng, 5), safety_distance=10.0, tracking_margin=1.0, **CUB)
        except sdfast.SdfastError:  # a path through another UAV's start or target
            refused += 1
            continue
        f = sixdof.fly_deconfliction(plan, min_speed=CUB["min_speed"])
        grid.append({"planned": plan.min_separation, "flown": min(f.separation, float(f.leader_separation.min())),
                     "track": float(f.tracking_error.max())})  # fmt: skip
    out["deconflicted_random_5_uavs_margin_2"] = {
        "least_flown_separation_m": round(min(g["flown"] for g in grid), 2),
        "largest_loss_m": round(max(g["planned"] - g["flown"] for g in grid), 2),
        "tracking_error_m_max": round(max(g["track"] for g in grid), 2), "switches": len(grid),
        "refused_by_the_planner": refused,
    }  # fmt: skip
    print("deconflicted random", json.dumps(out["deconflicted_random_5_uavs_margin_2"]), flush=True)
    for margin in (2.0, 0.0):
        rows = [s for s in safe if s["margin"] == margin]
        out[f"deconflicted_margin_{margin:g}"] = {
            "least_flown_separation_m": min(s["flown"] for s in rows),
            "least_planned_separation_m": min(s["planned"] for s in rows),
            "largest_loss_m": round(max(s["planned"] - s["flown"] for s in rows), 2),
            "tracking_error_m_max": max(s["track"] for s in rows), "switches": len(rows),
        }  # fmt: skip
        print("deconflicted", margin, json.dumps(out[f"deconflicted_margin_{margin:g}"]), flush=True)
    planned = sdfast.evaluate(mission).formation.delta_avg
    hold = sdfast.evaluate(mission, sdfast.hold_costs(mission)).formation.delta_avg
    kinematic = sdfast.evaluate(mission, sdfast.flown_costs(mission)).formation.delta_avg
    t0 = time.perf_counter()
    costs = sdfast.flown_costs(mission, flight_model="jsbsim:J3Cub")
    wall = time.perf_counter() - t0
    flown = sdfast.evaluate(mission, costs).formation.delta_avg
    out["cub_mission"] = {"delta_avg_planned": round(planned, 4), "delta_avg_planned_hold": round(hold, 4),
                          "delta_avg_flown_kinematic": round(kinematic, 4),
                          "delta_avg_flown_6dof": round(flown, 4), "flown_costs_wall_s": round(wall, 1),
                          "formation_switches": mission.n_formations ** 2,
                          "uavs": len(mission.names)}  # fmt: skip
    print("j3cub mission", json.dumps(out["cub_mission"]), flush=True)
    path = Path(__file__).parent / "results" / "sixdof.json"
    path.write_text(json.dumps(out, indent=1) + "\n", encoding="utf-8")
    print("wrote", path)


if __name__ == "__main__":
    main()
