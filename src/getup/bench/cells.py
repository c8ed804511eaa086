"""``getup bench``: the paper's Table II, every cell (task x strategy x repeat) a sweep item.

A cell is an item of the sweep engine (:mod:`getup.sweep`): on a Dask worker, a child
process runs ``getup solve TASK ... --out DIR/cells/<name> --force --quiet`` with one
OpenMP thread, re-checks the run folder with :func:`getup.check.check_run` and writes its
``report.html``; its output goes to ``DIR/cells/<name>.log``. :func:`run_cells` runs the
cells ``jobs`` at a time (an embedded LocalCluster of that many workers, or the cluster of
``scheduler``); :func:`getup.bench.results.bench_results` folds them into the
``getup.bench/1`` results of docs/conventions.md and :mod:`getup.bench.tables` writes them
out. A failed cell (solver failure, crash, missing run folder, timeout, killed worker) is a
row with its status, never an exception.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from getup.bench.paper import load_bench_data
from getup.io.limits import ITEMS, REPEAT, WORKERS, check_count, check_name
from getup.io.outputs import BENCH, check_output
from getup.io.records import ConfigError
from getup.io.runs import RunFormatError, read_run
from getup.io.task import load_task, task_names, task_path
from getup.model.params import load_model
from getup.solve.overrides import apply_model, plan_laws, split_overrides
from getup.solve.plan import CONTACTS, FORCES, load_plan, plan_names
from getup.sweep.engine import EngineOptions
from getup.sweep.items import Item, make_item
from getup.sweep.run import run_items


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
        Wall-time limit of one cell (its solve, check and report), s.
    reports : bool
        Write each cell's report.html.
    scheduler : str or None
        ``tcp://HOST:PORT`` of a Dask scheduler to run the cells on; None: a LocalCluster
        of ``jobs`` workers.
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
    scheduler: str | None = None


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
                model: str | None = None, scheduler: str | None = None,
                force: bool = False) -> BenchConfig:
    """Validate the whole bench before anything runs.

    Parameters
    ----------
    tasks, strategies : str, optional
        Comma-separated lists; default all tasks and the ``columns`` of bench.toml.
    jobs, repeat : int
        At most :data:`getup.io.limits.WORKERS` and :data:`getup.io.limits.REPEAT`; the
        cells (tasks x strategies x repeats) at most :data:`getup.io.limits.ITEMS`.
    force : bool
        Replace an existing bench folder (its results and this bench's cells; other cells
        stay), never another folder (:func:`getup.io.outputs.check_output`).

    Raises
    ------
    ConfigError
        Unknown task, bad strategy or stage plan, bad override, a bad model file, or bad
        numbers; ``field`` names the argument.
    RunDestinationError
        ``out`` may not be written.
    """
    if jobs is not None:
        check_count(jobs, "jobs", WORKERS)
    check_count(repeat, "repeat", REPEAT)
    if not 0 < timeout < float("inf"):
        raise ConfigError(f"must be a positive number of seconds, got {timeout:g}",
                          field="timeout")
    check_output(out, BENCH, force=force)
    if model is not None:
        load_model(model, field="model")  # a bad file fails here, before any cell runs
        model = str(Path(model).resolve())  # results.json names the file unambiguously
    task_args = _split(tasks) if tasks is not None else task_names()
    columns = [parse_column(c) for c in (_split(strategies) if strategies is not None
                                         else load_bench_data().columns)]
    if not task_args or not columns:
        raise ConfigError("nothing to run (no task or no strategy)",
                          field="tasks" if not task_args else "strategies")
    split = split_overrides(overrides)  # task, model.* and contact.* keys, as getup solve
    apply_model(load_model(model), split.model)
    for column in columns:
        plan_laws(load_plan(column.stages), split.contact)
    refs = [TaskRef(arg, load_task(arg, list(split.task)).name) for arg in task_args]
    for ref in refs:  # a cell's folder is named after its task
        check_name(ref.name, f"{task_path(ref.arg).name}: name")
    _unique([r.name for r in refs], "tasks")
    if len(refs) * len(columns) * repeat > ITEMS:
        raise ConfigError(f"{len(refs)} tasks x {len(columns)} strategies x {repeat} repeats "
                          f"are {len(refs) * len(columns) * repeat:,} cells, more than "
                          f"{ITEMS:,}", field="repeat" if repeat > 1 else "strategies")
    _unique([c.slug for c in columns], "strategies")
    EngineOptions(scheduler=scheduler)  # refuses a malformed address (field 'scheduler')
    return BenchConfig(tuple(refs), tuple(columns), Path(out), jobs or os.cpu_count() or 1,
                       repeat, tuple(overrides), float(timeout), reports, model, scheduler)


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


def _absolute(arg: str) -> str:
    """A .toml path made absolute (workers may run elsewhere); a shipped name as it is."""
    return str(Path(arg).resolve()) if arg.endswith(".toml") else arg


def cell_item(cell: Cell, config: BenchConfig) -> Item:
    """The sweep item of a cell: its solve, its folder under DIR, its repeat index.

    Parameters
    ----------
    cell : Cell
    config : BenchConfig
        Gives the ``--set`` overrides and the ``--model`` file of every solve, and the bench
        folder DIR the item's folder is relative to.

    Returns
    -------
    Item
    """
    c = cell.column
    return make_item(_absolute(cell.task.arg), f"{c.forces}:{c.contacts}:{_absolute(c.stages)}",
                     list(config.overrides), config.model, repeat=cell.repeat,
                     folder=Path(os.path.relpath(cell.folder, config.out)).as_posix())


def execution_of(cell: Cell, row: dict[str, Any]) -> Execution:
    """The :class:`Execution` of a cell from its sweep row (the summary read from its folder).

    Parameters
    ----------
    cell : Cell
    row : dict
        The cell's sweep row (``status``, ``exit_code``, ``process_s``, ``check``,
        ``checks_failed``, ``check_s``, ``report_s``).
    """
    code = row.get("exit_code")
    status = row["status"]
    summary = None
    if code is not None and status not in ("timeout", "interrupted"):
        try:
            summary = read_run(cell.folder).summary
        except RunFormatError as exc:
            if status == "no run folder":
                status = f"no run folder ({exc})"
    report = cell.folder / "report.html"
    return Execution(cell, code, status, summary, float(row.get("process_s") or 0.0),
                     check_passed={"pass": True, "fail": False}.get(row.get("check")),
                     checks_failed=tuple(row.get("checks_failed") or ()),
                     report=report if summary is not None and report.exists() else None,
                     post_s=float(row.get("check_s") or 0.0) + float(row.get("report_s") or 0.0))


CellDone = Callable[[Execution, int, int], None]
"""on_done(execution, cells done, cells in all), called in the main thread."""


def run_cells(config: BenchConfig, on_done: CellDone | None = None
              ) -> tuple[list[Execution], bool]:
    """Run every cell on the sweep engine, ``config.jobs`` at a time.

    Each cell is a sweep item (:func:`cell_item`) run by :func:`getup.sweep.run.run_items`
    without resuming: solved, checked and (with ``config.reports``) reported in its own
    child process; every row is also appended to ``DIR/journal.jsonl``.

    Parameters
    ----------
    config : BenchConfig
    on_done : CellDone, optional
        Called after each finished cell, in the main thread.

    Returns
    -------
    executions : list of Execution
        In the order of :func:`cells_of`; cells that never ran are left out.
    interrupted : bool
        Ctrl-C stopped the bench (finished cells are kept, the others cancelled).
    """
    cells = cells_of(config)
    by_key = {cell_item(c, config).key: c for c in cells}
    items = [cell_item(c, config) for c in cells]
    done: dict[Cell, Execution] = {}

    def on_row(row: dict[str, Any]) -> None:
        cell = by_key[row["key"]]
        done[cell] = execution_of(cell, row)
        if on_done is not None:
            on_done(done[cell], len(done), len(cells))

    options = EngineOptions(scheduler=config.scheduler, workers=config.jobs,
                            timeout=config.timeout, check=True, item_reports=config.reports)
    result = run_items(items, config.out, options, resume=False, on_row=on_row)
    return [done[c] for c in cells if c in done], result.interrupted
