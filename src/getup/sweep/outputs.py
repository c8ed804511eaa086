"""``DIR/sweep.json`` and ``DIR/results.csv`` (docs/conventions.md, section Sweeps), from the rows.

A row of ``results.csv`` is one item: key, status, success, check, iterations, wall_s,
objective, run, then one column per varied parameter (named as its spec key), then
task, strategy, plans (what each plan of a portfolio strategy gave, the winner starred),
poses_recomputed, simulation (what ``[simulate]`` gave, if the spec has one), process_s,
exit_code and log. Both files are written
to a temporary name and renamed, so a reader never sees half of one.
"""

from __future__ import annotations

import csv
import io
import json
import os
import platform
import shlex
import sys
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from getup import numerics
from getup._version import __version__
from getup.sweep.items import Item
from getup.sweep.journal import ok

SWEEP_FORMAT = "getup.sweep/1"
FIRST = ("key", "status", "success", "check", "iterations", "wall_s", "objective", "run")
LAST = ("task", "strategy", "plans", "poses_recomputed", "simulation", "process_s", "exit_code",
        "log")


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def param_columns(items: Sequence[Item]) -> list[str]:
    """The varied parameters, in the order they first appear."""
    return list(dict.fromkeys(k for item in items for k, _ in item.params))


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, list | tuple):
        return json.dumps(list(value))
    if isinstance(value, float):
        return repr(value)
    return str(value)


def result_rows(items: Sequence[Item], rows: dict[str, dict]) -> list[dict[str, Any]]:
    """One record a finished item, in the items' order: its row and its parameters.

    Parameters
    ----------
    items : sequence of Item
    rows : dict
        Item key -> row.

    Returns
    -------
    list of dict
        Each row with the item's ``params``, ``task`` and ``strategy`` added.
    """
    out = []
    for item in items:
        row = rows.get(item.key)
        if row is None:
            continue
        out.append({**row, **dict(item.params), "task": item.task, "strategy": item.strategy})
    return out


def write_results_csv(path: Path, items: Sequence[Item], rows: dict[str, dict]) -> Path:
    """``results.csv``: one line a finished item (columns: module docstring).

    Parameters
    ----------
    path : Path
        The file to write.
    items : sequence of Item
    rows : dict
        Item key -> row.

    Returns
    -------
    Path
        ``path``.
    """
    params = [c for c in param_columns(items) if c not in FIRST]
    columns = [*FIRST, *params, *[c for c in LAST if c not in params]]
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(columns)
    for rec in result_rows(items, rows):
        writer.writerow([_cell(rec.get(c)) for c in columns])
    _write_atomic(path, buf.getvalue())
    return path


def provenance() -> dict[str, Any]:
    """Versions, machine and command of the sweep."""
    import casadi
    import dask
    import distributed

    return {"getup": __version__, "casadi": casadi.__version__, "dask": dask.__version__,
            "distributed": distributed.__version__,
            "numerics": "pinned" if numerics.wanted() else "native",  # the items' processes
            "python": platform.python_version(),
            "platform": platform.platform(), "cpu_count": os.cpu_count(),
            "command": shlex.join(["getup", *sys.argv[1:]]),
            "date": datetime.now(UTC).isoformat(timespec="seconds")}


def sweep_record(spec_table: dict, items: Sequence[Item], rows: dict[str, dict],
                 wall_s: float, engine: dict[str, Any], interrupted: bool) -> dict[str, Any]:
    """``sweep.json``: format, spec, n, done (finished rows), failed (rows not solved and
    checked), wall_s, engine, provenance; plus ok, interrupted and the status counts.

    Parameters
    ----------
    spec_table : dict
        The spec as parsed from TOML.
    items : sequence of Item
        Every item of the sweep.
    rows : dict
        Item key -> row, of the finished items.
    wall_s : float
        Wall time of the sweep, s.
    engine : dict
        :meth:`getup.sweep.engine.Engine.info`.
    interrupted : bool
        Ctrl-C stopped the sweep.
    """
    mine = [rows[i.key] for i in items if i.key in rows]
    statuses: dict[str, int] = {}
    for row in mine:
        statuses[row["status"]] = statuses.get(row["status"], 0) + 1
    return {"format": SWEEP_FORMAT, "spec": spec_table, "n": len(items), "done": len(mine),
            "failed": sum(not ok(r) for r in mine), "ok": sum(ok(r) for r in mine),
            "wall_s": wall_s, "engine": engine, "provenance": provenance(),
            "interrupted": interrupted, "statuses": statuses}


def write_sweep_json(path: Path, record: dict[str, Any]) -> Path:
    """Write ``sweep.json`` atomically.

    Parameters
    ----------
    path : Path
        The file to write.
    record : dict
        :func:`sweep_record`.

    Returns
    -------
    Path
        ``path``.
    """
    _write_atomic(path, json.dumps(record, indent=2, default=str) + "\n")
    return path
