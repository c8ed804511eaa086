"""Run a strategy on a task: fold over the stages of its plan, each warm-starting the next.

:func:`solve_task` returns a :class:`RunOutcome` holding everything the run folder needs
(docs/conventions.md: ``trajectory.npz``, ``warmstart.npz`` for multi-stage runs, ``summary.json``).
"""

from __future__ import annotations

import dataclasses
import functools
import platform
import time
from collections.abc import Callable, Sequence
from datetime import UTC, datetime
from typing import Any

import casadi as ca
import numpy as np

from getup import numerics
from getup._version import __version__
from getup.io.margins import Margins
from getup.io.records import ConfigError, as_dict, expect
from getup.io.task import Task
from getup.model.kinematics import positions_array
from getup.model.params import ContactParams, ModelParams, load_model
from getup.ocp.free_mesh import FreeMeshProblem
from getup.ocp.problem import Problem
from getup.ocp.stage import Formulation
from getup.solve.build import active_contacts_of, compile_in_background, final_first, stage_forms
from getup.solve.build import build_problem as _build_problem
from getup.solve.contacts import detect_contacts
from getup.solve.ipopt import (
    LINEAR_SOLVER,
    Progress,
    SolverSettings,
    ipopt_version,
    solve,
)
from getup.solve.outcome import RunOutcome, StageRecord
from getup.solve.overrides import CONTACT_PREFIX, field_values, stage_laws
from getup.solve.plan import Stage, Strategy, load_strategy
from getup.solve.start import start_point, warm_multipliers
from getup.solve.warm import MU_INIT as WARM_MU_INIT
from getup.solve.warm import Neighbour, multipliers_of, start_from

StageProgress = Callable[[int, Stage, int, float, float, float], None]
"""progress(stage_index, stage, iteration, objective, inf_pr, inf_du)."""


ON_FAILURE = {"restart": "the next stage restarted from the initial guess",
              "stop": "the run stopped",
              "continue": "the next stage continued from its last iterate (not trusted: the "
                          "run is not a success)"}
"""What a stage plan's ``on_failure`` does after a failed non-final stage, as the summary's
``strategy.fallback`` and the command's result line say it."""


def run_provenance(settings: dict) -> dict:
    """Versions, solver and platform for ``summary.json``."""
    return {"getup": __version__, "casadi": ca.__version__, "ipopt": ipopt_version(),
            "linear_solver": LINEAR_SOLVER, "solver_options": settings,
            "numerics": numerics.report(),
            "python": platform.python_version(), "platform": platform.platform(),
            "date": datetime.now(UTC).isoformat(timespec="seconds")}


def solve_task(task: Task, strategy: Strategy | None = None, model: ModelParams | None = None,
               *, progress: StageProgress | None = None,
               on_stage: Callable[[int, dict], None] | None = None,
               contacts: Sequence[ContactParams] | None = None,
               margins: Margins | None = None,
               neighbour: Neighbour | None = None,
               contact_overrides: Sequence[tuple[str, Any]] = ()) -> RunOutcome:
    """Solve ``task`` with ``strategy``: one IPOPT solve per stage of the plan.

    Parameters
    ----------
    task : Task
    strategy : Strategy, optional
        Default :func:`getup.solve.plan.load_strategy` (A, F+C, 4S-FM).
    model : ModelParams, optional
        The body; default the shipped Table I model.
    contacts : sequence of ContactParams, optional
        The contact law of each stage of the plan as loaded (see
        :func:`getup.solve.overrides.stage_laws`); default the sets of ``contact.toml`` the
        plan's stages name. Stages the task's grid leaves out (``only_below_final``) are
        dropped with their laws.
    contact_overrides : mapping or sequence of (str, value), optional
        Contact-law fields changed (``{"mu": 0.8}``, ``"contact.mu"`` also taken), instead
        of ``contacts``: each plan's stage laws are
        :func:`getup.solve.overrides.stage_laws` of them, a portfolio's member by member.
    progress : callable, optional
        Live IPOPT iterations, see :data:`StageProgress`.
    on_stage : callable, optional
        Called with (stage_index, stage summary dict) after each stage.
    margins : Margins, optional
        Execution margins (:mod:`getup.io.margins`) of the dynamic stages (a pseudo-static
        stage under the relaxed law cannot hold them: its own equilibrium of the start pose
        has the centre of pressure off the sole); None: the paper's problem. Recorded as
        ``summary["margins"]``. A margin set's ``N`` and ``stages`` are the grid and plan
        it was tuned with; the task and strategy given here decide them (``getup solve
        --margins`` applies them: ``load_task(name, [f"N={m.N}"])``,
        ``load_strategy(stages=m.stages)``).
    neighbour : Neighbour, optional
        Solve only the plan's final stage, started primal and dual from this run
        (:func:`getup.solve.warm.load_neighbour`, loaded for this task, body, forces and set
        F; another is refused); recorded as ``strategy.warm_start``. Not with a portfolio.

    Raises
    ------
    ConfigError
        ``field`` 'contacts' or 'neighbour': both laws and overrides, laws not one a stage,
        a neighbour loaded for another problem, either with a portfolio; a bad override.

    A Ctrl-C inside IPOPT ends the run after that iteration (the stage's status is IPOPT's
    ``User_Requested_Stop``, ``summary["interrupted"]`` names the stage and iteration); one
    anywhere else in a later stage (building or compiling its problem,
    setting up the solver) ends it with the stages already solved, ``summary["interrupted"]``
    saying where. Before the first stage has solved, the KeyboardInterrupt propagates.

    What the JIT cache misses is compiled in a detached background process (it may outlive
    this call by some seconds; ``GETUP_JIT_BACKGROUND=0`` compiles in the foreground instead,
    :func:`getup.solve.build.compile_in_background`).
    """
    strategy = load_strategy() if strategy is None else strategy
    model = load_model() if model is None else model
    contact_overrides = tuple(field_values(contact_overrides, CONTACT_PREFIX,
                                           "contact_overrides"))
    _check_arguments(task, strategy, model, margins, contacts, contact_overrides, neighbour)
    if strategy.plan.portfolio:
        return _solve_portfolio(task, strategy, model, progress, on_stage, margins,
                                contact_overrides)
    return _solve_plan(task, strategy, model, progress=progress, on_stage=on_stage,
                       contacts=contacts, margins=margins, neighbour=neighbour,
                       contact_overrides=contact_overrides)


