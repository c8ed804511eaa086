"""Equations of motion  B(q) qdd + C(q, qd) qd + G(q) = Q(q, qd, u)  (paper eq. 1), two ways.

(a) ``compressed_*``: the paper's graph-compressed form. Kinetic energy additivity
    (Sec. II-C, B = sum_l M_l + I_l) collapses in absolute angles theta = T q (T the lower
    triangular matrix of ones) to

        B_abs[i, j] = D[i, j] cos(theta_i - theta_j),
        D[i, j]     = sum_(l >= max(i, j)) m_l a^l_i a^l_j + delta_ij i_i,
        a^l_i       = a_i (i < l),  a_l - c_l (i = l),

    with constant D; then B = T^T B_abs T, C = T^T C_abs T with the Christoffel matrix
    C_abs[i, j] = D[i, j] sin(theta_i - theta_j) thetad_j, and G = T^T G_abs with
    G_abs[i] = g cos(theta_i) sum_(l >= i) m_l a^l_i. The ten angle differences and their
    sines and cosines are computed once; T^T (.) T are reverse cumulative sums (additions only).
(b) ``reference_*``: B, C, G by automatic differentiation of the Lagrangian of the forward
    kinematics, the generic formulation the tests compare (a) against.

Units: q rad, qd rad/s, B kg m^2, C kg m^2/s, G and Q N m.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from getup.io.names import NLINK
from getup.model.kinematics import absolute_angles, com_positions
from getup.model.params import ModelParams


def lever_arms(model: ModelParams) -> np.ndarray:
    """Matrix A (5, 5) with A[l, i] = a^l_i, m: the lever of joint i in link l's COM position."""
    A = np.zeros((NLINK, NLINK))
    for l in range(NLINK):
        A[l, :l] = model.a[:l]
        A[l, l] = model.a[l] - model.c[l]
    return A


def inertia_coefficients(model: ModelParams) -> np.ndarray:
    """The constant symmetric matrix D (5, 5), kg m^2, of B_abs = D o cos(theta_i - theta_j)."""
    A = lever_arms(model)
    return A.T @ np.diag(model.m) @ A + np.diag(model.I)


def mass_moments(model: ModelParams) -> np.ndarray:
    """First mass moments s_i = sum_(l >= i) m_l a^l_i, kg m, shape (5,).

    They give both gravity (G_abs = g s o cos theta) and the whole-body linear momentum
    sum_l m_l v_COM_l = sum_i s_i thetad_i (-sin theta_i, cos theta_i).
    """
    return lever_arms(model).T @ np.asarray(model.m)


def rcumsum(v: ca.SX) -> ca.SX:
    """Reverse cumulative sum of a CasADi column (n, 1), i.e. T^T v: out[j] = sum_(i >= j) v[i].

    The result is (n, 1), in the units of ``v``.
    """
    n = v.shape[0]
    out = [v[n - 1]]
    for i in range(n - 2, -1, -1):
        out.append(out[-1] + v[i])
    return ca.vertcat(*reversed(out))


def _sandwich(X: ca.SX) -> ca.SX:
    """T^T X T for a (5, 5) expression X, by reverse cumulative sums over rows and columns."""
    rows = ca.horzcat(*[rcumsum(X[:, j]) for j in range(NLINK)])
    return ca.horzcat(*[rcumsum(rows[i, :].T) for i in range(NLINK)]).T


def _angle_tables(theta: ca.SX) -> tuple[dict, dict]:
    """cos and sin of theta_i - theta_j for i < j, each computed once."""
    cos, sin = {}, {}
    for i in range(NLINK):
        for j in range(i + 1, NLINK):
            d = theta[i] - theta[j]
            cos[i, j], sin[i, j] = ca.cos(d), ca.sin(d)
    return cos, sin


