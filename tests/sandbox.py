"""A child process that runs fuzz calls, so that a crash in one call (an abort, a segfault, a
hang, an allocation that takes the machine) fails that call's test instead of ending the run."""

import importlib
import multiprocessing


def _serve(conn):
    while True:
        try:
            module, function, args = conn.recv()
        except EOFError:
            return
        try:
            reply = ("ok", getattr(importlib.import_module(module), function)(*args))
        except BaseException as exc:  # the oracle's AssertionError, or whatever escaped it
            reply = ("raised", f"{type(exc).__name__}: {exc}")
        conn.send(reply)


class Sandbox:
    """``call(module, function, *args)`` runs ``module.function(*args)`` in a child process
    (spawned: a forked child would inherit rayon's pool without its threads) and returns its
    value; an exception it raised, its death or a hang past ``timeout`` seconds raise
    AssertionError in the caller, and a dead or hung child is replaced for the next call."""

    def __init__(self, timeout=60.0):
        self.timeout = timeout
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
        if not self.conn.poll(self.timeout):
            self._restart()
            raise AssertionError(f"{what}: no answer in {self.timeout:g} s (a hang)")
        try:
            status, value = self.conn.recv()
        except EOFError:
            raise AssertionError(f"{what}: the child process died (exit code {self._restart()}): a crash") from None
        if status == "raised":
            raise AssertionError(value)
        return value

    def close(self):
        self.conn.close()
        self.proc.join(timeout=10)
        if self.proc.is_alive():
            self.proc.kill()