def _solve_portfolio(task: Task, strategy: Strategy, model: ModelParams,
                     progress: StageProgress | None, on_stage: Callable[[int, dict], None] | None,
                     margins: Margins | None,
                     contact_overrides: tuple[tuple[str, Any], ...]) -> RunOutcome:
    """A portfolio's plans in turn (rule 'fallback', in this process) or raced
    (:mod:`getup.solve.portfolio`); each member is a plan of stages (:func:`_solve_plan`)."""
    if strategy.plan.rule == "fallback":
        from getup.solve.portfolio import run_in_turn

        member = functools.partial(_solve_plan, progress=progress, margins=margins,
                                   contact_overrides=contact_overrides)
        return run_in_turn(task, strategy, model, member, on_stage=on_stage)
    from getup.solve.portfolio import run_portfolio

    members = [load_strategy(strategy.forces, strategy.contacts, p)
               for p in strategy.plan.portfolio]
    members = [dataclasses.replace(m, plan=m.plan.for_grid(task.N)) for m in members]
    wanted = [] if strategy.contacts == "auto" else [
        sf for m in members for sf in stage_forms(
            task, model, m, laws=stage_laws(m.plan, contact_overrides), margins=margins)]
    mode = compile_in_background(task, model, final_first(wanted, members))
    member = functools.partial(_solve_plan, jit_mode=mode, margins=margins,
                               contact_overrides=contact_overrides)
    return run_portfolio(task, strategy, model, member, on_stage=on_stage)


def _active_contacts(task: Task, model: ModelParams, strategy: Strategy,
                     neighbour: Neighbour | None) -> tuple[Sequence[int], dict | None]:
    """The set F the stages use (and ``--contacts auto``'s record), checked against a
    neighbour to re-plan from."""
    auto = None
    if strategy.contacts == "auto":
        active_contacts, auto, _ = detect_contacts(task, model, _solve_stage)
    else:
        active_contacts = active_contacts_of(task, strategy.contacts)
    if neighbour is not None:
        why = neighbour.mismatch(task, model, strategy.forces, tuple(active_contacts))
        if why:
            raise ConfigError(f"{neighbour.path}: {why}; load the neighbour for this problem "
                              f"(load_neighbour with this task, body, forces and set F)",
                              field="neighbour")
    return active_contacts, auto


