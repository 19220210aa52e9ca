"""Progress of a long command-line run on stderr: on a terminal one line kept up to date
(what runs, the engine's bar when it runs, the seconds so far); piped, a line now and then,
so that a log shows the run is alive."""

from __future__ import annotations

import os
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TextIO

#: Seconds between the lines of a piped run (SDFAST_PROGRESS_EVERY overrides).
PIPED_EVERY = 10.0
#: Seconds between redraws on a terminal, and before the first line (short runs show none).
TERMINAL_EVERY, QUIET_FOR = 0.25, 1.0


class Progress:
    """What a run is doing, told by the command (``stage``) and the engine (a call with
    ``done, total``), shown by a thread while the run lasts."""

    def __init__(self, stream: TextIO | None = None, every: float | None = None) -> None:
        self.stream = stream if stream is not None else sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        piped = float(os.environ.get("SDFAST_PROGRESS_EVERY", PIPED_EVERY))
        self.every = every if every is not None else (TERMINAL_EVERY if self.tty else piped)
        self.label, self.unit = "starting", ""
        self.done = self.total = 0
        self.start = time.monotonic()
        self.shown = False
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None

    def stage(self, label: str) -> None:
        """The part of the run now going on, in words ("pricing the switches")."""
        with self._lock:
            self.label, self.done, self.total, self.unit = label, 0, 0, ""

    def engine(self, unit: str) -> _EngineCallback:
        """A ``progress`` callback for the engine, counting ``unit`` (scenarios, tasks)."""
        return _EngineCallback(self, unit)

    def line(self) -> str:
        """The status now: the label, the engine's share done if it runs, and the time so far."""
        with self._lock:
            label, done, total, unit = self.label, self.done, self.total, self.unit
        seconds = f"{time.monotonic() - self.start:.0f} s"
        if not total:
            return f"{label}, {seconds}"
        frac = min(done / total, 1.0)
        if self.tty:
            return f"{label} [{'#' * int(30 * frac):<30}] {100 * frac:5.1f} %  {done:,}/{total:,} {unit}, {seconds}"
        return f"{label}: {100 * frac:.0f} % ({done:,}/{total:,} {unit}), {seconds}"

    def _run_terminal(self) -> None:
        if self._stop.wait(QUIET_FOR):
            return
        while True:
            self._show()
            if self._stop.wait(self.every):
                return

    def _show(self) -> None:
        text = self.line()
        if self.tty:
            self.stream.write(f"\r\x1b[K  {text}")
        else:
            self.stream.write(f"sdfast: {text}\n")
        self.stream.flush()
        self.shown = True

    def clear(self) -> None:
        """Take the terminal's status line away (before the command prints)."""
        if self.tty and self.shown:
            self.stream.write("\r\x1b[K")
            self.stream.flush()

    @contextmanager
    def running(self) -> Iterator[Progress]:
        """Show the status while the block runs (piped: first after ``every`` seconds)."""
        self.start = time.monotonic()
        self._thread = threading.Thread(target=self._run_terminal if self.tty else self._run_piped, daemon=True)
        self._thread.start()
        try:
            yield self
        finally:
            self._stop.set()
            self._thread.join()
            self.clear()

    def _run_piped(self) -> None:
        while not self._stop.wait(self.every):
            self._show()


class _EngineCallback:
    """The engine's ``progress(done, total)``: it updates the run's status."""

    def __init__(self, progress: Progress, unit: str) -> None:
        self.progress, self.unit = progress, unit

    def __call__(self, done: int, total: int) -> None:
        p = self.progress
        with p._lock:
            p.done, p.total, p.unit = done, total, self.unit
