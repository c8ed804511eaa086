"""Another body: a 5 % heavier copy of Table I, its own equilibrium poses, then a solve.

The shipped tasks' start and goal poses are static equilibria of the shipped body; with
other masses they are not, and a solve from them is infeasible. So the example copies a
task, recomputes its poses for the new body (what ``getup poses --model`` does), and
solves. Usage::

    python examples/another_body.py [TASK] [N] [OUT]    # defaults: T3 40 runs/example-heavy
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

from getup.check import check_run
from getup.io.records import data_path
from getup.io.runs import read_run, write_run
from getup.io.task import load_task, write_poses
from getup.model.params import load_contact, load_model
from getup.solve.plan import make_strategy
from getup.solve.poses import task_poses
from getup.solve.runner import run_strategy

SCALE = 1.05
"""Factor on every link mass and moment of inertia."""


def scaled_model(path: Path) -> Path:
    """Write a copy of the shipped model.toml with masses and inertias times SCALE."""
    text = data_path("model.toml").read_text()
    for key in ("m", "I"):
        match = re.search(rf"^{key} = \[([^\]]*)\]", text, flags=re.M)
        values = ", ".join(f"{SCALE * float(v):.6g}" for v in match.group(1).split(","))
        text = text[:match.start(1)] + values + text[match.end(1):]
    path.write_text(text)
    return path


def main(task_name: str = "T3", N: int = 40, out: str = "runs/example-heavy") -> int:
    """Solve a copy of ``task_name`` for the heavier body; 0 if solved and checked."""
    folder = Path(out)
    folder.parent.mkdir(parents=True, exist_ok=True)
    model = load_model(scaled_model(folder.with_suffix(".model.toml")))
    task_file = folder.with_suffix(".task.toml")
    shipped = data_path("tasks", f"{task_name}.toml").read_text()
    task_file.write_text(re.sub(r'^name = ".*"', f'name = "{task_name}-heavy"', shipped,
                                count=1, flags=re.M))  # a task of its own needs its own name
    start, goal = task_poses(model, load_contact("nominal"), load_task(str(task_file)))
    write_poses(task_file, start, goal)
    print(f"body {sum(model.m):.2f} kg; new start pose {start.round(4)}")
    task = load_task(str(task_file), [f"N={N}"])
    outcome = run_strategy(task, make_strategy("A", "F+C", "2S"), model)
    write_run(folder, outcome.summary, outcome.traj, outcome.warm, force=True)
    failed = [r.line() for r in check_run(read_run(folder)) if not r.ok]
    print(f"{'solved' if outcome.success else 'FAILED'}: {outcome.summary['iterations']} "
          f"iterations; " + ("; ".join(failed) or f"all checks pass -> {folder}"))
    return 0 if outcome.success and not failed else 1


if __name__ == "__main__":
    args = sys.argv[1:]
    sys.exit(main(*(args[:1] or ["T3"]), *([int(args[1])] if len(args) > 1 else []),
                  *args[2:3]))
