"""Run a strategy on a task: fold over the stages of its plan, each warm-starting the next.

:func:`solve_task` returns a :class:`RunOutcome` holding everything the run folder needs
(docs/conventions.md: ``trajectory.npz``, ``warmstart.npz`` for multi-stage runs, ``summary.json``).
"""

from __future__ import annotations

import platform
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import casadi as ca
import numpy as np

from getup._version import __version__
from getup.io.grid import interpolate, resample
from getup.io.margins import Margins
from getup.io.names import NLINK
from getup.io.records import as_dict
from getup.io.runs import write_run
from getup.io.task import Task
from getup.model.kinematics import positions_array
from getup.model.params import ContactParams, ModelParams, load_contact, load_model
from getup.ocp.guess import linear_guess, static_consistent
from getup.ocp.problem import Problem
from getup.ocp.stage import Formulation, static_torques
from getup.solve.ipopt import (
    LINEAR_SOLVER,
    Progress,
    SolveResult,
    SolverSettings,
    ipopt_version,
    solve,
)
from getup.solve.plan import Stage, Strategy, load_strategy

StageProgress = Callable[[int, Stage, int, float, float, float], None]
"""progress(stage_index, stage, iteration, objective, inf_pr, inf_du)."""


@dataclass
class StageRecord:
    """One solved stage: its problem, solver result, physical trajectory and start point.

    ``start`` is the physical trajectory IPOPT was started from on this stage's grid: the
    initial guess, or the previous stage's solution interpolated (see :func:`_start_point`).
    """

    stage: Stage
    problem: Problem
    result: SolveResult
    traj: dict[str, np.ndarray]
    build_s: float
    jit: str
    start: dict[str, np.ndarray] = field(default_factory=dict)

    def summary(self) -> dict:
        """The stage's entry in ``summary.json`` (the format's keys first)."""
        r = self.result
        return {"name": self.stage.name, "status": "interrupted" if r.interrupted else r.status,
                "success": r.success, "iterations": r.iterations,
                "wall_s": self.build_s + r.build_s + r.solve_s, "objective": r.objective,
                "N": self.problem.N, "model": self.stage.dynamics, "contact": self.stage.contact,
                "hessian": self.stage.hessian, "n_variables": self.problem.n_variables,
                "n_constraints": self.problem.n_constraints,
                "build_s": self.build_s + r.build_s, "solve_s": r.solve_s, "eval_s": r.eval_s,
                "jit": self.jit, "ipopt": dict(self.stage.ipopt), "timings": r.timings}


@dataclass
class RunOutcome:
    """What a run produced: summary dict, final trajectory, optional warm start, IPOPT logs.

    Attributes
    ----------
    summary : dict
        ``summary.json`` of the run folder (the format's keys and more).
    traj : dict of str to ndarray
        ``trajectory.npz`` arrays (t, q, qd, u, P, fc, foot), SI units.
    warm : dict of str to ndarray or None
        ``warmstart.npz`` arrays (t, q, qd, u, P) of a multi-stage run.
    logs : list of str
        IPOPT's output of each stage.
    """

    summary: dict
    traj: dict[str, np.ndarray]
    warm: dict[str, np.ndarray] | None
    logs: list[str] = field(default_factory=list)

    def write(self, path: str | Path, *, force: bool = False) -> Path:
        """Write the run folder (atomically, :func:`getup.io.runs.write_run`) with the logs.

        Returns the folder written, ``..`` and links resolved; raises
        :class:`getup.io.runs.RunDestinationError` for a place that may not be written.
        """
        logs = {f"ipopt-stage{i + 1}.log": log for i, log in enumerate(self.logs)}
        return write_run(path, self.summary, self.traj, self.warm, force=force, texts=logs)

    @property
    def success(self) -> bool:
        return bool(self.summary["success"])

    @property
    def interrupted(self) -> bool:
        """Ctrl-C inside IPOPT (a stage's status) or while a later stage was being built
        (``summary["interrupted"]`` says which; the finished stages are kept)."""
        return "interrupted" in self.summary or any(
            s["status"] == "interrupted" for s in self.summary["stages"])


def active_contacts_of(task: Task, contacts: str) -> tuple[int, ...]:
    """The contact points with a contact force: all five (F) or the task's set (F+C)."""
    return tuple(range(1, NLINK + 1)) if contacts == "F" else tuple(sorted(task.active_contacts))


def _resample(mat: np.ndarray, cols: int) -> np.ndarray:
    """Linear resampling of a (rows, c) matrix onto ``cols`` evenly spaced columns."""
    if mat.shape[1] == cols:
        return mat
    return resample(np.linspace(0.0, 1.0, cols), np.linspace(0.0, 1.0, mat.shape[1]), mat.T).T


