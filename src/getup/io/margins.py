"""Margin sets for plans a closed loop can execute (``getup solve --margins NAME``).

A margin set is TOML data (``getup/data/margins/<name>.toml`` or a user's path): top-level
values for every task and an optional ``[tasks.<task name>]`` table overriding some of them
for one task. With a margin set, each stage of the plan gets a block of ``margin`` rows on
top of the paper's constraints (:func:`getup.ocp.stage.stage_function`), evaluated at the
interval midpoints like the others and left free on interval 0 (its torques are fixed to
the start pose's holding torques, which satisfy the paper's rows only):

    fn0 >= fn_min
    friction * mu fn0 -+ ft0 >= 0
    centre of pressure (``cop = "exact"``: x_p = (u_1 - h0 ft0) / fn0, ``"paper"``: u_1 / fn0)
        at least cop_margin inside the sole, multiplied by fn0; with cop_load < 1 it stays
        inside even if the foot carried only cop_load fn0 (the moment against
        cop_load fn0: a landing's impact or another load share unloads the foot)
    y_i >= clearance                       for the contact points outside F
    ydot_i + approach_speed (1 + y_i / approach_height) >= 0
                                            for the points in F (a soft landing:
                                            at most approach_speed towards the ground at
                                            y = 0, more higher up); approach_speed = 0: off
    contact_friction * mu fn_i + (1 - contact_friction) mu contact_friction_floor -+ ft_i >= 0
                                            for the points in F: no saturated sliding,
                                            so the force does not grow with the plant's mu
                                            (with ft = -mu fn tanh(xdot / xdot_hat) it keeps
                                            |xdot_i| <= xdot_hat atanh(contact_friction)
                                            where fn_i > 0; the floor, N, lets a point slide
                                            at full friction while fn_i <= floor);
                                            contact_friction = 1: off

``goal_box`` (rad, 0: the task's goal_tol) bounds the plan's final pose to that half-width
around q_goal instead (the plan ends where it is a rest state; a simulation is still judged
against goal_tol). ``rest_gap`` (m, 0: off) makes ``getup solve --margins`` replace the
task's lying start and goal poses by rest states on a rigid floor
(:func:`getup.solve.poses.rest_poses`): the points of F that touch within ``rest_gap`` of
the ground, the others ``clearance`` above it, the foot carrying at least ``rest_fn_min``
with its centre of pressure ``rest_cop_margin`` inside the sole.

``torque`` plans with that fraction of the task's torque limits (the controller keeps the
full limits for its feedback). ``N`` (0: the task's) sets a finer final grid. ``stages``
('': none) names the stage plan ``getup solve --margins`` uses when ``--stages`` is not given:
which optimum a plan falls into decides how well it executes (docs/simulation.md). Without a
margin set nothing changes.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from getup.io.records import ConfigError, as_dict, build, read_toml, shipped_or_path, spec
from getup.io.task import Task


@dataclass(frozen=True)
class Margins:
    """One task's margins (see the module docstring); units m, N, m/s, fractions of mu."""

    name: str = spec()
    cop: str = spec(choices=("paper", "exact"), default="exact")
    cop_margin: float = spec(0.0, 0.1, unit="m", default=0.0)
    cop_load: float = spec(0.0, 1.0, strict_lo=True, default=1.0)
    friction: float = spec(0.0, 1.0, strict_lo=True, default=1.0)
    fn_min: float = spec(0.0, 1e4, unit="N", default=0.0)
    clearance: float = spec(0.0, 0.2, unit="m", default=0.0)
    approach_speed: float = spec(0.0, 10.0, unit="m/s", default=0.0)
    approach_height: float = spec(0.0, 1.0, unit="m", strict_lo=True, default=0.05)
    torque: float = spec(0.0, 1.0, strict_lo=True, default=1.0)
    contact_friction: float = spec(0.0, 1.0, strict_lo=True, default=1.0)
    contact_friction_floor: float = spec(0.0, 1e4, unit="N", default=0.0)
    goal_box: float = spec(0.0, 1.0, unit="rad", default=0.0)
    rest_gap: float = spec(0.0, 0.01, unit="m", default=0.0)
    rest_fn_min: float = spec(0.0, 1e4, unit="N", default=0.0)
    rest_cop_margin: float = spec(0.0, 0.1, unit="m", default=0.0)
    N: int = spec(0, 2000, default=0)
    stages: str = spec(default="")

    def summary(self) -> dict:
        """The ``margins`` entry of summary.json (the plan is the run's ``strategy``)."""
        return {k: v for k, v in as_dict(self).items() if k != "stages"}


def load_margins(name_or_path: str | Path, task: str | Task) -> Margins:
    """The margins of ``task`` in the margin set ``name_or_path`` (shipped name or TOML path).

    Parameters
    ----------
    name_or_path : str or Path
        A shipped margin set's name or the path of a margin-set ``.toml``.
    task : str or Task
        The task (or its name); the set's ``[tasks.<name>]`` table, if any, overrides its
        top level.

    Returns
    -------
    Margins
        Its ``N`` and ``stages`` are the grid and plan the set was tuned with, which
        ``getup solve --margins`` applies (``solve_task`` takes them from its task and
        strategy).

    Raises
    ------
    ConfigError
        Unknown set (``field`` 'margins'), malformed file, unknown field or a value out of
        range.
    """
    name = task.name if isinstance(task, Task) else task
    if not isinstance(name, str):
        raise ConfigError(f"expected a task or its name, got {task!r}", field="task")
    path = shipped_or_path(name_or_path, "margins", "unknown margin set", "margins")
    table = read_toml(path)
    per_task = table.pop("tasks", {})
    if not isinstance(per_task, dict) or not all(isinstance(v, dict)
                                                 for v in per_task.values()):
        raise ConfigError(f"{path.name}: tasks: expected a table of task tables")
    merged = {**table, **per_task.get(name, {})}
    merged.setdefault("name", path.stem)
    return build(Margins, merged, prefix=f"{path.name}: ")
