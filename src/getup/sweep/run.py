"""Run a list of items into a sweep folder: resume from the journal, run the rest, journal each row.

:func:`run_items` is what ``getup sweep`` and ``getup bench`` share: the items whose key
already has a row in ``DIR/journal.jsonl`` are not run again (with ``retry_failed``, those
whose row is not :func:`~getup.sweep.journal.ok` are), the others go to the
:class:`~getup.sweep.engine.Engine`, and each row is journalled as it arrives.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from getup.io.outputs import SWEEP, RunDestinationError, check_output
from getup.io.records import ConfigError
from getup.sweep.engine import Engine, EngineOptions
from getup.sweep.items import Item, grid_size
from getup.sweep.journal import Journal, ok


@dataclass
class SweepRun:
    """What a run of items gave.

    Attributes
    ----------
    rows : dict
        key -> row, for every item with a row (earlier ones from the journal included).
    ran : int
        Items run this time.
    resumed : int
        Items whose row came from the journal.
    wall_s : float
        Wall time of this run, engine start-up included, s.
    interrupted : bool
    engine : dict
        :meth:`Engine.info`.
    """

    rows: dict[str, dict[str, Any]] = field(default_factory=dict)
    ran: int = 0
    resumed: int = 0
    wall_s: float = 0.0
    interrupted: bool = False
    engine: dict[str, Any] = field(default_factory=dict)


def check_out(out: Path, name: str) -> Path:
    """Refuse a sweep folder that is a file, another command's or another spec's.

    A new or empty folder is started, a sweep folder of the spec ``name`` is resumed
    (:data:`getup.io.outputs.SWEEP`, :func:`getup.io.outputs.check_output`).

    Parameters
    ----------
    out : Path
        The sweep folder.
    name : str
        The spec's name (checked as a folder name: :func:`getup.io.outputs.check_name`).

    Returns
    -------
    Path
        ``out`` resolved.

    Raises
    ------
    ConfigError
        ``field="out"``.
    """
    try:
        target = check_output(out, SWEEP)
    except RunDestinationError as exc:
        raise ConfigError(exc.say("--force"), field="out") from None
    try:
        earlier = json.loads((target / "sweep.json").read_text())["spec"]["name"]
    except (OSError, ValueError, KeyError, TypeError):
        earlier = name
    if earlier != name:
        raise ConfigError(f"{out} is the folder of the sweep {earlier!r}, not of {name!r}; "
                          f"give another folder", field="out")
    return target


def pending(items: Sequence[Item], rows: dict[str, dict], retry_failed: bool) -> list[Item]:
    """The items to run: those without a row, and with ``retry_failed`` those not ok.

    Parameters
    ----------
    items : sequence of Item
    rows : dict
        Item key -> row, from the journal.
    retry_failed : bool
        Run again the items whose row is not :func:`~getup.sweep.journal.ok`.
    """
    return [i for i in items
            if i.key not in rows or (retry_failed and not ok(rows[i.key]))]


def run_items(items: Sequence[Item], out: Path, options: EngineOptions, *,
              retry_failed: bool = False, resume: bool = True,
              on_start: Callable[[Engine, int], None] | None = None,
              on_row: Callable[[dict[str, Any]], None] | None = None,
              on_tick: Callable[[Engine], None] | None = None) -> SweepRun:
    """Run the items not yet done into ``out``, journalling each row as it finishes.

    Parameters
    ----------
    resume : bool
        Take finished rows from the journal (False: run every item, as the bench does).
    on_start : callable, optional
        ``on_start(engine, n_to_run)`` once the cluster is up.
    on_row, on_tick : callable, optional
        Each finished row; about once a second.

    Raises
    ------
    ConfigError
        An unreachable scheduler, workers that do not see ``out``.
    """
    t0 = time.perf_counter()
    created = not out.exists()
    out.mkdir(parents=True, exist_ok=True)
    journal = Journal(out)
    rows = journal.read() if resume else {}
    keys = {i.key for i in items}
    # longest first (by grid size; a stable sort keeps the spec's order otherwise)
    todo = sorted(pending(items, rows, retry_failed), key=grid_size, reverse=True)
    result = SweepRun(rows={k: r for k, r in rows.items() if k in keys},
                      resumed=len(items) - len(todo))
    if not todo:
        result.wall_s = time.perf_counter() - t0
        return result
    started = False
    try:
        with Engine(options) as engine:
            engine.check_folder(out)
            started = True
            result.engine = engine.info()
            if on_start is not None:
                on_start(engine, len(todo))

            def row_done(row: dict[str, Any]) -> None:
                journal.append(row)
                result.rows[row["key"]] = row
                result.ran += 1
                if on_row is not None:
                    on_row(row)

            tick = (lambda: on_tick(engine)) if on_tick is not None else None
            result.interrupted = engine.run([i.record() for i in todo], out, row_done, tick)
    except BaseException:
        if not started and created and not any(out.iterdir()):
            out.rmdir()  # no usable cluster: leave no empty folder behind
        raise
    result.wall_s = time.perf_counter() - t0
    return result
