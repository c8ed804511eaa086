"""The bench's numbers: the ``getup.bench/1`` results (docs/conventions.md).

:func:`bench_results` folds the executions of :mod:`getup.bench.cells` into one cell per
(task, column), repeats aggregated; :mod:`getup.bench.tables` writes them out.
"""

from __future__ import annotations

import hashlib
import os
import platform
import shlex
import statistics
import subprocess
import sys
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from getup._version import __version__
from getup.bench.cells import BenchConfig, Execution, TaskRef
from getup.bench.paper import Claims, PaperCell, load_bench_data
from getup.io.task import task_names
from getup.model.params import load_model
from getup.ocp.transcription import graph_nodes

BENCH_FORMAT = "getup.bench/1"


def _median(values: Sequence[float]) -> float | None:
    return float(statistics.median(values)) if values else None


def _rel(path: Path, out: Path) -> str:
    return Path(os.path.relpath(path, out)).as_posix()


def _per_stage(runs: Sequence[dict], key: str, n: int) -> list[float | None]:
    """Median over the runs of ``stages[i][key]``, for i < n (runs lacking stage i skipped)."""
    return [_median([s["stages"][i][key] for s in runs
                     if len(s["stages"]) > i and s["stages"][i].get(key) is not None])
            for i in range(n)]


def _repeat(e: Execution, out: Path) -> dict[str, Any]:
    s = e.summary or {}
    return {"run": _rel(e.cell.folder, out), "exit_code": e.returncode, "status": e.status,
            "success": bool(s.get("success", False)),
            "iterations": [st["iterations"] for st in s.get("stages", [])],
            "total_wall_s": s.get("wall_s"), "process_s": e.process_s,
            "check_passed": e.check_passed, "post_s": e.post_s}


def _check_passed(execs: Sequence[Execution]) -> bool | None:
    """All repeats checked and passing; None if none could be checked."""
    checks = [e.check_passed for e in execs if e.check_passed is not None]
    return (len(checks) == len(execs) and all(checks)) if checks else None


STAGE_LISTS = (("stages", "name"), ("stage_status", "status"), ("objective", "objective"),
               ("N", "N"), ("n_variables", "n_variables"), ("n_constraints", "n_constraints"))
"""Per-stage lists of a results cell taken from the last repeat: (cell key, stage key)."""


def cell_record(execs: Sequence[Execution], paper: PaperCell | None, out: Path) -> dict:
    """One results cell (the format's keys first) from the repeats of one (task, column).

    Parameters
    ----------
    execs : sequence of Execution
        The repeats, in order; ``run`` and the per-stage lists are the last one's,
        ``wall_s`` (per stage, s) and ``total_wall_s`` are over all repeats.
    paper : PaperCell or None
        The paper's numbers of this cell, None if the paper has no such column.
    out : Path
        The bench folder; relative paths (``run_rel``, ``log``, ``report``) start there.
    """
    last = execs[-1]
    runs = [e.summary for e in execs if e.summary is not None]
    stages = (last.summary or {}).get("stages", [])
    totals = [s["wall_s"] for s in runs]
    evals = [sum(st.get("eval_s", 0.0) for st in s["stages"]) for s in runs]
    solves = [sum(st.get("solve_s", 0.0) for st in s["stages"]) for s in runs]
    repeats = [_repeat(e, out) for e in execs]
    suffix = f"-r{last.cell.repeat}" if len(execs) > 1 else ""
    return {
        "task": last.cell.task.name, "strategy": last.cell.column.record(),
        "run": str(last.cell.folder.resolve()),
        "success": len(runs) == len(execs) and all(bool(s["success"]) for s in runs),
        "status": last.status, "iterations": [st["iterations"] for st in stages],
        "wall_s": _per_stage(runs, "wall_s", len(stages)),
        "total_wall_s": {"median": _median(totals), "min": min(totals, default=None),
                         "max": max(totals, default=None)},
        "eval_s": _median(evals), "paper": paper.record() if paper else None,
        "name": last.cell.folder.name.removesuffix(suffix), "column": last.cell.column.key,
        "run_rel": _rel(last.cell.folder, out), "log": _rel(last.cell.log, out),
        **{key: [st.get(src) for st in stages] for key, src in STAGE_LISTS},
        **{key: _per_stage(runs, key, len(stages)) for key in ("build_s", "solve_s")},
        "eval_fraction": _median([ev / sv for ev, sv in zip(evals, solves) if sv > 0]),
        "check_passed": _check_passed(execs),
        "checks_failed": sorted({c for e in execs for c in e.checks_failed}),
        "report": _rel(last.report, out) if last.report else None,
        "post_s": _median([e.post_s for e in execs if e.summary is not None]),
        "deterministic": len({tuple(r["iterations"]) for r in repeats}) == 1,
        "repeats": repeats,
    }


