"""The ``qp`` controller: the LQR torque projected by a small QP onto the foot constraints.

At state x the foot reaction after one step is r(u) ~ r(u_lqr) + F_u (u - u_lqr) (the step
linearised in u), so the friction cone |ft0| <= phi mu fn0, the exact centre of pressure
-a0b + d <= (u_1 - h0 ft0) / fn0 <= a0f - d (multiplied by fn0) and fn0 >= fn_min are
linear rows in u. Slacks (heavily weighted) keep the QP feasible. With ``bias`` the
prediction is corrected by the last step's measured minus predicted reaction, as an ankle
force sensor would allow.
"""

from __future__ import annotations

import contextlib
import ctypes
import io
import os
import sys
import time
from dataclasses import asdict, dataclass

import casadi as ca
import numpy as np

from getup.sim.compliance import ComplianceSettings, ContactShift, StiffnessFilter
from getup.sim.controllers import Tvlqr
from getup.sim.fastcall import FastCall
from getup.sim.lqr import DEFAULT_WEIGHTS, LqrWeights
from getup.sim.plant import NP, Plant

PREVIEW_WEIGHT = 0.01
"""Weight of a violated preview row relative to one of the current step: the preview
warns early, the current step's rows are the ones that must hold."""


@contextlib.contextmanager
def _stdout_silenced():
    """Standard output discarded for the block: Python's (where CasADi sends what its
    plugins print) and C's (file descriptor 1, when the process has one)."""
    if sys.stdout is not None:
        sys.stdout.flush()
    try:
        saved = os.dup(1)
    except OSError:   # no file descriptor 1: only Python's output to silence
        with contextlib.redirect_stdout(io.StringIO()):
            yield
        return
    try:
        with open(os.devnull, "w") as null, contextlib.redirect_stdout(io.StringIO()):
            os.dup2(null.fileno(), 1)
            yield
    finally:
        ctypes.CDLL(None).fflush(None)   # what C buffered goes to /dev/null too
        os.dup2(saved, 1)
        os.close(saved)


@dataclass(frozen=True)
class QpSettings:
    """Foot margins of the ``qp`` controller and its QP solver.

    Attributes
    ----------
    cop_margin : float
        d, m: the exact centre of pressure kept this far inside the sole. 5 mm: the
        plans keep 2-3 cm, so feedback has 1.5-2.5 cm of the sole to use (with 2 cm, T3's
        plan rides the QP's own limit and its feedback has none; docs/simulation.md).
    friction : float
        phi, fraction of the nominal mu the foot may use.
    fn_min : float
        Least foot normal force, N.
    slack_weight : float
        Weight of a violated row (N or N m, squared and linear), against 1/(N m)^2 on
        the torque change.
    bias : bool
        Correct the predicted reaction by the previous steps' measured error.
    bias_gain : float
        Low-pass gain of that correction per step (1: the last step's error alone).
    solver : str
        CasADi conic plugin: qpoases, osqp, highs or proxqp.
    preview : int
        Steps ahead (0: this step only) whose foot rows the QP also imposes, predicting the
        closed loop (the LQR law plus the same torque correction held over the preview)
        with the step linearised along the reference.
    cost : {'lqr', 'torque'}
        Distance to the LQR torque measured by the LQR's own one-step cost
        (u - u_lqr)' (R + B' P_(k+1) B) (u - u_lqr), so that the QP gives up the torque
        change that harms the cost-to-go least; or plainly |u - u_lqr|^2.
    """

    cop_margin: float = 0.005
    friction: float = 0.8
    fn_min: float = 50.0
    slack_weight: float = 1.0e3
    bias: bool = True
    bias_gain: float = 1.0
    solver: str = "qpoases"
    cost: str = "lqr"
    preview: int = 0


