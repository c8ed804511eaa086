"""What a child process costs an item: the same warm item forked and spawned, side by side.

Run: ``.venv/bin/python benchmarks/isolation_overhead.py [--repeat 3] [--out DIR]``. Runs
one item (T4, A:F+C:1S, N = 30) once to warm the JIT cache and the worker's fork server,
then ``--repeat`` times with ``isolation = "fork"`` and ``"spawn"`` alternating, and prints
each run's child seconds, solve seconds (the run's own ``wall_s``) and check seconds, then
the medians of child minus solve: what the isolation costs an item besides the solve.
"""

from __future__ import annotations

import argparse
import statistics

from getup.sweep.items import make_item
from getup.sweep.worker import _server, run_item


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--out", default="bench-isolation")
    args = parser.parse_args()
    item = make_item("T4", "A:F+C:1S", ["N=30"]).record()
    run_item(item, args.out, 600)  # warm: JIT compilation and the fork server
    runs: dict[str, list[tuple[float, float, float]]] = {"fork": [], "spawn": []}
    for _ in range(args.repeat):
        for isolation in runs:
            row = run_item(item, args.out, 600, isolation=isolation)
            runs[isolation].append((row["process_s"], row["wall_s"], row["check_s"]))
            print(f"{isolation:5s} child {row['process_s']:7.2f} s  solve {row['wall_s']:7.2f} s"
                  f"  check {row['check_s']:.2f} s", flush=True)
    for isolation, values in runs.items():
        extra = statistics.median(p - w for p, w, _ in values)
        check = statistics.median(c for _, _, c in values)
        print(f"{isolation:5s} median child - solve {extra:.2f} s, check {check:.2f} s")
    print(f"fork server start {_server().start_s:.2f} s")
    _server().close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
