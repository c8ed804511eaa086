"""getup.procs: the pieces every child process of getup is started, signalled and ended with."""

from __future__ import annotations

import os
import signal
import threading
import time

import pytest

from getup import numerics, procs


def _square(x):
    return x * x


def _slow(x):
    time.sleep(0.2)
    return x


def test_fork_map_returns_every_result():
    rows: list[int] = []
    procs.fork_map(_square, range(7), 2, rows)
    assert sorted(rows) == [x * x for x in range(7)]


def test_a_ctrl_c_ends_fork_map_with_the_results_so_far():
    """SIGINT to this process alone (the workers ignore it): the pool is terminated, the
    rows that came are kept and KeyboardInterrupt is raised."""
    rows: list[int] = []
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)  # even if started
    timer = threading.Timer(0.9, os.kill, (os.getpid(), signal.SIGINT))  # with it ignored
    timer.start()
    t0 = time.perf_counter()
    try:
        with pytest.raises(KeyboardInterrupt):
            procs.fork_map(_slow, range(200), 2, rows)
    finally:
        timer.join()
        signal.signal(signal.SIGINT, previous)
    assert 2 <= len(rows) < 200 and time.perf_counter() - t0 < 10
    assert not procs.fork_context().active_children()


def _session_then_sleep():
    procs.new_session()
    time.sleep(60)


def test_kill_group_ends_a_child_session_and_says_when_it_is_gone():
    child = procs.fork_context().Process(target=_session_then_sleep)
    child.start()
    deadline = time.time() + 10
    while os.getpgid(child.pid) != child.pid and time.time() < deadline:
        time.sleep(0.01)  # until the child leads its own group
    assert procs.kill_group(child.pid)
    child.join(10)
    assert child.exitcode == -signal.SIGKILL
    assert not procs.kill_group(child.pid) and not procs.send(child.pid, signal.SIGINT)


def test_run_detached_work_runs_in_its_own_session_and_outlives_the_call(tmp_path):
    out = tmp_path / "sid"

    def work():
        time.sleep(0.3)  # still running when run_detached has returned
        part = out.with_suffix(".part")  # whole when it appears: the test polls for it
        part.write_text(f"{os.getsid(0)} {os.getpid()}")
        part.rename(out)

    t0 = time.perf_counter()
    procs.run_detached(work)
    assert time.perf_counter() - t0 < 0.3 and not out.exists()
    deadline = time.time() + 10
    while not out.exists() and time.time() < deadline:
        time.sleep(0.02)
    sid, pid = map(int, out.read_text().split())
    assert sid == pid != os.getsid(0)


def test_sigint_ignored_restores_the_handler():
    before = signal.getsignal(signal.SIGINT)
    with procs.sigint_ignored():
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    assert signal.getsignal(signal.SIGINT) is before


def test_child_env_holds_one_thread_and_the_pin(monkeypatch):
    monkeypatch.delenv(numerics.SWITCH, raising=False)
    env = procs.child_env({"EXTRA": "1"})
    assert env["EXTRA"] == "1" and env["MKL_NUM_THREADS"] == "1"
    assert numerics.started_pinned(env)
    monkeypatch.setenv(numerics.SWITCH, "native")
    for name in (*numerics.PINNED, "GLIBC_TUNABLES"):  # the suite itself may run pinned
        monkeypatch.delenv(name, raising=False)
    assert not numerics.started_pinned(procs.child_env())
