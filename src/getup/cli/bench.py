"""Sub-command ``getup bench``: reproduce the paper's Table II, every cell its own process."""

from __future__ import annotations

import argparse
import time

from getup.bench.cells import Execution, make_config, run_cells
from getup.cli.values import given
from getup.io.limits import REPEAT, WORKERS
from getup.io.task import task_names
from getup.solve.overrides import all_keys
from getup.solve.plan import plan_names

DEFAULT_OUT = "bench"


def _cell_line(e: Execution) -> str:
    """One finished cell: name, status, iterations, seconds, check."""
    s = e.summary
    if s is None:
        return f"{e.cell.folder.name:24s} {e.status}  (log: {e.cell.log})"
    its = "+".join(str(st["iterations"]) for st in s["stages"])
    check = {None: "not checked", True: "check ok", False: "check FAILED"}[e.check_passed]
    word = "solved" if s["success"] else "FAILED"
    return (f"{e.cell.folder.name:24s} {word:6s} {e.status:28s} {its:>9s} it "
            f"{s['wall_s']:8.2f} s  {check}")


def cmd_bench(args: argparse.Namespace) -> int:
    """``getup bench``: run the cells, write results.json, table.csv, table.md.

    Returns 0 when the bench ran (failed cells are rows of the table), 130 if interrupted;
    bad input raises (exit 2) before any solve.
    """
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
    )

    from getup.bench.results import bench_results, git_state
    from getup.bench.tables import write_outputs
    from getup.cli.errors import UsageError
    from getup.io.outputs import RunDestinationError

    try:
        config = make_config(args.tasks, args.strategies, out=args.out, jobs=args.jobs,
                             repeat=args.repeat, overrides=args.set or [],
                             timeout=args.timeout, reports=not args.no_reports,
                             model=args.model, scheduler=args.scheduler, force=args.force)
    except RunDestinationError as exc:
        raise UsageError(f"--out: {exc.say('--force')}") from None
    k = len(config.tasks) * len(config.columns)
    n = k * config.repeat
    console = Console(stderr=True)
    each = f", {config.repeat} runs each" if config.repeat > 1 else ""
    console.print(f"getup bench: {k} cell{'' if k == 1 else 's'} "
                  f"({', '.join(t.name for t in config.tasks)} x "
                  f"{', '.join(c.key for c in config.columns)}){each}, "
                  f"{config.jobs} at a time -> {config.out}"
                  + (" (replacing its bench: --force)" if (config.out / "results.json").exists()
                     else ""),
                  highlight=False, soft_wrap=True)
    git_start = git_state()
    t0 = time.perf_counter()
    columns = (TextColumn("cells"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    with Progress(*columns, console=console) as progress:
        bar = progress.add_task("cells", total=n)

        def on_done(e: Execution, done: int, total: int) -> None:
            progress.advance(bar)
            progress.console.print(_cell_line(e), highlight=False, soft_wrap=True)

        executions, interrupted = run_cells(config, on_done)
    results = bench_results(config, executions, time.perf_counter() - t0, interrupted,
                            git_start)
    for path in write_outputs(results, config.out):
        print(path)
    solved = sum(c["success"] for c in results["cells"])
    k = len(results["cells"])
    runs = f" ({k} x {config.repeat} runs)" if config.repeat > 1 else ""
    console.print(f"{solved} of {k} cell{'' if k == 1 else 's'}{runs} solved in "
                  f"{results['wall_s']:.1f} s", highlight=False)
    return 130 if interrupted else 0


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
               f"stages a plan ({', '.join(plan_names())}) or a stage-plan .toml path. "
               f"--set keys: {', '.join(all_keys())}.")
    p.add_argument("--tasks", metavar="T1,T2,...",
                   help=f"tasks (names or .toml paths; default all: {','.join(task_names())})")
    p.add_argument("--strategies", metavar="A:F+C:2S,...",
                   help="strategies (default: the columns of getup/data/bench.toml)")
    p.add_argument("--jobs", type=int, default=None,
                   help=f"cells running at a time, 1 to {WORKERS} (default: the number of CPUs)")
    p.add_argument("--repeat", type=int, default=1,
                   help=f"runs of each cell, 1 to {REPEAT} (default 1)")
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
