"""Initial guesses of a stage: the paper's linear one, and one consistent with the law.

A trajectory here is a dict in run-folder layout: t (N+1,), q and qd (N+1, 5) at the nodes,
u (N, 5) and fc (N, 5, 2) on the intervals.
"""

from __future__ import annotations

import numpy as np

from getup.io.names import NLINK
from getup.io.task import Task
from getup.model.balance import holding_along
from getup.model.params import ContactParams, ModelParams


def linear_guess(task: Task, N: int) -> dict[str, np.ndarray]:
    """The paper's initial guess: q linear from start to goal, qd constant, u and fc zero.

    Parameters
    ----------
    task : Task
        Supplies ``q_start`` and ``q_goal`` (5 values, rad) and the horizon ``T``, s.
    N : int
        Number of intervals.

    Returns
    -------
    dict of str to ndarray
        t (N+1,) s, uniform on [0, T]; q (N+1, 5) rad; qd (N+1, 5) rad/s, equal to
        (q_goal - q_start) / T except the fixed rates qd_0 = qd_(N-1) = qd_N = 0;
        u (N, 5) N m and fc (N, 5, 2) N, all zero.
    """
    t = np.linspace(0.0, task.T, N + 1)
    q0, q1 = np.asarray(task.q_start), np.asarray(task.q_goal)
    q = q0 + (t / task.T)[:, None] * (q1 - q0)
    qd = np.tile((q1 - q0) / task.T, (N + 1, 1))
    qd[[0, N - 1, N]] = 0.0
    return {"t": t, "q": q, "qd": qd, "u": np.zeros((N, NLINK)), "fc": np.zeros((N, NLINK, 2))}


def static_consistent(traj: dict[str, np.ndarray], model: ModelParams, cp: ContactParams,
                      active_contacts: tuple[int, ...]) -> dict[str, np.ndarray]:
    """Set u and fc of a guess consistent with the pseudo-static dynamics along its path.

    On each interval, fc = contact law at the midpoint state and u = G(qbar) - J^T fc (the
    model (8) is algebraic in u, :func:`getup.model.balance.holding_along`), so that the
    guess satisfies (8) exactly.

    Parameters
    ----------
    traj : dict of str to ndarray
        Trajectory with q (N+1, 5) rad and qd (N+1, 5) rad/s; other keys are kept.
    model : ModelParams
    cp : ContactParams
        Contact law.
    active_contacts : tuple of int
        1-based contact points that get forces (the set F); the others get fc = 0.

    Returns
    -------
    dict of str to ndarray
        A copy of ``traj`` with u (N, 5), N m, and fc (N, 5, 2) [ft, fn], N, replaced.
    """
    qb = 0.5 * (traj["q"][1:] + traj["q"][:-1])
    qdb = 0.5 * (traj["qd"][1:] + traj["qd"][:-1])
    u, fc = holding_along(model, cp, active_contacts, qb, qdb)
    return {**traj, "u": u, "fc": fc}
