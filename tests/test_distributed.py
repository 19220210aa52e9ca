"""Runs in pieces: the same bits in-process, in a process pool and on a Dask LocalCluster;
refused partial results; worker loss; sweeps."""

import json
import multiprocessing
import os
import random
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import matplotlib.figure
import numpy as np
import pytest

import sdfast
from shared import one_error_line, run

distributed = pytest.importorskip("distributed")
import sdfast.dask  # noqa: E402

SPAWN = multiprocessing.get_context("spawn")
H = [1, 1, 2, 2, 3, 3, 4, 5, 6]  # 6 formations: 6 * 9!/8 = 272,160 scenarios


def random_costs(k=3, m=6, seed=1):
    rng = np.random.default_rng(seed)
    return rng.uniform(1.0, 30.0, (k, m, m)), rng.uniform(1.0, 30.0, (k, m))


def same_bits(a, b):
    """Every field of two ScenarioStats equal, arrays element for element."""
    da, db = a.as_dict(), b.as_dict()
    assert da.keys() == db.keys()
    for key in da:
        assert da[key] == db[key], key


@pytest.fixture(scope="module")
def client():
    c = sdfast.dask.local_cluster(2)
    yield c
    cluster = c.cluster
    c.close()
    cluster.close()


def test_in_process_pool_and_cluster_give_the_same_bits(client):
    c, c0 = random_costs()
    local = sdfast.evaluate_scenarios(c, c0, H)
    plan = sdfast.plan_scenarios(c, c0, H, tasks=7)
    assert len(plan.tasks) >= 5
    here = plan.run()
    with ProcessPoolExecutor(2, mp_context=SPAWN) as pool:
        pooled = plan.run(pool)
    clustered = sdfast.dask.run_plan(client, plan, progress=False)
    via_executor = sdfast.evaluate_scenarios(c, c0, H, executor=client.get_executor())
    same_bits(here, pooled)
    same_bits(here, clustered)
    # The default plan is the local run's: the same bits as without an executor.
    same_bits(local, via_executor)
    assert here.scenarios == sdfast.count_scenarios(H, n_formations=6) == local.scenarios


def test_completion_order_changes_nothing_and_task_sizes_only_the_rounding():
    c, c0 = random_costs(seed=2)
    plan = sdfast.plan_scenarios(c, c0, H, tasks=9)
    partials = [sdfast.run_task(t) for t in plan.tasks]
    first = plan.merge(partials)
    random.Random(4).shuffle(partials)
    same_bits(first, plan.merge(partials))
    other = sdfast.plan_scenarios(c, c0, H, tasks=2).run()
    for name in ("scenarios", "pathological", "tp_min", "tp_max", "delta_min", "delta_max", "faster_share"):
        assert np.array_equal(getattr(first, name), getattr(other, name)), name
    assert np.array_equal(first.histogram, other.histogram)
    for name in ("tp_mean", "delta_avg"):
        np.testing.assert_allclose(getattr(first, name), getattr(other, name), rtol=1e-12)


def test_monte_carlo_runs_in_pieces_too(client):
    c, c0 = random_costs(seed=3)
    local = sdfast.evaluate_scenarios(c, c0, H, sample=200_000, seed=5)
    plan = sdfast.plan_scenarios(c, c0, H, sample=200_000, seed=5)
    same_bits(local, sdfast.dask.run_plan(client, plan, progress=False))
    small = sdfast.plan_scenarios(c, c0, H, sample=200_000, seed=5, tasks=4)
    assert len(small.tasks) == 4
    assert np.array_equal(small.run().histogram, local.histogram)


def test_foreign_missing_and_duplicated_results_are_refused():
    c, c0 = random_costs(seed=6)
    plan = sdfast.plan_scenarios(c, c0, H, tasks=4)
    other = sdfast.plan_scenarios(c + 1.0, c0, H, tasks=4)
    assert plan.digest != other.digest
    partials = [sdfast.run_task(t) for t in plan.tasks]
    with pytest.raises(sdfast.SdfastError, match="another run"):
        plan.merge(partials[:-1] + [sdfast.run_task(other.tasks[-1])])
    with pytest.raises(sdfast.SdfastError, match="missing"):
        plan.merge(partials[:-1])
    with pytest.raises(sdfast.SdfastError, match="twice"):
        plan.merge(partials + partials[:1])
    with pytest.raises(TypeError, match="partials"):
        plan.merge([b"bytes"])
    with pytest.raises(TypeError, match="executor"):
        plan.run(executor=object())
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("fork")) as forking:
        with pytest.raises(sdfast.SdfastError, match="spawn"):
            plan.run(forking)
    with pytest.raises(sdfast.SdfastError, match="tasks"):
        sdfast.plan_scenarios(c, c0, H, tasks=0)


def exit_once_then_run(task, marker):
    """The first call anywhere kills its worker process; later calls run the task."""
    try:
        fd = os.open(marker, os.O_CREAT | os.O_EXCL)
    except FileExistsError:
        return sdfast.run_task(task)
    os.close(fd)
    os._exit(1)


