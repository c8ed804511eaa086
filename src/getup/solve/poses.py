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
                     margins: PoseMargins = DEFAULT_MARGINS) -> np.ndarray:
    """The static equilibrium pose nearest to ``q_nominal``, solved with IPOPT.

    Minimises |q - q_nominal|^2 + torque_weight |u / 100 N m|^2 (the torque term once per
    contact law) subject to, for every contact law in ``contacts``: fn0 >= fn_min, the
    centre of pressure inside [-a0b + cop_margin, a0f - cop_margin], |u| <= u_max;
    joints outside F at least ``clearance`` above the ground, so that modelling them
    (scheme F) changes little; modelled joints that touch the ground in the nominal pose
    (|y| < 1 cm under ``contacts[0]``) keep touching, each with fn >= ``fc_min``; and
    q_min <= q <= q_max, |q - q_nominal| <= ``reach``, so that a pose far from the
    intended one is an error, not an answer.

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

    Returns
    -------
    ndarray (5,)
        The equilibrium pose, rad.

    Raises
    ------
    RuntimeError
        If IPOPT finds no such pose.
    """
    q = ca.MX.sym("q", NLINK)
    qs = ca.SX.sym("q", NLINK)
    q_nominal = np.asarray(q_nominal, dtype=float)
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
    nlp = {"x": q, "f": cost, "g": ca.vertcat(*g)}
    bounds = {"lbx": np.maximum(q_min, q_nominal - margins.reach),
              "ubx": np.minimum(q_max, q_nominal + margins.reach), "lbg": np.array(lbg),
              "ubg": np.array(ubg)}
    res = solve(nlp, bounds, q_nominal,
                SolverSettings(tol=1e-10, max_iter=500))
    if not (res.success or (res.status in STALLED and _feasible(nlp, bounds, res.x))):
        raise RuntimeError(f"no static equilibrium near {np.round(q_nominal, 3)}: {res.status}")
    return res.x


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
