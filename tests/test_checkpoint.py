"""Checkpointed runs: killed with SIGKILL partway (a thread pool in the process, and a Dask
LocalCluster), resumed from the same directory, and compared byte for byte with an
uninterrupted run's JSON; the checkpoint's refusals."""

import json
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import sdfast

TASKS = 12

# The run in a child process of its own session: the progress callback kills the whole
# process group (the child and its cluster's workers) with SIGKILL once KILL_AFTER tasks are
# done, as a crash would, or the run finishes and prints its JSON.
CHILD = textwrap.dedent(
    """
    import json, os, signal, sys
    from concurrent.futures import ThreadPoolExecutor

    import sdfast

    def main():
        executor, directory, kill_after, out = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
        mission = sdfast.load_mission(sdfast.examples.path("example4"))
        seen = []

        def progress(done, total):
            seen.append([done, total])
            if kill_after and done >= kill_after:
                os.killpg(os.getpgid(0), signal.SIGKILL)

        options = dict(sample=400_000, seed=7, tasks=%d, progress=progress, checkpoint=directory or None)
        if executor == "pool":
            with ThreadPoolExecutor(2) as pool:
                res = sdfast.evaluate(mission, executor=pool, workers=1, **options)
        else:
            from sdfast.dask import evaluate_on, local_cluster

            client = local_cluster(2)
            try:
                res = evaluate_on(client, mission, workers=1, **options)
            finally:
                client.cluster.close()
                client.close()
        with open(out, "w") as f:
            json.dump({"result": res.as_dict(), "progress": seen}, f, sort_keys=True)

    if __name__ == "__main__":
        main()
    """
    % TASKS
)


def _child(tmp_path: Path, executor: str, directory: Path | None, kill_after: int) -> tuple[int, dict | None]:
    script = tmp_path / "child.py"
    script.write_text(CHILD)
    out = tmp_path / f"out-{executor}-{kill_after}-{directory is not None}.json"
    proc = subprocess.run(
        [sys.executable, str(script), executor, str(directory or ""), str(kill_after), str(out)],
        start_new_session=True,
        capture_output=True,
        timeout=300,
    )
    if proc.returncode != 0:
        return proc.returncode, None
    return 0, json.loads(out.read_text())


@pytest.mark.parametrize("executor", ["pool", pytest.param("cluster", marks=pytest.mark.slow)])
def test_a_run_killed_partway_resumes_to_the_same_bytes(tmp_path, executor):
    if executor == "cluster":
        pytest.importorskip("distributed")
    mission = sdfast.load_mission(sdfast.examples.path("example4"))
    tasks = len(sdfast.plan(mission, sample=400_000, seed=7, tasks=TASKS).tasks)
    assert tasks > 6
    directory = tmp_path / "checkpoint"
    code, _ = _child(tmp_path, executor, directory, kill_after=5)
    assert code == -signal.SIGKILL
    kept = sorted(directory.glob("task-*.bin"))
    assert 5 <= len(kept) < tasks, len(kept)
    # A write cut short by the kill leaves at most a temporary file, which the resume drops.
    (directory / ".task-00000099.bin.1-deadbeef.tmp").write_bytes(b"half a task")
    code, resumed = _child(tmp_path, executor, directory, kill_after=0)
    assert not list(directory.glob(".task-*.tmp"))
    assert code == 0 and resumed is not None
    # The progress bar starts at the resumed tasks and counts up to all of them.
    assert resumed["progress"][0] == [len(kept), tasks] and resumed["progress"][-1] == [tasks, tasks]
    code, whole = _child(tmp_path, executor, None, kill_after=0)
    assert code == 0 and whole is not None
    assert json.dumps(resumed["result"], sort_keys=True) == json.dumps(whole["result"], sort_keys=True)


C = np.random.default_rng(1).random((2, 5, 5))
C0 = np.random.default_rng(2).random((2, 5))
H = [1, 2, 3, 4, 5, 1, 2, 3]


def test_without_tasks_a_checkpointed_run_is_the_local_run(tmp_path):
    whole = sdfast.evaluate_scenarios(C, C0, H)
    kept = sdfast.evaluate_scenarios(C, C0, H, checkpoint=tmp_path / "cp")
    assert json.dumps(kept.as_dict()) == json.dumps(whole.as_dict())
    again = sdfast.evaluate_scenarios(C, C0, H, checkpoint=tmp_path / "cp")
    assert json.dumps(again.as_dict()) == json.dumps(whole.as_dict())


def test_a_checkpoint_of_another_plan_is_refused(tmp_path):
    sdfast.evaluate_scenarios(C, C0, H, tasks=4, checkpoint=tmp_path / "cp")
    with pytest.raises(sdfast.SdfastError, match=r"^checkpoint: .*cp holds the checkpoint of another run \(plan [0-9a-f]{12}\.\.\., this run's is"):
        sdfast.evaluate_scenarios(C, C0, H, tasks=3, checkpoint=tmp_path / "cp")
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "notes.txt").write_text("mine")
    with pytest.raises(sdfast.SdfastError, match="^checkpoint: .*other is not empty and holds no sdfast checkpoint"):
        sdfast.evaluate_scenarios(C, C0, H, checkpoint=tmp_path / "other")
    with pytest.raises(TypeError, match="^checkpoint: expected a directory path, got int"):
        sdfast.evaluate_scenarios(C, C0, H, checkpoint=3)


def test_a_foreign_task_file_is_refused(tmp_path):
    plan = sdfast.plan_scenarios(C, C0, H, tasks=4)
    plan.run(checkpoint=tmp_path / "cp")
    victim = sorted((tmp_path / "cp").glob("task-*.bin"))[0]
    victim.write_bytes(b"sdfast-task-1 0123 0\n" + victim.read_bytes().partition(b"\n")[2])
    with pytest.raises(sdfast.SdfastError, match="is not a task of this run's checkpoint"):
        plan.run(checkpoint=tmp_path / "cp")


def test_the_command_line_resumes_and_refuses_another_mission(tmp_path, capsys):
    from sdfast.cli import main

    first, second = tmp_path / "a.json", tmp_path / "b.json"
    assert main(["run", "example4", "--checkpoint", str(tmp_path / "cp"), "--tasks", "4", "--json", str(first)]) == 0
    assert main(["run", "example4", "--checkpoint", str(tmp_path / "cp"), "--tasks", "4", "--json", str(second)]) == 0
    assert first.read_bytes() == second.read_bytes()
    assert len(list((tmp_path / "cp" / "scenarios").glob("task-*.bin"))) == 4
    capsys.readouterr()
    assert main(["run", "example3", "--checkpoint", str(tmp_path / "cp"), "--tasks", "4"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "holds the checkpoint of another run" in err
    assert main(["run", "example4", "--tasks", "0"]) == 2
    assert "tasks: expected a positive number of tasks, got 0" in capsys.readouterr().err
