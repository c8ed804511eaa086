"""How much the sweep engine costs: a 40-item sweep of about 2-second solves on 2 workers.

Run: ``.venv/bin/python benchmarks/sweep_efficiency.py [--items 40] [--workers 2]
[--isolation fork|spawn] [--out DIR]``. Not a test: it prints (and writes to DIR/bench.json)

- ``start_s``: LocalCluster start-up (workers ready), s;
- ``server_s``: a worker's fork-server start (NumPy, CasADi, getup imported once), s;
- ``wall_s``: the sweep from submitting the first item to the last row journalled, s;
- ``solve_sum_s``: the sum of the items' solve times (``wall_s`` of their summary.json:
  problem construction, JIT lookup and IPOPT), s;
- ``process_sum_s``: the sum of the items' child-process lifetimes (solve plus argument
  parsing, destination check, writing the run folder, ``getup check``), s;
- ``efficiency``: wall_s / (solve_sum_s / workers), the target being at most 1.15;
- ``engine_per_item_s``: (wall_s * workers - solve_sum_s) / items, what the engine costs
  an item (child, check, Dask, journal), with its parts: ``child_overhead_s`` (median of
  process - solve, of which ``check_s``) and ``dask_per_item_s`` (the rest).

The items differ only in ``goal_tol`` (a bound, not part of the compiled stage functions),
so they share one JIT compilation, done once before the timing starts.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

from getup.sweep.engine import Engine, EngineOptions
from getup.sweep.items import make_item
from getup.sweep.journal import Journal

TASK, STRATEGY, N = "T2", "A:F:1S", 100
"""About 2 s a solve on a quiet core of the development machine (README's results)."""


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--items", type=int, default=40)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--isolation", choices=("fork", "spawn"), default="fork")
    parser.add_argument("--out", default="bench-sweep")
    args = parser.parse_args()
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    (out / "journal.jsonl").unlink(missing_ok=True)
    forces, contacts, stages = STRATEGY.split(":")
    subprocess.run([sys.executable, "-m", "getup", "solve", TASK, "--forces", forces,
                    "--contacts", contacts, "--stages", stages, "--N", str(N), "--out",
                    str(out / "warm-up"), "--force", "--quiet"], check=True,
                   stdout=subprocess.DEVNULL)  # compiles the stage functions once
    items = [make_item(TASK, STRATEGY, [f"N={N}", f"goal_tol={0.05 + 1e-4 * k!r}"])
             for k in range(args.items)]
    journal = Journal(out)
    rows = []
    t0 = time.perf_counter()
    with Engine(EngineOptions(workers=args.workers, isolation=args.isolation)) as engine:
        start_s = time.perf_counter() - t0
        servers = engine.client.run(_warm)  # the fork servers, before the clock starts
        t1 = time.perf_counter()

        def on_row(row):
            journal.append(row)
            rows.append(row)

        engine.run([i.record() for i in items], out, on_row)
        wall = time.perf_counter() - t1
    solve = [r["wall_s"] for r in rows]
    process = [r["process_s"] for r in rows]
    check = [r["check_s"] or 0.0 for r in rows]
    w = args.workers
    child = statistics.median(p - s for p, s in zip(process, solve))
    result = {
        "items": len(rows), "workers": w, "isolation": args.isolation,
        "ok": sum(r["success"] and r["check"] == "pass" for r in rows),
        "start_s": start_s, "server_s": statistics.median(servers.values()),
        "wall_s": wall, "solve_sum_s": sum(solve), "process_sum_s": sum(process),
        "solve_median_s": statistics.median(solve),
        "efficiency": wall / (sum(solve) / w),
        "engine_per_item_s": (wall * w - sum(solve)) / len(rows),
        "child_overhead_s": child, "check_s": statistics.median(check),
        "dask_per_item_s": (wall * w - sum(process)) / len(rows),
    }
    (out / "bench.json").write_text(json.dumps(result, indent=2) + "\n")
    for key, value in result.items():
        print(f"{key:18s} {value:.3f}" if isinstance(value, float) else f"{key:18s} {value}")
    return 0


def _warm() -> float:
    """On a worker: start its fork server now; its start-up time, s."""
    from getup.sweep.worker import _server

    server = _server()
    if server.proc is None:
        server._start()
    return server.start_s


if __name__ == "__main__":
    sys.exit(main())
