"""Initial guesses and grid-to-grid interpolation of trajectories.

A trajectory here is a dict in run-folder layout: t (N+1,), q and qd (N+1, 5) at the nodes,
u (N, 5) and fc (N, 5, 2) on the intervals (placed at their midpoints when interpolated).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from .contact import contact_forces, generalized_force_abs
from .dynamics import pseudo_static_residual
from .params import NLINK
from .task import Task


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


def _midpoint_law(traj: dict[str, np.ndarray], model, cp, modelled: tuple[int, ...]
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Contact forces (N, 5, 2) at the midpoints and the pseudo-static torques (N, 5)."""
    q, qd = ca.SX.sym("q", NLINK), ca.SX.sym("qd", NLINK)
    f = contact_forces(model, cp, q, qd, modelled)
    u = pseudo_static_residual(model, q, generalized_force_abs(model, q, f))
    N = traj["u"].shape[0]
    fun = ca.Function("cons", [q, qd], [u, f]).map(N)
    qb = 0.5 * (traj["q"][1:] + traj["q"][:-1])
    qdb = 0.5 * (traj["qd"][1:] + traj["qd"][:-1])
    uu, ff = fun(qb.T, qdb.T)
    return np.array(ff).reshape(2, NLINK, N, order="F").transpose(2, 1, 0), np.array(uu).T


def static_consistent(traj: dict[str, np.ndarray], model, cp, modelled: tuple[int, ...]
                      ) -> dict[str, np.ndarray]:
    """Set u and fc of a guess consistent with the pseudo-static model along its path.

    On each interval, fc = contact law at the midpoint state and u = G(qbar) - J^T fc (the
    model (8) is algebraic in u), so that the guess satisfies (8) exactly.

    Parameters
    ----------
    traj : dict of str to ndarray
        Trajectory with q (N+1, 5) rad, qd (N+1, 5) rad/s and u (N, 5) (only its length is
        read); other keys are kept.
    model : ModelParams
    cp : ContactParams
        Contact law.
    modelled : tuple of int
        1-based contact points that get forces (the set F); the others get fc = 0.

    Returns
    -------
    dict of str to ndarray
        A copy of ``traj`` with u (N, 5), N m, and fc (N, 5, 2) [ft, fn], N, replaced.
    """
    fc, u = _midpoint_law(traj, model, cp, modelled)
    return {**traj, "u": u, "fc": fc}


def interpolate(traj: dict[str, np.ndarray], N: int, T: float) -> dict[str, np.ndarray]:
    """Linear interpolation of a trajectory onto a uniform grid of N intervals over [0, T].

    Nodes (q, qd) interpolate node to node; interval values (u, fc) interpolate between
    interval midpoints. Beyond the source's first and last node (or midpoint) values are
    held constant.

    Parameters
    ----------
    traj : dict of str to ndarray
        Source on any grid of M intervals: t (M+1,) s, q (M+1, 5) rad, qd (M+1, 5) rad/s,
        u (M, 5) N m and optionally fc (M, 5, 2) N. Other keys are ignored.
    N : int
        Number of intervals of the new grid.
    T : float
        Horizon of the new grid, s.

    Returns
    -------
    dict of str to ndarray
        t (N+1,) s, q (N+1, 5) rad, qd (N+1, 5) rad/s, u (N, 5) N m and, if ``traj`` has
        it, fc (N, 5, 2) N.
    """
    t_new = np.linspace(0.0, T, N + 1)
    mid_new = 0.5 * (t_new[1:] + t_new[:-1])
    t_old = np.asarray(traj["t"])
    mid_old = 0.5 * (t_old[1:] + t_old[:-1])

    def interp(x_new, x_old, values):
        flat = values.reshape(values.shape[0], -1)
        cols = [np.interp(x_new, x_old, flat[:, j]) for j in range(flat.shape[1])]
        return np.stack(cols, axis=1).reshape((len(x_new), *values.shape[1:]))

    out = {"t": t_new, "q": interp(t_new, t_old, traj["q"]), "qd": interp(t_new, t_old, traj["qd"]),
           "u": interp(mid_new, mid_old, traj["u"])}
    if "fc" in traj:
        out["fc"] = interp(mid_new, mid_old, traj["fc"])
    return out
