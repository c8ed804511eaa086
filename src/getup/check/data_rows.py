"""The data rows of ``getup check``, in NumPy: the task's poses, rest, goal box and bounds.

They read ``q_start``, ``q_goal``, ``goal_tol`` and ``bounds`` (``q_min``, ``q_max``,
``qd_max``, ``u_max``) from ``summary.json`` and the node arrays from ``trajectory.npz``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from getup.check.rows import Row
from getup.check.summary import NLINK, Margins, number, numbers
from getup.io.run_fields import bound_fields


def read_bounds(value: Any) -> dict[str, Any]:
    """``summary["bounds"]`` validated: q_min, q_max (5, rad), qd_max (rad/s), u_max (5, N m).

    Each key is optional (a row is made for the bounds that are given); other keys are
    refused (:func:`getup.io.run_fields.bound_fields`).
    """
    return {k: v if k == "qd_max" else np.asarray(v) for k, v in bound_fields(value).items()}


def data_rows(summary: dict, traj: dict[str, np.ndarray], bounds: dict[str, Any],
              has_warm: bool, margins: Margins | None = None) -> list[Row]:
    """Start pose, rest at start and end, goal box, the bounds and the warm-start file.

    Parameters
    ----------
    summary : dict
        ``summary.json``; uses q_start, q_goal (5, rad), goal_tol (rad, default 0), stages.
    traj : dict of str to ndarray
        q (N+1, 5) rad, qd (N+1, 5) rad/s, u (N, 5) N m.
    bounds : dict
        From :func:`read_bounds`.
    has_warm : bool
        The folder holds ``warmstart.npz``.
    margins : Margins, optional
        A margin set's ``torque`` fraction limits the planned torques of intervals 1..N-1.

    Returns
    -------
    list of Row
        Nodes 0, N-1 and N are fixed at rest and interval 0's torques are fixed (they hold
        the start pose), so the rate row covers every node and the torque row intervals
        1..N-1, interval 0 having its own row.
    """
    q, qd, u = traj["q"], traj["qd"], traj["u"]
    N = u.shape[0]
    start = np.asarray(numbers("q_start", summary["q_start"], NLINK))
    goal = np.asarray(numbers("q_goal", summary["q_goal"], NLINK))
    goal_tol = number("goal_tol", summary.get("goal_tol", 0.0), 0.0)
    rows: list[Row] = [
        ("start pose", float(np.abs(q[0] - start).max()), "rad", False, ""),
        ("rest at start and end", float(np.abs(qd[[0, N - 1, N]]).max()), "rad/s", False, ""),
        ("goal box", max(float(np.abs(q[N] - goal).max()) - goal_tol, 0.0), "rad", False, ""),
    ]
    if "q_min" in bounds:
        over = max(float(np.max(bounds["q_min"] - q)), float(np.max(q - bounds["q_max"])), 0.0)
        rows.append(("joint bounds", over, "rad", False, ""))
    if "qd_max" in bounds:
        rows.append(("rate bounds", max(float(np.abs(qd).max()) - bounds["qd_max"], 0.0),
                     "rad/s", False, ""))
    if "u_max" in bounds:
        fraction = 1.0 if margins is None else margins.torque
        over = np.abs(u) - bounds["u_max"]
        planned = np.abs(u[1:]) - fraction * bounds["u_max"]
        rows.append(("torque bounds", max(float(planned.max(initial=0.0)), 0.0), "N m", False,
                     "" if fraction == 1.0 else f"{fraction:g} u_max ({margins.name})"))
        rows.append(("start torques", max(float(over[0].max()), 0.0), "N m", False, ""))
    stages = summary.get("stages") or []
    if len(stages) > 1:
        rows.append(("warm start file", float(not has_warm), "files", False,
                     "" if has_warm else "warmstart.npz missing"))
    return rows
