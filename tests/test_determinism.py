"""Results are bit-identical for any thread count and any ``workers``: the task plan and the
merge order depend on the problem alone. Each run is a fresh interpreter with its own
RAYON_NUM_THREADS (rayon reads it once, when its global pool starts)."""

import os
import subprocess
import sys

import numpy as np
import pytest

import sdfast

SCRIPT = r"""
import hashlib, sys
import numpy as np
import sdfast

def digest(*arrays):
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(np.asarray(a, dtype=float)).tobytes())
    return h.hexdigest()

def stats(s):
    return digest(s.t0, s.tp_mean, s.tp_min, s.tp_max, s.delta_avg, s.delta_min, s.delta_max, s.faster_share,
                  s.histogram, s.tp_mean_se if s.tp_mean_se is not None else 0.0,
                  s.delta_avg_se if s.delta_avg_se is not None else 0.0)

workers = None if sys.argv[1] == "none" else int(sys.argv[1])
rng = np.random.default_rng(11)
m = 7
c, c0, c0_matrix = rng.uniform(0, 100, (3, m, m)), rng.uniform(0, 100, (3, m)), rng.uniform(0, 100, (3, m, m))
h10 = (1, 1, 2, 2, 3, 3, 4, 5, 6, 7)
h11 = (1, 1, 2, 2, 3, 3, 4, 4, 5, 6, 7)  # above 10^7 scenarios: the run goes in chunks
out = [
    stats(sdfast.evaluate_scenarios(c, c0, h10, workers=workers)),
    stats(sdfast.evaluate_scenarios(c, c0, h11, workers=workers)),
    stats(sdfast.evaluate_scenarios(c, c0_matrix, h11, workers=workers)),
    stats(sdfast.evaluate_scenarios(c, c0, h11, sample=(1 << 22) + 1000, seed=5, workers=workers)),
]
slots = rng.uniform(-1000, 1000, (3, m, 2))
chain = sdfast.MarkovSpec(np.full((m, m), 1.0 / m), steps=6, samples=300_000, seed=2)
mission = sdfast.Mission(slots=slots, leader_speed=5.0, max_speed=20.0, commands=h10, markov=chain)
horizon = sdfast.markov_report(mission, workers=workers).formation_horizon
out.append(digest(horizon.stay_mc, horizon.per_formation_mc, horizon.delta_avg, horizon.histogram))
med = sdfast.geometric_median(rng.normal(size=(150_000, 8, 3)), rng.random((150_000, 8)), workers=workers)
out.append(digest(med.x, med.fun, med.gap, med.nit))
# Slot densities: cubature sums (the pair sum runs in parallel) and the seeded Monte Carlo.
sector = sdfast.density.polygon([[0, 0], [400, -100], [420, 0], [400, 100]])
dens = sdfast.evaluate_density(sector, start=[200.0, 0.0], horizon=5, samples=70_000, seed=3, leader_speed=5.0, max_speed=20.0)
out.append(digest(dens.t0_mean, dens.tp_mean, dens.t0_error, dens.tp_error, dens.delta_avg, dens.delta_avg_se, dens.delta_hist))
fam = sdfast.family(slots[:, 0], scale=(0.5, 2.0), rotation=(-0.3, 0.3))
f = sdfast.evaluate_family(fam, horizon=5, samples=70_000, seed=4, leader_speed=5.0, max_speed=20.0)
out.append(digest(f.t0_mean, f.t0_se, f.tp_mean, f.delta_avg, f.delta_avg_se, f.faster_share, f.delta_hist, f.standby))
# Collision-free switches: planned in parallel over switches, each one sequential.
fw = sdfast.load_mission(sdfast.examples.path("fixed_wing"))
rep = sdfast.avoidance_report(fw, 10.0)
out.append(digest(*[s.plan.delay for s in rep.switches], *[s.plan.time for s in rep.switches], rep.safe.delta_avg))
print(" ".join(out))
"""


def run(threads: int, workers: str) -> list[str]:
    env = {**os.environ, "RAYON_NUM_THREADS": str(threads)}
    proc = subprocess.run(
        [sys.executable, "-c", SCRIPT, workers], env=env, capture_output=True, text=True, timeout=600, check=True
    )
    return proc.stdout.split()


@pytest.mark.slow  # processes and a cold start (CI runs it)
def test_bits_do_not_depend_on_the_thread_count_or_workers():
    reference = run(1, "none")
    assert len(reference) == 9
    for threads, workers in ((2, "none"), (8, "none"), (2, "1"), (2, "3")):
        assert run(threads, workers) == reference, (threads, workers)


def test_the_issue_case_is_the_same_for_every_thread_count():
    # The problem of the report that found the old plan depended on the thread count.
    rng = np.random.default_rng(0)
    c, c0 = rng.uniform(0, 10, (7, 7)), rng.uniform(0, 10, 7)
    h = (1, 1, 2, 2, 3, 3, 4, 5, 6, 7)
    values = {sdfast.evaluate_scenarios(c, c0, h, workers=w).delta_avg for w in (None, 1, 2, 3, 8)}
    assert len(values) == 1
