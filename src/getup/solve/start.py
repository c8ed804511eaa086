"""Where a stage starts: the initial guess, or the previous stage's solution on this grid.

The previous stage may be on another grid (N) or a free mesh (its own node times); its
trajectory is interpolated in time, and with ``warm_start = "primal-dual"`` its multipliers
too (:func:`warm_multipliers`). A neighbouring run as the start is
:func:`getup.solve.warm.start_from`.
"""

from __future__ import annotations

import numpy as np

from getup.io.grid import interpolate, resample
from getup.io.task import Task
from getup.model.params import ModelParams
from getup.ocp.guess import linear_guess, static_consistent
from getup.ocp.problem import Problem
from getup.solve.plan import Stage


def block_times(problem: Problem, t: np.ndarray) -> dict[str, np.ndarray]:
    """The time of each column of each layout block, s, for node times t (N+1,).

    Parameters
    ----------
    problem : Problem
        Its N (and block names q, qd, u, fc, h).
    t : ndarray, shape (N+1,)
        Node times, s.

    Returns
    -------
    dict of str to ndarray
        Block name -> the times of its columns (nodes or interval midpoints), s.
    """
    N = problem.N
    mid = 0.5 * (t[1:] + t[:-1])
    return {"q": t[1:], "qd": t[1:N - 1], "u": mid[1:], "fc": mid, "h": mid}


def warm_multipliers(prev: Problem, t_old: np.ndarray, lam_x: np.ndarray, lam_g: np.ndarray,
                     problem: Problem, t_new: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Multipliers of the previous stage mapped onto ``problem`` (same blocks, other grid).

    Each block of the bound multipliers and the stage rows' multipliers are interpolated in
    time (the previous stage's t, which a free mesh warps; the new grid's ``t_new``). The
    objective is a time integral, so multipliers scale with h: they are multiplied by
    N_prev / N. Rows beyond the stages' (a free mesh's sum row) start at zero.

    Parameters
    ----------
    prev : Problem
        The previous stage's problem.
    t_old : ndarray, shape (N_prev+1,)
        Its node times, s.
    lam_x, lam_g : ndarray
        Its solution's bound and constraint multipliers (scaled as IPOPT sees them).
    problem : Problem
        The stage to start.
    t_new : ndarray, shape (N+1,)
        Its node times, s.

    Returns
    -------
    lam_x0, lam_g0 : ndarray
        IPOPT's initial multipliers of ``problem``.
    """
    ratio = prev.N / problem.N
    t_old = np.asarray(t_old)
    old_times, new_times = block_times(prev, t_old), block_times(problem, t_new)
    out = {}
    split = prev.layout.split(lam_x, physical=False)
    for b in problem.layout.blocks:
        if b.name in split and b.name != "h":
            out[b.name] = resample(new_times[b.name], old_times[b.name], split[b.name].T).T
        else:
            out[b.name] = np.zeros((b.rows, b.cols))
    x = problem.layout.join(out, physical=False) * ratio
    n_old = prev.N * prev.nc
    g = np.zeros(problem.lbg.size)
    if prev.nc == problem.nc:
        old = lam_g[:n_old].reshape(prev.N, prev.nc)
        mid_old, mid_new = 0.5 * (t_old[1:] + t_old[:-1]), 0.5 * (t_new[1:] + t_new[:-1])
        g[:problem.N * problem.nc] = resample(mid_new, mid_old, old).ravel()
    return x, g * ratio


def start_point(task: Task, model: ModelParams, stage: Stage, problem: Problem,
                prev: tuple[dict, str] | None) -> dict[str, np.ndarray]:
    """The physical start trajectory of a stage.

    Parameters
    ----------
    task : Task
    model : ModelParams
    stage : Stage
        Its ``guess`` and ``warm_rates``.
    problem : Problem
        The stage's problem (its grid and law).
    prev : tuple of (dict, str) or None
        The previous stage's trajectory (t, q, qd, u, fc; SI units) and its dynamics
        ('dynamic' or 'static'); None: the initial guess.

    Returns
    -------
    dict of str to ndarray
        t (N+1,), q, qd (N+1, 5), u (N, 5), fc (N, 5, 2) on the stage's grid.
    """
    if prev is None:
        guess = linear_guess(task, problem.N)
        if stage.guess == "static":
            form = problem.form
            guess = static_consistent(guess, model, form.contact, form.active_contacts)
        return guess
    traj, dynamics = prev
    guess = interpolate(traj, problem.N, task.T)
    if stage.warm_rates == "differentiated" and dynamics == "static":
        guess["qd"] = np.gradient(guess["q"], guess["t"], axis=0)
    return guess
