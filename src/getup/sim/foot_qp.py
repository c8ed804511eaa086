"""The ``qp`` controller: the LQR torque projected by a small QP onto the foot constraints.

At state x the foot reaction after one step is r(u) ~ r(u_lqr) + F_u (u - u_lqr) (the step
linearised in u), so the friction cone |ft0| <= phi mu fn0, the exact centre of pressure
-a0b + d <= (u_1 - h0 ft0) / fn0 <= a0f - d (multiplied by fn0) and fn0 >= fn_min are
linear rows in u. Slacks (heavily weighted) keep the QP feasible. With ``bias`` the
prediction is corrected by the last step's measured minus predicted reaction, as an ankle
force sensor would allow.

The QP's variables v (:data:`NV` = 11) and its rows, A v >= lba:

==========  ========================================================================
variables   ``v[U]`` the torque u (5), N m; ``v[SLACK]`` this step's slacks of the rows
            fn_min, friction and centre of pressure (3); ``v[PREVIEW_SLACK]`` the
            same three slacks shared by every preview step's rows (3)
rows        :data:`ROWS` per step (5): this step's, then ``QpSettings.preview`` steps'
==========  ========================================================================

A row of one step, in the order of :data:`ROWS` (ft0, fn0 the predicted reaction, phi mu
the friction the QP may use, d the centre-of-pressure margin):

- ``fn_min``: fn0 >= fn_min;
- ``friction_ahead``: phi mu fn0 - ft0 >= 0 (ft0 <= phi mu fn0);
- ``friction_behind``: phi mu fn0 + ft0 >= 0 (ft0 >= -phi mu fn0);
- ``cop_toe``: (a0f - d) fn0 + h0 ft0 - u_1 >= 0 (x_p <= a0f - d);
- ``cop_heel``: (a0b - d) fn0 - h0 ft0 + u_1 >= 0 (x_p >= -a0b + d).

Each row has the slack :data:`ROW_SLACK` names (the two friction rows share one, so do the
two centre-of-pressure rows).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass

import casadi as ca
import numpy as np

from getup.sim.compliance import ComplianceSettings, ContactShift, StiffnessFilter
from getup.sim.controllers import Tvlqr
from getup.sim.fastcall import FastCall, stdout_silenced
from getup.sim.foot_preview import preview_rows
from getup.sim.lqr import DEFAULT_WEIGHTS, LqrWeights
from getup.sim.plant import NP, Param, Plant

ROWS = ("fn_min", "friction_ahead", "friction_behind", "cop_toe", "cop_heel")
"""The foot rows of one step, in order (see the module docstring)."""
ROW_SLACK = (0, 1, 1, 2, 2)
"""The slack of each row of :data:`ROWS`: fn_min, friction, centre of pressure."""
NU = 5
"""Torques among the QP's variables."""
NSLACK = 3
"""Slacks of one step's rows."""
U = slice(0, NU)
SLACK = slice(NU, NU + NSLACK)
PREVIEW_SLACK = slice(NU + NSLACK, NU + 2 * NSLACK)
NV = NU + 2 * NSLACK
"""The QP's variables: u, this step's slacks, the preview's slacks."""

PREVIEW_WEIGHT = 0.01
"""Weight of a violated preview row relative to one of the current step: the preview
warns early, the current step's rows are the ones that must hold."""