def test_a_lost_worker_changes_nothing(client, tmp_path):
    c, c0 = random_costs(seed=7)
    plan = sdfast.plan_scenarios(c, c0, H, tasks=4)
    marker = str(tmp_path / "killed")
    futures = client.map(exit_once_then_run, plan.tasks, marker=marker, pure=False)
    partials = client.gather(futures)
    assert Path(marker).exists()
    same_bits(plan.run(), plan.merge(partials))


def test_a_failing_task_names_itself(client):
    c, c0 = random_costs(seed=8)
    plan = sdfast.plan_scenarios(c, c0, H, tasks=3)
    bad = sdfast.ScenarioTask(**{**plan.tasks[1].__dict__, "piece": (10**6, 10**6 + 1)})
    broken = sdfast.ScenarioPlan(plan.digest, (plan.tasks[0], bad, plan.tasks[2]), plan.scenarios, True, False)
    with pytest.raises(sdfast.SdfastError, match="task 1"):
        sdfast.dask.run_plan(client, broken, progress=False)


def test_mission_level_runs(client):
    m = sdfast.load_mission(sdfast.examples.resolve("example4"))
    local = sdfast.evaluate(m)
    assert sdfast.dask.evaluate_on(client, m, progress=False).as_dict() == local.as_dict()
    plan = sdfast.plan(m, tasks=3)
    assert sdfast.mission_result(m, sdfast.time_costs(m), plan.run()).as_dict()["scenarios"] == local.scenarios


@pytest.mark.slow  # processes and a cold start (CI runs it)
def test_cli_local_cluster_equals_the_in_process_run(tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert run("run", "example4", "--json", str(a)).returncode == 0
    proc = run("run", "example4", "--local-cluster", "2", "--json", str(b))
    assert proc.returncode == 0, proc.stderr
    assert a.read_text() == b.read_text()
    assert "--local-cluster" in one_error_line(run("run", "example4", "--local-cluster", "0"))


def test_sweep_rows_equal_separate_runs(tmp_path, monkeypatch):
    out = tmp_path / "sweep.json"
    proc = run("sweep", "example4", "--vary", "leader_speed=3:7:3", "--json", str(out))
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(out.read_text())
    assert doc["parameters"] == ["leader_speed"]
    text = Path(sdfast.examples.resolve("example4")).read_text()
    for row in doc["rows"]:
        mission = tmp_path / f"m{row['leader_speed']}.toml"
        mission.write_text(text.replace("leader_speed = 5.0", f"leader_speed = {row['leader_speed']}"))
        single = tmp_path / "single.json"
        assert run("run", str(mission), "--json", str(single)).returncode == 0
        alone = json.loads(single.read_text())
        assert row["formation"] == alone["formation"] and row["uavs"] == alone["uavs"]
    # The plot names its axes.
    saved, save = [], matplotlib.figure.Figure.savefig
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", lambda self, *a, **k: (saved.append(self), save(self, *a, **k)))
    m = sdfast.load_mission(sdfast.examples.resolve("example4"))
    from sdfast.plot import plot_sweep

    plot_sweep(sdfast.sweep(m, {"leader_speed": [3.0, 5.0], "max_speed": [20.0, 25.0]}), tmp_path / "s.png")
    ax = saved[0].axes[0]
    assert ax.get_xlabel() == "leader_speed" and "Delta_avgT" in ax.get_ylabel()
    assert len(ax.get_lines()) == 2
    proc = run("sweep", "example4", "--vary", "leader_speed=1,2", "--plot", str(tmp_path / "p.png"))
    assert proc.returncode == 0 and (tmp_path / "p.png").stat().st_size > 0


def test_sweep_errors_name_the_parameter():
    m = sdfast.load_mission(sdfast.examples.resolve("example4"))
    with pytest.raises(sdfast.SdfastError, match="wingspan"):
        sdfast.sweep(m, {"wingspan": [1.0]})
    with pytest.raises(sdfast.SdfastError, match="max_speed"):
        sdfast.sweep(m, {"max_speed": [4.0]})  # below the leader's speed
    with pytest.raises(TypeError, match="leader_speed"):
        sdfast.sweep(m, {"leader_speed": "fast"})
    assert "--vary" in one_error_line(run("sweep", "example4", "--vary", "leader_speed"))
    assert "twice" in one_error_line(run("sweep", "example4", "--vary", "leader_speed=1,2", "--vary", "leader_speed=3"))


def test_an_interrupt_cancels_what_is_still_running(client):
    c, c0 = random_costs(seed=9)
    plan = sdfast.plan_scenarios(c, c0, H, tasks=6)

    def stop(done, total):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sdfast.dask.run_plan(client, plan, progress=stop)
    ours = [k for k in client.futures if str(k).startswith(f"sdfast-{plan.digest[:16]}")]
    assert ours == []
