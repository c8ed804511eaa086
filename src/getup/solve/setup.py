"""What ``getup solve`` does, as one library call: the problem from names, paths and
``--set`` overrides, with every rule of the command (a margin set's grid and stage plan, the
body's overrides, the stage laws, the neighbour to re-plan from).

:func:`setup_solve` builds a :class:`SolveSetup`; its :meth:`SolveSetup.solve` is the run.
The command line, sweeps and benches call these, so a Python user gets the command's run
bit for bit::

    setup = getup.setup_solve("T3", margins="robust")
    outcome = setup.solve()
    outcome.write("runs/T3-robust")
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from getup.io.limits import check_name
from getup.io.margins import Margins, load_margins
from getup.io.records import ConfigError, data_path
from getup.io.task import Task, is_shipped_task, load_task, task_path
from getup.model.params import ContactParams, ModelParams, load_model
from getup.solve.build import active_contacts_of
from getup.solve.overrides import (
    CONTACT_PREFIX,
    MODEL_PREFIX,
    apply_model,
    plan_laws,
    split_overrides,
)
from getup.solve.plan import DEFAULT_PLAN, Strategy, load_strategy, plan_path
from getup.solve.runner import RunOutcome, StageProgress, solve_task
from getup.solve.warm import Neighbour, load_neighbour


@dataclass(frozen=True)
class SolveSetup:
    """A problem ready to solve, as ``getup solve`` builds it.

    Attributes
    ----------
    task, strategy, model : Task, Strategy, ModelParams
        The task (with the margin set's N unless an override gave one), the strategy (the
        margin set's stage plan unless one was given) and the body (overrides applied).
    laws : tuple of ContactParams
        Each stage's contact law, the ``contact.*`` overrides applied.
    contact_overrides : tuple of (str, value)
        The ``contact.*`` overrides, as :func:`getup.solve_task` takes them.
    margins : Margins or None
    neighbour : Neighbour or None
        The run to re-plan from (``--warm-start``).
    inputs : tuple of Path
        The files the solve reads (task, stage plan, body, margin set, the neighbour's
        summary): a destination must not be one of them.
    notes : tuple of str
        What the setup changed that a user should be told (a pose replaced by a rest state
        on a rigid floor, for a margin set with ``rest_gap``).
    """

    task: Task
    strategy: Strategy
    model: ModelParams
    laws: tuple[ContactParams, ...]
    contact_overrides: tuple[tuple[str, Any], ...]
    margins: Margins | None
    neighbour: Neighbour | None
    inputs: tuple[Path, ...]
    notes: tuple[str, ...] = ()

    def default_out(self) -> Path:
        """``runs/<task>-<forces>-<contacts>-<plan>`` ('+' left out), the folder
        ``getup solve`` writes without ``--out``.

        Raises
        ------
        ConfigError
            The task's or the stage plan's ``name`` cannot name a folder
            (:func:`getup.io.limits.check_name`), naming the file's field.
        """
        check_name(self.task.name, f"{self.inputs[0].name}: name")
        check_name(self.strategy.plan.name, f"{self.inputs[1].name}: name")
        s = self.strategy
        return Path("runs") / (f"{self.task.name}-{s.forces}-{s.contacts.replace('+', '')}-"
                               f"{s.plan.name}")

    def header(self) -> list[str]:
        """The lines ``getup solve`` prints before the solve: the problem, and the neighbour
        it re-plans from."""
        with_margins = f", margins {self.margins.name}" if self.margins is not None else ""
        lines = [f"getup solve {self.task.name} ({self.task.description}) with "
                 f"{self.strategy.label()}{with_margins}, N={self.task.N}, T={self.task.T:g} s"]
        if self.neighbour is not None:
            looser = self.neighbour.looser
            lines.append(f"final stage only, warm-started from {self.neighbour.path}"
                         + (f" (looser: {'; '.join(looser)})" if looser else ""))
        return lines

    def solve(self, *, progress: StageProgress | None = None,
              on_stage: Callable[[int, dict], None] | None = None) -> RunOutcome:
        """Solve it (:func:`getup.solve_task` with this setup's records).

        Parameters
        ----------
        progress : callable, optional
            Live IPOPT iterations (:data:`getup.solve.runner.StageProgress`).
        on_stage : callable, optional
            Called with (stage index, stage summary) after each stage.
        """
        return solve_task(self.task, self.strategy, self.model, progress=progress,
                          on_stage=on_stage, contact_overrides=self.contact_overrides,
                          margins=self.margins, neighbour=self.neighbour)


def stage_line(index: int, s: dict) -> str:
    """The one-line result of a finished stage (``on_stage``'s summary ``s``)."""
    return (f"stage {index + 1} {s['name']:14s} N={s['N']:<4d} {s['status']:28s} "
            f"{s['iterations']:5d} it  {s['wall_s']:7.2f} s  objective {s['objective']:.6g}")


def result_line(outcome: RunOutcome, folder: str | Path) -> str:
    """The run's one-line result: solved, FAILED or interrupted, each failed stage and what
    followed it (the plan's ``on_failure``), iterations and seconds."""
    summary = outcome.summary
    word = "interrupted" if outcome.interrupted else ("solved" if outcome.success else "FAILED")
    if summary["strategy"].get("fallback"):
        word += f" after a failed stage ({'; '.join(summary['strategy']['fallback'])})"
    return f"{word}: {summary['iterations']} iterations, {summary['wall_s']:.2f} s -> {folder}"


def setup_solve(task: str, *, forces: str = "A", contacts: str = "F+C",
                stages: str | None = None, overrides: Sequence[str] = (),
                model: str | Path | None = None, margins: str | Path | None = None,
                warm_start: str | Path | None = None) -> SolveSetup:
    """The problem ``getup solve TASK ...`` solves, from the command's words.

    Parameters
    ----------
    task : str
        A shipped task's name or a task ``.toml`` path.
    forces : {'A', 'E'}
    contacts : {'F+C', 'F', 'auto'}
    stages : str, optional
        A stage plan's name or ``.toml`` path; None: the margin set's, else 4S-FM.
    overrides : sequence of str
        ``KEY=VALUE`` overrides of task keys, ``model.*`` and ``contact.*`` (``--set``).
    model : str or Path, optional
        A body TOML; None: the shipped Table I body.
    margins : str or Path, optional
        A margin set (shipped name or TOML path): its ``N``, when not 0, replaces the task's
        (an ``N=`` override still wins) and its ``stages``, when set, is the plan unless
        ``stages`` is given.
    warm_start : str or Path, optional
        A run folder: only the plan's final stage is solved, started primal and dual from it.

    Returns
    -------
    SolveSetup

    Raises
    ------
    ConfigError
        Bad input, naming the field (``margins``, ``model``, ``warm_start``, a task key ...).
    """
    if isinstance(overrides, str):
        raise ConfigError(f"overrides: a list of KEY=VALUE strings, not the string "
                          f"{overrides!r}", field="overrides")
    for field, value in (("task", task), ("stages", stages), ("model", model),
                         ("margins", margins), ("warm_start", warm_start)):
        if not isinstance(value, str | os.PathLike) and (value is not None or field == "task"):
            raise ConfigError(f"expected a name or a path, got {value!r}", field=field)
        if isinstance(value, str) and not value.strip():  # never taken as the default
            raise ConfigError("empty: give a name or a path, or None for the default",
                              field=field)
    split = split_overrides(list(overrides))
    body = apply_model(load_model(model, field="model"), split.model)
    the_task = load_task(task, list(split.task))
    margin_set = None
    if margins is not None:
        margin_set = load_margins(margins, the_task.name)
        if margin_set.N and not any(o.split("=")[0].strip() == "N" for o in split.task):
            the_task = load_task(task, [*split.task, f"N={margin_set.N}"])
    from_margins = stages is None and margin_set is not None and bool(margin_set.stages)
    plan = margin_set.stages if from_margins else (stages or DEFAULT_PLAN)
    try:
        strategy = load_strategy(forces, contacts, plan)
    except ConfigError as exc:
        if not from_margins:
            raise
        raise ConfigError(f"{margins}: stages: {exc.args[0]}", field="margins") from None
    laws = tuple(plan_laws(strategy.plan, split.contact))
    notes: tuple[str, ...] = ()
    if margin_set is not None and margin_set.rest_gap > 0:
        the_task, notes = _rest_task(body, laws[-1], the_task, margin_set, contacts)
    neighbour = None
    if warm_start is not None:
        neighbour = load_neighbour(warm_start, the_task, body, forces,
                                   active_contacts_of(the_task, contacts))
    inputs = input_files(task, plan, model, margins, warm_start)
    return SolveSetup(the_task, strategy, body, laws, tuple(split.contact), margin_set,
                      neighbour, inputs, notes)


def pose_warnings(setup: SolveSetup, task: str, model: str | Path | None = None,
                  overrides: Sequence[str] = ()) -> list[str]:
    """What ``getup solve`` warns of on stderr: each pose of the task that is not a static
    equilibrium of the setup's body under its final stage's law (the solve is then likely
    infeasible from its first interval), with the ``getup poses`` command that fixes it.

    Parameters
    ----------
    setup : SolveSetup
    task, model, overrides
        The task, body file and overrides :func:`setup_solve` was given (the ``model.*``
        and ``contact.*`` overrides are repeated in the command).

    Returns
    -------
    list of str
        One line a pose, without a prefix.
    """
    from getup.model.balance import unbalanced

    sets = tuple(o for o in overrides
                 if o.split("=")[0].strip().startswith((MODEL_PREFIX, CONTACT_PREFIX)))
    active_contacts = active_contacts_of(setup.task, setup.strategy.contacts)
    lines = []
    for key in ("q_start", "q_goal"):
        why = unbalanced(setup.model, setup.laws[-1], active_contacts,
                         getattr(setup.task, key), setup.task.bounds.u_max)
        if why:
            what = "body and contact law" if sets or model else "the task's contact law"
            lines.append(f"{key} is not a static equilibrium of this {what}: {why}; "
                         f"{_poses_recipe(task, model, sets)}")
    return lines


def _poses_recipe(task: str, model: str | Path | None, sets: tuple[str, ...]) -> str:
    """How to recompute a task's poses for this body and law, as a user would type it."""
    import shlex

    path = task_path(task)
    flags = f" --model {model}" if model else ""
    flags += "".join(f" --set {shlex.quote(s)}" for s in sets)
    if is_shipped_task(path):  # a shipped task: copy it
        return (f"copy {path} to a file of yours (say mine.toml), change its `name`, then run "
                f"`getup poses mine.toml{flags} --write`")
    return f"`getup poses {task}{flags} --write` recomputes the poses"


def input_files(task: str, stages: str | None, model: str | Path | None = None,
                margins: str | Path | None = None,
                warm_start: str | Path | None = None) -> tuple[Path, ...]:
    """The files a solve reads: its task, stage plan (when named), body and margin set (the
    shipped ones or the user's), and the warm-start run's summary (so that its folder is an
    input too); a destination may hold none of them."""
    inputs = [task_path(task), Path(model) if model else data_path("model.toml")]
    if stages is not None:
        inputs.insert(1, plan_path(stages))
    if margins is not None and Path(margins).suffix == ".toml":
        inputs.append(Path(margins))
    if warm_start is not None:
        inputs.append(Path(warm_start) / "summary.json")
    return tuple(inputs)


def _rest_task(body: ModelParams, law: ContactParams, task: Task, margin_set: Margins,
               contacts: str) -> tuple[Task, tuple[str, ...]]:
    """The task with its lying poses replaced by rest states on a rigid floor (the margin
    set's ``rest_gap``, :func:`getup.solve.poses.rest_poses`), and a note for each pose
    that changed.

    Raises
    ------
    ConfigError
        ``field="margins"``: no rest state near the task's pose.
    """
    from getup.solve.poses import rest_poses

    on = dataclasses.replace(task, active_contacts=tuple(active_contacts_of(task, contacts)))
    try:
        q_start, q_goal = rest_poses(body, law, on, margin_set)
    except RuntimeError as exc:
        raise ConfigError(f"margins {margin_set.name}: rest_gap: {exc}",
                          field="margins") from None
    notes = tuple(f"{key}: a rest state on a rigid floor (margins {margin_set.name}): "
                  f"{[round(v, 6) for v in q]}"
                  for key, q in (("q_start", q_start), ("q_goal", q_goal))
                  if tuple(q) != tuple(getattr(task, key)))
    return dataclasses.replace(task, q_start=tuple(q_start), q_goal=tuple(q_goal)), notes