def _abs_matrices(model: ModelParams, theta: ca.SX) -> tuple[ca.SX, ca.SX]:
    """B_abs (5, 5) and S (5, 5) with S[i, j] = D[i, j] sin(theta_i - theta_j)."""
    D = inertia_coefficients(model)
    cos, sin = _angle_tables(theta)
    B = ca.SX(NLINK, NLINK) if isinstance(theta, ca.SX) else ca.MX(NLINK, NLINK)
    S = ca.SX(NLINK, NLINK) if isinstance(theta, ca.SX) else ca.MX(NLINK, NLINK)
    for i in range(NLINK):
        B[i, i] = D[i, i]
        for j in range(i + 1, NLINK):
            B[i, j] = B[j, i] = D[i, j] * cos[i, j]
            S[i, j] = D[i, j] * sin[i, j]
            S[j, i] = -S[i, j]
    return B, S


def compressed_gravity_abs(model: ModelParams, theta: ca.SX) -> ca.SX:
    """Gravity in absolute coordinates, G_abs[i] = g s_i cos(theta_i).

    Parameters
    ----------
    model : ModelParams
    theta : CasADi (5, 1)
        Absolute link angles, rad.

    Returns
    -------
    CasADi (5, 1)
        G_abs, N m.
    """
    s = mass_moments(model)
    return ca.vertcat(*[model.g * s[i] * ca.cos(theta[i]) for i in range(NLINK)])


