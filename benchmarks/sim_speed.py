"""How long a closed-loop simulation and a Monte Carlo take: the figures of docs/simulation.md.

Run: ``.venv/bin/python benchmarks/sim_speed.py [--task T2] [--repeat 3] [--samples 100] [--out
DIR] [--engine getup|mujoco]``. Plans ``TASK --margins robust`` into ``DIR/TASK-robust`` unless
it is there, simulates it once under ``qp`` to compile the plant's step and Jacobians, then
times ``--repeat`` single ``qp`` simulations (the plan plus the 2 s hold) and one Monte Carlo
of ``--samples`` samples on two processes (seed 0, kick 0.2 rad/s), and prints each wall time
and the median of the single ones. Quote the numbers with the machine's load: seconds on a
shared machine are only comparable within one run.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

from getup.sim.montecarlo import run_montecarlo
from getup.sim.mujoco.loop import simulate as simulate_mujoco
from getup.sim.simulate import simulate


def _plan(task: str, folder: Path) -> None:
    if (folder / "summary.json").exists():
        return
    cmd = [sys.executable, "-m", "getup", "solve", task, "--margins", "robust",
           "--out", str(folder), "--quiet"]
    subprocess.run(cmd, check=True, env={**os.environ, "OMP_NUM_THREADS": "1"})


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="T2")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--samples", type=int, default=100)
    parser.add_argument("--out", default="bench-sim")
    parser.add_argument("--engine", default="getup", choices=("getup", "mujoco"))
    args = parser.parse_args()
    run = Path(args.out) / f"{args.task}-robust"
    _plan(args.task, run)
    sim = simulate_mujoco if args.engine == "mujoco" else simulate
    sim(run, "qp", label="speed", force=True)  # compile (cached after the first time)
    walls = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        summary = sim(run, "qp", label="speed", force=True)
        walls.append(time.perf_counter() - t0)
        print(f"qp simulation {walls[-1]:.2f} s ({summary['timing']['steps']} steps, "
              f"success {summary['success']})", flush=True)
    print(f"median of {args.repeat}: {statistics.median(walls):.2f} s; "
          f"load average {os.getloadavg()[0]:.1f}")
    t0 = time.perf_counter()
    mc = run_montecarlo(run, "qp", n=args.samples, seed=0, kick=0.2, label="speed", jobs=2,
                        force=True, engine=args.engine)
    print(f"Monte Carlo of {args.samples} samples on 2 processes: "
          f"{time.perf_counter() - t0:.1f} s, survival {mc['success_rate']:.2f}; "
          f"load average {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
