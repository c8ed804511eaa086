"""The ``qp`` controller's preview: the foot rows of the next steps, predicted linearly.

The closed loop (the LQR law plus this step's torque correction held) is predicted on the
reference's own linearisation, which the TVLQR pass stored (``Tvlqr.lin_ref``), so the rows
of every previewed step are affine in this step's torque (``QpSettings.preview`` steps).
"""

from __future__ import annotations

import numpy as np


def preview_rows(ctrl, k: int, st, B: np.ndarray, u_lqr: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Foot rows of steps k+1 .. k+H as G u >= lb (5 H, 5), predicted linearly.

    With du = u - u_lqr held over the preview, the error e = x - x_ref after this step is
    st.x1 - x_ref,k+1 + B du, then e' = A e + B v + d with v = -K e + du (the torque
    relative to u_ff) on the reference's own linearisation (A, B, Fx, Fu, the reaction r
    and the drift d of the reference under the step); the reaction r + Fx e + Fu v (plus
    the measured bias) and u_1 = u_ff,1 + v_1 are affine in du. Each step's rows are
    :data:`getup.sim.foot_qp.ROWS`.

    Parameters
    ----------
    ctrl : FootQp
        The controller: its settings, gains, reference, the reference's linearisation
        (``lin_ref``), its measured bias and its row coefficients.
    k : int
        Step index.
    st : StepResult
        This step, from the state at step k with ``u_lqr`` on the controller's model (the
        prediction starts from it).
    B : ndarray, shape (10, 5)
        d x1 / d u of this step.
    u_lqr : ndarray, shape (5,)
        The clipped LQR torque, N m.

    Returns
    -------
    G : ndarray, shape (5 H, 5)
    lb : ndarray, shape (5 H,)
        H = ``settings.preview``.
    """
    s, L, M = ctrl.settings, ctrl.lin_ref, len(ctrl.times)
    C3, base = ctrl.coefficients()
    j1 = min(k + 1, M - 1)
    c, D = st.x1 - ctrl.x_ref[j1], B.copy()  # e = c + D du
    eye = np.eye(5)
    Gs, lbs = [], []
    bias = ctrl.bias if s.bias else 0.0
    for j in range(1, s.preview + 1):
        i = min(k + j, M - 1)
        K = ctrl.K[i]
        vc, vD = -K @ c, -K @ D + eye
        wc = np.r_[L["r"][i] + L["Fx"][i] @ c + L["Fu"][i] @ vc + bias,
                   ctrl.u_ff[i][0] + vc[0]]
        wD = np.vstack([L["Fx"][i] @ D + L["Fu"][i] @ vD, vD[0:1]])
        # rows C3 (wc + wD du) >= base  ->  (C3 wD) u >= base - C3 wc + (C3 wD) u_lqr
        G = C3 @ wD
        Gs.append(G)
        lbs.append(base - C3 @ wc + G @ u_lqr)
        c = L["A"][i] @ c + L["B"][i] @ vc + L["d"][i]
        D = L["A"][i] @ D + L["B"][i] @ vD
    return np.vstack(Gs), np.concatenate(lbs)
