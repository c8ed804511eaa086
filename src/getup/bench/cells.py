"""``getup bench``: the paper's Table II, every cell (task x strategy x repeat) its own process.

A cell runs ``python -m getup solve TASK ... --out DIR/cells/<name> --force --quiet``
with ``OMP_NUM_THREADS=1``, then a post-processing process (``python -m getup.bench.post
CELL [--report]``, see :func:`getup.bench.post.main`) that re-checks the run folder with
:func:`getup.check.check_run` and writes its ``report.html``; the output of both goes to
``DIR/cells/<name>.log``. :func:`run_cells` keeps ``jobs`` cells running at a time (a thread
pool driving the subprocesses); :func:`getup.bench.results.bench_results` folds them into
the ``getup.bench/1`` results (docs/conventions.md) and :mod:`getup.bench.tables` writes
them out. A failed cell
(solver failure, crash, missing run folder, timeout) is a row with its status, never an
exception.
"""

from __future__ import annotations

import json
import os
import shlex
import shutil
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from getup.bench.paper import load_bench_data
from getup.io.records import ConfigError
from getup.io.runs import RunFormatError, read_run
from getup.io.task import load_task, task_names
from getup.model.params import load_model
from getup.solve.plan import CONTACTS, FORCES, load_plan, plan_names


@dataclass(frozen=True)
class Column:
    """A strategy column ``FORCES:CONTACTS:STAGES``.

    Attributes
    ----------
    forces : {'E', 'A'}
    contacts : {'F', 'F+C'}
    stages : str
        Stage plan name or .toml path, as given.
    plan : str
        The stage plan's own ``name``.
    """

    forces: str
    contacts: str
    stages: str
    plan: str

    @property
    def key(self) -> str:
        """``A:F+C:2S``: the column as written, the key of the paper's numbers."""
        return f"{self.forces}:{self.contacts}:{self.stages}"

    @property
    def slug(self) -> str:
        """``A-FC-2S``: the column in a folder name."""
        stages = Path(self.stages).stem if self.stages.endswith(".toml") else self.stages
        return f"{self.forces}-{self.contacts.replace('+', '')}-{stages}"

    def record(self) -> dict[str, str]:
        """The cell's ``strategy`` entry (plus ``plan_file`` for a plan given by path)."""
        out = {"forces": self.forces, "contacts": self.contacts, "stages": self.plan}
        if self.stages.endswith(".toml"):
            out["plan_file"] = self.stages
        return out


def parse_column(text: str) -> Column:
    """Parse and validate ``FORCES:CONTACTS:STAGES`` (the stage plan is loaded).

    Raises
    ------
    ConfigError
        Naming the strategy and the bad field.
    """
    parts = text.strip().split(":", 2)
    if len(parts) != 3 or not all(parts):
        raise ConfigError(f"{text!r} is not FORCES:CONTACTS:STAGES (e.g. A:F+C:2S)",
                          field="strategies")
    forces, contacts, stages = parts
    if forces not in FORCES:
        raise ConfigError(f"{text!r}: forces {forces!r} is not one of {', '.join(FORCES)}",
                          field="strategies")
    if contacts not in CONTACTS:
        raise ConfigError(f"{text!r}: contacts {contacts!r} is not one of "
                          f"{', '.join(CONTACTS)}", field="strategies")
    if not stages.endswith(".toml") and stages not in plan_names():
        raise ConfigError(f"{text!r}: stages {stages!r} is not a stage plan "
                          f"({', '.join(plan_names())}, or a path to a .toml file)",
                          field="strategies")
    try:
        plan = load_plan(stages)
    except ConfigError as exc:
        raise ConfigError(f"{text!r}: stages: {exc}", field="strategies") from None
    return Column(forces, contacts, stages, plan.name)


@dataclass(frozen=True)
class TaskRef:
    """A task as the user named it (``arg``: name or .toml path) and its own ``name``."""

    arg: str
    name: str


@dataclass(frozen=True)
class BenchConfig:
    """A validated bench: tasks x columns x repeats, and how to run them.

    Attributes
    ----------
    tasks : tuple of TaskRef
    columns : tuple of Column
    out : Path
        The bench folder DIR.
    jobs : int
        Cells running at a time.
    repeat : int
        Runs of each cell.
    overrides : tuple of str
        ``--set KEY=VALUE`` for every solve.
    model : str or None
        ``--model`` TOML for every solve (None: the shipped model).
    timeout : float
        Wall-time limit of one cell's solve process, s.
    reports : bool
        Write each cell's report.html.
    """

    tasks: tuple[TaskRef, ...]
    columns: tuple[Column, ...]
    out: Path
    jobs: int
    repeat: int = 1
    overrides: tuple[str, ...] = ()
    timeout: float = 900.0
    reports: bool = True
    model: str | None = None


