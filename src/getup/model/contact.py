"""Smooth penalty contact law (paper eqs. 3-4, docs/conventions.md) and its generalised forces.

    fn(y)       = f0 log2(1 + 2^(-kappa y / f0))            N,  y the height of the point, m
    ft(y, xdot) = -mu fn(y) tanh(xdot / xdot_hat)           N,  xdot its horizontal velocity, m/s

fn is evaluated as (f0 / ln 2) softplus(-kappa ln2 y / f0) with an overflow-safe softplus
that switches between two analytic branches, z + log1p(exp(-z)) for z > 0 and
log1p(exp(z)) otherwise: finite, with exact first and second derivatives, for any y.
"""

from __future__ import annotations

import math

import casadi as ca

from getup.io.names import NLINK
from getup.model.kinematics import (
    absolute_angles,
    contact_jacobians,
    contact_velocities,
    joint_positions,
)
from getup.model.params import ContactParams, ModelParams


def softplus(z: ca.SX) -> ca.SX:
    """log(1 + exp(z)) without overflow for large |z| (each branch only sees exp(-|z|))."""
    return ca.if_else(z > 0, z + ca.log1p(ca.exp(-z)), ca.log1p(ca.exp(z)))


def normal_force(y: ca.SX, cp: ContactParams) -> ca.SX:
    """Normal contact force fn(y) (eq. 3), elementwise.

    Parameters
    ----------
    y : CasADi, any shape
        Height of the contact point above the ground, m (negative = penetration).
    cp : ContactParams
        Uses kappa (N/m) and f0 (N).

    Returns
    -------
    CasADi, shape of ``y``
        fn >= 0, N.
    """
    ln2 = math.log(2.0)
    return (cp.f0 / ln2) * softplus(-cp.kappa * ln2 / cp.f0 * y)


def tangential_force(y: ca.SX, xdot: ca.SX, cp: ContactParams) -> ca.SX:
    """Tangential contact force ft(y, xdot) = -mu fn(y) tanh(xdot / xdot_hat) (eq. 4), elementwise.

    Parameters
    ----------
    y : CasADi, any shape
        Height of the contact point, m.
    xdot : CasADi, shape of ``y``
        Horizontal velocity of the contact point, m/s.
    cp : ContactParams

    Returns
    -------
    CasADi, shape of ``y``
        ft, N; opposes sliding.
    """
    return -cp.mu * normal_force(y, cp) * ca.tanh(xdot / cp.xdot_hat)


def contact_forces(model: ModelParams, cp: ContactParams, q: ca.SX, qd: ca.SX,
                   active_contacts: tuple[int, ...]) -> ca.SX:
    """Contact forces at O1..O5 from the contact law.

    Parameters
    ----------
    model : ModelParams
    cp : ContactParams
    q, qd : CasADi (5, 1)
        Joint angles (rad) and rates (rad/s).
    active_contacts : tuple of int
        1-based contact points that get forces (the set F).

    Returns
    -------
    CasADi (2, 5)
        Column i-1 is [ft; fn] at O_i, N; zero for i not in ``active_contacts``.
    """
    P = joint_positions(model, q)
    v = contact_velocities(model, q, qd)
    cols = []
    for i in range(1, NLINK + 1):
        if i in active_contacts:
            y, xdot = P[1, i], v[0, i - 1]
            cols.append(ca.vertcat(tangential_force(y, xdot, cp), normal_force(y, cp)))
        else:
            cols.append(ca.vertcat(0.0, 0.0))
    return ca.horzcat(*cols)


def generalized_force_abs(model: ModelParams, q: ca.SX, f: ca.SX) -> ca.SX:
    """Generalised contact force on the absolute angles.

    Q_abs[k] = a_k (-sin theta_k, cos theta_k) . sum_(i >= k) f_i (0-based: f_i = f[:, i]
    acts at O_(i+1)); the force on the relative angles is T^T Q_abs
    (see :func:`getup.model.dynamics.rcumsum`).

    Parameters
    ----------
    model : ModelParams
    q : CasADi (5, 1)
        Joint angles, rad.
    f : CasADi (2, 5)
        Forces on the body at O1..O5, column i-1 = (fx, fy) = [ft; fn] at O_i, N.

    Returns
    -------
    CasADi (5, 1)
        Q_abs, N m.
    """
    theta = absolute_angles(q)
    out = [None] * NLINK
    acc = f[:, NLINK - 1]
    for k in range(NLINK - 1, -1, -1):
        if k < NLINK - 1:
            acc = acc + f[:, k]
        out[k] = model.a[k] * (-ca.sin(theta[k]) * acc[0] + ca.cos(theta[k]) * acc[1])
    return ca.vertcat(*out)


def generalized_force_reference(model: ModelParams, q: ca.SX, f: ca.SX) -> ca.SX:
    """Reference generalised contact force sum_i J_i(q)^T f_i, with AD Jacobians.

    Parameters
    ----------
    model : ModelParams
    q : CasADi SX symbol (5, 1)
        Joint angles, rad (differentiated, so a symbol).
    f : CasADi (2, 5)
        Forces on the body at O1..O5, column i-1 = (fx, fy) = [ft; fn] at O_i, N.

    Returns
    -------
    CasADi SX (5, 1)
        Generalised force on the relative angles q, N m.
    """
    J = contact_jacobians(model, q)
    return sum((J[i].T @ f[:, i] for i in range(NLINK)), ca.SX.zeros(NLINK, 1))
