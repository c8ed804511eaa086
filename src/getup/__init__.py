"""getup: whole-body motion planning of a planar humanoid with unscheduled ground contacts.

It plans motions such as getting up from the floor by direct transcription (implicit
midpoint rule, smooth penalty contacts, steady-foot constraints) solved with CasADi and
IPOPT, with the two-stage strategy of the method it implements (``docs/method.md``).
The public API, in the order of a session::

    import getup

    task = getup.load_task("T1")                  # a shipped task, or a path to a .toml
    outcome = getup.solve_task(task)              # strategy A, F+C, 2S on the Table I body
    folder = outcome.write("runs/T1")             # the run folder (docs/conventions.md)
    run = getup.read_run(folder)
    failed = [row for row in getup.check_run(run) if not row.ok]

Other bodies, contact laws and strategies: :func:`load_model`, :func:`load_contact`,
:func:`load_strategy`; equilibrium poses for another body: :func:`task_poses`. The modules
behind these names (``getup.io``, ``getup.model``, ``getup.ocp``, ``getup.solve``,
``getup.check``, ``getup.viz``, ``getup.bench``, ``getup.cli``) are documented in
``docs/architecture.md``; only the names below are the supported interface.
"""

from getup._version import __version__
from getup.check import CheckResult, check_run
from getup.io.records import ConfigError
from getup.io.runs import Run, RunFormatError, read_run, write_run
from getup.io.task import Task, load_task
from getup.model.params import ContactParams, ModelParams, load_contact, load_model
from getup.solve.plan import Strategy, load_strategy
from getup.solve.poses import task_poses
from getup.solve.runner import RunOutcome, solve_task

__all__ = [
    "CheckResult",
    "ConfigError",
    "ContactParams",
    "ModelParams",
    "Run",
    "RunFormatError",
    "RunOutcome",
    "Strategy",
    "Task",
    "__version__",
    "check_run",
    "load_contact",
    "load_model",
    "load_strategy",
    "load_task",
    "read_run",
    "solve_task",
    "task_poses",
    "write_run",
]
