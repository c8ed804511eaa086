"""The LQR of the ``tvlqr`` and ``qp`` controllers: its weights and the Riccati pass.

The step is linearised along the reference by the implicit-function theorem
(:mod:`getup.sim.plant`); this module only turns A_k, B_k and the weights into gains.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from getup.io.records import ConfigError


@dataclass(frozen=True)
class LqrWeights:
    """Stage cost x' Q x + u' R u of the discrete LQR (per step), plus a capture-point term.

    The joint weights were chosen by measurement on the robust runs of T1-T4 (qp): at
    5 ms, q = 1e4, qd = 1e2 tracked T1 within 0.007 rad under tvlqr but chattered at the
    elbow's lift-off with the foot rows; q = 1e3, qd = 10 executed T1, T2 and T4. At the
    2.5 ms step, with the capture-point term, q = 2e4 survives the kicks best (Monte
    Carlo, docs/notes.md): the term makes the gains balance the body on its foot
    first, and the stiffer joints keep the errors under the 0.3 rad a survival allows.

    Attributes
    ----------
    q : float
        Weight of a joint-angle error, 1/rad^2.
    qd : float
        Weight of a joint-rate error, s^2/rad^2.
    u : float
        Weight of a torque, 1/(N m)^2.
    capture : float
        Weight of the capture point's error, 1/m^2: xi = x_com + v_com,x / omega0,
        omega0 = sqrt(g / y_com), linearised along the reference and scaled by the share of
        the weight the trajectory's foot carries, (fn0_ref / M g)^2, so that it counts where the
        body balances on the foot and fades where other contacts hold it (0: off).
    """

    q: float = 2.0e4
    qd: float = 1.0e1
    u: float = 1.0e-2
    capture: float = 1.0e6


DEFAULT_WEIGHTS = LqrWeights()


def riccati(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray,
            P_end: np.ndarray) -> np.ndarray:
    """Time-varying LQR gains by the backward Riccati recursion.

    Parameters
    ----------
    A : ndarray (M, 10, 10)
    B : ndarray (M, 10, 5)
    Q : ndarray (10, 10) or (M, 10, 10)
        State weight, constant or per step.
    R : ndarray (5, 5)
    P_end : ndarray (10, 10)
        Cost-to-go after the last step.

    Returns
    -------
    K : ndarray (M, 5, 10)
        K_k with u_k = u_ff,k - K_k (x_k - x_ref,k).
    P : ndarray (M + 1, 10, 10)
        Cost-to-go matrices, P[M] = P_end.

    Raises
    ------
    ConfigError
        ``field="dt"``: the recursion diverges (a step too coarse for the plan).
    """
    M = A.shape[0]
    K = np.zeros((M, B.shape[2], A.shape[1]))
    Ps = np.zeros((M + 1, *P_end.shape))
    P = Ps[M] = P_end
    for k in range(M - 1, -1, -1):
        BtP = B[k].T @ P
        try:
            K[k] = np.linalg.solve(R + BtP @ B[k], BtP @ A[k])
        except np.linalg.LinAlgError:
            K[k] = np.nan
        if not np.isfinite(K[k]).all():  # the recursion diverged: the step is too coarse
            raise ConfigError(f"the LQR gains diverge at step {k} of {M} (the plant's "
                              f"linearisation is unstable at this step): give a smaller "
                              f"step", field="dt")
        Acl = A[k] - B[k] @ K[k]
        P = (Q if Q.ndim == 2 else Q[k]) + K[k].T @ R @ K[k] + Acl.T @ P @ Acl
        P = 0.5 * (P + P.T)
        Ps[k] = P
    return K, Ps
