"""Checkpoints: a run's finished tasks on disk, so that a run killed at any moment (Ctrl-C,
SIGKILL, a lost machine) resumes where it stopped.

A checkpoint directory holds one plan's tasks (:func:`sdfast.plan_scenarios`): a manifest
with the plan's digest, and one file per finished task with its statistics. Every file is
written to a temporary name, synced, then renamed over its final name, so a file is either
whole or absent. A run given the same directory again skips the tasks it finds and folds them
with the rest in task order: the result is bit-identical to an uninterrupted run's. A directory
of another plan is refused, as is a non-empty directory that holds no checkpoint.
"""

from __future__ import annotations

import json
import os
import uuid
from pathlib import Path
from typing import Any

from .errors import SdfastError

#: The manifest's format tag; a task file's header tag.
FORMAT = "sdfast-checkpoint-1"
_TASK = "sdfast-task-1"
_MANIFEST = "checkpoint.json"


def write_atomically(path: Path, data: bytes) -> None:
    """``data`` at ``path``, whole or not at all: a synced temporary file renamed over it."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}-{uuid.uuid4().hex[:8]}.tmp")
    try:
        with open(tmp, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    try:  # the rename itself survives a power cut once the directory is synced
        fd = os.open(path.parent, os.O_RDONLY)
    except OSError:  # pragma: no cover - platforms without directory handles
        return
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class Checkpoint:
    """The checkpoint directory of one plan (created if missing).

    Parameters
    ----------
    directory : str or os.PathLike
    digest : str
        The plan's digest (:attr:`sdfast.ScenarioPlan.digest`).
    tasks : int
        The plan's number of tasks.
    name : str
        The user's argument, for messages (``checkpoint``, ``--checkpoint``).
    """

    def __init__(self, directory: Any, digest: str, tasks: int, *, name: str = "checkpoint") -> None:
        if not isinstance(directory, (str, os.PathLike)):
            raise TypeError(f"{name}: expected a directory path, got {type(directory).__name__}")
        self.path, self.digest, self.tasks, self.name = Path(directory), digest, tasks, name
        try:
            self.path.mkdir(parents=True, exist_ok=True)
            manifest = self.path / _MANIFEST
            if manifest.exists():
                self._check(manifest)
                # Temporary files of a run killed mid-write: never renamed, never read.
                for stale in self.path.glob(".task-*.tmp"):
                    stale.unlink(missing_ok=True)
            elif any(self.path.iterdir()):
                raise SdfastError(f"{name}: {self.path} is not empty and holds no sdfast checkpoint; give a new or empty directory")
            else:
                doc = {"format": FORMAT, "digest": digest, "tasks": tasks}
                write_atomically(manifest, json.dumps(doc).encode())
        except OSError as exc:
            raise SdfastError(f"{name}: cannot use the directory {self.path} ({exc.strerror or exc})") from None

    def _check(self, manifest: Path) -> None:
        try:
            doc = json.loads(manifest.read_text())
            theirs = doc["digest"] if doc.get("format") == FORMAT else None
        except (ValueError, KeyError, TypeError, AttributeError):
            theirs = None
        if not isinstance(theirs, str):
            raise SdfastError(f"{self.name}: {manifest} is not an sdfast checkpoint manifest")
        if theirs != self.digest:
            raise SdfastError(
                f"{self.name}: {self.path} holds the checkpoint of another run (plan {theirs[:12]}..., this "
                f"run's is {self.digest[:12]}...); give another directory, or delete it to start over"
            )

    def _file(self, index: int) -> Path:
        return self.path / f"task-{index:08d}.bin"

    def finished(self) -> dict[int, bytes]:
        """The statistics of every task finished so far, by task index."""
        out: dict[int, bytes] = {}
        for f in sorted(self.path.glob("task-*.bin")):
            header, _, stats = f.read_bytes().partition(b"\n")
            parts = header.decode("ascii", "replace").split(" ")
            index = int(parts[2]) if len(parts) == 3 and parts[2].isdigit() else -1
            if parts[:2] != [_TASK, self.digest] or f != self._file(index) or not 0 <= index < self.tasks:
                raise SdfastError(f"{self.name}: {f} is not a task of this run's checkpoint")
            out[index] = stats
        return out

    def save(self, index: int, stats: bytes) -> None:
        """Task ``index``'s statistics, atomically."""
        header = f"{_TASK} {self.digest} {index}\n".encode()
        try:
            write_atomically(self._file(index), header + stats)
        except OSError as exc:
            raise SdfastError(f"{self.name}: cannot write into {self.path} ({exc.strerror or exc})") from None