def _split(text: str | None) -> list[str]:
    return [s.strip() for s in (text or "").split(",") if s.strip()]


def _unique(items: Sequence[Any], field: str) -> None:
    seen = set()
    for item in items:
        if item in seen:
            raise ConfigError(f"{item!r} is given twice", field=field)
        seen.add(item)


def make_config(tasks: str | None = None, strategies: str | None = None, *, out: str | Path,
                jobs: int | None = None, repeat: int = 1, overrides: Sequence[str] = (),
                timeout: float = 900.0, reports: bool = True,
                model: str | None = None) -> BenchConfig:
    """Validate the whole bench before anything runs.

    Parameters
    ----------
    tasks, strategies : str, optional
        Comma-separated lists; default all tasks and the ``columns`` of bench.toml.

    Raises
    ------
    ConfigError
        Unknown task, bad strategy or stage plan, bad override, a bad model file, or bad
        numbers; ``field`` names the argument.
    """
    if jobs is not None and jobs < 1:
        raise ConfigError(f"must be at least 1, got {jobs}", field="jobs")
    if repeat < 1:
        raise ConfigError(f"must be at least 1, got {repeat}", field="repeat")
    if not timeout > 0:
        raise ConfigError(f"must be positive, got {timeout:g}", field="timeout")
    if model is not None:
        load_model(model)  # a bad file fails here, before any cell runs
        model = str(Path(model).resolve())  # results.json names the file unambiguously
    task_args = _split(tasks) if tasks is not None else task_names()
    columns = [parse_column(c) for c in (_split(strategies) if strategies is not None
                                         else load_bench_data().columns)]
    if not task_args or not columns:
        raise ConfigError("nothing to run (no task or no strategy)",
                          field="tasks" if not task_args else "strategies")
    refs = [TaskRef(arg, load_task(arg, list(overrides)).name) for arg in task_args]
    _unique([r.name for r in refs], "tasks")
    _unique([c.slug for c in columns], "strategies")
    return BenchConfig(tuple(refs), tuple(columns), Path(out), jobs or os.cpu_count() or 1,
                       repeat, tuple(overrides), float(timeout), reports, model)


@dataclass(frozen=True)
class Cell:
    """One solve of the bench: a task, a column and a repeat index (1-based)."""

    task: TaskRef
    column: Column
    repeat: int
    folder: Path

    @property
    def log(self) -> Path:
        """``DIR/cells/<name>.log``: the output of the cell's processes."""
        return self.folder.with_name(self.folder.name + ".log")


def cells_of(config: BenchConfig) -> list[Cell]:
    """All cells, repeat-major (every cell once before any cell twice)."""
    cells = []
    for k in range(1, config.repeat + 1):
        suffix = f"-r{k}" if config.repeat > 1 else ""
        for task in config.tasks:
            for column in config.columns:
                name = f"{task.name}-{column.slug}{suffix}"
                cells.append(Cell(task, column, k, config.out / "cells" / name))
    return cells


@dataclass(frozen=True)
class Execution:
    """What running one cell gave.

    Attributes
    ----------
    returncode : int or None
        Exit code of the solve process; None after a timeout.
    status : str
        IPOPT's status of the last stage, or 'timeout', 'crashed (exit n)', 'interrupted',
        'no run folder (...)'.
    summary : dict or None
        The run folder's summary.json, None when there is no valid run folder.
    process_s : float
        Wall time of the solve process (interpreter start-up and writing included), s.
    check_passed : bool or None
        All checks of :func:`getup.check.check_run` pass; None if not checked.
    checks_failed : tuple of str
    report : Path or None
        The cell's report.html, if written.
    post_s : float
        Wall time of the post-processing process (check + report), s.
    """

    cell: Cell
    returncode: int | None
    status: str
    summary: dict[str, Any] | None
    process_s: float
    check_passed: bool | None = None
    checks_failed: tuple[str, ...] = ()
    report: Path | None = None
    post_s: float = 0.0


def cell_env() -> dict[str, str]:
    """The environment of a cell's processes: one OpenMP thread, headless matplotlib."""
    return {**os.environ, "OMP_NUM_THREADS": "1", "MPLBACKEND": "Agg"}


def solve_command(cell: Cell, overrides: Sequence[str], model: str | None = None) -> list[str]:
    """The ``getup solve`` command line of a cell."""
    c = cell.column
    cmd = [sys.executable, "-m", "getup", "solve", cell.task.arg, "--forces", c.forces,
           "--contacts", c.contacts, "--stages", c.stages, "--out", str(cell.folder),
           "--force", "--quiet"]
    for kv in overrides:
        cmd += ["--set", kv]
    if model is not None:
        cmd += ["--model", model]
    return cmd