def _solve_plan(task: Task, strategy: Strategy, model: ModelParams, *,
                progress: StageProgress | None = None,
                on_stage: Callable[[int, dict], None] | None = None,
                contacts: Sequence[ContactParams] | None = None,
                margins: Margins | None = None, neighbour: Neighbour | None = None,
                contact_overrides: tuple[tuple[str, Any], ...] = (),
                jit_mode: bool | str | None = None) -> RunOutcome:
    """A plan of stages (no portfolio), folded over its stages (:func:`_fold_stages`).

    ``jit_mode``: None compiles what the JIT cache misses in the background; True before each
    stage; 'cached' uses what the cache holds (a raced portfolio's members, whose compiles
    their parent has started).
    """
    kept = strategy.plan.kept_stages(task.N)  # the stages this grid runs
    strategy = dataclasses.replace(strategy, plan=strategy.plan.for_grid(task.N))
    contacts = None if contacts is None else [contacts[i] for i in kept]
    if contact_overrides:
        contacts = stage_laws(strategy.plan, contact_overrides)
    t_run = time.perf_counter()
    active_contacts, auto = _active_contacts(task, model, strategy, neighbour)
    forms = [f for _, f in stage_forms(task, model, strategy, active_contacts, contacts,
                                        margins)]
    first = len(strategy.plan.stages) - 1 if neighbour is not None else 0
    if jit_mode is None:
        wanted = list(zip(strategy.plan.stages, forms))[first:]
        jit_mode = compile_in_background(task, model, [wanted[-1], *wanted[:-1]])
    records, fallback, stopped = _fold_stages(task, model, strategy.plan, forms, neighbour,
                                              progress, on_stage, jit_mode)
    out = _outcome(task, strategy, model, records, fallback, time.perf_counter() - t_run,
                   stopped, neighbour)
    out.summary["margins"] = None if margins is None else margins.summary()
    if auto is not None:
        out.summary["strategy"].update(contacts="F+C", auto_contacts=auto)
        out.summary["iterations"] += auto["iterations"]
    return out


def _fold_stages(task: Task, model: ModelParams, plan, forms: list[Formulation],
                 neighbour: Neighbour | None, progress: StageProgress | None,
                 on_stage: Callable[[int, dict], None] | None, jit_mode: bool | str
                 ) -> tuple[list[StageRecord], list[str], str | None]:
    """Solve the plan's stages in order, each from the one before it (or the neighbour);
    what a failed stage passes on is the plan's ``on_failure`` (:data:`ON_FAILURE`).

    Returns the stage records, the fallback lines and where a Ctrl-C stopped the run (None).
    """
    records: list[StageRecord] = []
    fallback: list[str] = []
    prev: StageRecord | Neighbour | None = neighbour
    first = len(plan.stages) - 1 if neighbour is not None else 0
    for index, stage in enumerate(plan.stages):
        if index < first:
            continue

        def stage_progress(it, obj, pr, du, _i=index, _s=stage):
            if progress is not None:
                progress(_i, _s, it, obj, pr, du)

        try:
            record = _solve_stage(task, model, stage, forms[index], prev, stage_progress,
                                  jit_mode)
        except KeyboardInterrupt:  # IPOPT's own iterations turn Ctrl-C into a stop flag
            if not records:
                raise  # nothing solved yet: nothing to write
            return records, fallback, (f"at stage {index + 1} ({stage.name}), outside "
                                       f"IPOPT's iterations")
        records.append(record)
        if on_stage is not None:
            on_stage(index, record.summary())
        result = record.result
        if result.interrupted:
            return records, fallback, (f"at stage {index + 1} ({stage.name}), inside IPOPT's "
                                       f"iterations (after iteration {result.iterations})")
        if index == len(plan.stages) - 1:
            break
        prev = record
        if not result.success:
            fallback.append(f"stage {stage.name} failed ({result.status}): "
                            f"{ON_FAILURE[plan.on_failure]}")
            if plan.on_failure == "stop":
                break
            prev = None if plan.on_failure == "restart" else record
    return records, fallback, None


def _check_arguments(task: Task, strategy: Strategy, model: ModelParams,
                     margins: Margins | None, contacts, contact_overrides, neighbour) -> None:
    """Refuse arguments of another kind and combinations :func:`solve_task` cannot honour
    (a ConfigError of the argument)."""
    expect(task, Task, "task", "a Task (getup.load_task)")
    expect(strategy, Strategy, "strategy", "a Strategy (getup.load_strategy)")
    expect(model, ModelParams, "model", "a ModelParams (getup.load_model)")
    expect(margins, Margins, "margins", "Margins (getup.load_margins) or None", optional=True)
    expect(neighbour, Neighbour, "neighbour", "a Neighbour (getup.load_neighbour) or None",
           optional=True)
    if contacts is not None and (isinstance(contacts, str) or not isinstance(contacts, Sequence)
                                 or not all(isinstance(c, ContactParams) for c in contacts)):
        raise ConfigError(f"expected a list of ContactParams, got {contacts!r}",
                          field="contacts")
    if contacts is not None and contact_overrides:
        raise ConfigError("give contacts or contact_overrides, not both", field="contacts")
    if strategy.plan.portfolio:
        for name, value in (("contacts", contacts), ("neighbour", neighbour)):
            if value is not None:
                raise ConfigError(f"a portfolio ({strategy.plan.name}) runs whole plans: "
                                  f"{name} applies to one plan's stages; give a plan",
                                  field=name)
    elif contacts is not None and len(contacts) != len(strategy.plan.stages):
        raise ConfigError(f"{len(contacts)} laws for the {len(strategy.plan.stages)} stages "
                          f"of {strategy.plan.name}", field="contacts")


