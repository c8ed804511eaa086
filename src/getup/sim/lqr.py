"""The LQR of the ``tvlqr`` and ``qp`` controllers: its weights and the Riccati pass.

The step is linearised along the reference by the implicit-function theorem
(:mod:`getup.sim.plant`); this module only turns A_k, B_k and the weights into gains.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LqrWeights:
    """Stage cost x' Q x + u' R u of the discrete LQR (per step).

    The defaults were chosen by measurement on the robust plans of T1-T4 (qp, 5 ms):
    q = 1e4, qd = 1e2 tracks T1's joints within 0.007 rad under tvlqr but the closed loop
    with the foot rows chatters at the elbow's lift-off and falls at 0.36 s; q = 1e3,
    qd = 10 executes T1, T2 and T4 (worst error 0.019 / 0.030 / 0.114 rad); q = 3e2,
    qd = 3 also does, with larger errors.

    Attributes
    ----------
    q : float
        Weight of a joint-angle error, 1/rad^2.
    qd : float
        Weight of a joint-rate error, s^2/rad^2.
    u : float
        Weight of a torque, 1/(N m)^2.
    """

    q: float = 1.0e3
    qd: float = 1.0e1
    u: float = 1.0e-2


DEFAULT_WEIGHTS = LqrWeights()


def riccati(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray,
            P_end: np.ndarray) -> np.ndarray:
    """Time-varying LQR gains by the backward Riccati recursion.

    Parameters
    ----------
    A : ndarray (M, 10, 10)
    B : ndarray (M, 10, 5)
    Q : ndarray (10, 10)
    R : ndarray (5, 5)
    P_end : ndarray (10, 10)
        Cost-to-go after the last step.

    Returns
    -------
    K : ndarray (M, 5, 10)
        K_k with u_k = u_ff,k - K_k (x_k - x_ref,k).
    P : ndarray (M + 1, 10, 10)
        Cost-to-go matrices, P[M] = P_end.
    """
    M = A.shape[0]
    K = np.zeros((M, B.shape[2], A.shape[1]))
    Ps = np.zeros((M + 1, *P_end.shape))
    P = Ps[M] = P_end
    for k in range(M - 1, -1, -1):
        BtP = B[k].T @ P
        K[k] = np.linalg.solve(R + BtP @ B[k], BtP @ A[k])
        Acl = A[k] - B[k] @ K[k]
        P = Q + K[k].T @ R @ K[k] + Acl.T @ P @ Acl
        P = 0.5 * (P + P.T)
        Ps[k] = P
    return K, Ps
