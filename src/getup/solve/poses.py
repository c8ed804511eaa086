"""Static equilibrium poses: the start and goal poses of a task are computed, not guessed.

With qd = 0 every friction force vanishes (tanh(0) = 0), so a pose q is a static
equilibrium when the torques u = G(q) - sum J^T fn(y(q)) are within bounds and the foot
stays steady. :func:`equilibrium_pose` finds the pose closest to a nominal one that holds
the foot with a margin (fn0 >= ``fn_min``, centre of pressure at least ``cop_margin`` inside
the sole) under one contact law (the nominal one, see :func:`task_poses`), with the
joints outside F clear of the ground.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from getup.io.names import NLINK
from getup.io.records import expect
from getup.io.task import PoseMargins, Task
from getup.model.balance import balance, balance_exprs
from getup.model.params import ContactParams, ModelParams
from getup.solve.ipopt import SolverSettings, solve

DEFAULT_MARGINS = PoseMargins()
"""The margins of a task file without a ``[poses]`` table."""


def equilibrium_pose(model: ModelParams, contacts: list[ContactParams],
                     active_contacts: tuple[int, ...], q_nominal: np.ndarray, q_min: np.ndarray,
                     q_max: np.ndarray, u_max: np.ndarray,
                     margins: PoseMargins = DEFAULT_MARGINS,
                     gap: float | None = None) -> np.ndarray:
    """The static equilibrium pose nearest to ``q_nominal``, solved with IPOPT.

    Minimises |q - q_nominal|^2 + torque_weight |u / 100 N m|^2 (the torque term once per
    contact law) subject to, for every contact law in ``contacts``: fn0 >= fn_min, the
    centre of pressure inside [-a0b + cop_margin, a0f - cop_margin], |u| <= u_max;
    joints outside F at least ``clearance`` above the ground, so that modelling them
    (scheme F) changes little; modelled joints that touch the ground in the nominal pose
    (|y| < 1 cm under ``contacts[0]``) keep touching, each with fn >= ``fc_min``; and
    q_min <= q <= q_max, |q - q_nominal| <= ``reach``, so that a pose far from the
    intended one is an error, not an answer. With ``gap``, the touching joints also lie
    within ``gap`` of the ground (|y| <= gap), so that the pose rests on a rigid floor as it
    rests on the law (:func:`rest_poses`).

    Parameters
    ----------
    model : ModelParams
    contacts : list of ContactParams
        Contact laws the pose must balance under, all at once.
    active_contacts : tuple of int
        1-based contact points that get forces (the set F).
    q_nominal : ndarray (5,)
        Nominal pose, rad; also the initial guess.
    q_min, q_max : ndarray (5,)
        Joint bounds, rad.
    u_max : ndarray (5,)
        Torque bounds, N m.
    margins : PoseMargins
        fn_min (N), cop_margin (m), clearance (m), fc_min (N), reach (rad) and
        torque_weight of the constraints above (a task's ``[poses]`` table).
    gap : float, optional
        Largest |height| of the touching joints, m; None: no such bound.

    Returns
    -------
    ndarray (5,)
        The equilibrium pose, rad.

    Raises
    ------
    RuntimeError
        If IPOPT finds no such pose.
    """
    q_nominal = np.asarray(q_nominal, dtype=float)
    nlp, lbg, ubg = _pose_problem(model, contacts, active_contacts, q_nominal, u_max,
                                  margins, gap)
    bounds = {"lbx": np.maximum(q_min, q_nominal - margins.reach),
              "ubx": np.minimum(q_max, q_nominal + margins.reach), "lbg": np.array(lbg),
              "ubg": np.array(ubg)}
    res = solve(nlp, bounds, q_nominal,
                SolverSettings(tol=1e-10, max_iter=500))
    if not (res.success or (res.status in STALLED and _feasible(nlp, bounds, res.x))):
        raise RuntimeError(f"no static equilibrium near {np.round(q_nominal, 3)}: {res.status}")
    return res.x


def _pose_problem(model: ModelParams, contacts: list[ContactParams],
                  active_contacts: tuple[int, ...], q_nominal: np.ndarray, u_max: np.ndarray,
                  margins: PoseMargins, gap: float | None) -> tuple[dict, list, list]:
    """:func:`equilibrium_pose`'s NLP in q: its cost, and for each law in turn the rows
    (foot load, centre of pressure, torques, clearance of the joints outside F, load of the
    touching joints and, with ``gap``, their height) with their lower and upper bounds.

    Returns
    -------
    nlp : dict
        ``x``, ``f``, ``g`` (CasADi MX).
    lbg, ubg : list
        The rows' bounds (numbers and arrays, in the rows' order).
    """
    q = ca.MX.sym("q", NLINK)
    qs = ca.SX.sym("q", NLINK)
    y_nominal = balance(model, contacts[0], active_contacts, q_nominal).heights
    touching = [i for i in active_contacts if abs(y_nominal[i - 1]) < 0.01]
    outside = [i for i in range(1, NLINK + 1) if i not in active_contacts]
    g, lbg, ubg = [], [], []
    cost = ca.sumsqr(q - q_nominal)
    for cp in contacts:
        exprs = balance_exprs(model, cp, active_contacts, qs)
        uq, Rq, fq, yq = ca.Function("b", [qs], list(exprs))(q)
        cost = cost + margins.torque_weight * ca.sumsqr(uq / 100.0)
        g += [Rq[1], uq[0] + (model.a0b - margins.cop_margin) * Rq[1],
              (model.a0f - margins.cop_margin) * Rq[1] - uq[0], uq]
        lbg += [margins.fn_min, 0.0, 0.0, *(-u_max)]
        ubg += [np.inf, np.inf, np.inf, *u_max]
        g += [yq[i - 1] for i in outside]
        lbg += [margins.clearance] * len(outside)
        ubg += [np.inf] * len(outside)
        g += [fq[1, i - 1] for i in touching]
        lbg += [margins.fc_min] * len(touching)
        ubg += [np.inf] * len(touching)
        if gap is not None:
            g += [yq[i - 1] for i in touching]
            lbg += [-gap] * len(touching)
            ubg += [gap] * len(touching)
    return {"x": q, "f": cost, "g": ca.vertcat(*g)}, lbg, ubg


STALLED = ("Search_Direction_Becomes_Too_Small", "Solved_To_Acceptable_Level")
"""IPOPT statuses after which the last iterate is kept when it satisfies every constraint
(:func:`_feasible`): the equilibrium solve asks for tol 1e-10, and a stiff contact law can
stall it a hair short of that at a pose that balances all the same."""

FEASIBLE_TOL = 1e-6
"""Largest violation of a bound or constraint (rad, N, N m, m) of a kept last iterate."""


def _feasible(nlp: dict, bounds: dict, x: np.ndarray) -> bool:
    """Whether ``x`` satisfies the NLP's variable bounds and constraints to FEASIBLE_TOL."""
    g = np.asarray(ca.Function("g", [nlp["x"]], [nlp["g"]])(x)).ravel()
    over = max(np.max(bounds["lbx"] - x), np.max(x - bounds["ubx"]),
               np.max(bounds["lbg"] - g), np.max(g - bounds["ubg"]))
    return bool(over <= FEASIBLE_TOL)


