"""Implicit midpoint transcription (paper eq. 6) of the full and pseudo-static dynamics.

On interval k with midpoint qbar = (q_k + q_(k+1)) / 2, qdbar = (qd_k + qd_(k+1)) / 2:

    (6a)  q_(k+1) - q_k - h qdbar                                           = 0
    (6b)  B(qbar) (qd_(k+1) - qd_k) + h (C(qbar, qdbar) qdbar + G(qbar) - Q) = 0
    (8)   pseudo-static: h (G(qbar) - Q)                                   = 0   instead of (6b)

with Q = u_k + sum_(i in F) J_i(qbar)^T fc_i. The defect Functions are built once (SX) and
meant to be ``map``ped over the N intervals.
"""

from __future__ import annotations

import casadi as ca

from getup.io.names import NLINK
from getup.model.contact import contact_forces, generalized_force_abs
from getup.model.dynamics import compressed_residual, pseudo_static_residual, terms_function
from getup.model.params import ContactParams, ModelParams

DEFECT_INPUTS = ("q0", "qd0", "q1", "qd1", "u", "fc", "h")
"""Inputs of a defect Function: nodes k and k+1 (5 each), torque u_k (5), contact forces
fc_k (2, 5) as [ft; fn] columns at O1..O5 (N), interval h (s)."""


def midpoint_defect_expr(model: ModelParams, q0, qd0, q1, qd1, u, fc, h, *,
                         dynamic: bool = True) -> ca.SX:
    """Implicit-midpoint defect of one interval k: (6a) stacked on (6b), or on (8).

    Inputs are CasADi expressions (SX or MX); the result has the same type.

    Parameters
    ----------
    model : ModelParams
    q0, qd0 : CasADi (5, 1)
        Joint angles (rad) and rates (rad/s) at node k.
    q1, qd1 : CasADi (5, 1)
        The same at node k+1.
    u : CasADi (5, 1)
        Joint torques u_k on the interval, N m.
    fc : CasADi (2, 5)
        Contact forces on the interval, column i-1 = [ft; fn] at O_i, N (zero columns for
        i not in F). The run folder stores interval k transposed, as fc[k] (5, 2).
    h : CasADi scalar or float
        Interval length, s.
    dynamic : bool
        True: full dynamics (6b); False: pseudo-static dynamics (8).

    Returns
    -------
    CasADi (10, 1)
        Rows 0-4: (6a) q1 - q0 - h qdbar, rad. Rows 5-9: (6b)
        B(qbar) (qd1 - qd0) + h (C qdbar + G - Q), or (8) h (G(qbar) - Q), N m s;
        Q = u + sum_i J_i(qbar)^T fc_i, with qbar, qdbar the midpoint means.
    """
    qbar = 0.5 * (q0 + q1)
    qdbar = 0.5 * (qd0 + qd1)
    kin = q1 - q0 - h * qdbar
    Q_abs = generalized_force_abs(model, qbar, fc)
    if dynamic:
        dyn = compressed_residual(model, qbar, qdbar, qd1 - qd0, Q_abs, scale=h) - h * u
    else:
        dyn = h * (pseudo_static_residual(model, qbar, Q_abs) - u)
    return ca.vertcat(kin, dyn)


def defect_function(model: ModelParams, *, dynamic: bool = True) -> ca.Function:
    """SX Function ``defect(q0, qd0, q1, qd1, u, fc, h) -> (defect,)`` (see DEFECT_INPUTS).

    Parameters
    ----------
    model : ModelParams
    dynamic : bool
        True: full dynamics (6b); False: pseudo-static dynamics (8).

    Returns
    -------
    casadi.Function
        Inputs q0, qd0, q1, qd1 (5, 1) rad and rad/s, u (5, 1) N m, fc (2, 5) N, h (1, 1) s;
        output ``defect`` (10, 1) as in :func:`midpoint_defect_expr`.
    """
    syms = [ca.SX.sym("q0", NLINK), ca.SX.sym("qd0", NLINK), ca.SX.sym("q1", NLINK),
            ca.SX.sym("qd1", NLINK), ca.SX.sym("u", NLINK), ca.SX.sym("fc", 2, NLINK),
            ca.SX.sym("h")]
    out = midpoint_defect_expr(model, *syms, dynamic=dynamic)
    name = "defect_full" if dynamic else "defect_static"
    return ca.Function(name, syms, [out], list(DEFECT_INPUTS), ["defect"])


def embedded_defect_function(model: ModelParams, cp: ContactParams,
                             active_contacts: tuple[int, ...], *,
                             dynamic: bool = True) -> ca.Function:
    """Scheme E: SX Function ``defect(q0, qd0, q1, qd1, u, h)`` with the contact law inside Q.

    Parameters
    ----------
    model : ModelParams
    cp : ContactParams
        Contact law, evaluated at the midpoint state (qbar, qdbar).
    active_contacts : tuple of int
        1-based contact points that get forces (the set F).
    dynamic : bool
        True: full dynamics (6b); False: pseudo-static dynamics (8).

    Returns
    -------
    casadi.Function
        Inputs q0, qd0, q1, qd1 (5, 1) rad and rad/s, u (5, 1) N m, h (1, 1) s; output
        ``defect`` (10, 1) as in :func:`midpoint_defect_expr`.
    """
    syms = [ca.SX.sym("q0", NLINK), ca.SX.sym("qd0", NLINK), ca.SX.sym("q1", NLINK),
            ca.SX.sym("qd1", NLINK), ca.SX.sym("u", NLINK), ca.SX.sym("h")]
    q0, qd0, q1, qd1, u, h = syms
    fc = contact_forces(model, cp, 0.5 * (q0 + q1), 0.5 * (qd0 + qd1), active_contacts)
    out = midpoint_defect_expr(model, q0, qd0, q1, qd1, u, fc, h, dynamic=dynamic)
    return ca.Function("defect_embedded", syms, [out],
                       ["q0", "qd0", "q1", "qd1", "u", "h"], ["defect"])


def graph_nodes(model: ModelParams) -> dict[str, int]:
    """Expression-graph nodes of one interval's dynamics (CasADi SX ``n_nodes``).

    ``defect_full`` / ``defect_static``: the midpoint defect (6) with the full dynamics and
    with the pseudo-static dynamics (8); ``terms_compressed`` / ``terms_reference``: B, C, G in
    the compressed form and by AD of the Lagrangian.
    """
    return {"defect_full": defect_function(model, dynamic=True).n_nodes(),
            "defect_static": defect_function(model, dynamic=False).n_nodes(),
            "terms_compressed": terms_function(model, "compressed").n_nodes(),
            "terms_reference": terms_function(model, "reference").n_nodes()}
