"""Sub-command ``getup bench``: reproduce the paper's Table II, every cell its own process."""

from __future__ import annotations

import argparse

from getup import bench, io, solve
from getup.cli.errors import UsageError
from getup.cli.values import given

DEFAULT_OUT = "bench"


def _cell_line(e) -> str:
    """One finished cell (an :class:`getup.bench.Execution`): name, status, iterations,
    seconds, check."""
    s = e.summary
    if s is None:
        return f"{e.cell.folder.name:24s} {e.status}  (log: {e.cell.log})"
    its = "+".join(str(st["iterations"]) for st in s["stages"])
    check = {None: "not checked", True: "check ok", False: "check FAILED"}[e.check_passed]
    word = "solved" if s["success"] else "FAILED"
    return (f"{e.cell.folder.name:24s} {word:6s} {e.status:28s} {its:>9s} it "
            f"{s['wall_s']:8.2f} s  {check}")


def cmd_bench(args: argparse.Namespace) -> int:
    """``getup bench``: run the cells, write results.json, table.csv, table.md
    (:func:`getup.bench.make_config`, :func:`getup.bench.run_bench`).

    Returns 0 when the bench ran (failed cells are rows of the table), 130 if interrupted;
    bad input raises (exit 2) before any solve.
    """
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    try:
        config = bench.make_config(args.tasks, args.strategies, out=args.out, jobs=args.jobs,
                                   repeat=args.repeat, overrides=args.set or [],
                                   timeout=args.timeout, reports=not args.no_reports,
                                   model=args.model, scheduler=args.scheduler,
                                   force=args.force)
    except io.RunDestinationError as exc:
        raise UsageError(f"--out: {exc.say('--force')}") from None
    console = Console(stderr=True)
    console.print(bench.start_line(config), highlight=False, soft_wrap=True)
    columns = (TextColumn("cells"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    with Progress(*columns, console=console) as progress:
        bar = progress.add_task("cells", total=len(config.tasks) * len(config.columns)
                                * config.repeat)

        def on_done(e, done: int, total: int) -> None:
            progress.advance(bar)
            progress.console.print(_cell_line(e), highlight=False, soft_wrap=True)

        done = bench.run_bench(config, on_done)
    for path in done.paths:
        print(path)
    console.print(bench.summary_line(done), highlight=False)
    return 130 if done.interrupted else 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``bench`` to the ``getup`` command line."""
    p = subparsers.add_parser(
        "bench", help="reproduce the paper's Table II (tasks x strategies)",
        description="Solve every task x strategy cell, each in its own process, and write "
                    "DIR/results.json (format getup.bench/1), DIR/table.csv and DIR/table.md "
                    "(our iterations and seconds beside the paper's). A failed cell is a row "
                    "with its status. Exit 0 when the bench ran, 2 on bad input (checked "
                    "before any solve), 130 interrupted.",
        epilog=f"A strategy is FORCES:CONTACTS:STAGES with forces E|A, contacts F|F+C and "
               f"stages a plan ({', '.join(solve.plan_names())}) or a stage-plan .toml path. "
               f"--set keys: {', '.join(solve.all_keys())}.")
    p.add_argument("--tasks", metavar="T1,T2,...",
                   help=f"tasks (names or .toml paths; default all: {','.join(io.task_names())})")
    p.add_argument("--strategies", metavar="A:F+C:2S,...",
                   help="strategies (default: the columns of getup/data/bench.toml)")
    p.add_argument("--jobs", type=int, default=None,
                   help=f"cells running at a time, 1 to {io.WORKERS} (default: the number of CPUs)")
    p.add_argument("--repeat", type=int, default=1,
                   help=f"runs of each cell, 1 to {io.REPEAT} (default 1)")
    p.add_argument("--out", type=given, metavar="DIR", default=DEFAULT_OUT,
                   help=f"bench folder (default {DEFAULT_OUT}); cells go to DIR/cells")
    p.add_argument("--force", action="store_true",
                   help="replace an existing bench folder (its results and these cells; "
                        "never another folder)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a task key in every cell (as getup solve --set)")
    p.add_argument("--timeout", type=float, default=900.0,
                   help="wall-time limit of one cell (its solve, check and report), s "
                        "(default 900)")
    p.add_argument("--no-reports", action="store_true",
                   help="do not write each cell's report.html")
    p.add_argument("--model", type=given, metavar="TOML",
                   help="body model of every cell (as getup solve --model; default the shipped "
                        "Table I model); the paper's columns then stay empty")
    p.add_argument("--scheduler", type=given, metavar="ADDRESS",
                   help="run the cells on a running Dask scheduler, tcp://HOST:PORT (default: "
                        "a LocalCluster of --jobs workers here)")
    p.set_defaults(handler=cmd_bench)
