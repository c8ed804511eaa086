"""Sub-command ``getup sweep``: many solves of one spec on a Dask cluster, resumable."""

from __future__ import annotations

import argparse

from getup import sweep
from getup.cli.values import given


def _line(row: dict) -> str:
    """One finished item: key, status, iterations, seconds, check."""
    its = row.get("iterations")
    wall = row.get("wall_s")
    mark = "ok    " if sweep.ok(row) else "FAILED"
    return (f"{row['key']} {mark} {row['status']:28s} {its if its is not None else '-':>6} it "
            f"{wall if wall is not None else float('nan'):8.2f} s  check {row['check']}"
            f"{'  poses recomputed' if row.get('poses_recomputed') else ''}")


def _progress(console):
    """The live progress of the items (shown once running)."""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    columns = (TextColumn("{task.fields[label]}"), BarColumn(), MofNCompleteColumn(),
               TextColumn("failed {task.fields[failed]}  running {task.fields[running]}"),
               TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn())
    return Progress(*columns, console=console, transient=False)


def cmd_sweep(args: argparse.Namespace) -> int:
    """``getup sweep``: run the items not yet done, then write sweep.json, results.csv and
    report.html (:func:`getup.sweep.setup_sweep`). Returns 0 when the sweep ran (failed
    items are rows), 130 interrupted."""
    from rich.console import Console

    setup = sweep.setup_sweep(args.spec, out=args.out, workers=args.workers,
                              timeout=args.timeout, scheduler=args.scheduler)
    console = Console(stderr=True)
    counts = {"done": 0, "failed": 0}
    progress = _progress(console)
    bar = None

    def on_start(engine, n: int) -> None:
        nonlocal bar
        info = engine.info()
        console.print(setup.start_line(info, n), highlight=False, soft_wrap=True)
        if info.get("dashboard"):
            console.print(f"Dask dashboard: {info['dashboard']}", highlight=False)
        progress.start()
        bar = progress.add_task("items", total=n, label="items", failed=0, running=0)

    def on_row(row: dict) -> None:
        counts["done"] += 1
        counts["failed"] += not sweep.ok(row)
        progress.update(bar, advance=1, failed=counts["failed"])
        progress.console.print(_line(row), highlight=False, soft_wrap=True)

    def on_tick(engine) -> None:
        progress.update(bar, running=engine.running())

    try:
        done = setup.run(retry_failed=args.retry_failed, on_start=on_start, on_row=on_row,
                         on_tick=on_tick)
    finally:
        if bar is not None:
            progress.stop()
    for path in done.paths:
        print(path)
    console.print(setup.summary_line(done), highlight=False, soft_wrap=True)
    return 130 if done.result.interrupted else 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``sweep`` to the ``getup`` command line."""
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
        epilog=f"Shipped specs: {', '.join(sweep.sweep_names())}. Monte-Carlo distributions: "
               f"{'; '.join(sweep.DISTRIBUTIONS.values())}. A grid axis is a list of values or "
               f"{{ scale = [f, ...] }}. Workers of an external cluster must see DIR at the "
               f"same path and run getup's own environment.")
    p.add_argument("spec", metavar="SPEC", help="sweep spec: a shipped name or a .toml path")
    p.add_argument("--scheduler", type=given, metavar="ADDRESS",
                   help="a running Dask scheduler, tcp://HOST:PORT (default: start a "
                        "LocalCluster here)")
    p.add_argument("--workers", type=int, default=None,
                   help="LocalCluster workers, one thread each (default: the number of CPUs)")
    p.add_argument("--out", type=given, metavar="DIR", help="sweep folder (default sweeps/NAME)")
    p.add_argument("--retry-failed", action="store_true",
                   help="run again the items whose row is not solved and checked")
    p.add_argument("--timeout", type=float, default=None,
                   help="wall-time limit of one item, s (default the spec's [resources] "
                        "timeout, 900)")
    p.set_defaults(handler=cmd_sweep)