def _solve_stage(task: Task, model: ModelParams, stage: Stage, form: Formulation,
                 prev: StageRecord | None, progress: Progress,
                 jit_mode: bool | str = True) -> StageRecord:
    """Build one stage's problem, start it from ``prev`` (or the guess) and solve it."""
    t0 = time.perf_counter()
    problem, jit = _build_problem(model, task, form, stage, jit_mode)
    if isinstance(prev, Neighbour):
        start, lam_x0, lam_g0 = start_from(prev, problem)
        x0 = problem.pack(start["q"], start["qd"], start["u"], start["fc"])
        return _solve_from(problem, stage, jit, start, x0, lam_x0, lam_g0, progress,
                           time.perf_counter() - t0, extra=(("mu_init", WARM_MU_INIT),))
    start = start_point(task, model, stage, problem,
                        None if prev is None else (prev.traj, prev.stage.dynamics))
    if isinstance(problem, FreeMeshProblem):
        x0 = problem.pack(start["q"], start["qd"], start["u"], start["fc"], t=start["t"])
    else:
        x0 = problem.pack(start["q"], start["qd"], start["u"], start["fc"])
    lam_x0 = lam_g0 = None
    if prev is not None and stage.warm_start == "primal-dual":
        lam_x0, lam_g0 = warm_multipliers(prev.problem, prev.traj["t"], prev.result.lam_x,
                                          prev.result.lam_g, problem, start["t"])
    return _solve_from(problem, stage, jit, start, x0, lam_x0, lam_g0, progress,
                       time.perf_counter() - t0)


def _solve_from(problem: Problem, stage: Stage, jit: str, start: dict, x0: np.ndarray,
                lam_x0: np.ndarray | None, lam_g0: np.ndarray | None, progress: Progress,
                build_s: float, extra: tuple = ()) -> StageRecord:
    """Solve a built stage problem from x0 (and multipliers, if given); ``extra`` IPOPT
    options come before the stage's own (which win)."""
    settings = SolverSettings(hessian=stage.hessian, max_iter=stage.max_iter, tol=stage.tol,
                              warm_start=lam_g0 is not None, extra=(*extra, *stage.ipopt))
    bounds = {"lbx": problem.lbx, "ubx": problem.ubx, "lbg": problem.lbg, "ubg": problem.ubg}
    result = solve(problem.nlp, bounds, x0, settings, lam_x0=lam_x0, lam_g0=lam_g0,
                   progress=progress, functions=problem.functions)
    return StageRecord(stage, problem, result, problem.trajectory(result.x), build_s, jit, start)


def _outcome(task: Task, strategy: Strategy, model: ModelParams, records: list[StageRecord],
             fallback: list[str], wall_s: float, stopped: str | None = None,
             neighbour: Neighbour | None = None) -> RunOutcome:
    final = records[-1]
    completed = len(records) == (1 if neighbour is not None else len(strategy.plan.stages))
    traj = dict(final.traj)
    traj["P"] = positions_array(model, traj["q"])
    warm = None
    if len(records) > 1 or neighbour is not None:  # the start point of the final stage
        warm = {k: np.asarray(final.start[k]) for k in ("t", "q", "qd", "u")}
        warm["P"] = positions_array(model, warm["q"])
    stages = [r.summary() for r in records]
    summary = {
        "task": task.name, "q_start": list(task.q_start), "q_goal": list(task.q_goal),
        "T": task.T, "N": final.problem.N,
        "strategy": {**strategy.as_summary(), "fallback": fallback,
                     **({"warm_start": neighbour.record()} if neighbour is not None else {})},
        "active_contacts": list(final.problem.form.active_contacts),
        "contact": as_dict(final.problem.form.contact), "model": as_dict(model),
        "weights": as_dict(task.weights), "bounds": as_dict(task.bounds),
        "goal_tol": task.goal_tol, "stages": stages,
        "success": (completed and final.result.success
                    and not any(f.endswith(ON_FAILURE["continue"]) for f in fallback)),
        "iterations": sum(s["iterations"] for s in stages),
        "wall_s": wall_s, "n_variables": final.problem.n_variables,
        "provenance": run_provenance(final.result.options),
    }
    if stopped:
        summary["interrupted"] = stopped
    mult = multipliers_of(final.problem, final.result.lam_x, final.result.lam_g)
    return RunOutcome(summary=summary, traj=traj, warm=warm, logs=[r.result.log for r in records],
                      multipliers=mult)