def compressed_terms(model: ModelParams, q: ca.SX, qd: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
    """(a) The paper's compressed form of B, C and G, in relative coordinates.

    Parameters
    ----------
    model : ModelParams
    q, qd : CasADi (5, 1)
        Joint angles (rad) and rates (rad/s).

    Returns
    -------
    B : CasADi (5, 5)
        Mass matrix, kg m^2.
    C : CasADi (5, 5)
        Coriolis/centrifugal matrix (C qd is the velocity term), kg m^2/s.
    G : CasADi (5, 1)
        Gravity torques, N m.
    """
    theta = absolute_angles(q)
    thetad = ca.cumsum(qd)
    B_abs, S = _abs_matrices(model, theta)
    C_abs = S @ ca.diag(thetad)
    return _sandwich(B_abs), _sandwich(C_abs), rcumsum(compressed_gravity_abs(model, theta))


def compressed_residual(model: ModelParams, q: ca.SX, qd: ca.SX, dqd: ca.SX,
                        Q_abs: ca.SX, scale: ca.SX | float = 1.0) -> ca.SX:
    """T^T [B_abs dthetad + scale (S thetad^2 + G_abs - Q_abs)], the EoM residual without u.

    With ``dqd = qdd`` and ``scale = 1`` this is B qdd + C qd + G - Q_ext; with
    ``dqd = qd_(k+1) - qd_k`` and ``scale = h`` it is the midpoint defect (6b) without the
    joint torques. The whole residual is assembled in absolute angles and mapped by one T^T.

    Parameters
    ----------
    model : ModelParams
    q, qd : CasADi (5, 1)
        Joint angles (rad) and rates (rad/s).
    dqd : CasADi (5, 1)
        qdd (rad/s^2), or the rate increment qd_(k+1) - qd_k (rad/s).
    Q_abs : CasADi (5, 1)
        External generalised forces on theta (contacts), N m.
    scale : CasADi scalar or float
        1, or the interval length h (s).

    Returns
    -------
    CasADi (5, 1)
        N m with ``scale = 1``; N m s with ``scale = h``.
    """
    theta = absolute_angles(q)
    thetad = ca.cumsum(qd)
    B_abs, S = _abs_matrices(model, theta)
    inner = S @ (thetad * thetad) + compressed_gravity_abs(model, theta) - Q_abs
    return rcumsum(B_abs @ ca.cumsum(dqd) + scale * inner)


def pseudo_static_residual(model: ModelParams, q: ca.SX, Q_abs: ca.SX) -> ca.SX:
    """The pseudo-static residual G(q) - Q_ext in relative coordinates (the torques u to hold q).

    Parameters
    ----------
    model : ModelParams
    q : CasADi (5, 1)
        Joint angles, rad.
    Q_abs : CasADi (5, 1)
        External generalised forces on theta (contacts), N m.

    Returns
    -------
    CasADi (5, 1)
        T^T (G_abs - Q_abs), N m.
    """
    theta = absolute_angles(q)
    return rcumsum(compressed_gravity_abs(model, theta) - Q_abs)


def reference_terms(model: ModelParams, q: ca.SX, qd: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
    """(b) B, C, G by automatic differentiation of the Lagrangian (generic reference).

    Kinetic energy K = sum_l (m_l |v_l|^2 + i_l thetad_l^2) / 2 with v_l = d COM_l/dq qd;
    potential V = g sum_l m_l y_COM_l; B = d^2 K / d qd^2; C from the Christoffel symbols
    of B; G = dV/dq.

    Parameters
    ----------
    model : ModelParams
    q, qd : CasADi SX or MX symbols (5, 1)
        Joint angles (rad) and rates (rad/s); symbols, since they are differentiated.

    Returns
    -------
    B, C, G : CasADi (5, 5), (5, 5), (5, 1)
        As in :func:`compressed_terms`: kg m^2, kg m^2/s, N m.
    """
    com = com_positions(model, q)
    thetad = ca.cumsum(qd)
    K = 0.0
    V = 0.0
    for l in range(NLINK):
        v = ca.jacobian(com[:, l], q) @ qd
        K = K + 0.5 * model.m[l] * ca.dot(v, v) + 0.5 * model.I[l] * thetad[l] ** 2
        V = V + model.g * model.m[l] * com[1, l]
    B = ca.hessian(K, qd)[0]
    dB = [ca.jacobian(B[:, j], q) for j in range(NLINK)]  # dB[j][i, k] = dB_ij / dq_k
    C = ca.SX(NLINK, NLINK) if isinstance(q, ca.SX) else ca.MX(NLINK, NLINK)
    for i in range(NLINK):
        for j in range(NLINK):
            C[i, j] = sum(0.5 * (dB[j][i, k] + dB[k][i, j] - dB[k][j, i]) * qd[k]
                          for k in range(NLINK))
    G = ca.gradient(V, q)
    return B, C, G


def terms_function(model: ModelParams, form: str = "compressed") -> ca.Function:
    """SX Function ``dyn(q, qd) -> (B, C, G)`` for ``form`` 'compressed' (a) or 'reference' (b).

    Inputs q (5, 1) rad, qd (5, 1) rad/s; outputs B (5, 5) kg m^2, C (5, 5) kg m^2/s,
    G (5, 1) N m. Raises ValueError for any other ``form``.

    Parameters
    ----------
    model : ModelParams
    form : {'compressed', 'reference'}
        The construction of B, C, G.

    Returns
    -------
    casadi.Function
    """
    builders = {"compressed": compressed_terms, "reference": reference_terms}
    if form not in builders:
        raise ValueError(f"form: {form!r} is not one of {', '.join(builders)}")
    q = ca.SX.sym("q", NLINK)
    qd = ca.SX.sym("qd", NLINK)
    B, C, G = builders[form](model, q, qd)
    return ca.Function(f"dyn_{form}", [q, qd], [B, C, G], ["q", "qd"], ["B", "C", "G"])


def energy_function(model: ModelParams) -> ca.Function:
    """SX Function ``energy(q, qd) -> (K, V)``: kinetic and potential energy, J.

    Inputs q (5, 1) rad, qd (5, 1) rad/s; V is measured from y = 0.
    """
    q = ca.SX.sym("q", NLINK)
    qd = ca.SX.sym("qd", NLINK)
    B, _, _ = compressed_terms(model, q, qd)
    V = model.g * ca.dot(np.asarray(model.m), com_positions(model, q)[1, :].T)
    return ca.Function("energy", [q, qd], [0.5 * ca.bilin(B, qd, qd), V], ["q", "qd"], ["K", "V"])
