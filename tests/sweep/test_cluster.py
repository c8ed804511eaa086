"""The engine against real failures: an external ``dask scheduler`` + ``dask worker``, a worker
killed mid-sweep, a child that segfaults. Slow: each starts processes and solves."""

from __future__ import annotations

import csv
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import psutil
import pytest

from cli_helpers import run_cli
from getup.sweep.engine import EngineOptions
from getup.sweep.items import expand
from getup.sweep.run import run_items
from getup.sweep.spec import load_spec
from getup.sweep.worker import run_item

pytestmark = pytest.mark.slow
DASK = str(Path(sys.executable).with_name("dask"))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def external_cluster(tmp_path):
    """``dask scheduler`` and ``dask worker --nworkers 2 --nthreads 1`` on 127.0.0.1, from
    getup's own environment; stopped (and waited for) at the end."""
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    logs = [open(tmp_path / n, "w") for n in ("scheduler.log", "worker.log")]
    procs = [subprocess.Popen([DASK, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], stdout=logs[0], stderr=logs[0])]
    time.sleep(1.0)
    procs.append(subprocess.Popen([DASK, "worker", address, "--nworkers", "2", "--nthreads",
                                   "1", "--no-dashboard"], stdout=logs[1], stderr=logs[1]))
    from distributed import Client

    with Client(address, timeout=60) as client:
        client.wait_for_workers(2, timeout=120)
    yield address
    for proc in reversed(procs):
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    for log in logs:
        log.close()


def test_the_same_sweep_on_an_external_scheduler_and_workers(external_cluster, tiny_spec,
                                                             tmp_path, capsys):
    out = tmp_path / "sweep"
    code, _, err = run_cli(["sweep", str(tiny_spec), "--out", str(out), "--scheduler",
                            external_cluster], capsys)
    assert code == 0, err
    with (out / "results.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert [r["status"] for r in rows] == ["Solve_Succeeded"] * 2
    assert all(r["check"] == "pass" for r in rows)
    import json

    engine = json.loads((out / "sweep.json").read_text())["engine"]
    assert engine["scheduler"] == external_cluster and engine["workers"] == 2
    assert engine["embedded"] is False


def test_a_worker_killed_mid_sweep_loses_no_row(tmp_path, spec_of):
    # four items that solve under the pinned numerics (at mu = 0.8 the pseudo-static stage of
    # T4 2S at N = 30 is infeasible and the plan restarts: a row, but not this test's point)
    items = expand(load_spec(spec_of([0.7, 0.9, 1.0, 1.1])))
    killed = []

    def kill_a_busy_worker(engine):
        if killed or not engine.running():
            return
        busy = [w for w, keys in engine.client.processing().items() if keys]
        pids = engine.client.run(os.getpid, workers=busy[:1])
        for pid in pids.values():
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    result = run_items(items, tmp_path / "sweep", EngineOptions(workers=2),
                       on_tick=kill_a_busy_worker)
    assert killed and not result.interrupted
    assert set(result.rows) == {i.key for i in items}  # every row present
    for row in result.rows.values():  # its item retried on the restarted worker, or recorded
        assert row["status"] in ("Solve_Succeeded", "killed worker"), row
    assert sum(r["status"] == "Solve_Succeeded" for r in result.rows.values()) >= 3


def test_a_segfaulting_child_is_a_row(tmp_path, spec_of):
    (item,) = expand(load_spec(spec_of([0.9])))
    out = tmp_path / "sweep"
    rows = []
    worker = threading.Thread(target=lambda: rows.append(
        run_item(item.record(), str(out), timeout=600)))
    worker.start()
    me = psutil.Process()
    deadline = time.time() + 300
    victim = None
    while victim is None and time.time() < deadline:
        time.sleep(0.2)
        for proc in me.children(recursive=True):  # the fork server's child runs the item
            try:
                if proc.parent().pid != me.pid and "forkserver" in " ".join(
                        proc.parent().cmdline()):
                    victim = proc
            except psutil.Error:
                continue
    assert victim is not None
    victim.send_signal(signal.SIGSEGV)
    worker.join(timeout=120)
    (row,) = rows
    assert row["status"] == "crashed (signal SIGSEGV)" and row["success"] is False
    assert row["key"] == item.key and "exit code -11" in (out / row["log"]).read_text()
