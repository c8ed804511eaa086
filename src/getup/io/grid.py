"""Trajectories on time grids: linear resampling, the one implementation getup uses.

A trajectory in run-folder layout (docs/conventions.md) has node arrays t (N+1,), q and qd
(N+1, 5) and interval arrays u (N, 5) and fc (N, 5, 2) that belong to the interval midpoints.
"""

from __future__ import annotations

import numpy as np


def resample(x_new: np.ndarray, x_old: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Piecewise-linear interpolation of samples along their first axis.

    Parameters
    ----------
    x_new : ndarray (n,)
        Where to evaluate (e.g. times, s); increasing.
    x_old : ndarray (m,)
        Where ``values`` are given; increasing.
    values : ndarray (m, ...)
        Samples of any trailing shape.

    Returns
    -------
    ndarray (n, ...)
        Interpolated samples; beyond the ends of ``x_old`` the end values are held.
    """
    values = np.asarray(values, dtype=float)
    flat = values.reshape(values.shape[0], -1)
    cols = [np.interp(x_new, x_old, flat[:, j]) for j in range(flat.shape[1])]
    return np.stack(cols, axis=1).reshape((len(x_new), *values.shape[1:]))


def midpoints(t: np.ndarray) -> np.ndarray:
    """Interval midpoint times, s: shape (N,) from node times of shape (N+1,)."""
    t = np.asarray(t, dtype=float)
    return 0.5 * (t[:-1] + t[1:])


def interpolate(traj: dict[str, np.ndarray], N: int, T: float) -> dict[str, np.ndarray]:
    """A trajectory moved onto a uniform grid of N intervals over [0, T].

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
    mid_new, t_old = midpoints(t_new), np.asarray(traj["t"])
    mid_old = midpoints(t_old)
    out = {"t": t_new, "q": resample(t_new, t_old, traj["q"]),
           "qd": resample(t_new, t_old, traj["qd"]), "u": resample(mid_new, mid_old, traj["u"])}
    if "fc" in traj:
        out["fc"] = resample(mid_new, mid_old, traj["fc"])
    return out
