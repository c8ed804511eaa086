"""Planar kinematics of the humanoid (docs/conventions.md: frame, links, signs).

Angles: ``q`` are the relative joint angles (q_1 = theta_1, q_j = theta_j - theta_(j-1)),
``theta = cumsum(q)`` the absolute link angles from +x, rad. Joint O_i is the distal end of
link i; O0 = (0, h0) is the fixed ankle. Contact point i (1..5) is the joint O_i.

The functions take CasADi expressions (SX or MX) of shape (5, 1) and return CasADi
expressions, so that the same code builds the transcription graphs and numeric Functions;
:func:`positions_array` is the NumPy version for whole trajectories.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from getup.io.names import NLINK
from getup.model.params import ModelParams


def absolute_angles(q: ca.SX) -> ca.SX:
    """Absolute link angles theta (5, 1), rad, from relative joint angles q (5, 1)."""
    return ca.cumsum(q)


def joint_positions(model: ModelParams, q: ca.SX) -> ca.SX:
    """Positions of the joints O0..O5.

    Parameters
    ----------
    model : ModelParams
    q : CasADi (5, 1)
        Joint angles, rad.

    Returns
    -------
    CasADi (2, 6)
        Column i is O_i = (x_i, y_i), m; column 0 is the ankle (0, h0).
    """
    theta = absolute_angles(q)
    cols = [ca.vertcat(0.0, model.h0)]
    for i in range(NLINK):
        cols.append(cols[-1] + model.a[i] * ca.vertcat(ca.cos(theta[i]), ca.sin(theta[i])))
    return ca.horzcat(*cols)


def com_positions(model: ModelParams, q: ca.SX) -> ca.SX:
    """Positions of the five link centres of mass.

    COM_i = O_(i-1) + (a_i - c_i) (cos theta_i, sin theta_i)  (c_i is measured from O_i).

    Parameters
    ----------
    model : ModelParams
    q : CasADi (5, 1)
        Joint angles, rad.

    Returns
    -------
    CasADi (2, 5)
        Column i-1 is (x, y) of COM_i, m.
    """
    theta = absolute_angles(q)
    P = joint_positions(model, q)
    cols = [P[:, i] + (model.a[i] - model.c[i]) * ca.vertcat(ca.cos(theta[i]), ca.sin(theta[i]))
            for i in range(NLINK)]
    return ca.horzcat(*cols)


def contact_velocities(model: ModelParams, q: ca.SX, qd: ca.SX) -> ca.SX:
    """Velocities of the contact points O1..O5.

    Parameters
    ----------
    model : ModelParams
    q, qd : CasADi (5, 1)
        Joint angles (rad) and rates (rad/s).

    Returns
    -------
    CasADi (2, 5)
        Column i-1 is the velocity of O_i, m/s; row 0 horizontal (xdot), row 1 vertical.
    """
    theta = absolute_angles(q)
    thetad = ca.cumsum(qd)
    cols = []
    vel = ca.vertcat(0.0, 0.0)
    for i in range(NLINK):
        vel = vel + model.a[i] * thetad[i] * ca.vertcat(-ca.sin(theta[i]), ca.cos(theta[i]))
        cols.append(vel)
    return ca.horzcat(*cols)


def contact_jacobians(model: ModelParams, q: ca.SX) -> list[ca.SX]:
    """Linear-velocity Jacobians J_i = d O_i / d q of the contact points O1..O5.

    Parameters
    ----------
    model : ModelParams
    q : CasADi SX or MX symbol (5, 1)
        Joint angles, rad (differentiated with respect to, so a symbol).

    Returns
    -------
    list of 5 CasADi (2, 5)
        J_1..J_5, m/rad.
    """
    P = joint_positions(model, q)
    return [ca.jacobian(P[:, i], q) for i in range(1, NLINK + 1)]


def kinematics_function(model: ModelParams) -> ca.Function:
    """SX Function ``kin(q, qd) -> (P, com, y, xdot)`` of ``model``.

    Inputs: q (5, 1) rad, qd (5, 1) rad/s. Outputs: P (2, 6) joint positions O0..O5, m;
    com (2, 5) link COMs, m; y (5, 1) heights of O1..O5, m; xdot (5, 1) horizontal
    velocities of O1..O5, m/s.
    """
    q = ca.SX.sym("q", NLINK)
    qd = ca.SX.sym("qd", NLINK)
    P = joint_positions(model, q)
    v = contact_velocities(model, q, qd)
    return ca.Function("kin", [q, qd], [P, com_positions(model, q), P[1, 1:].T, v[0, :].T],
                       ["q", "qd"], ["P", "com", "y", "xdot"])


def positions_array(model: ModelParams, q: np.ndarray) -> np.ndarray:
    """Joint positions along a trajectory, in NumPy (the run-folder ``P``).

    Parameters
    ----------
    model : ModelParams
    q : array_like (K, 5) or (5,)
        Joint angles, rad.

    Returns
    -------
    ndarray (K, 6, 2)
        P[k, i] = (x, y) of O_i at sample k, m (K = 1 for a single pose).
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    theta = np.cumsum(q, axis=1)
    steps = np.stack([np.cos(theta), np.sin(theta)], axis=-1) * np.asarray(model.a)[None, :, None]
    P = np.zeros((q.shape[0], NLINK + 1, 2))
    P[:, 0, 1] = model.h0
    P[:, 1:, :] = P[:, :1, :] + np.cumsum(steps, axis=1)
    return P


def capture_point(model: ModelParams, q: ca.SX, qd: ca.SX, y_floor: float = 1e-3) -> ca.SX:
    """The linear-pendulum capture point xi = x_com + v_com,x / sqrt(g / y_com), m.

    Parameters
    ----------
    model : ModelParams
    q, qd : CasADi (5, 1)
        Joint angles (rad) and rates (rad/s).
    y_floor : float
        Least y_com used, m (a body lying on the ground has y_com near 0).

    Returns
    -------
    CasADi scalar
        xi in the world frame (the ankle at x = 0).
    """
    com = com_positions(model, q) @ np.asarray(model.m) / model.total_mass
    v = ca.jacobian(com, q) @ qd
    return com[0] + v[0] / ca.sqrt(model.g / ca.fmax(com[1], y_floor))