class FootQp(Tvlqr):
    """The LQR torque projected onto this step's foot constraints by a QP."""

    kind = "qp"

    def __init__(self, ref, model_plant, times, u_max, weights: LqrWeights = DEFAULT_WEIGHTS,
                 settings: QpSettings = QpSettings(), cache: dict | None = None,
                 compliance: ComplianceSettings | None = None):
        super().__init__(ref, model_plant, times, u_max, weights, cache)
        compliance = compliance or ComplianceSettings()
        self.settings, self.compliance = settings, compliance
        self.filter = StiffnessFilter(compliance)
        self.mu_filter = StiffnessFilter(compliance, friction=True)
        self._sens_mu = 0.0
        self.shift = (ContactShift(model_plant.model, model_plant.cp, compliance)
                      if compliance.enabled and compliance.shift else None)
        self._probe = Plant(model_plant.model, model_plant.cp, model_plant.dt,
                            model_plant.method, model_plant.fun)
        self._p_nom = model_plant.p[:NP].copy()
        self._sens = 0.0
        m = model_plant.model
        self.h0, self.a0f, self.a0b = m.h0, m.a0f, m.a0b
        self.mu = float(model_plant.cp.mu)
        n = 11  # u (5); slacks fn_min, friction, centre of pressure: this step (3), preview (3)
        self.nv = n
        H = ca.DM.zeros(n, n)
        self._H = np.zeros((n, n))
        self._H[:5, :5] = np.eye(5)
        self._slack_w = settings.slack_weight * np.r_[np.ones(3), np.full(3, PREVIEW_WEIGHT)]
        self._H[5:, 5:] = np.diag(self._slack_w)
        H = ca.DM(self._H)
        self.nrow = 5 * (1 + settings.preview)
        A = ca.DM.ones(self.nrow, n)
        opts = {"qpoases": {"printLevel": "none", "sparse": False, "error_on_fail": False},
                "osqp": {"osqp": {"verbose": False, "eps_abs": 1e-7, "eps_rel": 1e-7,
                                  "polish": True}, "error_on_fail": False},
                "highs": {"highs": {"output_flag": False}, "error_on_fail": False},
                "proxqp": {"proxqp": {"eps_abs": 1e-7}, "error_on_fail": False}}
        with _stdout_silenced():   # qpOASES prints its licence for every new solver memory
            self.qp = ca.conic("foot_qp", settings.solver, {"h": H.sparsity(),
                               "a": A.sparsity()}, opts.get(settings.solver, {}))
            self._call = FastCall(self.qp)
        self._index = {self.qp.name_in(i): i for i in range(self.qp.n_in())}
        self._lbx = np.r_[-self.u_max, np.zeros(6)]
        self._ubx = np.r_[self.u_max, np.full(6, np.inf)]
        self.bias = np.zeros(2)
        self._pred = None
        self.z = model_plant.guess()
        self.slack_steps = 0
        self.max_slack = 0.0
        self.failures = 0
        self.lin_failures = 0

    def params(self) -> dict:
        """The summary's ``controller`` entry, with the QP's and the estimator's settings."""
        return {**super().params(), "kind": self.kind, "qp": asdict(self.settings),
                "compliance": asdict(self.compliance)}

    def p_hat(self, theta: float, theta_mu: float = 0.0) -> np.ndarray:
        """The nominal parameter vector (14,) with kappa scaled by e^theta, mu by
        e^theta_mu.

        Parameters
        ----------
        theta : float
            Log of the stiffness scale.
        theta_mu : float
            Log of the friction scale.
        """
        p = self._p_nom.copy()
        p[10] *= np.exp(theta)
        p[13] *= np.exp(theta_mu)
        return p

    def rows(self, r_bar: np.ndarray, Fu: np.ndarray, u_bar: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray]:
        """Rows G u + slack >= lb of the foot constraints (5, 5) and their bounds (5,).

        The reaction is r(u) = r_bar + Fu (u - u_bar); rows: fn0 >= fn_min;
        phi mu fn0 -+ ft0 >= 0; (a0f - d) fn0 + h0 ft0 - u_1 >= 0; (a0b - d) fn0 - h0 ft0
        + u_1 >= 0.

        Parameters
        ----------
        r_bar : ndarray, shape (2,)
            Predicted foot reaction (ft0, fn0) at ``u_bar``, N.
        Fu : ndarray, shape (2, 5)
            d (ft0, fn0) / d u, N / (N m).
        u_bar : ndarray, shape (5,)
            The torque of the linearisation, N m.

        Returns
        -------
        G : ndarray, shape (5, 5)
        lb : ndarray, shape (5,)
            N for the fn0 and friction rows, N m for the centre-of-pressure rows.
        """
        s = self.settings
        fm = s.friction * self.mu
        # c . (ft0, fn0) + e . u per row
        C = np.array([[0.0, 1.0], [-1.0, fm], [1.0, fm], [self.h0, self.a0f - s.cop_margin],
                      [-self.h0, self.a0b - s.cop_margin]])
        E = np.zeros((5, 5))
        E[3, 0], E[4, 0] = -1.0, 1.0
        G = C @ Fu + E
        lb = np.array([s.fn_min, 0.0, 0.0, 0.0, 0.0]) - C @ (r_bar - Fu @ u_bar)
        return G, lb

    def preview_rows(self, k: int, x: np.ndarray, st, B: np.ndarray, u_lqr: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
        """Foot rows of steps k+1 .. k+H as G u >= lb (5 H, 5), predicted linearly.

        With du = u - u_lqr held over the preview, the error e = x - x_ref after this step is
        st.x1 - x_ref,k+1 + B du, then e' = A e + B v + d with v = -K e + du (the torque
        relative to u_ff) on the reference's own linearisation (A, B, Fx, Fu, the reaction r
        and the drift d of the reference under the step); the reaction r + Fx e + Fu v (plus
        the measured bias) and u_1 = u_ff,1 + v_1 are affine in du.

        Parameters
        ----------
        k : int
            Step index.
        x : ndarray, shape (10,)
            State at step k; the prediction starts from ``st``, the step from it.
        st : StepResult
            This step from x with ``u_lqr`` on the controller's model.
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
        s, L, M = self.settings, self.lin_ref, len(self.times)
        fm = s.friction * self.mu
        C3 = np.array([[0.0, 1.0, 0.0], [-1.0, fm, 0.0], [1.0, fm, 0.0],
                       [self.h0, self.a0f - s.cop_margin, -1.0],
                       [-self.h0, self.a0b - s.cop_margin, 1.0]])
        base = np.array([s.fn_min, 0.0, 0.0, 0.0, 0.0])
        j1 = min(k + 1, M - 1)
        c, D = st.x1 - self.x_ref[j1], B.copy()  # e = c + D du
        eye = np.eye(5)
        Gs, lbs = [], []
        bias = self.bias if s.bias else 0.0
        for j in range(1, s.preview + 1):
            i = min(k + j, M - 1)
            K = self.K[i]
            vc, vD = -K @ c, -K @ D + eye
            wc = np.r_[L["r"][i] + L["Fx"][i] @ c + L["Fu"][i] @ vc + bias,
                       self.u_ff[i][0] + vc[0]]
            wD = np.vstack([L["Fx"][i] @ D + L["Fu"][i] @ vD, vD[0:1]])
            # rows C3 (wc + wD du) >= base  ->  (C3 wD) u >= base - C3 wc + (C3 wD) u_lqr
            G = C3 @ wD
            Gs.append(G)
            lbs.append(base - C3 @ wc + G @ u_lqr)
            c = L["A"][i] @ c + L["B"][i] @ vc + L["d"][i]
            D = L["A"][i] @ D + L["B"][i] @ vD
        return np.vstack(Gs), np.concatenate(lbs)

    def __call__(self, k, x, measured):
        s, comp = self.settings, self.compliance
        if s.bias and measured is not None and self._pred is not None:
            self.bias = self.bias + s.bias_gain * (measured - self._pred - self.bias)
        if measured is not None and self._pred is not None:
            if comp.enabled:
                self.filter.update(measured[1] - self._pred[1], self._sens)
            if comp.mu:
                self.mu_filter.update(measured[0] - self._pred[0], self._sens_mu)
        theta = self.filter.theta if comp.enabled else 0.0
        theta_mu = self.mu_filter.theta if comp.mu else 0.0
        self.mu = self._p_nom[13] * np.exp(theta_mu)
        p_hat = self.p_hat(theta, theta_mu)
        dx = self.shift(self.x_ref[k], theta) if self.shift is not None else 0.0
        u_lqr = np.clip(self.u_ff[k] - self.K[k] @ (x - self.x_ref[k] - dx),
                        -self.u_max, self.u_max)
        t0 = time.perf_counter()
        st, _, B, _, Fu = self.nominal.linearise(x, u_lqr, self.z, p_hat)
        t1 = time.perf_counter()
        self.wall["linearise"] += t1 - t0
        if not st.residual <= 1e-6:  # Newton failed on the full step: no linear model
            self.lin_failures += 1
            self.z = self.nominal.guess()
            self._pred = None
            return self.clip(u_lqr)
        self.z = st.z
        if comp.enabled:  # d fn0_pred / d theta, for the next step's filter update
            probe = self._probe.step(x, u_lqr, st.z, self.p_hat(theta + comp.fd, theta_mu))
            self._sens = (probe.reaction[1] - st.reaction[1]) / comp.fd
        if comp.mu:  # d ft0_pred / d theta_mu
            probe = self._probe.step(x, u_lqr, st.z, self.p_hat(theta, theta_mu + comp.fd))
            self._sens_mu = (probe.reaction[0] - st.reaction[0]) / comp.fd
        r_bar = st.reaction + (self.bias if s.bias else 0.0)
        G, lb = self.rows(r_bar, Fu, u_lqr)
        if s.preview:
            Gp, lbp = self.preview_rows(k, x, st, B, u_lqr)
            G, lb = np.vstack([G, Gp]), np.r_[lb, lbp]
        A = np.zeros((self.nrow, self.nv))
        A[:, :5] = G
        A[0, 5] = 1.0
        A[1:3, 6] = 1.0
        A[3:5, 7] = 1.0
        A[5::5, 8] = 1.0
        A[6::5, 9] = A[7::5, 9] = 1.0
        A[8::5, 10] = A[9::5, 10] = 1.0
        Hu = self.R + B.T @ self.P[k + 1] @ B if s.cost == "lqr" else np.eye(5)
        self._H[:5, :5] = 0.5 * (Hu + Hu.T)
        g = np.r_[-self._H[:5, :5] @ u_lqr, self._slack_w]
        c = self._call
        for name, value in (("h", self._H), ("g", g), ("a", A), ("lba", lb),
                            ("uba", np.full(self.nrow, np.inf)), ("lbx", self._lbx),
                            ("ubx", self._ubx), ("x0", np.r_[u_lqr, np.zeros(6)])):
            c.args[self._index[name]][:] = np.ravel(value, order="F")
        c()
        self.wall["qp"] += time.perf_counter() - t1
        z = c.res[0].copy()
        if not np.all(np.isfinite(z)):
            self.failures += 1
            z = np.r_[u_lqr, np.zeros(6)]
        u = z[:5]
        slack = float(np.max(z[5:8]))
        if slack > 1e-6:
            self.slack_steps += 1
            self.max_slack = max(self.max_slack, slack)
        self._pred = st.reaction + Fu @ (u - u_lqr)
        return self.clip(u)

    def qp_report(self) -> dict:
        """Slack use and solver failures, for summary.json."""
        return {"slack_steps": self.slack_steps, "max_slack": self.max_slack,
                "failures": self.failures, "linearisation_failures": self.lin_failures,
                "kappa_scale_estimate": float(np.exp(self.filter.theta)),
                "mu_estimate": float(self.mu),
                "fn0_bias_estimate": self.filter.bias}
