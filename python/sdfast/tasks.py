"""A run as a plan of tasks that any executor runs (docs/model.md, "Runs in pieces"): the
tasks of :func:`sdfast.evaluate_scenarios` (:func:`plan_scenarios`), running one
(:func:`run_task`), and folding their partial statistics in task order
(:meth:`ScenarioPlan.merge`), with checkpoints (:mod:`sdfast.checkpoint`)."""

from __future__ import annotations

import concurrent.futures
import functools
import hashlib
import math
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _core
from ._validate import callback, integer, workers_count
from .checkpoint import Checkpoint
from .errors import SdfastError
from .stats import (
    DEFAULT_MAX_SCENARIOS,
    ScenarioStats,
    _problem,
    _within_limit,
    bin_edges,
    check_costs,
    check_histogram_memory,
    histogram_spec,
    stats_from_core,
)

SCENARIOS_PER_TASK: int = _core.PIECE_SCENARIOS


@dataclass(frozen=True, eq=False)
class ScenarioTask:
    """One task of a :class:`ScenarioPlan`: picklable, run by :func:`run_task`.

    Attributes
    ----------
    index : int
        Its place in the plan.
    digest : str
        The plan's digest.
    problem, costs, hist, sample, piece
        Its inputs: the problem (M, H, starts), the cost sets, the histogram, the Monte Carlo
        size and seed (None: exhaustive), and its range of command-prefix tasks or chunks.

    Examples
    --------
    >>> import sdfast
    >>> C = [[0, 2.0, 3.0], [2.0, 0, 1.0], [3.0, 1.0, 0]]
    >>> plan = sdfast.plan_scenarios(C, [1.0, 1.5, 2.0], [1, 2, 3], tasks=2)
    >>> plan.tasks[0].index, plan.tasks[0].digest == plan.digest
    (0, True)
    """

    index: int
    digest: str
    problem: tuple[int, list[int], list[int]]
    costs: tuple[np.ndarray, np.ndarray]
    hist: tuple[float, float, int]
    sample: tuple[int, int] | None
    piece: tuple[int, int]


@dataclass(frozen=True)
class PartialStats:
    """A task's statistics (plain bytes), with the task's index and its plan's digest.

    Attributes
    ----------
    index : int
    digest : str
    stats : bytes
        Every sum, extreme, count and bin of every cost set (little-endian).

    Examples
    --------
    >>> import sdfast
    >>> C = [[0, 2.0, 3.0], [2.0, 0, 1.0], [3.0, 1.0, 0]]
    >>> plan = sdfast.plan_scenarios(C, [1.0, 1.5, 2.0], [1, 2, 3], tasks=2)
    >>> part = sdfast.run_task(plan.tasks[1])
    >>> part.index, part.digest == plan.digest, isinstance(part.stats, bytes)
    (1, True, True)
    """

    index: int
    digest: str
    stats: bytes


def run_task(task: ScenarioTask, workers: int | None = None, progress: Callable[[int, int], object] | None = None) -> PartialStats:
    """Run one task (GIL released; ``workers`` caps its threads, None: every core).

    Parameters
    ----------
    task : ScenarioTask
        One of :attr:`sdfast.ScenarioPlan.tasks`.
    workers : int, optional
        Threads (None or -1: every core).
    progress : callable, optional
        ``progress(done, total)`` within the task.

    Returns
    -------
    PartialStats
        The task's statistics as bytes, for :meth:`sdfast.ScenarioPlan.merge`.

    Raises
    ------
    TypeError
        Not a ScenarioTask.
    SdfastError (a ValueError)
        A task whose inputs do not hold together (named by its index).

    Examples
    --------
    >>> import sdfast
    >>> C = [[0, 2.0, 3.0], [2.0, 0, 1.0], [3.0, 1.0, 0]]   # seconds between formations
    >>> c0 = [1.0, 1.5, 2.0]                                  # seconds from the SD point
    >>> plan = sdfast.plan_scenarios(C, c0, [1, 2, 3], tasks=2)
    >>> parts = [sdfast.run_task(t) for t in plan.tasks]
    >>> round(plan.merge(parts).delta_avg, 4)
    0.0932
    """
    if not isinstance(task, ScenarioTask):
        raise TypeError(f"task: expected a ScenarioTask, got {type(task).__name__}")
    n = workers_count(workers)
    progress = callback(progress, "progress")
    # Arrays that travelled (pickled, or as a cluster's buffers) may arrive unaligned.
    c, c0 = (np.require(a, np.float64, ["C", "A"]) for a in task.costs)
    try:
        raw = _core.run_piece(task.problem, (c, c0), task.hist, task.sample, task.piece, n, progress)
    except SdfastError as exc:
        raise SdfastError(f"task {task.index}: {exc}") from None
    return PartialStats(task.index, task.digest, raw)


