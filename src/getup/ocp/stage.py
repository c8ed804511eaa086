"""The discrete stage of one interval, built once and called per node with named arguments.

:class:`Formulation` says what a stage models (scheme E/A, the set F, full or pseudo-static
dynamics, grid and contact law); :func:`stage_function` builds one interval's constraints
and cost as an SX Function, which :class:`getup.ocp.problem.Problem` maps over the N
intervals. The stage stacks four blocks of rows:

    defect  (10)        eq. (6) or (8), rows 0-4 in rad/s (divided by h), rows 5-9 in N m / U_SCALE
    foot    (4)         steady-foot bounds (5b-c multiplied out) / (M g / FOOT_UNITS), >= 0
    law     (2|F|)      scheme A: (fc - contact law) / f0 = 0
    clear   (5 - |F|)   scheme F+C: height of each contact point outside F, m, >= 0
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import casadi as ca
import numpy as np

from getup.io.margins import Margins
from getup.io.names import NLINK
from getup.io.task import Task
from getup.model.balance import balance
from getup.model.contact import contact_forces
from getup.model.foot import foot_constraints, foot_reaction
from getup.model.kinematics import contact_velocities, joint_positions
from getup.model.params import ContactParams, ModelParams
from getup.ocp.scaling import FOOT_UNITS, U_SCALE
from getup.ocp.transcription import midpoint_defect_expr


@dataclass(frozen=True)
class Formulation:
    """What one stage models.

    Attributes
    ----------
    forces : {'E', 'A'}
        Contact forces embedded in Q (E) or decision variables with the law as equalities (A).
    active_contacts : tuple of int
        Contact points (1-based) with a contact force; the others get y_i >= 0.
    dynamic : bool
        Full dynamics (6) or pseudo-static (8).
    N : int
        Intervals.
    contact : ContactParams
        The contact law of this stage.
    u0 : tuple of 5 floats
        Fixed torques of interval 0, N m: those holding the start pose in static equilibrium
        under the final stage's contact law (:func:`static_torques`). A relaxed stage keeps
        them, since the relaxed law's own holding torques of a pose balanced under the
        nominal law put the foot's centre of pressure metres off the sole (measured on T1:
        u_1 = -253 N m, fn0 = -168 N), which makes the stage infeasible at interval 0.
    margins : Margins or None
        Execution margins (:mod:`getup.io.margins`): a ``margin`` block of rows, >= 0; None
        is the paper's problem, unchanged.
    """

    forces: str
    active_contacts: tuple[int, ...]
    dynamic: bool
    N: int
    contact: ContactParams
    u0: tuple[float, ...]
    margins: Margins | None = None

    @property
    def outside_contacts(self) -> tuple[int, ...]:
        """Contact points replaced by non-penetration constraints."""
        return tuple(i for i in range(1, NLINK + 1) if i not in self.active_contacts)


def force_matrix(fc_vars: ca.SX, active_contacts: tuple[int, ...]) -> ca.SX:
    """(2, 5) matrix of [ft; fn] at O1..O5 from the force variables of F stacked (2|F|,).

    Parameters
    ----------
    fc_vars : CasADi (2|F|,)
        [ft, fn] of each point of F in turn, N.
    active_contacts : tuple of int
        The set F (1-based contact points), in the order of ``fc_vars``.

    Returns
    -------
    CasADi (2, 5)
        Zero columns outside F.
    """
    cols = []
    for i in range(1, NLINK + 1):
        if i in active_contacts:
            k = active_contacts.index(i)
            cols.append(fc_vars[2 * k:2 * k + 2])
        else:
            cols.append(ca.DM.zeros(2, 1))
    return ca.horzcat(*cols)


def stage_function(model: ModelParams, task: Task, form: Formulation, *,
                   free_h: bool = False) -> ca.Function:
    """The discrete stage of one interval, built once (SX).

    Inputs (named): q0, qd0, q1, qd1, u (5 each, physical units), for scheme A fc (2|F|,)
    N, and with ``free_h`` the interval length h (1,) s. Outputs (named): defect, foot, law,
    clear (scaled, see module docstring; with ``free_h`` the defect rows are divided by the
    nominal T / N, not by h), cost (1,) the interval's share of the objective without the
    torque-rate term (w_du couples two intervals and is added by the problem), reaction (2,)
    (ft0, fn0) in N, and contact_forces (2, 5) at O1..O5 in N.

    Parameters
    ----------
    model : ModelParams
    task : Task
        Its horizon T, s (h = T / ``form.N``), and cost weights.
    form : Formulation
    free_h : bool
        The interval length h is an input (free mesh) instead of T / N.

    Returns
    -------
    casadi.Function
    """
    h = h_row = task.T / form.N
    w = task.weights
    q0, qd0, q1, qd1, u = (ca.SX.sym(n, NLINK) for n in ("q0", "qd0", "q1", "qd1", "u"))
    qb, qdb = 0.5 * (q0 + q1), 0.5 * (qd0 + qd1)
    law = contact_forces(model, form.contact, qb, qdb, form.active_contacts)
    inputs = [q0, qd0, q1, qd1, u]
    names = ["q0", "qd0", "q1", "qd1", "u"]
    if form.forces == "A":
        fc_vars = ca.SX.sym("fc", 2 * len(form.active_contacts))
        inputs.append(fc_vars)
        names.append("fc")
        fc = force_matrix(fc_vars, form.active_contacts)
        idx = [i - 1 for i in form.active_contacts]
        law_res = ca.vec(fc[:, idx] - law[:, idx]) / form.contact.f0
    else:
        fc = law
        law_res = ca.SX(0, 1)
    if free_h:
        h = ca.SX.sym("h")
        inputs.append(h)
        names.append("h")
    defect = midpoint_defect_expr(model, q0, qd0, q1, qd1, u, fc, h, dynamic=form.dynamic)
    defect = ca.vertcat(defect[:NLINK] / h_row, defect[NLINK:] / (h_row * U_SCALE))
    acc = (qd1 - qd0) / h
    reaction = foot_reaction(model, qb, qdb, acc if form.dynamic else None, fc)
    foot = foot_constraints(model, form.contact.mu, reaction, u[0]) * (FOOT_UNITS / model.weight)
    y = joint_positions(model, qb)[1, 1:].T
    outside = form.outside_contacts
    clear = ca.vertcat(*[y[i - 1] for i in outside]) if outside else ca.SX(0, 1)
    cost = h * (ca.dot(ca.DM(w.u), u * u) + 0.5 * w.qd * (ca.sumsqr(qd0) + ca.sumsqr(qd1))
                + w.dqd * ca.sumsqr(acc))
    outs = [defect, foot, law_res, clear, cost, reaction, fc]
    out_names = ["defect", "foot", "law", "clear", "cost", "reaction", "contact_forces"]
    if form.margins is not None:
        outs.append(margin_rows(model, form, reaction, u[0], qb, qdb, fc))
        out_names.append("margin")
    return ca.Function("stage", inputs, outs, names, out_names)


@functools.lru_cache(maxsize=32)
def readback_function(model: ModelParams, contact: ContactParams | None,
                      active_contacts: tuple[int, ...], dynamic: bool) -> ca.Function:
    """The stage's ``reaction`` and ``contact_forces`` outputs alone, for reading a solution.

    The same expressions as :func:`stage_function` (so the same values), without the rows
    and cost, and with h an input: one Function for every grid, mesh, weight and margin set.

    Parameters
    ----------
    model : ModelParams
    contact : ContactParams or None
        Scheme E's law (the forces are the law's at the midpoint); None for scheme A (the
        forces are the fc input).
    active_contacts : tuple of int
    dynamic : bool
        Whether the foot's reaction includes the momentum rate (full dynamics).

    Returns
    -------
    casadi.Function
        ``(q0, qd0, q1, qd1, u, [fc], h) -> (reaction (2,) N, contact_forces (2, 5) N)``,
        inputs as for :func:`stage_function` (fc (2|F|,) only for scheme A) and h (1,) s.
    """
    q0, qd0, q1, qd1, u = (ca.SX.sym(n, NLINK) for n in ("q0", "qd0", "q1", "qd1", "u"))
    qb, qdb = 0.5 * (q0 + q1), 0.5 * (qd0 + qd1)
    inputs, names = [q0, qd0, q1, qd1, u], ["q0", "qd0", "q1", "qd1", "u"]
    if contact is None:
        fc_vars = ca.SX.sym("fc", 2 * len(active_contacts))
        inputs.append(fc_vars)
        names.append("fc")
        fc = force_matrix(fc_vars, active_contacts)
    else:
        fc = contact_forces(model, contact, qb, qdb, active_contacts)
    h = ca.SX.sym("h")
    reaction = foot_reaction(model, qb, qdb, (qd1 - qd0) / h if dynamic else None, fc)
    return ca.Function("readback", [*inputs, h], [reaction, fc], [*names, "h"],
                       ["reaction", "contact_forces"])


def margin_rows(model: ModelParams, form: Formulation, reaction: ca.SX, u1: ca.SX,
                qb: ca.SX, qdb: ca.SX, fc: ca.SX) -> ca.SX:
    """The execution-margin rows of one interval, >= 0 (see :mod:`getup.io.margins`).

    Rows: fn0 - fn_min; friction mu fn0 -+ ft0; the centre of pressure's toe and heel rows
    against the load cop_load fn0 (all in units of M g / FOOT_UNITS, like the foot rows);
    y_i - clearance for the points
    outside F (m); ydot_i + v (1 + y_i / y_band) for the points in F (m/s), when
    approach_speed v > 0; mu (s fn_i + (1 - s) floor) -+ ft_i for the points of F
    (M g / FOOT_UNITS), when s = contact_friction < 1.

    Parameters
    ----------
    model : ModelParams
    form : Formulation
        Its ``margins`` (not None), contact law and set F.
    reaction : CasADi (2,)
        Foot reaction (ft0, fn0), N.
    u1 : CasADi scalar
        Ankle torque, N m.
    qb, qdb : CasADi (5,)
        Midpoint joint angles (rad) and rates (rad/s).
    fc : CasADi (2, 5)
        [ft; fn] at O1..O5, N.

    Returns
    -------
    CasADi column
        The rows, >= 0.
    """
    mg = form.margins
    ft0, fn0 = reaction[0], reaction[1]
    fm = mg.friction * form.contact.mu
    moment = u1 - model.h0 * ft0 if mg.cop == "exact" else u1
    held = fn0 if mg.cop_load == 1.0 else mg.cop_load * fn0  # the paper's rows bit for bit
    foot = ca.vertcat(fn0 - mg.fn_min, fm * fn0 - ft0, fm * fn0 + ft0,
                      moment + (model.a0b - mg.cop_margin) * held,
                      (model.a0f - mg.cop_margin) * held - moment) * (FOOT_UNITS / model.weight)
    y = joint_positions(model, qb)[1, 1:].T
    rows = [foot] + [y[i - 1] - mg.clearance for i in form.outside_contacts]
    if mg.approach_speed > 0:
        vy = contact_velocities(model, qb, qdb)[1, :].T
        rows += [vy[i - 1] + mg.approach_speed * (1 + y[i - 1] / mg.approach_height)
                 for i in form.active_contacts]
    scale = FOOT_UNITS / model.weight
    for i in form.active_contacts if mg.contact_friction < 1.0 else ():
        fmax = form.contact.mu * (mg.contact_friction * fc[1, i - 1]
                                  + (1 - mg.contact_friction) * mg.contact_friction_floor)
        rows += [(fmax - fc[0, i - 1]) * scale, (fmax + fc[0, i - 1]) * scale]
    return ca.vertcat(*rows)


def static_torques(model: ModelParams, cp: ContactParams, active_contacts: tuple[int, ...],
                   q: np.ndarray) -> np.ndarray:
    """Torques (5,) N m that hold pose q still: u = G(q) - sum J^T fc(q, 0).

    Parameters
    ----------
    model : ModelParams
    cp : ContactParams
        The contact law whose forces help hold the pose.
    active_contacts : tuple of int
        The set F.
    q : ndarray, shape (5,)
        Joint angles, rad.
    """
    return balance(model, cp, active_contacts, q).u
