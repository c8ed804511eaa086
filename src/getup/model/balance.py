"""Static balance: the torques that hold a pose, and whether the foot can carry them.

In the pseudo-static dynamics (paper eq. 8) the torques are algebraic in the state,

    u = G(q) - sum_(i in F) J_i(q)^T fc_i(q, qd),

and the foot reaction is (ft0, fn0) = (0, M g) - sum_(i in F) fc_i. With qd = 0 every
friction force vanishes (tanh(0) = 0): a pose is a static equilibrium when these torques
are within bounds and the foot stays steady (fn0 > 0, centre of pressure on the sole).
This is the one implementation of that law; the initial guesses, the fixed torques of
interval 0 and the equilibrium poses all use it.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from getup.io.names import NLINK
from getup.model.contact import contact_forces, generalized_force_abs
from getup.model.dynamics import pseudo_static_residual
from getup.model.foot import foot_reaction
from getup.model.kinematics import joint_positions
from getup.model.params import ContactParams, ModelParams


@dataclass(frozen=True)
class Balance:
    """Static balance of a pose under one contact law.

    Attributes
    ----------
    u : ndarray (5,)
        Holding torques, N m.
    fn0, ft0 : float
        Foot reaction, N.
    cop : float
        Centre of pressure u_1 / fn0, m (the sole spans [-a0b, a0f]).
    fc : ndarray (2, 5)
        Contact forces [ft; fn] at O1..O5, N.
    heights : ndarray (5,)
        Heights of O1..O5, m.
    """

    u: np.ndarray
    fn0: float
    ft0: float
    cop: float
    fc: np.ndarray
    heights: np.ndarray


def balance_exprs(model: ModelParams, cp: ContactParams, active_contacts: tuple[int, ...],
                  q: ca.SX, qd: ca.SX | None = None) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
    """The pseudo-static law at state (q, qd), as CasADi expressions.

    Parameters
    ----------
    model : ModelParams
    cp : ContactParams
        Contact law.
    active_contacts : tuple of int
        1-based contact points that get forces (the set F).
    q : CasADi (5, 1)
        Joint angles, rad.
    qd : CasADi (5, 1), optional
        Joint rates, rad/s (they set the friction forces); default zero.

    Returns
    -------
    u : CasADi (5, 1)
        Holding torques, N m.
    R : CasADi (2, 1)
        Foot reaction (ft0, fn0), N.
    fc : CasADi (2, 5)
        Contact forces [ft; fn] at O1..O5, N.
    y : CasADi (5, 1)
        Heights of O1..O5, m.
    """
    qd = ca.DM.zeros(NLINK) if qd is None else qd
    fc = contact_forces(model, cp, q, qd, active_contacts)
    u = pseudo_static_residual(model, q, generalized_force_abs(model, q, fc))
    R = foot_reaction(model, q, qd, None, fc)
    return u, R, fc, joint_positions(model, q)[1, 1:].T


def balance(model: ModelParams, cp: ContactParams, active_contacts: tuple[int, ...],
            q: np.ndarray) -> Balance:
    """Evaluate the static balance (qd = 0, so no friction) of pose ``q``.

    Parameters
    ----------
    model, cp, active_contacts
        The body, the contact law and the set F, as in :func:`balance_exprs`.
    q : ndarray (5,)
        Joint angles, rad.

    Returns
    -------
    Balance
        Holding torques, foot reaction, centre of pressure, contact forces and heights.
    """
    qs = ca.SX.sym("q", NLINK)
    fun = ca.Function("bal", [qs], list(balance_exprs(model, cp, active_contacts, qs)))
    u, R, f, y = (np.array(v) for v in fun(np.asarray(q, dtype=float)))
    u, R = u.ravel(), R.ravel()
    return Balance(u=u, fn0=float(R[1]), ft0=float(R[0]), cop=float(u[0] / R[1]),
                   fc=f, heights=y.ravel())


def holding_along(model: ModelParams, cp: ContactParams, active_contacts: tuple[int, ...],
                  q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The pseudo-static law along a path: torques and contact forces at K states.

    Parameters
    ----------
    model, cp, active_contacts
        The body, the contact law and the set F (the others get fc = 0), as in
        :func:`balance_exprs`.
    q, qd : ndarray (K, 5)
        Joint angles (rad) and rates (rad/s).

    Returns
    -------
    u : ndarray (K, 5)
        Holding torques, N m.
    fc : ndarray (K, 5, 2)
        [ft, fn] at O1..O5, N.
    """
    qs, qds = ca.SX.sym("q", NLINK), ca.SX.sym("qd", NLINK)
    u, _, fc, _ = balance_exprs(model, cp, active_contacts, qs, qds)
    K = q.shape[0]
    uu, ff = ca.Function("hold", [qs, qds], [u, fc]).map(K)(q.T, qd.T)
    return np.array(uu).T, np.array(ff).reshape(2, NLINK, K, order="F").transpose(2, 1, 0)


def unbalanced(model: ModelParams, cp: ContactParams, active_contacts: tuple[int, ...],
               q: np.ndarray, u_max: np.ndarray) -> str | None:
    """Why pose ``q`` is not a static equilibrium of ``model`` under ``cp``, or None.

    The checks are those the first interval of a solve must pass with the pose held still:
    the foot pressed down (fn0 > 0), the centre of pressure on the sole, the holding
    torques within ``u_max``. A task's poses fail them after a change of body
    (``--model``) until ``getup poses --write`` recomputes them.

    Parameters
    ----------
    model, cp, active_contacts
        The body, the contact law (the final stage's) and the set F, as in
        :func:`balance_exprs`.
    q : ndarray (5,)
        Joint angles, rad.
    u_max : ndarray (5,)
        Torque bounds, N m.

    Returns
    -------
    str or None
        The first failed check in words (with the value), or None if the pose holds.
    """
    b = balance(model, cp, active_contacts, np.asarray(q, dtype=float))
    if b.fn0 <= 0.0:
        return f"the foot is pulled off the ground (fn0 = {b.fn0:.0f} N)"
    if not -model.a0b <= b.cop <= model.a0f:
        return (f"the centre of pressure is {b.cop:+.3f} m, off the sole "
                f"[{-model.a0b:g}, {model.a0f:g}] m")
    over = np.abs(b.u) > np.asarray(u_max)
    if over.any():
        j = int(np.argmax(over))
        return f"joint {j + 1} needs {b.u[j]:.0f} N m to hold it (u_max {u_max[j]:g})"
    return None
