"""Foot reaction and the steady-foot constraints (paper eqs. 5a-c, signs of docs/conventions.md).

The massless foot is held by the ground reaction (ft0, fn0), the force of link 1 and the
ankle torque -u_1. Whole-body translational dynamics give

    (ft0, fn0) = sum_l m_l a_COM_l - sum_(i in F) fc_i + (0, M g),

and the steady-foot bounds, multiplied out so that their Jacobian stays regular at fn0 -> 0
(5a is then implied: adding the last two gives (a0f + a0b) fn0 >= 0):

    mu fn0 - ft0 >= 0,   mu fn0 + ft0 >= 0,   u_1 + a0b fn0 >= 0,   a0f fn0 - u_1 >= 0.
"""

from __future__ import annotations

import casadi as ca

from getup.io.names import NLINK
from getup.model.dynamics import mass_moments
from getup.model.kinematics import absolute_angles
from getup.model.params import ModelParams


def momentum_rate(model: ModelParams, q: ca.SX, qd: ca.SX, qdd: ca.SX) -> ca.SX:
    """Rate of linear momentum sum_l m_l a_COM_l, from the first mass moments (no Jacobians).

    sum_l m_l a_COM_l = sum_i s_i (thetadd_i (-sin theta_i, cos theta_i)
    - thetad_i^2 (cos theta_i, sin theta_i)).

    Parameters
    ----------
    model : ModelParams
    q, qd, qdd : CasADi (5, 1)
        Joint angles (rad), rates (rad/s) and accelerations (rad/s^2).

    Returns
    -------
    CasADi (2, 1)
        (x, y) components, N.
    """
    theta = absolute_angles(q)
    thetad = ca.cumsum(qd)
    thetadd = ca.cumsum(qdd)
    s = mass_moments(model)
    ax = 0.0
    ay = 0.0
    for i in range(NLINK):
        c, sn = ca.cos(theta[i]), ca.sin(theta[i])
        w2 = thetad[i] ** 2
        ax = ax + s[i] * (-thetadd[i] * sn - w2 * c)
        ay = ay + s[i] * (thetadd[i] * c - w2 * sn)
    return ca.vertcat(ax, ay)


def foot_reaction(model: ModelParams, q: ca.SX, qd: ca.SX, qdd: ca.SX | None,
                  f: ca.SX) -> ca.SX:
    """Ground reaction on the foot (ft0, fn0), shape (2, 1), N.

    Parameters
    ----------
    model : ModelParams
    q, qd, qdd : CasADi (5, 1)
        Configuration (rad), rates (rad/s), accelerations (rad/s^2); ``qdd=None`` drops the
        inertial term (pseudo-static dynamics).
    f : CasADi (2, 5)
        Contact forces [ft; fn] at O1..O5 (columns), N.

    Returns
    -------
    CasADi (2, 1)
        (ft0, fn0), the force of the ground on the foot, N.
    """
    total = ca.vertcat(ca.sum2(f[0, :]), ca.sum2(f[1, :]))
    static = ca.vertcat(0.0, model.weight) - total
    if qdd is None:
        return static
    return momentum_rate(model, q, qd, qdd) + static


def foot_constraints(model: ModelParams, mu: float, reaction: ca.SX, u1: ca.SX) -> ca.SX:
    """The four steady-foot inequalities g >= 0 (see module docstring).

    Parameters
    ----------
    model : ModelParams
        Uses a0b and a0f (sole extents, m).
    mu : float
        Friction coefficient of the foot on the ground.
    reaction : CasADi (2, 1)
        Foot reaction (ft0, fn0), N.
    u1 : CasADi scalar
        Ankle torque u_1, N m.

    Returns
    -------
    CasADi (4, 1)
        mu fn0 - ft0, mu fn0 + ft0 (N); u_1 + a0b fn0, a0f fn0 - u_1 (N m).
    """
    ft0, fn0 = reaction[0], reaction[1]
    return ca.vertcat(mu * fn0 - ft0, mu * fn0 + ft0, u1 + model.a0b * fn0, model.a0f * fn0 - u1)
