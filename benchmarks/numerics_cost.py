"""What the pinned numerics cost (docs/reproducibility.md), side by side in one run.

For each repeat, alternating pinned and native (``GETUP_NUMERICS=native``) processes:
- the command line's start (``getup --version``: the re-execution under the pin included);
- one solve's seconds per IPOPT iteration (``getup solve TASK --stages 1S``);
- one qp simulation of that run (``getup simulate RUN``), the plant's compiled code.

Usage: ``python benchmarks/numerics_cost.py [--task T1] [--repeat 3] [--out DIR]``; prints a
Markdown table of medians and the pinned / native ratios.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _run(args: list[str], native: bool, check: bool = True) -> float:
    env = {k: v for k, v in os.environ.items() if k != "GETUP_NUMERICS"}
    if native:
        env["GETUP_NUMERICS"] = "native"
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "getup", *args], env=env, check=check,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="T1")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--out", default=None, help="scratch folder (default a temporary one)")
    args = parser.parse_args()
    out = Path(args.out or tempfile.mkdtemp(prefix="numerics-cost-"))
    rows: dict[str, dict[str, list[float]]] = {m: {"start": [], "per_it": [], "sim": []}
                                               for m in ("pinned", "native")}
    for k in range(args.repeat):
        for mode in ("pinned", "native"):
            native = mode == "native"
            rows[mode]["start"].append(_run(["--version"], native))
            run = out / f"{args.task}-{mode}"
            run = run.with_name(f"{run.name}-{k}")
            _run(["solve", args.task, "--stages", "1S", "--out", str(run), "--quiet"], native)
            s = json.loads((run / "summary.json").read_text())
            rows[mode]["per_it"].append(s["wall_s"] / max(s["iterations"], 1))
            _run(["simulate", str(run), "--label", f"cost-{k}"], native, check=False)  # a fall: 1
            sim = json.loads((run / "sim" / f"cost-{k}" / "summary.json").read_text())
            rows[mode]["sim"].append(sim["wall_s"])
    print(f"| {args.task}, medians of {args.repeat} | pinned | native | pinned / native |")
    print("|---|---|---|---|")
    for key, label in (("start", "`getup --version`, s"), ("per_it", "solve, s an iteration"),
                       ("sim", "qp simulation, s")):
        p, n = (statistics.median(rows[m][key]) for m in ("pinned", "native"))
        print(f"| {label} | {p:.4f} | {n:.4f} | {p / n:.3f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
