"""Automatic contact set F: the contacts that carry load in a cheap all-contacts stage.

``--contacts auto`` runs one pseudo-static stage (:data:`DETECT`: model (8), scheme E,
the relaxed law, all five contact points, N = 30) from the task's guess and keeps the
points whose normal force reaches :data:`LOAD_FRACTION` of the body weight on the first or
the last interval: the body's supports at rest, lying at one end of the motion. Points that
carry load only on the way (the all-contacts motion may kneel or roll over a shoulder) are
reported but not kept. The run then goes on as F+C with that set, and ``summary.json``
records the stage and the loads under ``strategy.auto_contacts``.
"""

from __future__ import annotations

import numpy as np

from getup.io.names import NLINK
from getup.io.task import Task
from getup.model.params import ModelParams, load_contact
from getup.ocp.stage import Formulation, static_torques
from getup.solve.plan import Stage

DETECT = Stage(name="contact-detection", dynamics="static", N=30, contact="relaxed",
               forces="E", jit=True)
"""The detection stage: the paper's pseudo-static problem with every contact point in F."""

LOAD_FRACTION = 0.02
"""A point is in F when its normal force reaches this fraction of M g on an end interval."""

ALL = tuple(range(1, NLINK + 1))


def detect_contacts(task: Task, model: ModelParams, solve_stage) -> tuple[tuple[int, ...],
                                                                          dict, object]:
    """The set F of the contacts that carry load, from a pseudo-static all-contacts stage.

    Parameters
    ----------
    task : Task
    model : ModelParams
    solve_stage : callable
        ``solve_stage(task, model, stage, form, prev, progress) -> StageRecord`` (the
        runner's), so that the detection stage is built and solved like any other.

    Returns
    -------
    active_contacts : tuple of int
        The picked set F (1-based, sorted); all five if none carries load.
    record : dict
        ``{"stage", "status", "iterations", "wall_s", "end_fn": [N, 5 values, the larger of
        the first and last interval], "peak_fn": [N, over the path], "threshold": N,
        "picked": [...], "on_the_way": [points loaded only between the ends]}`` for
        ``summary.json``.
    stage_record : StageRecord
        The solved detection stage.
    """
    law = load_contact(DETECT.contact)
    u0 = tuple(static_torques(model, load_contact("nominal"), ALL, np.asarray(task.q_start)))
    form = Formulation(DETECT.forces, ALL, False, DETECT.N, law, u0)
    rec = solve_stage(task, model, DETECT, form, None, lambda *a: None)
    fn = rec.traj["fc"][:, :, 1]
    peak, ends = np.max(fn, axis=0), np.maximum(fn[0], fn[-1])
    threshold = LOAD_FRACTION * model.weight
    picked = tuple(int(i + 1) for i in np.flatnonzero(ends >= threshold)) or ALL
    summary = rec.summary()
    record = {"stage": DETECT.name, "status": summary["status"],
              "iterations": summary["iterations"], "wall_s": summary["wall_s"],
              "end_fn": [float(v) for v in ends], "peak_fn": [float(v) for v in peak],
              "threshold": float(threshold), "picked": list(picked),
              "on_the_way": [int(i + 1) for i in np.flatnonzero(peak >= threshold)
                             if i + 1 not in picked]}
    return picked, record, rec
