"""Planar kinematics of the humanoid (SPEC: frame, links, signs).

Angles: ``q`` are the relative joint angles (q_1 = theta_1, q_j = theta_j - theta_(j-1)),
``theta = cumsum(q)`` the absolute link angles from +x, rad. Joint O_i is the distal end of
link i; O0 = (0, h0) is the fixed ankle. Contact point i (1..5) is the joint O_i.

Every function takes CasADi expressions (SX or MX) of shape (5, 1) and returns CasADi
expressions, so that the same code builds the transcription graphs and the numeric
helpers at the bottom of the module.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from .params import NLINK, ModelParams


def absolute_angles(q: ca.SX) -> ca.SX:
    """Absolute link angles theta (5, 1), rad, from relative joint angles q (5, 1)."""
    return ca.cumsum(q)


def joint_positions(model: ModelParams, q: ca.SX) -> ca.SX:
    """Positions of O0..O5, shape (2, 6), m: column i is (x_i, y_i)."""
    theta = absolute_angles(q)
    cols = [ca.vertcat(0.0, model.h0)]
    for i in range(NLINK):
        cols.append(cols[-1] + model.a[i] * ca.vertcat(ca.cos(theta[i]), ca.sin(theta[i])))
    return ca.horzcat(*cols)


def com_positions(model: ModelParams, q: ca.SX) -> ca.SX:
    """Positions of the five link centres of mass, shape (2, 5), m.

    COM_i = O_(i-1) + (a_i - c_i) (cos theta_i, sin theta_i)  (c_i is measured from O_i).
    """
    theta = absolute_angles(q)
    P = joint_positions(model, q)
    cols = [P[:, i] + (model.a[i] - model.c[i]) * ca.vertcat(ca.cos(theta[i]), ca.sin(theta[i]))
            for i in range(NLINK)]
    return ca.horzcat(*cols)


def contact_velocities(model: ModelParams, q: ca.SX, qd: ca.SX) -> ca.SX:
    """Velocities of the contact points O1..O5, shape (2, 5), m/s (row 0: horizontal)."""
    theta = absolute_angles(q)
    thetad = ca.cumsum(qd)
    cols = []
    vel = ca.vertcat(0.0, 0.0)
    for i in range(NLINK):
        vel = vel + model.a[i] * thetad[i] * ca.vertcat(-ca.sin(theta[i]), ca.cos(theta[i]))
        cols.append(vel)
    return ca.horzcat(*cols)


def contact_jacobians(model: ModelParams, q: ca.SX) -> list[ca.SX]:
    """Linear-velocity Jacobians J_i = d O_i / d q of O1..O5, each of shape (2, 5), m/rad."""
    P = joint_positions(model, q)
    return [ca.jacobian(P[:, i], q) for i in range(1, NLINK + 1)]


def kinematics_function(model: ModelParams) -> ca.Function:
    """SX Function ``kin(q, qd) -> (P, com, y, xdot)``.

    Outputs: P (2, 6) joint positions, com (2, 5) link COMs, y (5, 1) heights of O1..O5,
    xdot (5, 1) horizontal velocities of O1..O5; SI units.
    """
    q = ca.SX.sym("q", NLINK)
    qd = ca.SX.sym("qd", NLINK)
    P = joint_positions(model, q)
    v = contact_velocities(model, q, qd)
    return ca.Function("kin", [q, qd], [P, com_positions(model, q), P[1, 1:].T, v[0, :].T],
                       ["q", "qd"], ["P", "com", "y", "xdot"])


def positions_array(model: ModelParams, q: np.ndarray) -> np.ndarray:
    """Joint positions for a trajectory: q (K, 5) rad -> P (K, 6, 2) m (the run-folder ``P``)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    theta = np.cumsum(q, axis=1)
    steps = np.stack([np.cos(theta), np.sin(theta)], axis=-1) * np.asarray(model.a)[None, :, None]
    P = np.zeros((q.shape[0], NLINK + 1, 2))
    P[:, 0, 1] = model.h0
    P[:, 1:, :] = P[:, :1, :] + np.cumsum(steps, axis=1)
    return P