def _warm_multipliers(prev: StageRecord, problem: Problem) -> tuple[np.ndarray, np.ndarray]:
    """Multipliers of ``prev`` mapped onto ``problem`` (same block structure, other N).

    The objective is a time integral, so multipliers scale with h: they are resampled along
    the time axis and multiplied by N_prev / N.
    """
    ratio = prev.problem.N / problem.N
    lam_x = {}
    split = prev.problem.layout.split(prev.result.lam_x, physical=False)
    for b in problem.layout.blocks:
        lam_x[b.name] = _resample(split[b.name], b.cols) if b.name in split else np.zeros(
            (b.rows, b.cols))
    x = problem.layout.join(lam_x, physical=False) * ratio
    old = prev.result.lam_g.reshape(prev.problem.N, prev.problem.nc).T
    if prev.problem.nc == problem.nc:
        lam_g = _resample(old, problem.N).T.ravel()
    else:
        lam_g = np.zeros(problem.nc * problem.N)
    return x, lam_g * ratio


def _start_point(task: Task, model: ModelParams, stage: Stage, problem: Problem,
                 prev: StageRecord | None) -> dict[str, np.ndarray]:
    """The physical start trajectory of a stage: the initial guess if ``prev`` is None."""
    if prev is None:
        guess = linear_guess(task, problem.N)
        if stage.guess == "static":
            form = problem.form
            guess = static_consistent(guess, model, form.contact, form.active_contacts)
    else:
        guess = interpolate(prev.traj, problem.N, task.T)
        if stage.warm_rates == "differentiated" and prev.stage.dynamics == "static":
            guess["qd"] = np.gradient(guess["q"], guess["t"], axis=0)
    return guess


def _build_problem(model: ModelParams, task: Task, form: Formulation,
                   stage: Stage) -> tuple[Problem, str]:
    """The stage's Problem, compiled when the stage asks for JIT and a C compiler works.

    Returns the problem and what happened to JIT: 'off', 'on', or 'unavailable: <reason>'
    (then the problem is built without it, and a warning says so on stderr).
    """
    if not stage.jit:
        return Problem(model, task, form), "off"
    try:
        return Problem(model, task, form, jit=True), "on"
    except RuntimeError as exc:
        print(f"getup: warning: JIT unavailable ({exc}); stage {stage.name} runs without it",
              file=sys.stderr)
        return Problem(model, task, form), f"unavailable: {exc}"


def run_provenance(settings: dict) -> dict:
    """Versions, solver and platform for ``summary.json``."""
    return {"getup": __version__, "casadi": ca.__version__, "ipopt": ipopt_version(),
            "linear_solver": LINEAR_SOLVER, "solver_options": settings,
            "python": platform.python_version(), "platform": platform.platform(),
            "date": datetime.now(timezone.utc).isoformat(timespec="seconds")}