def pose_line(model: ModelParams, cp: ContactParams, active_contacts: tuple[int, ...],
              q: np.ndarray) -> str:
    """A pose and its static balance as ``getup poses`` prints it: ``q = [...]``, the foot's
    normal force fn0 (N) and its centre of pressure (m)."""
    b = balance(model, cp, active_contacts, q)
    return (f"q = {np.array2string(q, precision=4)}  fn0 = {b.fn0:6.1f} N"
            f"  cop = {b.cop:+.3f} m")


def task_poses(model: ModelParams, cp: ContactParams, task) -> tuple[np.ndarray, np.ndarray]:
    """Static equilibria (q_start, q_goal) of a task, from its nominal poses.

    The contacts with a force are the task's set F and the contact law is ``cp`` (nominal): a
    stiff penalty law shares the load of several contacts by millimetres of penetration,
    so one pose cannot balance the foot under two laws at once (measured: the relaxed law
    moves the centre of pressure of a nominal equilibrium off the sole), and the pose is the
    equilibrium of the law the final stage uses.

    Parameters
    ----------
    model : ModelParams
    cp : ContactParams
        Contact law of the final stage.
    task : Task
        Supplies ``active_contacts``, ``q_start_nominal``, ``q_goal_nominal`` (rad),
        ``bounds`` (q_min, q_max rad; u_max N m) and ``poses`` (the margins).

    Returns
    -------
    q_start, q_goal : ndarray (5,)
        Equilibrium poses from :func:`equilibrium_pose` with the task's margins, rad.

    Raises
    ------
    ConfigError
        An argument of another kind.
    RuntimeError
        If either pose cannot be found.
    """
    expect(model, ModelParams, "model", "a ModelParams (getup.load_model)")
    expect(cp, ContactParams, "cp", "a ContactParams (getup.load_contact)")
    expect(task, Task, "task", "a Task (getup.load_task)")
    b = task.bounds
    args = (np.asarray(b.q_min), np.asarray(b.q_max), np.asarray(b.u_max))
    start = equilibrium_pose(model, [cp], task.active_contacts, task.q_start_nominal, *args,
                             task.poses)
    goal = equilibrium_pose(model, [cp], task.active_contacts, task.q_goal_nominal, *args,
                            task.poses)
    return start, goal


