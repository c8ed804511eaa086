"""A warm interpreter that forks one child per item: isolation without the import cost.

A fresh ``python -m getup solve`` spends about 1-2 s importing NumPy, CasADi and getup
before it builds anything (measured here, see the README); a forked child of a process
that has imported them starts in milliseconds and is still its own process: a segfault
or an ``os._exit`` kills only the child (its exit status becomes the item's row) and a
hung solve is killed with its whole process group at the timeout.

The server (``python -m getup.sweep.forkserver``) reads one JSON request a line on stdin,
forks, answers ``{"pid": n}`` and, when the child ends, ``{"pid": n, "status": s}`` (the
exit code, or minus the signal number), on a pipe of its own. It runs single-threaded
(OpenMP and BLAS held to one thread before NumPy loads) so that forking it is safe. A
child runs :func:`getup.sweep.child.run` in a new session with its output appended to the
item's log. On Linux both the server and each child die with their parent
(``PR_SET_PDEATHSIG``), so a killed worker leaves no solve behind.

Dask workers run as daemonic processes, which :mod:`multiprocessing` may not fork from;
that is why this is a small server of its own rather than multiprocessing's forkserver.
"""

from __future__ import annotations

import json
import os
import select
import subprocess
import sys
import time
from typing import Any

from getup import procs

PRELOAD = ("numpy", "casadi", "getup.solve.runner", "getup.solve.poses", "getup.solve.setup",
           "getup.check", "getup.sim.setup", "getup.sweep.child", "getup.sweep.items")
"""Modules the server imports once; every child starts with them loaded (what a child calls:
the solve's, the check's and the simulation's library calls, :mod:`getup.sweep.child`)."""


def _child(request: dict[str, Any]) -> int:
    """In the forked child: own session, output to the log, run the item."""
    log = os.open(request["log"], os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
    procs.new_session(log)
    procs.die_with_parent()
    os.environ.update(request.get("env", {}))
    from getup.sweep import child

    return child.run(request)


def serve() -> None:
    """The server loop: one request a line on stdin until EOF, then kill what still runs."""
    procs.die_with_parent()
    reply = os.fdopen(os.dup(1), "w", buffering=1)
    os.dup2(2, 1)  # nothing but replies on the reply pipe
    import importlib

    for name in PRELOAD:
        importlib.import_module(name)
    reply.write(json.dumps({"ready": os.getpid()}) + "\n")
    for line in sys.stdin:
        request = json.loads(line)
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:
            code = 70
            try:
                reply.close()
                code = _child(request)
            except BaseException:
                import traceback

                traceback.print_exc()
            finally:
                sys.stdout.flush()
                sys.stderr.flush()
                os._exit(code)
        reply.write(json.dumps({"pid": pid}) + "\n")
        _, status = os.waitpid(pid, 0)
        code = os.waitstatus_to_exitcode(status)
        reply.write(json.dumps({"pid": pid, "status": code}) + "\n")


class ForkServer:
    """The worker's handle on its fork server, started on first use and restarted if it died.

    Parameters
    ----------
    env : dict, optional
        Extra environment of the server (and so of every child).
    """

    def __init__(self, env: dict[str, str] | None = None) -> None:
        self.env = procs.child_env(env)
        self.proc: subprocess.Popen | None = None
        self.start_s = 0.0

    def _start(self) -> None:
        t0 = time.perf_counter()
        self.proc = subprocess.Popen([sys.executable, "-m", "getup.sweep.forkserver"],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                                     bufsize=1, env=self.env, start_new_session=True)
        ready = self.proc.stdout.readline()
        if not ready:
            raise RuntimeError(f"the fork server did not start (exit {self.proc.wait()})")
        self.start_s = time.perf_counter() - t0

    def _line(self, timeout: float | None) -> dict | None:
        """The next reply, or None at the timeout; RuntimeError if the server died."""
        out = self.proc.stdout
        if timeout is not None:
            ready, _, _ = select.select([out], [], [], max(timeout, 0.0))
            if not ready:
                return None
        line = out.readline()
        if not line:
            self.proc.wait()
            self.proc = None
            raise RuntimeError("the fork server died")
        return json.loads(line)

    def run(self, request: dict[str, Any], timeout: float) -> tuple[int | None, float]:
        """Run one child; returns (exit status or None after the timeout, child seconds).

        A negative status is the signal that ended the child. At the timeout the child's
        process group is killed.

        Parameters
        ----------
        request : dict
            The child's request (item, folder, check, report, facts and log paths), sent as JSON.
        timeout : float
            Wall-time limit of the child, s.
        """
        if self.proc is None or self.proc.poll() is not None:
            self._start()
        self.proc.stdin.write(json.dumps(request) + "\n")
        self.proc.stdin.flush()
        t0 = time.perf_counter()
        pid = self._line(None)["pid"]
        reply = self._line(timeout)
        if reply is None:
            procs.kill_group(pid)
            self._line(None)
            return None, time.perf_counter() - t0
        return reply["status"], time.perf_counter() - t0

    def close(self) -> None:
        """Stop the server (its children die with it on Linux)."""
        if self.proc is not None:
            self.proc.kill()
            self.proc.wait()
            self.proc = None


if __name__ == "__main__":
    serve()
