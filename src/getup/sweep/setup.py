"""What ``getup sweep`` does, as one library call: a spec's items, folder and engine options
from the command's words (the spec's defaults, the checks), the run, and the files written
after it (sweep.json, results.csv, report.html).

:func:`setup_sweep` builds a :class:`SweepSetup`; :meth:`SweepSetup.run` runs the items not
yet done and writes the files. The command line calls these (and adds its progress bar),
so a Python user gets the command's sweep::

    setup = getup.sweep.setup_sweep("grid", workers=2)
    done = setup.run()
    print(setup.summary_line(done))
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from getup.io.limits import WORKERS, check_count, check_name
from getup.io.records import ConfigError
from getup.sweep.engine import Engine, EngineOptions
from getup.sweep.items import Item, expand
from getup.sweep.run import SweepRun, check_out, run_items
from getup.sweep.spec import SweepSpec, load_spec


@dataclass(frozen=True)
class SweepDone:
    """A finished (or interrupted) sweep: the run, its sweep.json record, the files written."""

    result: SweepRun
    record: dict[str, Any]
    paths: tuple[Path, ...]


@dataclass(frozen=True)
class SweepSetup:
    """A sweep ready to run, as ``getup sweep`` builds it.

    Attributes
    ----------
    spec : SweepSpec
    out : Path
        The sweep folder (checked: a new folder, or this sweep's own).
    items : tuple of Item
        The spec's items (:func:`getup.sweep.items.expand`).
    options : EngineOptions
        The engine's options: the command's, else the spec's ``[resources]``.
    """

    spec: SweepSpec
    out: Path
    items: tuple[Item, ...]
    options: EngineOptions

    def start_line(self, info: dict[str, Any], n: int) -> str:
        """The line ``getup sweep`` prints once the engine (``info``: :meth:`Engine.info`)
        is up with ``n`` items to run."""
        k, w = len(self.items), info["workers"]
        return (f"getup sweep {self.spec.name}: {k} item{'' if k == 1 else 's'}, {n} to run "
                f"({k - n} already in the journal) on {w} worker{'' if w == 1 else 's'} at "
                f"{info['scheduler']} -> {self.out}")

    def run(self, *, retry_failed: bool = False,
            on_start: Callable[[Engine, int], None] | None = None,
            on_row: Callable[[dict[str, Any]], None] | None = None,
            on_tick: Callable[[Engine], None] | None = None) -> SweepDone:
        """Run the items not yet in the journal (with ``retry_failed``, the failed ones
        too), then write sweep.json, results.csv and (when a row is there) report.html.

        Parameters
        ----------
        on_start, on_row, on_tick : callable, optional
            As :func:`getup.sweep.run.run_items` takes them.
        """
        t0 = time.perf_counter()
        result = run_items(self.items, self.out, self.options, retry_failed=retry_failed,
                           on_start=on_start, on_row=on_row, on_tick=on_tick)
        return self.write(result, time.perf_counter() - t0)

    def write(self, result: SweepRun, wall_s: float) -> SweepDone:
        """Write sweep.json, results.csv and report.html of ``result`` (``wall_s``: its
        seconds); the files in the order written."""
        from getup.sweep.outputs import (
            param_columns,
            result_rows,
            sweep_record,
            write_results_csv,
            write_sweep_json,
        )
        from getup.sweep.report import write_sweep_report

        items, out = list(self.items), self.out
        record = sweep_record(self.spec.table, items, result.rows, wall_s, result.engine,
                              result.interrupted)
        record.update(ran=result.ran, resumed=result.resumed)
        paths = [write_sweep_json(out / "sweep.json", record),
                 write_results_csv(out / "results.csv", items, result.rows)]
        records = result_rows(items, result.rows)
        if records:
            paths.append(write_sweep_report(out, f"getup sweep {self.spec.name}", record,
                                            records, param_columns(items),
                                            self.spec.resources.reports))
        return SweepDone(result, record, tuple(paths))

    def summary_line(self, done: SweepDone) -> str:
        """The last line ``getup sweep`` prints: finished, passed, run now, resumed."""
        record, result = done.record, done.result
        return (f"{record['ok']} of {record['done']} finished items solved and passed the "
                f"check ({record['n']} in the sweep; {result.ran} run now, {result.resumed} "
                f"from the journal) in {record['wall_s']:.1f} s"
                + ("; interrupted: the same command resumes it" if result.interrupted
                   else ""))


def setup_sweep(spec: str | Path, *, out: str | Path | None = None,
                workers: int | None = None, timeout: float | None = None,
                scheduler: str | None = None) -> SweepSetup:
    """The sweep ``getup sweep SPEC ...`` runs, from the command's words.

    Parameters
    ----------
    spec : str or Path
        A shipped sweep's name or a spec ``.toml`` path.
    out : str or Path, optional
        The sweep folder; None: ``sweeps/<name>``.
    workers : int, optional
        LocalCluster workers (default: the number of CPUs).
    timeout : float, optional
        Wall-time limit of one item, s; None: the spec's ``[resources]`` timeout.
    scheduler : str, optional
        A running Dask scheduler, ``tcp://HOST:PORT``; None: a LocalCluster.

    Raises
    ------
    ConfigError
        Bad input, naming the field (``workers``, ``timeout``, ``scheduler``, the spec's
        keys, its ``name`` when it names the default folder); a folder that is neither new
        nor this sweep's.
    """
    if workers is not None:
        check_count(workers, "workers", WORKERS)
    if timeout is not None and not 0 < timeout < float("inf"):
        raise ConfigError(f"must be a positive number of seconds, got {timeout:g}",
                          field="timeout")
    the_spec = load_spec(spec)
    if out is None:
        check_name(the_spec.name, f"{the_spec.where}name")
    folder = Path(out or Path("sweeps") / the_spec.name)
    check_out(folder, the_spec.name)
    items = tuple(expand(the_spec))
    res = the_spec.resources
    options = EngineOptions(scheduler=scheduler, workers=workers,
                            timeout=timeout or res.timeout, isolation=res.isolation,
                            check=res.check, item_reports=res.item_reports)
    return SweepSetup(the_spec, folder, items, options)