def _cpu_model() -> str:
    """The CPU's model name from /proc/cpuinfo, else :func:`platform.processor`."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def git_state() -> str | None:
    """The source tree getup runs from: ``git describe --always --dirty``, and when dirty a
    hash of ``git diff HEAD`` (so that edits during a bench show); None outside git."""
    git = ["git", "-C", str(Path(__file__).parent)]
    try:
        state = subprocess.run([*git, "describe", "--always", "--dirty"], text=True,
                               capture_output=True, check=True).stdout.strip()
        if state.endswith("-dirty"):
            diff = subprocess.run([*git, "diff", "HEAD"], capture_output=True, check=True)
            state += "+" + hashlib.sha1(diff.stdout).hexdigest()[:8]
    except (OSError, subprocess.CalledProcessError):
        return None
    return state


def bench_provenance(config: BenchConfig, executions: Sequence[Execution],
               git_start: str | None = None) -> dict[str, Any]:
    """Versions (from a cell's summary), machine and the bench's own settings.

    ``git`` is the source tree's state when the bench started (``git_start``, else now),
    ``git_end`` its state at the end: they differ if the code changed during the bench.

    Parameters
    ----------
    config : BenchConfig
    executions : sequence of Execution
        The versions are taken from the first one with a summary.
    git_start : str, optional
        :func:`git_state` at the start of the bench.
    """
    prov = next((e.summary.get("provenance", {}) for e in executions if e.summary), {})
    end = git_state()
    return {"getup": __version__, "casadi": prov.get("casadi"), "ipopt": prov.get("ipopt"),
            "linear_solver": prov.get("linear_solver"), "numerics": prov.get("numerics"),
            "python": platform.python_version(),
            "platform": platform.platform(), "cpu": _cpu_model(), "cpu_count": os.cpu_count(),
            "date": datetime.now(UTC).isoformat(timespec="seconds"),
            "command": shlex.join(["getup", *sys.argv[1:]]),
            "tasks": [t.arg for t in config.tasks], "strategies": [c.key for c in config.columns],
            "repeat": config.repeat, "overrides": list(config.overrides), "model": config.model,
            "timeout_s": config.timeout, "reports": config.reports,
            "git": git_start or end, "git_end": end}


def total_wall(cell: dict) -> float | None:
    """Median wall seconds of a cell's whole run over its repeats; None if none finished."""
    return cell["total_wall_s"]["median"]


def two_stage_reductions(cells: Sequence[dict],
                         claims: Claims | None = None) -> list[dict[str, Any]]:
    """Per task with both claim columns (bench.toml's ``[claims]``, A:F+C:1S and A:F+C:2S):
    1 - t(2S) / t(1S), ours and the paper's.

    Parameters
    ----------
    cells : sequence of dict
        Results cells (:func:`cell_record`).
    claims : Claims, optional
        The claim columns; default bench.toml's.

    Returns
    -------
    list of dict
        One entry a task: ``task``, ``one_stage_s``, ``two_stage_s`` (median total wall, s),
        ``reduction``, ``paper_reduction`` (None where a time is missing) and ``both_solved``.
    """
    claims = claims or load_bench_data().claims
    by = {(c["task"], c["column"]): c for c in cells}
    out = []
    for task in dict.fromkeys(c["task"] for c in cells):
        one, two = by.get((task, claims.one_stage)), by.get((task, claims.two_stage))
        if one is None or two is None:
            continue
        t1, t2 = total_wall(one), total_wall(two)
        ours = 1 - t2 / t1 if t1 and t2 else None
        p1, p2 = one["paper"] or {}, two["paper"] or {}
        paper = (1 - sum(p2["seconds"]) / sum(p1["seconds"])
                 if p1.get("seconds") and p2.get("seconds") else None)
        out.append({"task": task, "one_stage_s": total_wall(one), "two_stage_s": total_wall(two),
                    "reduction": ours, "paper_reduction": paper,
                    "both_solved": one["success"] and two["success"]})
    return out


def paper_exclusions(task_args: Sequence[str], overrides: Sequence[str],
                     model: str | None = None) -> list[str]:
    """Why cells of these tasks do not solve the paper's problem; [] when they do.

    The paper's problem is a shipped task (T1-T4, named, not a .toml path) of the shipped
    model with no ``--set`` override; another N or T, other weights, a user's task file or
    another body make the paper's numbers not comparable.

    Parameters
    ----------
    task_args : sequence of str
        Tasks as given (shipped names or .toml paths).
    overrides : sequence of str
        ``--set KEY=VALUE`` overrides.
    model : str or None
        ``--model`` TOML file; None: the shipped model.

    Returns
    -------
    list of str
        The reasons, e.g. ``"--set N=50"`` or ``"task my.toml"``.
    """
    shipped = task_names()
    return ([f"--set {o}" for o in overrides]
            + [f"task {a}" for a in task_args if a not in shipped]
            + ([f"--model {model}"] if model is not None else []))


def paper_problem(config: BenchConfig, task: TaskRef) -> bool:
    """Whether a cell of ``task`` solves the paper's problem (:func:`paper_exclusions`).

    Parameters
    ----------
    config : BenchConfig
        Its ``overrides`` and ``model`` count.
    task : TaskRef
    """
    return not paper_exclusions([task.arg], config.overrides, config.model)


def bench_results(config: BenchConfig, executions: Sequence[Execution], wall_s: float,
                  interrupted: bool = False, git_start: str | None = None) -> dict[str, Any]:
    """The ``getup.bench/1`` results: one cell per (task, column), repeats folded in.

    ``wall_s`` is the whole bench's wall time, s; ``git_start`` see :func:`bench_provenance`.

    Parameters
    ----------
    config : BenchConfig
    executions : sequence of Execution
        Every finished cell run, any order.
    wall_s : float
        Wall time of the whole bench, s.
    interrupted : bool
        Ctrl-C stopped the bench.
    git_start : str, optional
        :func:`git_state` at the start of the bench.
    """
    data = load_bench_data()
    groups: dict[tuple[str, str], list[Execution]] = {}
    for e in executions:
        groups.setdefault((e.cell.task.name, e.cell.column.key), []).append(e)
    cells = [cell_record(sorted(groups[(t.name, c.key)], key=lambda e: e.cell.repeat),
                         data.paper.get((t.name, c.key)) if paper_problem(config, t) else None,
                         config.out)
             for t in config.tasks for c in config.columns if (t.name, c.key) in groups]
    return {"format": BENCH_FORMAT, "cells": cells, "wall_s": wall_s, "jobs": config.jobs,
            "provenance": bench_provenance(config, executions, git_start), "repeat": config.repeat,
            "interrupted": interrupted, "paper_setup": dict(data.setup),
            "graph_nodes": graph_nodes(load_model(config.model)),
            "two_stage_reductions": two_stage_reductions(cells, data.claims)}
