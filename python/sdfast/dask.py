"""sdfast on a Dask cluster (``pip install "sdfast[distributed]"``).

An exhaustive run or a Monte Carlo sample is a plan of independent tasks
(:func:`sdfast.plan_scenarios`); here they run as Dask futures, with retries (a worker lost
mid-run has its tasks run again elsewhere) and a progress bar over tasks, and are folded in
task order: the result is the same, to the last bit, as the run on this machine.

Any analysis also takes ``executor=client.get_executor()`` directly; :func:`evaluate_on` adds
the futures' retries, per-task errors, cancellation on Ctrl-C and the progress bar.
"""

from __future__ import annotations

import os
import sys
import uuid
from collections.abc import Callable
from functools import partial
from typing import Any

try:
    from distributed import Client, LocalCluster, as_completed
except ImportError as exc:  # pragma: no cover - the extra is installed in CI
    raise ImportError('sdfast.dask needs dask.distributed: pip install "sdfast[distributed]"') from exc

from ._validate import integer
from .analyses.summary import MissionResult, mission_result
from .costs import CostModel, time_costs
from .errors import SdfastError
from .mission import Mission
from .stats import ScenarioStats
from .tasks import ScenarioPlan, plan_scenarios, run_task

__all__ = ["evaluate_on", "local_cluster", "run_plan", "threads_per_task"]


def threads_per_task(processes: int) -> int:
    """Threads for each task when ``processes`` workers share this machine's cores."""
    return max(1, (os.cpu_count() or 1) // max(1, processes))


def local_cluster(processes: int) -> Client:
    """A client of a new ``LocalCluster`` on this machine: ``processes`` worker processes of
    one Dask thread each (the tasks' own threads run inside)."""
    n = integer(processes, "processes")
    if n < 1:
        raise SdfastError(f"processes: expected at least one worker process, got {n}")
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None)
    return Client(cluster)


class _Bar:
    """Tasks done, on stderr when it is a terminal."""

    def __init__(self) -> None:
        self.active = sys.stderr.isatty()

    def __call__(self, done: int, total: int) -> None:
        if self.active:
            frac = done / total if total else 1.0
            sys.stderr.write(f"\r  [{'#' * int(30 * frac):<30}] {done}/{total} tasks")
            sys.stderr.flush()
            if done == total:
                sys.stderr.write("\n")


def run_plan(
    client: Any,
    plan: ScenarioPlan,
    *,
    retries: int = 2,
    workers: int | None = None,
    progress: bool | Callable[[int, int], object] = True,
    checkpoint: Any = None,
) -> ScenarioStats:
    """Every task of ``plan`` as a future on ``client``, folded in task order.

    Parameters
    ----------
    retries : int
        Times a task is run again when its worker is lost or it fails.
    workers : int, optional
        Threads per task (None: every core of its worker's machine).
    progress : bool or callable
        A bar over tasks on stderr (True), none (False), or ``progress(done, total)``.
    checkpoint : str or os.PathLike, optional
        A directory on the client's machine that keeps every finished task as it arrives (see
        :mod:`sdfast.checkpoint`): run again with it, only the missing tasks are sent, and the
        result is the same bits.
    """
    if not isinstance(plan, ScenarioPlan):
        raise TypeError(f"plan: expected a ScenarioPlan, got {type(plan).__name__}")
    retries = integer(retries, "retries", low=0)
    report = _Bar() if progress is True else (progress or None)
    if report is not None and not callable(report):
        raise TypeError(f"progress: expected a bool or a callable, got {type(progress).__name__}")
    store, partials = plan.resume(checkpoint)
    finished = {p.index for p in partials}
    todo = [t for t in plan.tasks if t.index not in finished]
    if report is not None and partials:
        report(len(partials), len(plan.tasks))
    # A fresh token per call: each call runs its tasks (the results would be the same bits).
    token = uuid.uuid4().hex[:12]
    keys = [f"sdfast-{plan.digest[:16]}-{token}-{t.index}" for t in todo]
    futures = client.map(partial(run_task, workers=workers), todo, key=keys, retries=retries, pure=False) if todo else []
    index = {f.key: t.index for f, t in zip(futures, todo)}
    try:
        for fut in as_completed(futures):
            try:
                result = fut.result()
            except (SdfastError, TypeError):
                raise
            except Exception as exc:
                raise SdfastError(f"task {index[fut.key]}: failed on the cluster ({type(exc).__name__}: {exc})") from exc
            partials.append(result)
            if store is not None:
                store.save(result.index, result.stats)
            if report is not None:
                report(len(partials), len(plan.tasks))
    except BaseException:
        client.cancel(futures)
        raise
    return plan.merge(partials)


def evaluate_on(
    client: Any,
    mission: Mission,
    costs: CostModel | None = None,
    *,
    tasks: int | None = None,
    retries: int = 2,
    workers: int | None = None,
    progress: bool | Callable[[int, int], object] = True,
    checkpoint: Any = None,
    **options: Any,
) -> MissionResult:
    """:func:`sdfast.evaluate` with its tasks on a Dask cluster (see :func:`run_plan`, and
    its ``checkpoint``).

    ``options``: ``max_scenarios``, ``sample``, ``seed``, ``bins``, ``hist_range``.
    """
    model = time_costs(mission) if costs is None else costs
    plan = plan_scenarios(model.transition, model.standby, mission.commands, mission.starts, tasks=tasks, **options)
    stats = run_plan(client, plan, retries=retries, workers=workers, progress=progress, checkpoint=checkpoint)
    return mission_result(mission, model, stats)