@dataclass(frozen=True, eq=False)
class ScenarioPlan:
    """The tasks of one run and how to fold their results.

    ``tasks`` run in any order anywhere (:func:`run_task`); :meth:`merge` checks that every
    task's result is there exactly once and from this plan, then folds them in task order.

    Attributes
    ----------
    digest : str
        BLAKE2b of everything that defines the run.
    tasks : tuple of ScenarioTask
    scenarios : int
        Scenarios (or draws) of the run.
    exact : bool
        False for a Monte Carlo run.
    single : bool
        True for one cost set (scalar statistics).

    Examples
    --------
    >>> import sdfast
    >>> C = [[0, 2.0, 3.0], [2.0, 0, 1.0], [3.0, 1.0, 0]]
    >>> plan = sdfast.plan_scenarios(C, [1.0, 1.5, 2.0], [1, 2, 3], tasks=2)
    >>> stats = plan.run()                      # here, one task after another
    >>> round(stats.delta_avg, 4)
    0.0932
    """

    digest: str
    tasks: tuple[ScenarioTask, ...]
    scenarios: int
    exact: bool
    single: bool

    def merge(self, partials: Iterable[PartialStats]) -> ScenarioStats:
        """The run's statistics from every task's :class:`PartialStats`, in any order."""
        by_index: dict[int, PartialStats] = {}
        for p in partials:
            if not isinstance(p, PartialStats):
                raise TypeError(f"partials: expected PartialStats, got {type(p).__name__}")
            if p.digest != self.digest:
                raise SdfastError(f"partials: task {p.index} belongs to another run (digest {p.digest[:12]}..., this plan's is {self.digest[:12]}...)")
            if p.index in by_index:
                raise SdfastError(f"partials: task {p.index} is there twice")
            if not 0 <= p.index < len(self.tasks):
                raise SdfastError(f"partials: task {p.index} is not in this plan of {len(self.tasks)} tasks")
            by_index[p.index] = p
        missing = [i for i in range(len(self.tasks)) if i not in by_index]
        if missing:
            shown = ", ".join(map(str, missing[:10])) + (", ..." if len(missing) > 10 else "")
            raise SdfastError(f"partials: {len(missing)} of {len(self.tasks)} tasks missing ({shown})")
        hist = self.tasks[0].hist
        raw = _core.merge_pieces(hist, [by_index[i].stats for i in range(len(self.tasks))])
        out = stats_from_core(raw, bin_edges(hist), exact=self.exact)
        return out.select(0) if self.single else out

    def run(
        self,
        executor: Any = None,
        *,
        workers: int | None = None,
        progress: Callable[[int, int], object] | None = None,
        checkpoint: Any = None,
    ) -> ScenarioStats:
        """Every task through ``executor`` (a ``concurrent.futures`` executor,
        ``distributed.Client.get_executor()``, or any object with an order-preserving
        ``map``), or here one after another when None, then :meth:`merge`.
        ``progress(tasks done, tasks)`` after each task's result arrives.

        ``checkpoint``: a directory that keeps each finished task (see
        :class:`sdfast.checkpoint.Checkpoint`); run again with it, the finished tasks are
        skipped (and counted by ``progress`` from the start) and the result is the same bits.
        """
        progress = callback(progress, "progress")
        store, partials = self.resume(checkpoint)
        finished = {p.index for p in partials}
        todo = [t for t in self.tasks if t.index not in finished]
        if progress is not None and partials:
            progress(len(partials), len(self.tasks))
        for p in self._results(todo, executor, workers, ordered=store is None):
            partials.append(p)
            if store is not None:
                store.save(p.index, p.stats)
            if progress is not None:
                progress(len(partials), len(self.tasks))
        return self.merge(partials)

    def resume(self, checkpoint: Any) -> tuple[Checkpoint | None, list[PartialStats]]:
        """The checkpoint directory of this plan (None without one) and the tasks it holds."""
        if checkpoint is None:
            return None, []
        store = Checkpoint(checkpoint, self.digest, len(self.tasks))
        return store, [PartialStats(i, self.digest, b) for i, b in sorted(store.finished().items())]

    @staticmethod
    def _results(tasks: list[ScenarioTask], executor: Any, workers: int | None, ordered: bool) -> Iterator[PartialStats]:
        """The tasks' results, in task order, or (``ordered`` False, with an executor that
        submits) as they finish, so that a checkpoint keeps every finished task."""
        if executor is None:
            yield from (run_task(t, workers) for t in tasks)
            return
        job = functools.partial(run_task, workers=workers)
        submit, mapper = getattr(executor, "submit", None), getattr(executor, "map", None)
        if not callable(mapper) and not callable(submit):
            raise TypeError(f"executor: expected an object with an order-preserving map, got {type(executor).__name__}")
        _refuse_forking(executor)
        if ordered or not callable(submit):
            yield from mapper(job, tasks)  # type: ignore[misc]
            return
        futures = [submit(job, t) for t in tasks]
        try:
            for fut in concurrent.futures.as_completed(futures):
                yield fut.result()
        finally:
            for fut in futures:
                fut.cancel()


