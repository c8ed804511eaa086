"""A stage plan of your own, with IPOPT options, solved from Python and checked.

Writes a two-stage plan (the paper's 2S with ``mu_init`` and ``mu_strategy`` set for the
dynamic stage) to a TOML file, solves a task with it, writes the run folder and re-checks
it against the reference dynamics. Usage::

    python examples/tuned_plan.py [TASK] [N] [OUT]      # defaults: T3 30 runs/example-tuned
"""

from __future__ import annotations

import sys
from pathlib import Path

import getup

PLAN = """name = "2S-tuned"
description = "The paper's 2S, with IPOPT's adaptive barrier update in the dynamic stage."

[[stages]]
name = "pseudo-static"
model = "static"
N = 30
contact = "relaxed"

[[stages]]
name = "dynamic"
model = "dynamic"
contact = "nominal"
[stages.ipopt]
mu_strategy = "adaptive"
"""


def main(task_name: str = "T3", N: int = 30, out: str = "runs/example-tuned") -> int:
    """Solve ``task_name`` on ``N`` intervals with the plan above; 0 if solved and checked."""
    folder = Path(out)
    folder.parent.mkdir(parents=True, exist_ok=True)
    plan = folder.with_suffix(".plan.toml")
    plan.write_text(PLAN)
    task = getup.load_task(task_name, [f"N={N}"])
    strategy = getup.load_strategy("A", "F+C", str(plan))  # checked here, IPOPT options too
    outcome = getup.solve_task(task, strategy)
    for stage in outcome.summary["stages"]:
        print(f"{stage['name']:14s} {stage['status']:24s} {stage['iterations']:4d} it  "
              f"objective {stage['objective']:.4f}  options {stage['ipopt']}")
    folder = outcome.write(folder, force=True)
    failed = [r.line() for r in getup.check_run(getup.read_run(folder)) if not r.ok]
    print("\n".join(failed) or f"all checks pass -> {folder}")
    return 0 if outcome.success and not failed else 1


if __name__ == "__main__":
    args = sys.argv[1:]
    sys.exit(main(*(args[:1] or ["T3"]), *([int(args[1])] if len(args) > 1 else []),
                  *args[2:3]))
