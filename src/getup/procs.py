"""Child processes and Ctrl-C: how getup starts, signals and ends the processes it runs.

Every mechanism that starts a process uses these pieces (docs/architecture.md, "Child
processes and Ctrl-C", says why the mechanisms themselves differ):

- :func:`fork_context`: the ``multiprocessing`` fork context of the portfolio's race
  (``getup.solve.portfolio``) and the Monte Carlo's pool (:func:`fork_map`): the children
  share the parent's compiled functions;
- :func:`child_env`: the environment of a fresh interpreter (the sweep's fork servers and
  spawned items): one thread for OpenMP and BLAS and the pinned numerics;
- :func:`ignore_sigint` (a worker that leaves Ctrl-C to its parent) and
  :func:`sigint_ignored` (a block a Ctrl-C must not cut);
- :func:`send` and :func:`kill_group`: a signal to a process or to its process group, which
  may have ended already;
- :func:`new_session`, :func:`die_with_parent` and :func:`run_detached`: a child in a
  session of its own, with its output redirected, that dies with its parent, or one that
  outlives it.

This module imports nothing of getup but :mod:`getup.numerics` (any module may use it).
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing as mp
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterable, Mapping

from getup import numerics

THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
              "MPLBACKEND": "Agg"}
"""One thread for OpenMP and BLAS (a multi-threaded process must not be forked), and
headless matplotlib."""


def fork_context():
    """The ``multiprocessing`` context whose children are forks of this process."""
    return mp.get_context("fork")


def child_env(extra: Mapping[str, str] | None = None) -> dict[str, str]:
    """The environment a fresh getup interpreter starts with: this process's, with
    :data:`THREAD_ENV`, ``extra`` and the pinned numerics (:func:`getup.numerics.child_env`).

    Parameters
    ----------
    extra : mapping of str to str, optional
        Variables to set besides (they win over :data:`THREAD_ENV`).
    """
    return numerics.child_env({**os.environ, **THREAD_ENV, **(extra or {})})


def ignore_sigint() -> None:
    """Ignore SIGINT in this process from now on (a worker whose parent handles Ctrl-C)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextlib.contextmanager
def sigint_ignored():
    """SIGINT ignored while the block runs (in the main thread; elsewhere a no-op)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def send(pid: int, sig: int) -> bool:
    """Send ``sig`` to the process ``pid``; False if it has ended already."""
    try:
        os.kill(pid, sig)
    except ProcessLookupError:
        return False
    return True


def kill_group(pid: int, sig: int = signal.SIGKILL) -> bool:
    """Send ``sig`` (default SIGKILL) to the process group ``pid`` leads; False if the group
    has ended already."""
    try:
        os.killpg(pid, sig)
    except ProcessLookupError:
        return False
    return True


def die_with_parent() -> None:
    """Ask Linux to SIGKILL this process when its parent ends (a no-op elsewhere)."""
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass


def new_session(output: int | None = None) -> None:
    """Make this process a session (and process group) of its own, stdin from /dev/null and
    stdout and stderr to ``output`` (a file descriptor; default /dev/null).

    Parameters
    ----------
    output : int, optional
        An open file descriptor for stdout and stderr.
    """
    os.setsid()
    null = os.open(os.devnull, os.O_RDWR)
    os.dup2(null, 0)
    out = null if output is None else output
    os.dup2(out, 1)
    os.dup2(out, 2)


def run_detached(work: Callable[[], object]) -> None:
    """Run ``work()`` in a process of its own that outlives this one and is never its
    zombie: a double fork, the grandchild in a session of its own with its output to
    /dev/null; this process waits only for the short-lived child. What ``work`` raises is
    dropped (the grandchild exits 0 either way).

    Parameters
    ----------
    work : callable
        Called with no arguments in the grandchild.
    """
    pid = os.fork()
    if pid:
        os.waitpid(pid, 0)
        return
    try:  # child: fork once more so that the working process is not our zombie
        if os.fork() == 0:
            new_session()
            with contextlib.suppress(Exception):
                work()
    finally:
        os._exit(0)


def fork_map(fn: Callable, tasks: Iterable, jobs: int, into: list) -> None:
    """``fn`` of each task on a pool of ``jobs`` forked workers, each result appended to
    ``into`` as it comes (in no set order).

    The workers ignore SIGINT (:func:`ignore_sigint`): a Ctrl-C is this process's, which
    terminates the pool and raises KeyboardInterrupt, ``into`` holding the results that
    came before it.

    Parameters
    ----------
    fn : callable
        A module-level function of one task (the workers inherit this process's memory).
    tasks : iterable
        Drawn as the workers take them.
    jobs : int
        Worker processes.
    into : list
        Where the results go.
    """
    with fork_context().Pool(jobs, ignore_sigint) as pool:
        try:
            for row in pool.imap_unordered(fn, tasks):
                into.append(row)
        except KeyboardInterrupt:
            pool.terminate()
            raise
