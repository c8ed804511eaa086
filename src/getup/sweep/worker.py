"""The task a Dask worker runs for one item: a child process, then the item's row.

:func:`run_item` gets plain data (an :meth:`Item.record`), runs the item in a child process
(forked from the worker's warm :class:`~getup.sweep.forkserver.ForkServer`, or a fresh
interpreter), kills it at the timeout, and returns the row: a dict of strings and numbers.
Nothing here raises for a failing item; the row says what happened.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from getup import procs
from getup.sweep.forkserver import ForkServer

_SERVER: ForkServer | None = None
"""This worker process's fork server (one a worker: one thread, one item at a time)."""


def _server() -> ForkServer:
    global _SERVER
    if _SERVER is None:
        _SERVER = ForkServer()
    return _SERVER


def _spawn(request: dict[str, Any], timeout: float) -> tuple[int | None, float]:
    """A fresh ``python -m getup.sweep.child``; (exit status or None at the timeout, s)."""
    req = Path(request["facts"]).with_suffix(".request.json")
    req.write_text(json.dumps(request))
    t0 = time.perf_counter()
    with open(request["log"], "a") as log:
        proc = subprocess.Popen([sys.executable, "-m", "getup.sweep.child", str(req)],
                                stdin=subprocess.DEVNULL, stdout=log, stderr=log,
                                env=procs.child_env(),
                                start_new_session=True)
        try:
            code = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            procs.kill_group(proc.pid)
            proc.wait()
            code = None
    req.unlink(missing_ok=True)
    return code, time.perf_counter() - t0


def item_status(code: int | None, summary: dict | None, facts: dict[str, Any]) -> str:
    """The row's status: IPOPT's of the last stage, or what ended the item otherwise.

    Parameters
    ----------
    code : int or None
        The child's exit status (negative: the signal); None after a timeout.
    summary : dict or None
        The run folder's summary.json, None if it could not be read.
    facts : dict
        What the child reported (``pose_error`` ...).
    """
    if code is None:
        return "timeout"
    if code < 0:
        try:
            return f"crashed (signal {signal.Signals(-code).name})"
        except ValueError:
            return f"crashed (signal {-code})"
    if code == 130:
        return "interrupted"
    if "pose_error" in facts:
        return "no equilibrium pose"
    if summary is None:
        return f"crashed (exit {code})" if code not in (0, 1) else "no run folder"
    return str((summary.get("stages") or [{}])[-1].get("status", "unknown"))


def _summary(folder: Path) -> dict | None:
    """The summary of the run folder an item wrote, None if there is no readable run."""
    from getup.io.runs import RunFormatError, read_run

    try:
        return read_run(folder).summary
    except RunFormatError:
        return None


def row_of(item: dict[str, Any], code: int | None, facts: dict[str, Any], summary: dict | None,
           process_s: float) -> dict[str, Any]:
    """The results row of a finished item (the columns of docs/conventions.md first).

    Parameters
    ----------
    item : dict
        The item record.
    code : int or None
        The child's exit status (negative: the signal); None after a timeout.
    facts : dict
        What the child reported.
    summary : dict or None
        The run folder's summary.json.
    process_s : float
        Wall time of the child, s.
    """
    success = bool(summary and summary.get("success")) and code is not None
    checked = facts.get("check_passed")
    stages = (summary or {}).get("stages", [])
    return {
        "key": item["key"], "status": item_status(code, summary, facts), "success": success,
        "check": "none" if checked is None else ("pass" if checked else "fail"),
        "iterations": (summary or {}).get("iterations"),
        "wall_s": (summary or {}).get("wall_s"),
        "objective": stages[-1].get("objective") if stages else None,
        "run": item["run"], "poses_recomputed": "poses" in facts,
        "stage_iterations": [s.get("iterations") for s in stages],
        "exit_code": code, "process_s": process_s, "check_s": facts.get("check_s"),
        "checks_failed": facts.get("checks_failed", []), "report_s": facts.get("report_s"),
        "poses": facts.get("poses"), "log": item["run"] + ".log",
        "plans": plans_text(summary),
        "simulation": _simulation_text(facts.get("simulation")),
        "simulation_facts": facts.get("simulation"), "simulate_s": facts.get("simulate_s"),
    }


