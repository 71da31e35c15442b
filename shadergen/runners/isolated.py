"""Backend runs in worker processes, so that a run which hangs or crashes is that run's
reported failure, not the validator's.

A pack's sources may have been edited after the build (validating the files that ship is the
point of `validate PACK`), so they are untrusted code for the driver: an endless loop would
hang the process that runs it, an out-of-bounds write may kill it (SIGSEGV). Each backend
(runner and device) therefore runs in one long-lived worker process, started on first use
and kept for every later run (a GL context or an OpenCL platform takes ~0.5 s to start, a
run milliseconds). A run that gives no result within its time limit has its worker killed
(RunTimeout); a worker that dies mid-run is reported (WorkerDied); either way the next run
starts a fresh worker. docs/reliability.md states the contract and the limit's value.
"""
from __future__ import annotations

import atexit
import multiprocessing
import signal
import threading

from ..limits import RUN_TIMEOUT, START_TIMEOUT
from .base import BackendUnavailable, CompileError, Runner, RunRequest


class IsolationFailure(Exception):
    """The run did not come back from its worker; str() says why (no traceback needed)."""


class RunTimeout(IsolationFailure):
    pass


class WorkerDied(IsolationFailure):
    pass


def _serve(conn, name: str, device: str | None, roots: list[str]) -> None:
    """The worker: open the runner, then answer (method, args) calls until the pipe closes.
    Every reply is (kind, value); kind 'ok', 'unavailable', 'compile' or 'error'."""
    from ..resources import add_technique_roots
    from . import get_runner
    add_technique_roots(roots)
    try:
        runner = get_runner(name, device)
        conn.send(("ok", runner.describe()))
    except BackendUnavailable as e:
        conn.send(("unavailable", str(e)))
        return
    while True:
        try:
            method, args = conn.recv()
        except (EOFError, OSError):
            return
        try:
            reply = ("ok", getattr(runner, method)(*args))
        except CompileError as e:
            reply = ("compile", str(e))
        except Exception as e:   # a driver's own error: this run's failure, the worker lives
            reply = ("error", f"{type(e).__name__}: {e}")
        conn.send(reply)


def _died(code: int | None) -> str:
    if code is not None and code < 0:
        try:
            return f"killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exited with status {code}"


class IsolatedRunner(Runner):
    """A Runner whose calls run in a worker process (see the module's docstring)."""

    def __init__(self, name: str, device: str | None = None, timeout: float = RUN_TIMEOUT):
        self.runner, self.device, self.timeout = name, device, timeout
        self.name = name
        self.proc = self.conn = None
        self._starting = False
        self._describe = ""
        self._lock = threading.Lock()
        self._spawn()

    def _start(self) -> None:
        self._spawn()
        self.ready()

    def _spawn(self) -> None:
        from ..resources import extra_technique_roots
        ctx = multiprocessing.get_context("spawn")   # a fork would share GL/CL state
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_serve, daemon=True, name=f"shadergen-{self.runner}",
                                args=(child, self.runner, self.device,
                                      [str(r) for r in extra_technique_roots()]))
        self.proc.start()
        child.close()
        self._starting = True

    def ready(self) -> "IsolatedRunner":
        """Wait for the worker's runner to open its device; raises BackendUnavailable."""
        if not self._starting:
            return self
        self._starting = False
        try:
            kind, value = self._reply(START_TIMEOUT, "starting the backend")
        except IsolationFailure as e:      # a runtime that cannot start cannot run
            raise BackendUnavailable(str(e))
        if kind == "unavailable":
            self.stop()
            raise BackendUnavailable(value)
        self._describe = value
        return self

    def stop(self) -> None:
        """Kill the worker (if any); the next call starts a new one."""
        if self.proc is not None:
            if self.proc.is_alive():
                self.proc.kill()
            self.proc.join(5)
            self.conn.close()
        self.proc = self.conn = None

    def _reply(self, timeout: float, what: str):
        try:
            ready = self.conn.poll(timeout)
            if ready:
                return self.conn.recv()
        except (EOFError, OSError):
            self.proc.join(5)
            code = self.proc.exitcode
            self.stop()
            raise WorkerDied(f"the {self.runner} backend process died while {what} "
                             f"({_died(code)}); the run is lost, the next one restarts it")
        self.stop()
        raise RunTimeout(f"no result after {timeout:g} s while {what}: the run was stopped "
                         f"(the per-run time limit; validate --run-timeout)")

    def _call(self, method: str, *args):
        with self._lock:
            if self.proc is None or not self.proc.is_alive():
                self.stop()
                self._start()
            try:
                self.conn.send((method, args))
            except (OSError, ValueError):
                self.stop()
                raise WorkerDied(f"the {self.runner} backend process could not take the run")
            kind, value = self._reply(self.timeout, f"running {method}")
        if kind == "compile":
            raise CompileError(value)
        if kind == "error":
            raise RuntimeError(value)
        return value

    def describe(self) -> str:
        return self._describe

    def run(self, req: RunRequest) -> dict:
        return self._call("run", req)

    def filter_weights(self, *args):
        return self._call("filter_weights", *args)

    def subtexel_bits(self, *args) -> int | None:
        return self._call("subtexel_bits", *args)


_workers: dict[tuple[str, str | None, float], IsolatedRunner | BackendUnavailable] = {}


def isolated_runner(name: str, device: str | None = None,
                    timeout: float = RUN_TIMEOUT) -> IsolatedRunner:
    """The worker-backed runner `name` on `device`, started once per process (as get_runner
    caches the in-process one); raises BackendUnavailable."""
    key = (name, device or None, timeout)
    start_workers([(name, device)], timeout)
    got = _workers[key]
    if isinstance(got, BackendUnavailable):
        raise got
    return got


def start_workers(backends, timeout: float = RUN_TIMEOUT) -> None:
    """Start the workers of (runner name, device) pairs side by side (each imports its
    runtime and opens its device, the slow part), then wait for each."""
    fresh = []
    for name, device in backends:
        key = (name, device or None, timeout)
        if key not in _workers:
            _workers[key] = IsolatedRunner(name, device, timeout)
            fresh.append(key)
    for key in fresh:
        try:
            _workers[key].ready()
        except BackendUnavailable as e:
            _workers[key] = e


@atexit.register
def _stop_all() -> None:
    for w in _workers.values():
        if isinstance(w, IsolatedRunner):
            w.stop()