POSE_DECIMALS = 6
"""Decimals of a rest pose, rad (as :func:`getup.io.task.write_poses` writes a task's)."""


def touching_points(model: ModelParams, cp: ContactParams, active_contacts: tuple[int, ...],
                    q: np.ndarray) -> list[int]:
    """The points of F within 1 cm of the ground in pose q (1-based), as
    :func:`equilibrium_pose` keeps them touching."""
    y = balance(model, cp, active_contacts, np.asarray(q, dtype=float)).heights
    return [i for i in active_contacts if abs(y[i - 1]) < 0.01]


def rest_poses(model: ModelParams, cp: ContactParams, task, margins) -> tuple:
    """The task's start and goal poses as rest states on a rigid floor (a margin set's
    ``rest_gap``, :mod:`getup.io.margins`).

    Under the penalty law a lying pose shares its load by millimetres of penetration and
    holds force at points millimetres above the ground (35 N at 6 mm); on a rigid floor
    (MuJoCo's) the same pose rests on fewer points and its foot hangs (measured 3.8 mm on
    T1, 7.8 mm on T3). A rest pose has its touching points of F within ``rest_gap`` of the
    ground, the others ``clearance`` above it, and the foot loaded with ``rest_fn_min`` and
    its centre of pressure ``rest_cop_margin`` inside the sole, so that a redistribution of
    the load among the supports leaves the foot flat. A pose with no touching point (a
    standing one) is the task's, unchanged. The poses are rounded to
    :data:`POSE_DECIMALS` like a task file's (``getup poses --write``): the plans from them
    are chaotic in the start pose (T1 from the unrounded pose: objective 21.80 against
    11.17, docs/notes.md).

    Parameters
    ----------
    model : ModelParams
    cp : ContactParams
        The final stage's law.
    task : Task
        Its ``q_start`` and ``q_goal`` (the touching points; each rest pose is the nearest
        to it), bounds and ``poses`` margins (fc_min, reach, torque_weight).
    margins : getup.io.margins.Margins
        ``rest_gap`` (> 0), ``rest_fn_min``, ``rest_cop_margin`` and ``clearance``.

    Returns
    -------
    q_start, q_goal : tuple of 5 floats
        rad.

    Raises
    ------
    RuntimeError
        If no such pose is found near the nominal one.
    """
    import dataclasses

    b = task.bounds
    pm = dataclasses.replace(task.poses, fn_min=margins.rest_fn_min,
                             cop_margin=margins.rest_cop_margin,
                             clearance=max(margins.clearance, task.poses.clearance))
    out = []
    for pose in (task.q_start, task.q_goal):
        if not touching_points(model, cp, task.active_contacts, pose):
            out.append(tuple(pose))
            continue
        q = equilibrium_pose(model, [cp], task.active_contacts, np.asarray(pose), np.asarray(
            b.q_min), np.asarray(b.q_max), np.asarray(b.u_max), pm, gap=margins.rest_gap)
        out.append(tuple(round(float(v), POSE_DECIMALS) for v in q))
    return out[0], out[1]
