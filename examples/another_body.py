"""Another body: a 5 % heavier copy of Table I, its own equilibrium poses, then a solve.

The shipped tasks' start and goal poses are static equilibria of the shipped body; with
other masses they are not, and a solve from them is infeasible. So the example recomputes
the task's poses for the new body (what ``getup poses --model`` does), gives the task a
name of its own, and solves it. Usage::

    python examples/another_body.py [TASK] [N] [OUT]    # defaults: T3 40 runs/example-heavy
"""

from __future__ import annotations

import dataclasses
import sys

import getup

SCALE = 1.05
"""Factor on every link mass and moment of inertia."""


def main(task_name: str = "T3", N: int = 40, out: str = "runs/example-heavy") -> int:
    """Solve ``task_name`` for the heavier body; 0 if solved and checked."""
    shipped = getup.load_model()
    model = dataclasses.replace(shipped, m=tuple(SCALE * m for m in shipped.m),
                                I=tuple(SCALE * i for i in shipped.I))
    task = getup.load_task(task_name, [f"N={N}"])
    start, goal = getup.task_poses(model, getup.load_contact("nominal"), task)
    task = dataclasses.replace(task, name=f"{task_name}-heavy", q_start=tuple(start),
                               q_goal=tuple(goal))  # a task of its own needs its own name
    print(f"body {sum(model.m):.2f} kg; new start pose {start.round(4)}")
    outcome = getup.solve_task(task, getup.load_strategy("A", "F+C", "2S"), model)
    folder = outcome.write(out, force=True)
    failed = [r.line() for r in getup.check_run(getup.read_run(folder)) if not r.ok]
    print(f"{'solved' if outcome.success else 'FAILED'}: {outcome.summary['iterations']} "
          f"iterations; " + ("; ".join(failed) or f"all checks pass -> {folder}"))
    return 0 if outcome.success and not failed else 1


if __name__ == "__main__":
    args = sys.argv[1:]
    sys.exit(main(*(args[:1] or ["T3"]), *([int(args[1])] if len(args) > 1 else []),
                  *args[2:3]))
