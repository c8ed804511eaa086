"""Static equilibrium poses: the start and goal poses of a task are computed, not guessed.

With qd = 0 every friction force vanishes (tanh(0) = 0), so a pose q is a static
equilibrium when the torques u = G(q) - sum J^T fn(y(q)) are within bounds and the foot
stays steady. :func:`equilibrium_pose` finds the pose closest to a nominal one that holds
the foot with a margin (fn0 >= ``fn_min``, centre of pressure at least ``cop_margin`` inside
the sole) under one contact law (the nominal one, see :func:`task_poses`), with the
unmodelled joints clear of the ground.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .contact import contact_forces, generalized_force_abs
from .dynamics import pseudo_static_residual
from .foot import foot_reaction
from .kinematics import joint_positions
from .params import NLINK, ContactParams, ModelParams
from .solver import SolverSettings, solve
from .task import PoseMargins

DEFAULT_MARGINS = PoseMargins()
"""The margins of a task file without a ``[poses]`` table."""


@dataclass(frozen=True)
class Balance:
    """Static balance of a pose under one contact law.

    Attributes
    ----------
    u : ndarray (5,)
        Holding torques, N m.
    fn0, ft0 : float
        Foot reaction, N.
    cop : float
        Centre of pressure u_1 / fn0, m (the sole spans [-a0b, a0f]).
    forces : ndarray (2, 5)
        Contact forces [ft; fn] at O1..O5, N.
    heights : ndarray (5,)
        Heights of O1..O5, m.
    """

    u: np.ndarray
    fn0: float
    ft0: float
    cop: float
    forces: np.ndarray
    heights: np.ndarray


def _balance_exprs(model: ModelParams, cp: ContactParams, modelled: tuple[int, ...], q: ca.SX):
    """At pose q (5, 1) with qd = 0: u (5, 1) N m, R = (ft0, fn0) N, f (2, 5) N, y (5, 1) m."""
    f = contact_forces(model, cp, q, ca.DM.zeros(NLINK), modelled)
    u = pseudo_static_residual(model, q, generalized_force_abs(model, q, f))
    R = foot_reaction(model, q, ca.DM.zeros(NLINK), None, f)
    return u, R, f, joint_positions(model, q)[1, 1:].T


def balance(model: ModelParams, cp: ContactParams, modelled: tuple[int, ...],
            q: np.ndarray) -> Balance:
    """Evaluate the static balance (qd = 0, so no friction) of pose ``q``.

    Parameters
    ----------
    model : ModelParams
    cp : ContactParams
        Contact law.
    modelled : tuple of int
        1-based contact points that get forces (the set F).
    q : ndarray (5,)
        Joint angles, rad.

    Returns
    -------
    Balance
        Holding torques, foot reaction, centre of pressure, contact forces and heights.
    """
    qs = ca.SX.sym("q", NLINK)
    fun = ca.Function("bal", [qs], list(_balance_exprs(model, cp, modelled, qs)))
    u, R, f, y = (np.array(v) for v in fun(np.asarray(q, dtype=float)))
    u, R = u.ravel(), R.ravel()
    return Balance(u=u, fn0=float(R[1]), ft0=float(R[0]), cop=float(u[0] / R[1]),
                   forces=f, heights=y.ravel())


def equilibrium_pose(model: ModelParams, contacts: list[ContactParams],
                     modelled: tuple[int, ...], q_nominal: np.ndarray, q_min: np.ndarray,
                     q_max: np.ndarray, u_max: np.ndarray,
                     margins: PoseMargins = DEFAULT_MARGINS) -> np.ndarray:
    """The static equilibrium pose nearest to ``q_nominal``, solved with IPOPT.

    Minimises |q - q_nominal|^2 + torque_weight |u / 100 N m|^2 (the torque term once per
    contact law) subject to, for every contact law in ``contacts``: fn0 >= fn_min, the
    centre of pressure inside [-a0b + cop_margin, a0f - cop_margin], |u| <= u_max;
    unmodelled joints at least ``clearance`` above the ground, so that modelling them
    (scheme F) changes little; modelled joints that touch the ground in the nominal pose
    (|y| < 1 cm under ``contacts[0]``) keep touching, each with fn >= ``fc_min``; and
    q_min <= q <= q_max, |q - q_nominal| <= ``reach``, so that a pose far from the
    intended one is an error, not an answer.

    Parameters
    ----------
    model : ModelParams
    contacts : list of ContactParams
        Contact laws the pose must balance under, all at once.
    modelled : tuple of int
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
    y_nominal = balance(model, contacts[0], modelled, q_nominal).heights
    touching = [i for i in modelled if abs(y_nominal[i - 1]) < 0.01]
    unmodelled = [i for i in range(1, NLINK + 1) if i not in modelled]
    g, lbg, ubg = [], [], []
    cost = ca.sumsqr(q - q_nominal)
    for cp in contacts:
        uq, Rq, fq, yq = ca.Function("b", [qs], list(_balance_exprs(model, cp, modelled, qs)))(q)
        cost = cost + margins.torque_weight * ca.sumsqr(uq / 100.0)
        g += [Rq[1], uq[0] + (model.a0b - margins.cop_margin) * Rq[1],
              (model.a0f - margins.cop_margin) * Rq[1] - uq[0], uq]
        lbg += [margins.fn_min, 0.0, 0.0, *(-u_max)]
        ubg += [np.inf, np.inf, np.inf, *u_max]
        g += [yq[i - 1] for i in unmodelled]
        lbg += [margins.clearance] * len(unmodelled)
        ubg += [np.inf] * len(unmodelled)
        g += [fq[1, i - 1] for i in touching]
        lbg += [margins.fc_min] * len(touching)
        ubg += [np.inf] * len(touching)
    nlp = {"x": q, "f": cost, "g": ca.vertcat(*g)}
    bounds = {"lbx": np.maximum(q_min, q_nominal - margins.reach),
              "ubx": np.minimum(q_max, q_nominal + margins.reach), "lbg": np.array(lbg),
              "ubg": np.array(ubg)}
    res = solve(nlp, bounds, q_nominal,
                SolverSettings(tol=1e-10, max_iter=500))
    if not res.success:
        raise RuntimeError(f"no static equilibrium near {np.round(q_nominal, 3)}: {res.status}")
    return res.x