def plans_text(summary: dict | None) -> str:
    """What each plan of a portfolio gave (``2S: Infeasible_Problem_Detected, 4S-FM:
    Solve_Succeeded``), the winner's marked with a star; '' for a run of one plan."""
    portfolio = ((summary or {}).get("strategy") or {}).get("portfolio")
    if not portfolio:
        return ""
    return ", ".join(f"{r['plan']}{'*' if r['plan'] == portfolio['winner'] else ''}: "
                     f"{r['status']}" for r in portfolio["results"])


def _simulation_text(sim: dict | None) -> str:
    """The results column of a ``[simulate]`` item: ok, the fall, or the survival rate."""
    if sim is None:
        return ""
    if "error" in sim:
        return sim["error"]
    if "success_rate" in sim:
        low, high = sim["ci95"]
        return f"{sim['success_rate']:.2f} of {sim['n']} ({low:.2f}-{high:.2f})"
    if sim["success"]:
        return f"ok (max error {sim['max_error']:.3f} rad)"
    fall = sim.get("fall")
    return (f"fall ({fall['kind']}) at {fall['t']:.2f} s" if fall else
            f"failed (max error {sim['max_error']:.3f} rad)")


def run_item(item: dict[str, Any], out: str, timeout: float = 900.0, isolation: str = "fork",
             check: bool = True, report: bool = False) -> dict[str, Any]:
    """Run one item in a child process and return its row.

    Parameters
    ----------
    item : dict
        :meth:`getup.sweep.items.Item.record`.
    out : str
        The sweep folder (absolute, seen at the same path by this worker).
    timeout : float
        Wall-time limit of the child (solve and check), s.
    isolation : {'fork', 'spawn'}
        Fork from the warm server, or start a fresh interpreter.
    check, report : bool
        Re-check the run folder; write its report.html.

    Returns
    -------
    dict
        The row (:func:`row_of`) plus worker, started, ended.
    """
    started = datetime.now(UTC).isoformat(timespec="seconds")
    folder = Path(out) / item["run"]
    log = folder.with_name(folder.name + ".log")
    if (folder / "summary.json").is_file():  # an earlier run of this item: never read it again
        shutil.rmtree(folder, ignore_errors=True)
    folder.parent.mkdir(parents=True, exist_ok=True)
    log.write_text("")
    fd, facts_path = tempfile.mkstemp(prefix="getup-item-", suffix=".json")
    os.close(fd)
    request = {"item": item, "folder": str(folder), "check": check, "report": report,
               "facts": facts_path, "log": str(log)}
    try:
        if isolation == "fork":
            try:
                code, process_s = _server().run(request, timeout)
            except RuntimeError as exc:  # the server died under this item
                code, process_s = -signal.SIGKILL, 0.0
                with log.open("a") as fh:
                    fh.write(f"[getup sweep] {exc}\n")
        else:
            code, process_s = _spawn(request, timeout)
        text = Path(facts_path).read_text()
        facts = json.loads(text) if text else {}
    finally:
        Path(facts_path).unlink(missing_ok=True)
    with log.open("a") as fh:
        if code is None:
            fh.write(f"[getup sweep] killed after the {timeout:g} s timeout\n")
        else:
            fh.write(f"[getup sweep] exit code {code}\n")
    row = row_of(item, code, facts, _summary(folder) if code is not None else None, process_s)
    row.update(worker=f"{socket.gethostname()}:{os.getpid()}", started=started,
               ended=datetime.now(UTC).isoformat(timespec="seconds"))
    return row
