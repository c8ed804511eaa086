"""What ``getup bench`` does once its cells are set (:func:`getup.bench.cells.make_config`),
as one library call: the cells run, results.json, table.csv and table.md written, and the
lines the command prints around them.

The command line calls these (and adds its progress bar), so a Python user gets the
command's bench::

    config = getup.bench.make_config("T1", "A:F+C:2S", out="bench", jobs=2)
    done = getup.bench.run_bench(config)
    print(getup.bench.summary_line(done))
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from getup.bench.cells import BenchConfig, CellDone, run_cells
from getup.bench.results import bench_results, git_state
from getup.bench.tables import write_outputs


@dataclass(frozen=True)
class BenchDone:
    """A finished (or interrupted) bench: its ``getup.bench/1`` results, the files written."""

    config: BenchConfig
    results: dict[str, Any]
    paths: tuple[Path, ...]
    interrupted: bool


def start_line(config: BenchConfig) -> str:
    """The line ``getup bench`` prints before the cells run."""
    k = len(config.tasks) * len(config.columns)
    each = f", {config.repeat} runs each" if config.repeat > 1 else ""
    return (f"getup bench: {k} cell{'' if k == 1 else 's'} "
            f"({', '.join(t.name for t in config.tasks)} x "
            f"{', '.join(c.key for c in config.columns)}){each}, "
            f"{config.jobs} at a time -> {config.out}"
            + (" (replacing its bench: --force)" if (config.out / "results.json").exists()
               else ""))


def run_bench(config: BenchConfig, on_done: CellDone | None = None) -> BenchDone:
    """Run every cell (:func:`getup.bench.cells.run_cells`), then write results.json,
    table.csv and table.md into ``config.out``.

    Parameters
    ----------
    config : BenchConfig
    on_done : callable, optional
        ``on_done(execution, done, total)`` after each cell.
    """
    git_start = git_state()
    t0 = time.perf_counter()
    executions, interrupted = run_cells(config, on_done)
    results = bench_results(config, executions, time.perf_counter() - t0, interrupted,
                            git_start)
    paths = tuple(write_outputs(results, config.out))
    return BenchDone(config, results, paths, interrupted)


def summary_line(done: BenchDone) -> str:
    """The last line ``getup bench`` prints: the cells solved and the seconds."""
    results, repeat = done.results, done.config.repeat
    solved = sum(c["success"] for c in results["cells"])
    k = len(results["cells"])
    runs = f" ({k} x {repeat} runs)" if repeat > 1 else ""
    return f"{solved} of {k} cell{'' if k == 1 else 's'}{runs} solved in {results['wall_s']:.1f} s"
