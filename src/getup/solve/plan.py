"""Solution strategies as data: a contact-force scheme, a contact scheme and a stage plan.

A stage plan (``1S``, ``2S`` ... in ``getup/data/strategies``) lists stages; the runner
folds over them, each stage warm-started by the previous one. Nothing branches on a plan's
name: a new plan is a new TOML file.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from getup.io.records import ConfigError, build, data_path, read_toml, shipped_or_path, spec
from getup.model.params import law_names

# getup's default stage plan (docs/benchmark.md: the fastest at the best objectives on T1-T3).
DEFAULT_PLAN = "4S-FM"
FORCES = ("E", "A")
CONTACTS = ("F", "F+C", "auto")
"""F: all five contacts; F+C: the task's set F; auto: F+C with F picked by a detection stage
(:mod:`getup.solve.contacts`)."""


@dataclass(frozen=True)
class Stage:
    """One solve of a stage plan.

    Attributes
    ----------
    name : str
    dynamics : {'dynamic', 'static'}
        The stage's dynamics: full (6) or pseudo-static (8); the key ``model`` in a plan
        file and in the stage's summary entry.
    N : int
        Intervals; 0 means the task's N.
    contact : str
        The stage's contact law, by its name in ``contact.toml`` ('nominal' or 'relaxed').
    hessian : {'exact', 'limited-memory'}
        IPOPT's Hessian: exact (CasADi AD) or L-BFGS.
    warm_start : {'primal', 'primal-dual'}
        What the previous stage passes on (the paper: primal only).
    warm_rates : {'interpolated', 'differentiated'}
        Rates of a warm start from a pseudo-static stage: its rates interpolated (default,
        the paper), or central differences of the interpolated angles. The pseudo-static
        model (8) ties the rates only through (6a), so its node rates alternate; which
        choice is faster depends on the task (docs/notes.md).
    guess : {'static', 'paper'}
        Initial guess when this stage is first: interpolated q with torques and forces
        consistent with the pseudo-static dynamics ('static'), or u = fc = 0 ('paper').
    forces : {'', 'E', 'A'}
        Contact-force scheme of this stage; '' takes the strategy's (the column's).
    max_iter : int
    tol : float
        IPOPT's tol (scaled NLP error).
    jit : bool
        Compile the stage functions and their derivatives to C (:mod:`getup.ocp.jit`, needs a
        C compiler, cached on disk); same derivatives, faster evaluation.
    mesh : {'uniform', 'free'}
        Equal intervals T / N, or interval lengths as decision variables summing to T
        (:mod:`getup.ocp.free_mesh`); a stage after a free one starts from its solution
        interpolated in the free mesh's time.
    h_ratio : float
        With ``mesh = "free"``: each interval within [h / h_ratio, h_ratio h], h = T / N.
    only_below_final : bool
        Run this stage only when its N is below the final grid's (a step of the mesh
        sequence towards a finer final grid, say N = 100 before N = 200); otherwise the
        plan runs without it (:meth:`StagePlan.for_grid`).
    ipopt : tuple of (str, value)
        Further IPOPT options of this stage, from a ``[stages.ipopt]`` table (e.g.
        ``mu_strategy = "adaptive"``); checked by IPOPT itself when the plan is loaded.
        getup's own settings (see :data:`getup.solve.ipopt.RESERVED_OPTIONS`) are refused.
    """

    name: str = spec()
    dynamics: str = spec(choices=("dynamic", "static"), key="model")
    N: int = spec(0, 2000, default=0)
    contact: str = spec(default="nominal")
    hessian: str = spec(choices=("exact", "limited-memory"), default="exact")
    warm_start: str = spec(choices=("primal", "primal-dual"), default="primal")
    warm_rates: str = spec(choices=("interpolated", "differentiated"), default="interpolated")
    guess: str = spec(choices=("static", "paper"), default="static")
    forces: str = spec(choices=("", "E", "A"), default="")
    max_iter: int = spec(1, 100000, default=3000)
    tol: float = spec(0.0, 1.0, strict_lo=True, default=1e-6)
    jit: bool = spec(default=False)
    mesh: str = spec(choices=("uniform", "free"), default="uniform")
    h_ratio: float = spec(1.0, 100.0, strict_lo=True, default=2.0)
    only_below_final: bool = spec(default=False)
    ipopt: tuple[tuple[str, Any], ...] = spec(options=True, default=())

    def validate(self, prefix: str = "") -> None:
        """A stage grid has 0 (the task's N) or at least 4 intervals."""
        if 0 < self.N < 4:
            raise ConfigError(f"{prefix}N: {self.N} intervals is too few (0 = the task's N, "
                              f"else at least 4)")
        if self.only_below_final and self.N == 0:
            raise ConfigError(f"{prefix}only_below_final: needs the stage's own N (N = 0 is "
                              f"the final grid itself)")


@dataclass(frozen=True)
class StagePlan:
    """An ordered list of stages, and what a failed non-final stage passes on.

    ``on_failure`` (default 'restart'): 'restart' drops a failed non-final stage's iterate
    and starts the next stage from the initial guess (a fallback, recorded in the summary's
    ``strategy.fallback``); 'stop' ends the run there (not a success); 'continue' starts the
    next stage from the failed stage's last iterate, and the run is then not a success
    whatever the final stage does (a plan that passed through a failed stage is not
    reproducible: its path depends on the last bits of a failed iteration). ``description``
    is optional (free text, default empty).

    A plan may instead list other plans (names or paths) in ``portfolio``, and ``rule`` says
    how they run and which wins (:mod:`getup.solve.portfolio`): 'first' and 'best' run them
    at once, one process each, the first to succeed winning (the others are stopped) or the
    best objective; 'fallback' runs them one after the other in this process, each only if
    every plan before it failed (a restart from another plan, recorded in the summary).
    """

    name: str = spec()
    stages: tuple[Stage, ...] = spec(default=())
    description: str = spec(default="")
    on_failure: str = spec(choices=("continue", "restart", "stop"), default="restart")
    portfolio: tuple[str, ...] = spec(default=())
    rule: str = spec(choices=("first", "best", "fallback"), default="first")

    def kept_stages(self, N: int) -> list[int]:
        """Indices of the stages a final grid of ``N`` intervals (the task's) runs.

        A stage marked ``only_below_final`` is left out unless its N is below the final
        stage's (whose own N, or else ``N``).
        """
        final = self.stages[-1].N or N
        return [i for i, s in enumerate(self.stages) if not s.only_below_final or s.N < final]

    def for_grid(self, N: int) -> StagePlan:
        """This plan as run on a final grid of ``N`` intervals (see :meth:`kept_stages`)."""
        kept = self.kept_stages(N)
        if len(kept) == len(self.stages):
            return self
        return dataclasses.replace(self, stages=tuple(self.stages[i] for i in kept))

    @property
    def final_stage(self) -> Stage:
        """The last stage (of the first member plan, for a portfolio)."""
        if self.portfolio:
            return load_plan(self.portfolio[0]).stages[-1]
        return self.stages[-1]


@dataclass(frozen=True)
class Strategy:
    """Scheme E or A, F or F+C, and a stage plan (:func:`load_strategy` validates them).

    Attributes
    ----------
    forces : {'A', 'E'}
        Contact forces as variables with the law as rows, or the law substituted.
    contacts : {'F+C', 'F', 'auto'}
        The task's set F with the other points kept clear, all five contacts, or F picked
        by an all-contacts stage.
    plan : StagePlan
        The stages the runner folds over (or a portfolio of plans).
    """

    forces: str
    contacts: str
    plan: StagePlan

    def label(self) -> str:
        """Short label, e.g. ``A,F+C,2S``."""
        return f"{self.forces},{self.contacts},{self.plan.name}"

    def as_summary(self) -> dict:
        """The ``strategy`` entry of summary.json (docs/conventions.md)."""
        return {"forces": self.forces, "contacts": self.contacts, "stages": self.plan.name,
                "on_failure": self.plan.on_failure}


def plan_names() -> list[str]:
    """Names of the shipped stage plans."""
    return sorted(p.stem for p in data_path("strategies").glob("*.toml"))


def plan_path(name_or_path: str | Path) -> Path:
    """The file of a stage plan given by name (``1S``, ``2S`` ...) or path."""
    return shipped_or_path(name_or_path, "strategies", "unknown stage plan", "stages")


def _member(path: Path, member: str) -> str:
    """A portfolio member as :func:`load_plan` takes it: a ``.toml`` path relative to the
    portfolio's file, made absolute, or a shipped plan's name."""
    return str((path.parent / member).resolve()) if member.endswith(".toml") else member


def plan_files(name_or_path: str | Path) -> list[Path]:
    """The plan's file and, for a portfolio, its member plans' files (unchecked)."""
    path = plan_path(name_or_path)
    members = read_toml(path).get("portfolio", [])
    return [path, *(plan_path(_member(path, str(m))) for m in members)]


def load_plan(name_or_path: str | Path, *, member: bool = False) -> StagePlan:
    """Load a stage plan by name (``1S``, ``2S`` ...) or from a TOML path.

    ``member``: the plan is a portfolio's member, which may not be a portfolio itself (so a
    portfolio that names itself, or another portfolio, is refused before it is followed).
    """
    path = plan_path(name_or_path)
    table = read_toml(path)
    if member and isinstance(table, dict) and "portfolio" in table:
        raise ConfigError(f"{path.name}: is itself a portfolio (a portfolio's members are "
                          f"plans of stages)")
    plan = build(StagePlan, table, prefix=f"{path.name}: ")
    if bool(plan.stages) == bool(plan.portfolio):
        raise ConfigError(f"{path.name}: stages: a plan has stages or a portfolio of plans "
                          f"(one of the two)")
    members = []
    for i, name in enumerate(plan.portfolio):
        where = _member(path, name)
        try:
            load_plan(where, member=True)
        except ConfigError as exc:
            raise ConfigError(f"{path.name}: portfolio[{i}]: {exc}") from None
        members.append(where)
    if members:
        plan = dataclasses.replace(plan, portfolio=tuple(members))
    known = law_names()
    if plan.stages and plan.stages[-1].only_below_final:
        raise ConfigError(f"{path.name}: stages[{len(plan.stages) - 1}].only_below_final: the "
                          f"final stage always runs")
    for i, stage in enumerate(plan.stages):
        if stage.contact not in known:
            raise ConfigError(f"{path.name}: stages[{i}].contact: {stage.contact!r} is not one "
                              f"of {', '.join(known)} (the laws of contact.toml)")
        for key, value in stage.ipopt:
            from getup.solve.ipopt import check_ipopt_options  # CasADi: only for such options

            why = check_ipopt_options({key: value})
            if why:
                raise ConfigError(f"{path.name}: stages[{i}].ipopt.{key}: {why}")
    return plan


def load_strategy(forces: str = "A", contacts: str = "F+C",
                  stages: str = DEFAULT_PLAN) -> Strategy:
    """Validate the three choices of a strategy and load its stage plan.

    Parameters
    ----------
    forces : {'A', 'E'}
        Contact forces as variables with the law as rows (A), or the law substituted (E).
    contacts : {'F+C', 'F', 'auto'}
        The paper's two contact models, or F picked from an all-contacts stage
        (:mod:`getup.solve.contacts`).
    stages : str
        A shipped plan's name (``1S``, ``2S``, ``3S-E``, ``4S-FM``, ``P-FM`` ...; default
        getup's 4S-FM) or the path of a stage-plan ``.toml`` (docs/method.md,
        "Strategies").

    Returns
    -------
    Strategy

    Raises
    ------
    ConfigError
        ``field`` 'forces', 'contacts' or 'stages': a value not allowed, an unknown plan, a
        malformed plan file.
    """
    if forces not in FORCES:
        raise ConfigError(f"{forces!r} is not one of {', '.join(FORCES)}", field="forces")
    if contacts not in CONTACTS:
        raise ConfigError(f"{contacts!r} is not one of {', '.join(CONTACTS)}",
                          field="contacts")
    return Strategy(forces=forces, contacts=contacts, plan=load_plan(stages))
