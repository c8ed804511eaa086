"""What one simulation needs besides its controller: :class:`Setting`, read from a run folder
by :func:`load_setting` (the plan's reference, body, law, bounds and the compiled step), and
the checks of an engine and a step (:func:`check_engine`, :func:`check_step`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from getup.io.records import ConfigError, build
from getup.io.runs import Run, RunFormatError, as_run
from getup.model.params import ContactParams, ModelParams
from getup.sim import DT, DT_RANGE, ENGINES
from getup.sim.plant import StepFunctions, build_functions
from getup.sim.reference import Reference, from_trajectory

METHOD = "radau2"
"""Default integrator."""
METHODS = ("radau2", "euler")
"""The integrators of the plant (:mod:`getup.sim.plant`)."""


@dataclass
class Setting:
    """Everything one simulation needs besides its controller.

    Attributes
    ----------
    ref : Reference
    model, contact : ModelParams, ContactParams
        The plan's nominal body and law (what the controllers know).
    active : tuple of int
        The plan's set F.
    u_max : ndarray (5,)
    goal_tol : float
    functions : StepFunctions
        Compiled step for the geometry, dt and integrator.
    dt : float
    method : str
    run_path : Path
        The run folder, resolved.
    cache : dict
        What the controllers and the rest-pose solve compute once for this run and step
        (gains, the rest function), shared by the simulations of a Monte Carlo.
    plan_fc : ndarray (N, 5, 2) or None
        The plan's contact forces on its intervals, N.
    """

    ref: Reference
    model: ModelParams
    contact: ContactParams
    active: tuple[int, ...]
    u_max: np.ndarray
    goal_tol: float
    functions: StepFunctions
    dt: float
    method: str
    run_path: Path = field(default_factory=Path)
    cache: dict = field(default_factory=dict)
    plan_fc: np.ndarray | None = None


def check_engine(engine: str, contact: str = "nominal") -> None:
    """Refuse an unknown engine, or a contact law MuJoCo has no counterpart of.

    Raises
    ------
    ConfigError
        ``field`` engine or contact.
    """
    if engine not in ENGINES:
        raise ConfigError(f"engine: {engine!r} is not one of {', '.join(ENGINES)}",
                          field="engine")
    if engine == "mujoco" and contact != "nominal":
        raise ConfigError(f"contact: {contact!r} is getup's law; MuJoCo's contact is its "
                          f"own (only 'nominal')", field="contact")


def check_step(dt: float, method: str = METHOD) -> None:
    """Refuse a step outside :data:`getup.sim.DT_RANGE` or an unknown integrator.

    Raises
    ------
    ConfigError
        ``field="dt"`` or ``field="method"``, with what is allowed.
    """
    lo, hi = DT_RANGE
    if isinstance(dt, bool) or not isinstance(dt, int | float) or not lo <= dt <= hi:
        shown = f"{dt:g} s" if isinstance(dt, int | float) and not isinstance(dt, bool) \
            else repr(dt)
        raise ConfigError(f"{shown} is outside the allowed range [{lo:g}, {hi:g}] s",
                          field="dt")
    if method not in METHODS:
        raise ConfigError(f"{method!r} is not one of {', '.join(METHODS)}", field="method")


def _record(cls: type, table: dict, where: str, key: str):
    """``summary[key]`` as the record ``cls``, or RunFormatError naming it."""
    try:
        return build(cls, table, prefix=f"{key}.")
    except ConfigError as exc:
        raise RunFormatError(f"{where}: {exc}") from None


def load_setting(run_path: Run | str | Path, dt: float = DT, method: str = METHOD,
                 functions: StepFunctions | None = None) -> Setting:
    """Read the run folder and build (or reuse) the compiled step.

    Parameters
    ----------
    run_path : Run, str or Path
        The run folder, or a run read from one (:func:`getup.io.runs.as_run`).
    dt : float
        Step of the plant and the controllers, s, in :data:`getup.sim.DT_RANGE`.
    method : {'euler', 'radau2'}
        Integrator.
    functions : StepFunctions, optional
        Already built step functions of the run's body, step and method.

    Returns
    -------
    Setting

    Raises
    ------
    ConfigError
        A step or integrator not allowed (:func:`check_step`).
    RunFormatError
        A run folder the reader refuses, or one without the bounds a simulation needs.
    """
    check_step(dt, method)
    run = as_run(run_path)
    s = run.summary
    for key in ("bounds", "goal_tol"):  # getup's own keys, beyond the run-folder format
        if key not in s or (key == "bounds" and "u_max" not in (s[key] or {})):
            raise RunFormatError(f"{run.path}: summary.json has no {key}"
                                 f"{'.u_max' if key == 'bounds' else ''}, which a simulation "
                                 f"needs (a run written by getup has it)")
    where = f"{run.path / 'summary.json'}"
    model = _record(ModelParams, s["model"], where, "model")
    contact = _record(ContactParams, s["contact"], where, "contact")
    fun = functions or build_functions(model, method)
    return Setting(ref=from_trajectory(run.traj), model=model, contact=contact,
                   plan_fc=np.asarray(run.traj["fc"]),
                   active=tuple(s["active_contacts"]), u_max=np.asarray(s["bounds"]["u_max"]),
                   goal_tol=float(s["goal_tol"]), functions=fun, dt=float(dt), method=method,
                   run_path=Path(run.path).resolve())
