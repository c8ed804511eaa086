"""Building a stage's problem, with JIT, and compiling in the background what the cache misses.

:func:`build_problem` makes a stage's :class:`~getup.ocp.problem.Problem` (or its free-mesh
kind), compiled when the stage asks for JIT; :func:`compile_in_background` starts a
detached process that compiles the stages the JIT cache misses while the run goes on with
what the cache holds (bitwise the same results either way).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence

import numpy as np

from getup import procs
from getup.io.margins import Margins
from getup.io.names import NLINK
from getup.io.task import Task
from getup.model.params import ContactParams, ModelParams, load_contact
from getup.ocp.free_mesh import FreeMeshProblem
from getup.ocp.jit import find_compiler
from getup.ocp.problem import Problem
from getup.ocp.stage import Formulation, static_torques
from getup.solve.plan import Stage, Strategy


def active_contacts_of(task: Task, contacts: str) -> tuple[int, ...]:
    """The contact points with a contact force: all five (F) or the task's set (F+C, and
    for ``auto`` before its detection stage has run).

    Parameters
    ----------
    task : Task
        Its ``active_contacts``.
    contacts : {'F', 'F+C', 'auto'}
        The strategy's contact model.

    Returns
    -------
    tuple of int
        Sorted 1-based contact points.
    """
    return tuple(range(1, NLINK + 1)) if contacts == "F" else tuple(sorted(task.active_contacts))



def problem_class(stage: Stage) -> type[Problem]:
    """The transcription of a stage: the free mesh's, or the uniform grid's."""
    return FreeMeshProblem if stage.mesh == "free" else Problem


def build_problem(model: ModelParams, task: Task, form: Formulation,
                   stage: Stage, jit_mode: bool | str = True) -> tuple[Problem, str]:
    """The stage's Problem, compiled when the stage asks for JIT and a C compiler works.

    Parameters
    ----------
    model : ModelParams
    task : Task
    form : Formulation
        The stage's transcription choices (scheme, contacts, law, grid).
    stage : Stage
        Its entry of the stage plan (``mesh``, ``jit``, ``h_ratio``).
    jit_mode : {True, False, 'cached'}
        Compile what is missing (True), never compile (False), or take only what the
        cache holds while a background process compiles the rest
        (:func:`compile_in_background`).

    Returns
    -------
    problem : Problem
        The transcription (a FreeMeshProblem for ``mesh = "free"``).
    jit : str
        'off', 'on', 'partial: <compiled functions>' or 'unavailable: <reason>' (then the
        problem is built without it, and a warning says so on stderr).
    """
    def make(jit: bool | str) -> Problem:
        if stage.mesh == "free":
            return FreeMeshProblem(model, task, form, jit=jit, h_ratio=stage.h_ratio)
        return Problem(model, task, form, jit=jit)

    if not stage.jit:
        return make(False), "off"
    try:
        problem = make(jit_mode)
        done = [k for k, v in problem.compiled.items() if v]
        if len(done) == len(problem.compiled):
            return problem, "on"
        return problem, f"partial: {', '.join(done) or 'none'} compiled (background compile)"
    except RuntimeError as exc:
        if str(exc) not in _WARNED:  # once a process: every stage would say the same
            _WARNED.add(str(exc))
            print(f"getup: warning: JIT unavailable ({exc}); stages run without it "
                  f"(slower, the same iterates)", file=sys.stderr)
        return make(False), f"unavailable: {exc}"


_WARNED: set[str] = set()
"""The JIT failures already reported in this process."""


BACKGROUND_ENV = "GETUP_JIT_BACKGROUND"
"""Set to 0 to compile a missing stage in the foreground, before its solve."""


def stage_forms(task: Task, model: ModelParams, strategy: Strategy,
                active_contacts: tuple[int, ...] | None = None,
                laws: Sequence[ContactParams] | None = None,
                margins: Margins | None = None) -> list[tuple[Stage, Formulation]]:
    """Each stage of the plan with its formulation.

    ``active_contacts`` default the strategy's set F; ``laws`` (one a stage) default the sets
    of ``contact.toml`` the stages name; ``margins`` go to the dynamic stages.

    Parameters
    ----------
    task : Task
        Its start pose, N and (with F+C) set F.
    model : ModelParams
    strategy : Strategy
        The forces scheme, contact model and stage plan.
    active_contacts : tuple of int, optional
        The set F.
    laws : sequence of ContactParams, optional
        The contact law of each stage; the last one sets the fixed torques u0.
    margins : Margins, optional
        The margin set; None: the paper's problem.

    Returns
    -------
    list of (Stage, Formulation)
        In the plan's order.
    """
    stages = strategy.plan.stages
    if active_contacts is None:
        active_contacts = active_contacts_of(task, strategy.contacts)
    laws = list(laws) if laws is not None else [load_contact(s.contact) for s in stages]
    u0 = tuple(static_torques(model, laws[-1], active_contacts, np.asarray(task.q_start)))
    return [(stage, Formulation(stage.forces or strategy.forces, active_contacts,
                                stage.dynamics == "dynamic", stage.N or task.N, law, u0,
                                margins if stage.dynamics == "dynamic" else None))
            for stage, law in zip(stages, laws)]


def final_first(stages: list[tuple[Stage, Formulation]], members: list[Strategy]) -> list:
    """The members' final stages first, then the rest, in order.

    Parameters
    ----------
    stages : list of (Stage, Formulation)
        The stages of every member, as :func:`stage_forms` gives them.
    members : list of Strategy
        The plans of a portfolio.

    Returns
    -------
    list of (Stage, Formulation)
    """
    finals = {id(m.plan.stages[-1]) for m in members}
    return ([sf for sf in stages if id(sf[0]) in finals]
            + [sf for sf in stages if id(sf[0]) not in finals])


def compile_in_background(task: Task, model: ModelParams,
                           stages: list[tuple[Stage, Formulation]]) -> bool | str:
    """Start compiling, in a detached process, the stages the JIT cache misses, in order.

    Returns the JIT mode of the run: True when nothing is missing (or no compiler, or
    background compiling is off: :data:`BACKGROUND_ENV`), else 'cached': each stage then runs
    with what the cache holds when it is built, bitwise the same results either way.

    Parameters
    ----------
    task : Task
    model : ModelParams
    stages : list of (Stage, Formulation)
        In the order to compile; stages without ``jit`` are skipped.
    """
    wanted = [(s, f) for s, f in stages if s.jit]
    if not wanted or os.environ.get(BACKGROUND_ENV, "1") == "0" or find_compiler() is None:
        return True
    missing, seen = [], set()
    for s, f in wanted:
        key = (problem_class(s).recipe_for(model, task, f), s.mesh)
        if key not in seen and not problem_class(s).is_cached(model, task, f):
            missing.append((s, f))
        seen.add(key)
    if not missing:
        return True
    procs.run_detached(lambda: _compile_each(model, task, missing))
    return "cached"


def _compile_each(model: ModelParams, task: Task, stages: list[tuple[Stage, Formulation]]
                  ) -> None:
    """Build (and so compile into the JIT cache) each stage's problem; a stage that fails
    is passed over (the foreground run reports what fails)."""
    for stage, form in stages:
        try:
            build_problem(model, task, form, stage, True)
        except Exception:
            pass