@dataclass(frozen=True)
class QpSettings:
    """Foot margins of the ``qp`` controller and its QP solver.

    Attributes
    ----------
    cop_margin : float
        d, m: the exact centre of pressure kept this far inside the sole. 5 mm: the
        robust runs keep 2-3 cm, so feedback has 1.5-2.5 cm of the sole to use (with 2 cm, T3's
        robust run rides the QP's own limit and its feedback has none; docs/notes.md).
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
    """The LQR torque projected onto this step's foot constraints by a QP.

    Parameters
    ----------
    ref, model_plant, times, u_max, weights, cache
        As for :class:`getup.sim.controllers.Tvlqr`.
    settings : QpSettings
        The foot margins, the QP's cost and solver, the preview.
    compliance : ComplianceSettings, optional
        The contact-stiffness estimate (default: on, :class:`ComplianceSettings`).
    """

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
        self.nv = NV
        self._H = np.zeros((NV, NV))  # the cost's Hessian: torques, then the slacks' weights
        self._H[U, U] = np.eye(NU)
        self._slack_w = settings.slack_weight * np.r_[np.ones(NSLACK),
                                                      np.full(NSLACK, PREVIEW_WEIGHT)]
        self._H[NU:, NU:] = np.diag(self._slack_w)
        self.nrow = len(ROWS) * (1 + settings.preview)
        opts = {"qpoases": {"printLevel": "none", "sparse": False, "error_on_fail": False},
                "osqp": {"osqp": {"verbose": False, "eps_abs": 1e-7, "eps_rel": 1e-7,
                                  "polish": True}, "error_on_fail": False},
                "highs": {"highs": {"output_flag": False}, "error_on_fail": False},
                "proxqp": {"proxqp": {"eps_abs": 1e-7}, "error_on_fail": False}}
        with stdout_silenced():   # qpOASES prints its licence for every new solver memory
            self.qp = ca.conic("foot_qp", settings.solver,
                               {"h": ca.DM(self._H).sparsity(),
                                "a": ca.DM.ones(self.nrow, NV).sparsity()},
                               opts.get(settings.solver, {}))
            self._call = FastCall(self.qp)
        self._index = {self.qp.name_in(i): i for i in range(self.qp.n_in())}
        self._lbx = np.r_[-self.u_max, np.zeros(2 * NSLACK)]
        self._ubx = np.r_[self.u_max, np.full(2 * NSLACK, np.inf)]
        self._slack_columns = self._slack_pattern()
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
        p[Param.KAPPA] *= np.exp(theta)
        p[Param.MU] *= np.exp(theta_mu)
        return p

    def coefficients(self) -> tuple[np.ndarray, np.ndarray]:
        """Each row of :data:`ROWS` as c . (ft0, fn0, u_1) >= base.

        Returns
        -------
        C : ndarray, shape (5, 3)
            Coefficients of ft0 (-), fn0 (-) and u_1 (1/m), one row of :data:`ROWS` a row.
        base : ndarray, shape (5,)
            N for the fn0 and friction rows, N m for the centre-of-pressure rows.
        """
        s = self.settings
        fm = s.friction * self.mu
        C = np.array([[0.0, 1.0, 0.0],                                # fn_min
                      [-1.0, fm, 0.0],                                # friction_ahead
                      [1.0, fm, 0.0],                                 # friction_behind
                      [self.h0, self.a0f - s.cop_margin, -1.0],       # cop_toe
                      [-self.h0, self.a0b - s.cop_margin, 1.0]])      # cop_heel
        return C, np.array([s.fn_min, 0.0, 0.0, 0.0, 0.0])

    def rows(self, r_bar: np.ndarray, Fu: np.ndarray, u_bar: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray]:
        """Rows G u + slack >= lb of this step's foot constraints (5, 5) and their bounds (5,).

        The reaction is r(u) = r_bar + Fu (u - u_bar); the rows are :data:`ROWS`.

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
        C3, base = self.coefficients()
        C = np.ascontiguousarray(C3[:, :2])  # c . (ft0, fn0) + e . u per row
        E = np.zeros((len(ROWS), NU))
        E[:, 0] = C3[:, 2]
        G = C @ Fu + E
        lb = base - C @ (r_bar - Fu @ u_bar)
        return G, lb

    def _slack_pattern(self) -> np.ndarray:
        """The slack columns of the constraint matrix (nrow, NV): 1 where a row has its slack.

        This step's rows (the first five) have this step's slacks, every preview step's rows
        the preview's, each row the one :data:`ROW_SLACK` names.
        """
        A = np.zeros((self.nrow, NV))
        n = len(ROWS)
        for row, slack in enumerate(ROW_SLACK):
            A[row, SLACK.start + slack] = 1.0
            A[n + row::n, PREVIEW_SLACK.start + slack] = 1.0
        return A

    def _update_estimates(self, measured: np.ndarray | None) -> tuple[float, float]:
        """Feed the last step's measured reaction to the bias and the estimators.

        Parameters
        ----------
        measured : ndarray, shape (2,), or None
            The foot reaction (ft0, fn0) measured over the last step, N; None at the start.

        Returns
        -------
        theta, theta_mu : float
            Logs of the estimated stiffness and friction scales (0 where not estimated).
        """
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
        return theta, theta_mu

    def _probe_sensitivities(self, x: np.ndarray, u_lqr: np.ndarray, st, theta: float,
                             theta_mu: float) -> None:
        """d fn0 / d theta and d ft0 / d theta_mu of the predicted step, by finite
        differences of one more step each, for the next step's estimator updates."""
        comp = self.compliance
        if comp.enabled:
            probe = self._probe.step(x, u_lqr, st.z, self.p_hat(theta + comp.fd, theta_mu))
            self._sens = (probe.reaction[1] - st.reaction[1]) / comp.fd
        if comp.mu:
            probe = self._probe.step(x, u_lqr, st.z, self.p_hat(theta, theta_mu + comp.fd))
            self._sens_mu = (probe.reaction[0] - st.reaction[0]) / comp.fd

    def _solve(self, k: int, G: np.ndarray, lb: np.ndarray, B: np.ndarray,
               u_lqr: np.ndarray) -> np.ndarray:
        """Solve the QP of step k: min (u - u_lqr)' H_u (u - u_lqr) / 2 + w . (s + s^2 / 2)
        over v = (u, slacks s) with A v >= lb and the torque limits.

        H_u = R + B' P_(k+1) B (``cost = "lqr"``) or I; w the slack weights
        (``slack_weight``, times :data:`PREVIEW_WEIGHT` for the preview's slacks).

        Parameters
        ----------
        k : int
            Step index.
        G : ndarray, shape (nrow, 5)
            The rows' torque coefficients (this step's, then the preview's).
        lb : ndarray, shape (nrow,)
            Their lower bounds.
        B : ndarray, shape (10, 5)
            d x1 / d u of this step (for the ``lqr`` cost).
        u_lqr : ndarray, shape (5,)
            The clipped LQR torque, N m.

        Returns
        -------
        ndarray, shape (11,)
            The solution v, or (u_lqr, 0) if the solver returned a non-finite one (counted in
            ``failures``).
        """
        A = self._slack_columns.copy()
        A[:, U] = G
        Hu = self.R + B.T @ self.P[k + 1] @ B if self.settings.cost == "lqr" else np.eye(NU)
        self._H[U, U] = 0.5 * (Hu + Hu.T)
        g = np.r_[-self._H[U, U] @ u_lqr, self._slack_w]
        c = self._call
        for name, value in (("h", self._H), ("g", g), ("a", A), ("lba", lb),
                            ("uba", np.full(self.nrow, np.inf)), ("lbx", self._lbx),
                            ("ubx", self._ubx), ("x0", np.r_[u_lqr, np.zeros(2 * NSLACK)])):
            c.args[self._index[name]][:] = np.ravel(value, order="F")
        c()
        z = c.res[0].copy()
        if not np.all(np.isfinite(z)):
            self.failures += 1
            z = np.r_[u_lqr, np.zeros(2 * NSLACK)]
        return z

    def __call__(self, k: int, x: np.ndarray, measured: np.ndarray | None) -> np.ndarray:
        """The torque of step k: the LQR torque, projected onto the foot's rows by the QP.

        The measured reaction updates the bias and the stiffness estimate; the LQR torque
        u_lqr (clipped to the limits) is the linearisation point of this step on the
        controller's model with the estimated law; the QP then finds the torque nearest
        u_lqr (in the LQR's own one-step cost) whose predicted reaction keeps the rows of
        :data:`ROWS`, relaxed by slacks. Without a linear model (Newton failed on the full
        step) the step's torque is u_lqr.

        Parameters
        ----------
        k : int
            Step index (the reference and the gains of step k).
        x : ndarray, shape (10,)
            Measured state [q (rad), qd (rad/s)] at the start of the step.
        measured : ndarray, shape (2,), or None
            The foot reaction (ft0, fn0) measured over the last step (the ankle force
            sensor), N; None at the first step.

        Returns
        -------
        ndarray, shape (5,)
            Joint torques, N m, within the torque limits.
        """
        s = self.settings
        theta, theta_mu = self._update_estimates(measured)
        self.mu = self._p_nom[Param.MU] * np.exp(theta_mu)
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
        self._probe_sensitivities(x, u_lqr, st, theta, theta_mu)
        r_bar = st.reaction + (self.bias if s.bias else 0.0)
        G, lb = self.rows(r_bar, Fu, u_lqr)
        if s.preview:
            Gp, lbp = preview_rows(self, k, st, B, u_lqr)
            G, lb = np.vstack([G, Gp]), np.r_[lb, lbp]
        z = self._solve(k, G, lb, B, u_lqr)
        self.wall["qp"] += time.perf_counter() - t1
        u = z[U]
        slack = float(np.max(z[SLACK]))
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