def task_poses(model: ModelParams, cp: ContactParams, task) -> tuple[np.ndarray, np.ndarray]:
    """Static equilibria (q_start, q_goal) of a task, from its nominal poses.

    The modelled contacts are the task's set F and the contact law is ``cp`` (nominal): a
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
    RuntimeError
        If either pose cannot be found.
    """
    b = task.bounds
    args = (np.asarray(b.q_min), np.asarray(b.q_max), np.asarray(b.u_max))
    start = equilibrium_pose(model, [cp], task.active_contacts, task.q_start_nominal, *args,
                             task.poses)
    goal = equilibrium_pose(model, [cp], task.active_contacts, task.q_goal_nominal, *args,
                            task.poses)
    return start, goal


def unbalanced(model: ModelParams, cp: ContactParams, modelled: tuple[int, ...],
               q: np.ndarray, u_max: np.ndarray) -> str | None:
    """Why pose ``q`` is not a static equilibrium of ``model`` under ``cp``, or None.

    The checks are those the first interval of a solve must pass with the pose held still:
    the foot pressed down (fn0 > 0), the centre of pressure on the sole, the holding
    torques within ``u_max``. A task's poses fail them after a change of body
    (``--model``) until ``getup poses --write`` recomputes them.

    Parameters
    ----------
    model : ModelParams
    cp : ContactParams
        Contact law (the final stage's).
    modelled : tuple of int
        1-based contact points that get forces (the set F).
    q : ndarray (5,)
        Joint angles, rad.
    u_max : ndarray (5,)
        Torque bounds, N m.

    Returns
    -------
    str or None
        The first failed check in words (with the value), or None if the pose holds.
    """
    b = balance(model, cp, modelled, np.asarray(q, dtype=float))
    if b.fn0 <= 0.0:
        return f"the foot is pulled off the ground (fn0 = {b.fn0:.0f} N)"
    if not -model.a0b <= b.cop <= model.a0f:
        return (f"the centre of pressure is {b.cop:+.3f} m, off the sole "
                f"[{-model.a0b:g}, {model.a0f:g}] m")
    over = np.abs(b.u) > np.asarray(u_max)
    if over.any():
        j = int(np.argmax(over))
        return f"joint {j + 1} needs {b.u[j]:.0f} N m to hold it (u_max {u_max[j]:g})"
    return None
