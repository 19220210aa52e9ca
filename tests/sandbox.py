"""A child process that runs fuzz calls, so that a crash in one call (an abort, a segfault, a
hang, an allocation that takes the machine) fails that call's test instead of ending the run,
and so that a call whose memory is out of proportion fails too: the child's resident size is
watched during the call and its peak read after it."""

import importlib
import multiprocessing
import time
from pathlib import Path

#: Resident size a call may reach (the child's peak during the call, interpreter included).
MEMORY_LIMIT = 2 * 2**30


def _status_kib(pid, field):
    """``field`` (VmRSS, VmHWM) of /proc/PID/status in KiB; 0 where /proc is missing."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith(field + ":"):
                return int(line.split()[1])
    except (OSError, ValueError):
        pass
    return 0


def _serve(conn):
    while True:
        try:
            module, function, args = conn.recv()
        except EOFError:
            return
        try:
            Path("/proc/self/clear_refs").write_text("5")  # the peak starts afresh for this call
        except OSError:
            pass
        try:
            reply = ("ok", getattr(importlib.import_module(module), function)(*args))
        except BaseException as exc:  # the oracle's AssertionError, or whatever escaped it
            reply = ("raised", f"{type(exc).__name__}: {exc}")
        conn.send((*reply, _status_kib("self", "VmHWM") * 1024))


class Sandbox:
    """``call(module, function, *args)`` runs ``module.function(*args)`` in a child process
    (spawned: a forked child would inherit rayon's pool without its threads) and returns its
    value; an exception it raised, its death, a hang past ``timeout`` seconds or a resident
    size above ``memory_limit`` bytes raise AssertionError in the caller, and a dead, hung or
    swollen child is replaced for the next call."""

    def __init__(self, timeout=60.0, memory_limit=MEMORY_LIMIT):
        self.timeout, self.memory_limit = timeout, memory_limit
        self._start()

    def _start(self):
        context = multiprocessing.get_context("spawn")
        self.conn, child = context.Pipe()
        self.proc = context.Process(target=_serve, args=(child,), daemon=True)
        self.proc.start()
        child.close()

    def _restart(self):
        self.proc.kill()
        self.proc.join()
        code = self.proc.exitcode
        self.conn.close()
        self._start()
        return code

    def call(self, module, function, *args):
        what = f"{function}{args!r:.300}"
        try:
            self.conn.send((module, function, args))
        except (BrokenPipeError, OSError):
            raise AssertionError(f"{what}: the child died before the call (exit code {self._restart()})") from None
        start = time.monotonic()
        while not self.conn.poll(0.05):
            resident = _status_kib(self.proc.pid, "VmRSS") * 1024
            if resident > self.memory_limit:
                self._restart()
                raise AssertionError(f"{what}: {resident / 2**30:.1f} GiB resident, over the {self.memory_limit / 2**30:g} GiB limit")
            if time.monotonic() - start > self.timeout:
                self._restart()
                raise AssertionError(f"{what}: no answer in {self.timeout:g} s (a hang)")
        try:
            status, value, peak = self.conn.recv()
        except EOFError:
            raise AssertionError(f"{what}: the child process died (exit code {self._restart()}): a crash") from None
        if peak > self.memory_limit:
            raise AssertionError(f"{what}: peaked at {peak / 2**30:.1f} GiB resident, over the {self.memory_limit / 2**30:g} GiB limit")
        if status == "raised":
            raise AssertionError(value)
        return value

    def close(self):
        self.conn.close()
        self.proc.join(timeout=10)
        if self.proc.is_alive():
            self.proc.kill()