def _solve_status(code: int | None, summary: dict | None, problem: str) -> str:
    if code is None:
        return "timeout"
    if code == 130:
        return "interrupted"
    if summary is None:
        return f"crashed (exit {code})" if code not in (0, 1) else f"no run folder ({problem})"
    stages = summary.get("stages") or [{}]
    return str(stages[-1].get("status", "unknown"))


def _run_logged(cmd: list[str], log: Path, timeout: float) -> tuple[int | None, str]:
    """Run ``cmd`` appending stderr (and stdout) to ``log``; returns (exit code, stdout)."""
    with log.open("a") as fh:
        fh.write(f"$ {shlex.join(cmd)}\n")
        fh.flush()
        try:
            proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=fh, text=True,
                                  env=cell_env(), timeout=timeout, check=False)
        except subprocess.TimeoutExpired as exc:
            out = exc.stdout or ""
            out = out.decode(errors="replace") if isinstance(out, bytes) else out
            fh.write(f"{out}\n[getup bench] killed after the {timeout:g} s timeout\n")
            return None, out
        fh.write(proc.stdout if proc.stdout.endswith("\n") or not proc.stdout
                 else proc.stdout + "\n")
        fh.write(f"[getup bench] exit code {proc.returncode}\n")
    return proc.returncode, proc.stdout


def _post_process(cell: Cell, reports: bool, timeout: float) -> dict[str, Any]:
    """Check the cell's run folder (and write its report) in a separate process."""
    cmd = [sys.executable, "-m", "getup.bench.post", str(cell.folder)] + (["--report"] * reports)
    _, out = _run_logged(cmd, cell.log, timeout)
    facts: dict[str, Any] = {}
    for line in out.splitlines():
        try:
            facts.update(json.loads(line) if line.startswith("{") else {})
        except json.JSONDecodeError:
            continue
    return facts


def run_cell(cell: Cell, config: BenchConfig) -> Execution:
    """Solve one cell in a subprocess, then check it (and write its report) in another.

    Never raises for a failing solve: the outcome is in the returned :class:`Execution`.
    """
    if (cell.folder / "summary.json").is_file():  # an earlier bench's run: never read it again
        shutil.rmtree(cell.folder, ignore_errors=True)  # (anything else: the solve refuses it)
    cell.folder.parent.mkdir(parents=True, exist_ok=True)
    cell.log.write_text("")
    t0 = time.perf_counter()
    command = solve_command(cell, config.overrides, config.model)
    code, _ = _run_logged(command, cell.log, config.timeout)
    process_s = time.perf_counter() - t0
    try:
        summary, problem = read_run(cell.folder).summary, ""
    except RunFormatError as exc:
        summary, problem = None, str(exc)
    status = _solve_status(code, summary, problem)
    if summary is None or code == 130:
        return Execution(cell, code, status, summary, process_s)
    t1 = time.perf_counter()
    facts = _post_process(cell, config.reports, config.timeout)
    report = cell.folder / "report.html"
    return Execution(cell, code, status, summary, process_s,
                     check_passed=facts.get("check_passed"),
                     checks_failed=tuple(facts.get("checks_failed", ())),
                     report=report if report.exists() else None,
                     post_s=time.perf_counter() - t1)


CellDone = Callable[[Execution, int, int], None]
"""on_done(execution, cells done, cells in all), called in the main thread."""


def run_cells(config: BenchConfig, on_done: CellDone | None = None
              ) -> tuple[list[Execution], bool]:
    """Run every cell, ``config.jobs`` at a time.

    Returns
    -------
    executions : list of Execution
        In the order of :func:`cells_of`; cells that never ran are left out.
    interrupted : bool
        Ctrl-C stopped the bench (running cells stop at their next IPOPT iteration).
    """
    cells = cells_of(config)
    done: dict[Cell, Execution] = {}
    pool = ThreadPoolExecutor(max_workers=config.jobs)
    futures = {pool.submit(run_cell, cell, config): cell for cell in cells}
    try:
        for future in as_completed(futures):
            done[futures[future]] = future.result()
            if on_done is not None:
                on_done(done[futures[future]], len(done), len(cells))
    except KeyboardInterrupt:
        pool.shutdown(wait=True, cancel_futures=True)
        for future, cell in futures.items():
            if future.done() and not future.cancelled() and cell not in done:
                done[cell] = future.result()
        return [done[c] for c in cells if c in done], True
    pool.shutdown(wait=True)
    return [done[c] for c in cells], False
