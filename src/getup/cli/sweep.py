"""Sub-command ``getup sweep``: many solves of one spec on a Dask cluster, resumable."""

from __future__ import annotations

import argparse
import time
from pathlib import Path


def _line(row: dict) -> str:
    """One finished item: key, status, iterations, seconds, check."""
    from getup.sweep.journal import ok

    its = row.get("iterations")
    wall = row.get("wall_s")
    mark = "ok    " if ok(row) else "FAILED"
    return (f"{row['key']} {mark} {row['status']:28s} {its if its is not None else '-':>6} it "
            f"{wall if wall is not None else float('nan'):8.2f} s  check {row['check']}"
            f"{'  poses recomputed' if row.get('poses_recomputed') else ''}")


def cmd_sweep(args: argparse.Namespace) -> int:
    """``getup sweep``: run the items not yet done, then write sweep.json, results.csv and
    report.html. Returns 0 when the sweep ran (failed items are rows), 130 interrupted."""
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    from getup.io.limits import WORKERS, check_count, check_name
    from getup.io.records import ConfigError
    from getup.sweep.engine import EngineOptions
    from getup.sweep.items import expand
    from getup.sweep.journal import ok
    from getup.sweep.outputs import (
        param_columns,
        result_rows,
        sweep_record,
        write_results_csv,
        write_sweep_json,
    )
    from getup.sweep.report import write_sweep_report
    from getup.sweep.run import check_out, run_items
    from getup.sweep.spec import load_spec

    if args.workers is not None:
        check_count(args.workers, "workers", WORKERS)
    if args.timeout is not None and not 0 < args.timeout < float("inf"):
        raise ConfigError(f"must be a positive number of seconds, got {args.timeout:g}",
                          field="timeout")
    spec = load_spec(args.spec)
    if args.out is None:
        check_name(spec.name, f"{spec.where}name")
    out = Path(args.out or Path("sweeps") / spec.name)
    check_out(out, spec.name)
    items = expand(spec)
    res = spec.resources
    options = EngineOptions(scheduler=args.scheduler, workers=args.workers,
                            timeout=args.timeout or res.timeout, isolation=res.isolation,
                            check=res.check, item_reports=res.item_reports)
    console = Console(stderr=True)
    counts = {"done": 0, "failed": 0}
    columns = (TextColumn("{task.fields[label]}"), BarColumn(), MofNCompleteColumn(),
               TextColumn("failed {task.fields[failed]}  running {task.fields[running]}"),
               TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn())
    progress = Progress(*columns, console=console, transient=False)  # shown once running
    bar = None

    def on_start(engine, n: int) -> None:
        nonlocal bar
        info = engine.info()
        w = info["workers"]
        console.print(f"getup sweep {spec.name}: {len(items)} item"
                      f"{'' if len(items) == 1 else 's'}, {n} to run ({len(items) - n} "
                      f"already in the journal) on {w} worker{'' if w == 1 else 's'} at "
                      f"{info['scheduler']} -> {out}", highlight=False, soft_wrap=True)
        if info.get("dashboard"):
            console.print(f"Dask dashboard: {info['dashboard']}", highlight=False)
        progress.start()
        bar = progress.add_task("items", total=n, label="items", failed=0, running=0)

    def on_row(row: dict) -> None:
        counts["done"] += 1
        counts["failed"] += not ok(row)
        progress.update(bar, advance=1, failed=counts["failed"])
        progress.console.print(_line(row), highlight=False, soft_wrap=True)

    def on_tick(engine) -> None:
        progress.update(bar, running=engine.running())

    t0 = time.perf_counter()
    try:
        result = run_items(items, out, options, retry_failed=args.retry_failed,
                           on_start=on_start, on_row=on_row, on_tick=on_tick)
    finally:
        if bar is not None:
            progress.stop()
    record = sweep_record(spec.table, items, result.rows, time.perf_counter() - t0,
                          result.engine, result.interrupted)
    record.update(ran=result.ran, resumed=result.resumed)
    params = param_columns(items)
    paths = [write_sweep_json(out / "sweep.json", record),
             write_results_csv(out / "results.csv", items, result.rows)]
    records = result_rows(items, result.rows)
    if records:
        paths.append(write_sweep_report(out, f"getup sweep {spec.name}", record, records,
                                        params, res.reports))
    for path in paths:
        print(path)
    console.print(f"{record['ok']} of {record['done']} finished items solved and passed the "
                  f"check ({record['n']} in the sweep; {result.ran} run now, {result.resumed} "
                  f"from the journal) in {record['wall_s']:.1f} s"
                  + ("; interrupted: the same command resumes it" if result.interrupted else ""),
                  highlight=False, soft_wrap=True)
    return 130 if result.interrupted else 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``sweep`` to the ``getup`` command line."""
    from getup.sweep.sampling import DISTRIBUTIONS
    from getup.sweep.spec import sweep_names

    p = subparsers.add_parser(
        "sweep", help="solve every item of a sweep spec on a Dask cluster (resumable)",
        description="Expand SPEC (a shipped sweep name or a .toml path; docs/conventions.md, "
                    "section Sweeps) into items, solve each in its own process on a Dask cluster "
                    "(an embedded LocalCluster, or --scheduler), check each with getup check, "
                    "and write DIR/sweep.json, DIR/results.csv, DIR/report.html and a run "
                    "folder per item. Each finished item is appended to DIR/journal.jsonl: "
                    "the same command again resumes. Exit 0 when the sweep ran (failed items "
                    "are rows), 2 on bad input (nothing written), 130 interrupted (finished "
                    "rows kept).",
        epilog=f"Shipped specs: {', '.join(sweep_names())}. Monte-Carlo distributions: "
               f"{'; '.join(DISTRIBUTIONS.values())}. A grid axis is a list of values or "
               f"{{ scale = [f, ...] }}. Workers of an external cluster must see DIR at the "
               f"same path and run getup's own environment.")
    p.add_argument("spec", metavar="SPEC", help="sweep spec: a shipped name or a .toml path")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="a running Dask scheduler, tcp://HOST:PORT (default: start a "
                        "LocalCluster here)")
    p.add_argument("--workers", type=int, default=None,
                   help="LocalCluster workers, one thread each (default: the number of CPUs)")
    p.add_argument("--out", metavar="DIR", help="sweep folder (default sweeps/NAME)")
    p.add_argument("--retry-failed", action="store_true",
                   help="run again the items whose row is not solved and checked")
    p.add_argument("--timeout", type=float, default=None,
                   help="wall-time limit of one item, s (default the spec's [resources] "
                        "timeout, 900)")
    p.set_defaults(handler=cmd_sweep)
