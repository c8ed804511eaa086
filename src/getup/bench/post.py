"""Post-processing of one ``getup bench`` cell, run in its own process after the solve.

``python -m getup.bench.post CELL [--report]`` re-checks the run folder CELL against the
reference dynamics and, with ``--report``, writes ``CELL/report.html``; it prints one JSON
object a line on stdout for :mod:`getup.bench.cells` to collect.
"""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Sequence

from getup.io.runs import RunFormatError, read_run


def main(argv: Sequence[str]) -> int:
    """``python -m getup.bench.post CELL [--report]``: check a run folder, optionally report it.

    Prints one JSON object a line on stdout: {check_passed, checks_failed, check_s} and,
    with ``--report``, {report_s} once ``CELL/report.html`` is written. Check lines go to
    stderr (the cell's log). Returns 0, or 1 if the folder is not a valid run.
    """
    from getup.check import check_run

    t0 = time.perf_counter()
    try:
        run = read_run(argv[0])
        results = check_run(run)
    except RunFormatError as exc:  # includes a summary the checker cannot judge
        print(f"getup bench: {exc}", file=sys.stderr)
        return 1
    for r in results:
        print("  " + r.line(), file=sys.stderr)
    failed = [r.name for r in results if not r.ok]
    print(json.dumps({"check_passed": not failed, "checks_failed": failed,
                      "check_s": time.perf_counter() - t0}), flush=True)
    if "--report" in argv[1:]:
        from getup.viz.report import write_report

        t1 = time.perf_counter()
        write_report([run], run.path / "report.html")
        print(json.dumps({"report_s": time.perf_counter() - t1}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
