"""getup: whole-body motion planning of a planar humanoid with unscheduled ground contacts.

It plans motions such as getting up from the floor by direct transcription (implicit
midpoint rule, smooth penalty contacts, steady-foot constraints) solved with CasADi and
IPOPT, with the two-stage strategy of the method it implements (``docs/method.md``).
The public API, in the order of a session::

    import getup

    task = getup.load_task("T1")                  # a shipped task, or a path to a .toml
    outcome = getup.solve_task(task)              # strategy A, F+C, 4S-FM on the Table I body
    folder = outcome.write("runs/T1")             # the run folder (docs/conventions.md)
    run = getup.read_run(folder)
    failed = [row for row in getup.check_run(run) if not row.ok]

Other bodies, contact laws and strategies: :func:`load_model`, :func:`load_contact`,
:func:`load_strategy`; equilibrium poses for another body: :func:`task_poses`; execution
margins and re-planning from a neighbouring run: :func:`load_margins` and
:func:`load_neighbour` (``solve_task(margins=..., neighbour=...)``); what ``getup solve``
does, from the command's words (a margin set's grid and plan, ``--set`` overrides, a body
file, ``--warm-start``): :func:`setup_solve`, then ``.solve()``; executing a plan:
:func:`simulate` and :func:`run_montecarlo`, or what ``getup simulate`` does from its
words (the label, the engine, MuJoCo's settings and sensors, a Monte Carlo):
:func:`setup_simulation`, then ``.simulate()``; what ``getup sweep`` does:
:func:`setup_sweep`, then ``.run()``; a body or law changed field by field, validated:
:func:`apply_model`, :func:`apply_contact`. The modules behind these names (``getup.io``,
``getup.model``, ``getup.ocp``, ``getup.solve``, ``getup.check``, ``getup.sim``,
``getup.viz``, ``getup.sweep``, ``getup.bench``, ``getup.cli``) are documented in
``docs/architecture.md``; only the names below are the supported interface. They are
loaded on first use, so ``import getup`` (and the command line's start-up) stays cheap and
importing :mod:`getup.check` loads nothing of the planner.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from getup._version import __version__

if TYPE_CHECKING:
    from getup.check import CheckResult, check_run
    from getup.check.summary import SummaryError
    from getup.io.margins import Margins, load_margins
    from getup.io.records import ConfigError
    from getup.io.runs import Run, RunDestinationError, RunFormatError, read_run, write_run
    from getup.io.task import Task, load_task
    from getup.model.params import ContactParams, ModelParams, load_contact, load_model
    from getup.sim.montecarlo import run_montecarlo
    from getup.sim.setup import SimulationSetup, setup_simulation
    from getup.sim.simulate import simulate
    from getup.solve.outcome import RunOutcome
    from getup.solve.overrides import apply_contact, apply_model
    from getup.solve.plan import Strategy, load_strategy
    from getup.solve.poses import task_poses
    from getup.solve.runner import solve_task
    from getup.solve.setup import SolveSetup, setup_solve
    from getup.solve.warm import Neighbour, load_neighbour
    from getup.sweep.setup import SweepSetup, setup_sweep

_API = {
    "CheckResult": "getup.check", "check_run": "getup.check",
    "ConfigError": "getup.io.records",
    "Run": "getup.io.runs", "RunFormatError": "getup.io.runs", "read_run": "getup.io.runs",
    "write_run": "getup.io.runs", "RunDestinationError": "getup.io.runs",
    "Margins": "getup.io.margins", "load_margins": "getup.io.margins",
    "Neighbour": "getup.solve.warm", "load_neighbour": "getup.solve.warm",
    "simulate": "getup.sim.simulate", "run_montecarlo": "getup.sim.montecarlo",
    "SimulationSetup": "getup.sim.setup", "setup_simulation": "getup.sim.setup",
    "SweepSetup": "getup.sweep.setup", "setup_sweep": "getup.sweep.setup",
    "apply_model": "getup.solve.overrides", "apply_contact": "getup.solve.overrides",
    "SummaryError": "getup.check.summary",
    "Task": "getup.io.task", "load_task": "getup.io.task",
    "ContactParams": "getup.model.params", "ModelParams": "getup.model.params",
    "load_contact": "getup.model.params", "load_model": "getup.model.params",
    "Strategy": "getup.solve.plan", "load_strategy": "getup.solve.plan",
    "task_poses": "getup.solve.poses",
    "RunOutcome": "getup.solve.outcome", "solve_task": "getup.solve.runner",
    "SolveSetup": "getup.solve.setup", "setup_solve": "getup.solve.setup",
}
"""Each public name and the module that defines it."""

__all__ = [
    "CheckResult",
    "ConfigError",
    "ContactParams",
    "Margins",
    "ModelParams",
    "Neighbour",
    "Run",
    "RunDestinationError",
    "RunFormatError",
    "RunOutcome",
    "SimulationSetup",
    "SolveSetup",
    "Strategy",
    "SummaryError",
    "SweepSetup",
    "Task",
    "__version__",
    "apply_contact",
    "apply_model",
    "check_run",
    "load_contact",
    "load_margins",
    "load_model",
    "load_neighbour",
    "load_strategy",
    "load_task",
    "read_run",
    "run_montecarlo",
    "setup_simulation",
    "setup_solve",
    "setup_sweep",
    "simulate",
    "solve_task",
    "task_poses",
    "write_run",
]


def __getattr__(name: str) -> Any:
    """Load a public name from its module on first use (PEP 562)."""
    if name not in _API:
        raise AttributeError(f"module 'getup' has no attribute {name!r}")
    value = getattr(importlib.import_module(_API[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_API))