def _refuse_forking(executor: Any) -> None:
    """A process pool that forks: its children inherit a thread pool without its threads, and
    the first parallel call in them would wait forever."""
    context = getattr(executor, "_mp_context", None)
    if context is not None and context.get_start_method() == "fork":
        raise SdfastError(
            "executor: a process pool that forks would hang on sdfast's threads; create it with "
            "mp_context=multiprocessing.get_context('spawn') (or 'forkserver')"
        )


def _digest(problem: tuple[int, list[int], list[int]], c: np.ndarray, c0: np.ndarray, hist: tuple[float, float, int], sample: tuple[int, int] | None, per_task: int) -> str:
    h = hashlib.blake2b(digest_size=20)
    h.update(repr(("sdfast-plan-1", problem, hist, sample, per_task, c.shape, c0.shape)).encode())
    h.update(np.ascontiguousarray(c, dtype="<f8").tobytes())
    h.update(np.ascontiguousarray(c0, dtype="<f8").tobytes())
    return h.hexdigest()


def plan_scenarios(
    transition_costs: Any,
    standby_costs: Any,
    commands: Sequence[int],
    starts: Sequence[int] | None = None,
    *,
    tasks: int | None = None,
    max_scenarios: int = DEFAULT_MAX_SCENARIOS,
    sample: int | None = None,
    seed: int = 0,
    bins: int = 40,
    hist_range: tuple[float, float] = (-1.0, 1.0),
) -> ScenarioPlan:
    """The tasks of :func:`sdfast.evaluate_scenarios` with the same arguments (the others
    are as there).

    Parameters
    ----------
    tasks : int, optional, keyword-only
        About this many tasks (default: about 10^8 scenarios or draws each). Other task
        sizes give the same counts, histograms and extremes, and sums equal to rounding.

    Returns
    -------
    ScenarioPlan
        The tasks, in order, with the plan's digest.

    Raises
    ------
    TypeError, SdfastError
        As :func:`sdfast.evaluate_scenarios`; also a plan of more than 2^24 tasks.

    Examples
    --------
    >>> import sdfast
    >>> C = [[0, 2.0, 3.0], [2.0, 0, 1.0], [3.0, 1.0, 0]]   # seconds between formations
    >>> c0 = [1.0, 1.5, 2.0]                                  # seconds from the SD point
    >>> plan = sdfast.plan_scenarios(C, c0, [1, 2, 3], tasks=2)
    >>> len(plan.tasks), plan.scenarios, plan.exact
    (2, 18, True)
    """
    c, c0, single = check_costs(transition_costs, standby_costs)
    m = c.shape[1]
    h, s = _problem(commands, starts, m)
    hist = histogram_spec(bins, hist_range)
    check_histogram_memory(hist[2], c.shape[0])
    seed = integer(seed, "seed")
    if sample is not None:
        sample = integer(sample, "sample")
        if sample < 1:
            raise SdfastError(f"sample: expected a positive number of scenarios, got {sample}")
        total = sample
        mode: tuple[int, int] | None = (sample, seed % 2**64)
    else:
        total = _within_limit(h, s, max_scenarios, "max_scenarios")
        mode = None
    if tasks is None:
        per_task = SCENARIOS_PER_TASK
    else:
        wanted = integer(tasks, "tasks")
        if wanted < 1:
            raise SdfastError(f"tasks: expected a positive number of tasks, got {wanted}")
        per_task = max(1, math.ceil(total / wanted))
    problem = (m, h, s)
    pieces = _core.plan_pieces(problem, mode, min(per_task, 2**64 - 1))
    digest = _digest(problem, c, c0, hist, mode, per_task)
    return ScenarioPlan(
        digest=digest,
        tasks=tuple(ScenarioTask(i, digest, problem, (c, c0), hist, mode, piece) for i, piece in enumerate(pieces)),
        scenarios=total,
        exact=mode is None,
        single=single,
    )