def solve_task(task: Task, strategy: Strategy | None = None, model: ModelParams | None = None,
               *, progress: StageProgress | None = None,
               on_stage: Callable[[int, dict], None] | None = None,
               contacts: Sequence[ContactParams] | None = None,
               margins: Margins | None = None) -> RunOutcome:
    """Solve ``task`` with ``strategy``: one IPOPT solve per stage of the plan.

    Parameters
    ----------
    task : Task
    strategy : Strategy, optional
        Default :func:`getup.solve.plan.load_strategy` (A, F+C, 2S).
    model : ModelParams, optional
        The body; default the shipped Table I model.
    contacts : sequence of ContactParams, optional
        The contact law of each stage (see :func:`getup.solve.overrides.stage_laws`);
        default the sets of ``contact.toml`` the plan's stages name.
    progress : callable, optional
        Live IPOPT iterations, see :data:`StageProgress`.
    on_stage : callable, optional
        Called with (stage_index, stage summary dict) after each stage.
    margins : Margins, optional
        Execution margins (:mod:`getup.io.margins`) of the dynamic stages (a pseudo-static
        stage under the relaxed law cannot hold them: its own equilibrium of the start pose
        has the centre of pressure off the sole); None: the paper's problem. Recorded as
        ``summary["margins"]``.

    A Ctrl-C inside IPOPT ends the run after that iteration (the stage's status is
    'interrupted'); one anywhere else in a later stage (building or compiling its problem,
    setting up the solver) ends it with the stages already solved, ``summary["interrupted"]``
    saying where. Before the first stage has solved, the KeyboardInterrupt propagates.
    """
    t_run = time.perf_counter()
    strategy = load_strategy() if strategy is None else strategy
    model = load_model() if model is None else model
    active_contacts = active_contacts_of(task, strategy.contacts)
    plan = strategy.plan
    laws = (list(contacts) if contacts is not None
            else [load_contact(stage.contact) for stage in plan.stages])
    final_law = laws[-1]
    u0 = tuple(static_torques(model, final_law, active_contacts, np.asarray(task.q_start)))
    records: list[StageRecord] = []
    fallback: list[str] = []
    prev: StageRecord | None = None
    stopped = None
    for index, stage in enumerate(plan.stages):
        dynamic = stage.dynamics == "dynamic"
        form = Formulation(stage.forces or strategy.forces, active_contacts, dynamic,
                           stage.N or task.N, laws[index], u0, margins if dynamic else None)

        def stage_progress(it, obj, pr, du, _i=index, _s=stage):
            if progress is not None:
                progress(_i, _s, it, obj, pr, du)

        try:
            record = _solve_stage(task, model, stage, form, prev, stage_progress)
        except KeyboardInterrupt:  # IPOPT's own iterations turn Ctrl-C into a stop flag
            if not records:
                raise  # nothing solved yet: nothing to write
            stopped = f"at stage {index + 1} ({stage.name}), outside IPOPT's iterations"
            break
        records.append(record)
        if on_stage is not None:
            on_stage(index, record.summary())
        result = record.result
        if result.interrupted or index == len(plan.stages) - 1:
            break
        if not result.success:
            if plan.on_failure == "stop":
                break
            fallback.append(f"stage {stage.name} failed ({result.status}): {plan.on_failure}")
            prev = None if plan.on_failure == "restart" else record
        else:
            prev = record
    outcome = _outcome(task, strategy, model, records, fallback, time.perf_counter() - t_run,
                       stopped)
    outcome.summary["margins"] = None if margins is None else margins.summary()
    return outcome


def _solve_stage(task: Task, model: ModelParams, stage: Stage, form: Formulation,
                 prev: StageRecord | None, progress: Progress) -> StageRecord:
    """Build one stage's problem, start it from ``prev`` (or the guess) and solve it."""
    t0 = time.perf_counter()
    problem, jit = _build_problem(model, task, form, stage)
    start = _start_point(task, model, stage, problem, prev)
    x0 = problem.pack(start["q"], start["qd"], start["u"], start["fc"])
    lam_x0 = lam_g0 = None
    if prev is not None and stage.warm_start == "primal-dual":
        lam_x0, lam_g0 = _warm_multipliers(prev, problem)
    build_s = time.perf_counter() - t0
    settings = SolverSettings(hessian=stage.hessian, max_iter=stage.max_iter, tol=stage.tol,
                              warm_start=lam_g0 is not None, extra=stage.ipopt)
    bounds = {"lbx": problem.lbx, "ubx": problem.ubx, "lbg": problem.lbg, "ubg": problem.ubg}
    result = solve(problem.nlp, bounds, x0, settings, lam_x0=lam_x0, lam_g0=lam_g0,
                   progress=progress, functions=problem.functions)
    return StageRecord(stage, problem, result, problem.trajectory(result.x), build_s, jit, start)


def _outcome(task: Task, strategy: Strategy, model: ModelParams, records: list[StageRecord],
             fallback: list[str], wall_s: float, stopped: str | None = None) -> RunOutcome:
    final = records[-1]
    completed = len(records) == len(strategy.plan.stages)
    traj = dict(final.traj)
    traj["P"] = positions_array(model, traj["q"])
    warm = None
    if len(records) > 1:  # the start point of the final stage, whatever it was
        warm = {k: np.asarray(final.start[k]) for k in ("t", "q", "qd", "u")}
        warm["P"] = positions_array(model, warm["q"])
    stages = [r.summary() for r in records]
    summary = {
        "task": task.name, "q_start": list(task.q_start), "q_goal": list(task.q_goal),
        "T": task.T, "N": final.problem.N,
        "strategy": {**strategy.as_summary(), "fallback": fallback},
        "active_contacts": list(final.problem.form.active_contacts),
        "contact": as_dict(final.problem.form.contact), "model": as_dict(model),
        "weights": as_dict(task.weights), "bounds": as_dict(task.bounds),
        "goal_tol": task.goal_tol, "stages": stages,
        "success": completed and final.result.success,
        "iterations": sum(s["iterations"] for s in stages),
        "wall_s": wall_s, "n_variables": final.problem.n_variables,
        "provenance": run_provenance(final.result.options),
    }
    if stopped:
        summary["interrupted"] = stopped
    return RunOutcome(summary=summary, traj=traj, warm=warm, logs=[r.result.log for r in records])
